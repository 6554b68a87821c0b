"""``furscene batch`` manifests: one JSON object a line, each turned into a job a worker can run.

An item names a mesh and any option of ``furscene render`` by its command-line
name (``"size": "320x240"``, ``"length": 0.1``, ``"no-wind": true``,
``"base-color": [0.5, 0.4, 0.3]``), plus the batch's own keys:

``mesh``      the mesh ('sphere', 'teapot' or a file, relative to the manifest's folder)
``out``       the image, relative to the output folder (default ``NNNNNN_<mesh>.png``);
              with several views a ``%d`` pattern, or ``_000``, ``_001``... before the suffix
``views``     cameras placed round the object (turntable poses), default 1
``outputs``   any of ``rgba``, ``depth``, ``mask``, ``camera`` (default ``["rgba"]``)

The options go through the render command's own parser and its own checks,
so an item is refused exactly as ``furscene render`` would refuse it, in one
line. Nothing here imports GL.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional

from .._version import __version__
from ..fur.sizes import check_size
from ..geometry.sources import BUILTIN_MESHES, check_mesh_source
from ..io.imageio import check_output_path, frame_paths
from .options import params_from_args

__all__ = ["OUTPUTS", "BatchItemError", "Job", "ManifestParser"]

OUTPUTS = ("rgba", "depth", "mask", "camera")
"""What a view can write: the image, depth (float32 .npy), the coverage mask (8-bit PNG), the camera (JSON)."""

MAX_VIEWS = 100000

# render options that make no sense per item, and what to use instead
_NOT_BATCH = {
    "output": "use 'out'",
    "frames": "use 'views' for cameras round the object",
    "fps": "a batch renders still views",
    "turntable": "use 'views'",
    "quiet": "give --quiet to furscene batch",
    "stats": "batch.json records the times",
    "target_error": "pick the configuration with furscene render first",
    "budget_ms": "pick the configuration with furscene render first",
}
_OWN_KEYS = ("mesh", "out", "views", "outputs", "preset")


class BatchItemError(ValueError):
    """One manifest item is wrong: its one-line message is recorded in failures.jsonl."""


@dataclass
class Job:
    """One manifest item, checked: what a worker needs to render and write it (plain data: it pickles)."""

    line: int
    key: str                      # the item's ``out``, relative to the output folder
    mesh: str
    args: dict                    # the render command's parsed options (vars of its Namespace)
    views: int
    outputs: List[str]
    files: List[Dict[str, str]]   # per view: output kind -> absolute path
    hash: str = ""
    meta: dict = field(default_factory=dict)

    def all_files(self) -> List[str]:
        return [p for view in self.files for p in view.values()]


def _one_line(text) -> str:
    return " ".join(str(text).split())


def _render_subparser(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    # argparse keeps its sub-commands in a private action; this is the one place that reads it
    for action in parser._actions:  # noqa: SLF001
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            return action.choices["render"]
    raise RuntimeError("the furscene parser has no render command")


def _value_text(key: str, value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or value is None or isinstance(value, dict):
        raise BatchItemError(f"option {key!r} needs a value, got {json.dumps(value)}")
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            raise BatchItemError(f"option {key!r} must be finite, got {value!r}")
        return repr(value)
    if isinstance(value, list):
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise BatchItemError(f"option {key!r} must be a list of numbers, got {json.dumps(value)}")
        if key == "size":
            if len(value) != 2:
                raise BatchItemError(f"size must be [W, H] or 'WxH', got {json.dumps(value)}")
            return f"{value[0]}x{value[1]}"
        return ",".join(repr(v) for v in value)
    raise BatchItemError(f"option {key!r} has a value of type {type(value).__name__}")


def _mesh_id(mesh: str, path: Optional[Path]) -> dict:
    """What identifies the mesh's content for the item hash: the file's size and modification time."""
    if path is None:
        return {"builtin": mesh}
    st = path.stat()
    return {"path": str(path), "size": st.st_size, "mtime_ns": st.st_mtime_ns}


def _view_paths(out: str, views: int) -> List[str]:
    if views == 1 and "%" not in out:
        return [out]
    if "%" in out:
        return frame_paths(out, views)
    stem, suffix = os.path.splitext(out)
    return [f"{stem}_{k:03d}{suffix}" for k in range(views)]


def _extra(image: str, kind: str) -> str:
    stem = os.path.splitext(image)[0]
    return {"depth": f"{stem}_depth.npy", "mask": f"{stem}_mask.png", "camera": f"{stem}_camera.json"}[kind]


class ManifestParser:
    """Turns manifest lines into :class:`Job` s, with the render command's parser and checks.

    ``build_parser(preset)`` is :func:`furscene.app.cli.build_parser` (passed in: the CLI sits above this module).
    """

    def __init__(self, build_parser: Callable[[Optional[str]], argparse.ArgumentParser], manifest: Path,
                 out_dir: Path):
        self._build = build_parser
        self._parsers: Dict[Optional[str], argparse.ArgumentParser] = {}
        self.base = manifest.resolve().parent
        self.out_dir = out_dir.resolve()
        self._seen: Dict[str, int] = {}

    def _parser(self, preset: Optional[str]):
        if preset not in self._parsers:
            top = self._build(preset)
            self._parsers[preset] = (top, _render_subparser(top))
        return self._parsers[preset]

    def parse(self, text: str, line: int) -> Job:
        """The job of manifest line ``line`` (1-based); raises :class:`BatchItemError` in one line."""
        try:
            item = json.loads(text)
        except json.JSONDecodeError as exc:
            raise BatchItemError(f"not JSON: {exc.msg} (column {exc.colno})") from None
        if not isinstance(item, dict):
            raise BatchItemError(f"an item must be a JSON object, got {type(item).__name__}")
        try:
            return self._job(item, line)
        except BatchItemError:
            raise
        except (ValueError, OSError) as exc:   # the render command's parser and checks, argparse's CliError
            raise BatchItemError(_one_line(exc) or type(exc).__name__) from None
        except Exception as exc:  # noqa: BLE001  (argparse's own error class from the CLI)
            raise BatchItemError(_one_line(exc) or type(exc).__name__) from None

    def _job(self, item: dict, line: int) -> Job:
        mesh = item.get("mesh")
        if not isinstance(mesh, str) or not mesh:
            raise BatchItemError("no 'mesh' (a file, 'sphere' or 'teapot')")
        preset = item.get("preset")
        if preset is not None and not isinstance(preset, str):
            raise BatchItemError(f"preset must be a name, got {json.dumps(preset)}")
        top, render = self._parser(preset)
        options = {opt[2:]: a for a in render._actions for opt in a.option_strings  # noqa: SLF001
                   if opt.startswith("--")}
        argv: List[str] = []
        if preset is not None:
            argv += ["--preset", preset]
        for raw_key, value in item.items():
            if raw_key in _OWN_KEYS:
                continue
            key = str(raw_key).replace("_", "-")
            action = options.get(key)
            if action is None or action.dest == "help":
                raise BatchItemError(f"unknown option {raw_key!r} (a render option by its command-line name, "
                                     "e.g. 'length', or mesh, out, views, outputs)")
            if action.dest in _NOT_BATCH:
                raise BatchItemError(f"option {raw_key!r} is not a batch option ({_NOT_BATCH[action.dest]})")
            if action.nargs == 0:
                if not isinstance(value, bool):
                    raise BatchItemError(f"option {raw_key!r} is a flag: give true (or false to leave it off)")
                if value:
                    argv.append(f"--{key}")
            else:
                argv += [f"--{key}", _value_text(key, value)]
        views = item.get("views", 1)
        if isinstance(views, bool) or not isinstance(views, int) or not 1 <= views <= MAX_VIEWS:
            raise BatchItemError(f"views must be an integer in 1..{MAX_VIEWS}, got {json.dumps(views)}")
        outputs = item.get("outputs", ["rgba"])
        if isinstance(outputs, str):
            outputs = [outputs]
        if not isinstance(outputs, list) or not outputs or not all(o in OUTPUTS for o in outputs):
            raise BatchItemError(f"outputs must be a list of {', '.join(OUTPUTS)}, got {json.dumps(outputs)}")
        outputs = [o for o in OUTPUTS if o in outputs]
        out = item.get("out")
        if out is None:
            out = f"{line:06d}_{Path(mesh).stem or 'mesh'}.png"
        if not isinstance(out, str) or not out:
            raise BatchItemError(f"out must be a file name, got {json.dumps(out)}")
        rel = Path(out)
        if rel.is_absolute() or ".." in rel.parts:
            raise BatchItemError(f"out must stay inside the output folder, got {out!r}")
        mesh_path = None
        if mesh not in BUILTIN_MESHES:
            mesh_path = (self.base / mesh) if not Path(mesh).is_absolute() else Path(mesh)
            mesh = str(mesh_path)
        image = str(self.out_dir / rel)
        args = top.parse_args(["render", mesh, "-o", image, *argv])
        # the render command's own checks (cli._render), in its order
        if args.supersample < 1:
            raise BatchItemError(f"supersample must be an integer >= 1, got {args.supersample}")
        if args.background is not None and not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in args.background):
            raise BatchItemError(f"background colour must lie in [0, 1], got {args.background!r}")
        params_from_args(args)
        width, height = args.size
        check_size(width * args.supersample, height * args.supersample)
        check_mesh_source(mesh)
        files = []
        for path in _view_paths(image, views):
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            check_output_path(path)
            view = {"rgba": path} if "rgba" in outputs else {}
            view.update({kind: _extra(path, kind) for kind in outputs if kind != "rgba"})
            files.append(view)
        key = rel.as_posix()
        if key in self._seen:
            raise BatchItemError(f"out {key!r} is also line {self._seen[key]}'s")
        self._seen[key] = line
        meta = _mesh_id(item["mesh"], mesh_path)
        record = {"args": {k: v for k, v in sorted(vars(args).items()) if k not in ("output", "mesh")},
                  "mesh": meta, "views": views, "outputs": outputs,
                  "files": [{k: Path(p).relative_to(self.out_dir).as_posix() for k, p in view.items()}
                            for view in files],      # relative: a moved output folder still resumes
                  "version": __version__}
        digest = hashlib.sha256(json.dumps(record, sort_keys=True, default=list).encode()).hexdigest()[:32]
        return Job(line=line, key=key, mesh=mesh, args=vars(args), views=views, outputs=outputs, files=files,
                   hash=digest, meta=meta)

