"""``furscene batch MANIFEST.jsonl --out DIR``: many meshes times many views, resumable.

The plan: every manifest line becomes a job (:mod:`.batch_manifest`), or a
one-line failure. A job whose hash is recorded in ``DIR/batch.json`` and
whose files all exist is skipped. The others run on an engine
(:mod:`.batch_engines`); each finished job is appended to a journal at once,
so nothing done is lost, and ``DIR/batch.json`` is rewritten atomically at
the end (also after Ctrl-C) from the old record and the journal. A failure
goes to ``DIR/failures.jsonl`` with its one-line error; the batch goes on and
exits 1, saying how many failed.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable, Dict, Optional, Sequence

from .._version import __version__
from ..io.atomic import write_bytes_atomic

__all__ = ["add_batch_parser", "run_batch", "quick_rerun", "STATE_FILE", "FAILURES_FILE"]

STATE_FILE = "batch.json"
FAILURES_FILE = "failures.jsonl"
JOURNAL_FILE = ".batch-journal.jsonl"
_REPORT_EVERY_S = 10.0


def add_batch_parser(sub) -> argparse.ArgumentParser:
    """The ``batch`` sub-command's parser, added to the CLI's sub-parsers ``sub``."""
    b = sub.add_parser("batch", help="render a manifest of meshes and views (local processes, Ray or Dask)",
                       description="Render every item of a JSONL manifest: one JSON object a line, a 'mesh' "
                                   "and any render option by its command-line name, 'out', 'views' (cameras "
                                   "round the object) and 'outputs' (rgba, depth, mask, camera). A rerun "
                                   "skips the items already done with the same parameters.")
    b.add_argument("manifest", help="the JSONL manifest")
    b.add_argument("--out", required=True, metavar="DIR", help="output folder (batch.json, failures.jsonl)")
    b.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes, each with one renderer (default: the core count); with "
                        "--address, the cluster's own")
    b.add_argument("--engine", choices=("local", "ray", "dask"), default="local",
                   help="local spawn processes (default), Ray (pip install 'furscene[ray]') or Dask "
                        "distributed (pip install 'furscene[dask]')")
    b.add_argument("--address", default=None,
                   help="an existing cluster: Ray's address or a Dask scheduler's (default: a local one)")
    b.add_argument("--quiet", action="store_true", help="no progress bar or progress lines")
    return b


def read_items(out_dir: Path) -> Dict[str, dict]:
    """The items ``DIR/batch.json`` records, with those of a journal a killed run left."""
    path, journal = out_dir / STATE_FILE, out_dir / JOURNAL_FILE
    items: Dict[str, dict] = {}
    if path.exists():
        try:
            items = dict(json.loads(path.read_text()).get("items", {}))
        except (ValueError, AttributeError) as exc:
            raise ValueError(f"{path} is not a furscene batch record ({exc}); move it away") from None
    if journal.exists():   # a run that ended without writing batch.json
        for line in journal.read_text().splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue       # a line cut by a kill: its job runs again
            items[rec.pop("key")] = rec
    return items


class _State:
    """``DIR/batch.json``'s items, a journal of the jobs finished since, and the failures of this run."""

    def __init__(self, out_dir: Path, items: Optional[Dict[str, dict]] = None):
        self.dir = out_dir
        self.path = out_dir / STATE_FILE
        self.journal_path = out_dir / JOURNAL_FILE
        self.items: Dict[str, dict] = read_items(out_dir) if items is None else items
        self._journal = open(self.journal_path, "a", encoding="utf-8")
        self._failures = open(out_dir / FAILURES_FILE, "w", encoding="utf-8")
        self.n_failed = 0

    def done(self, key: str, job_hash: str) -> bool:
        rec = self.items.get(key)
        return rec is not None and rec.get("hash") == job_hash

    def record(self, result: dict, quick: Optional[dict] = None) -> None:
        rec = {"hash": result["hash"], "line": result["line"], "images": result["images"],
               "ms": round(result["ms"], 3), "render_ms": round(result["render_ms"], 3)}
        if quick:
            rec["quick"] = quick
        self.items[result["key"]] = rec
        self._journal.write(json.dumps({"key": result["key"], **rec}) + "\n")
        self._journal.flush()

    def fail(self, line: int, key: Optional[str], error: str) -> None:
        self.n_failed += 1
        self._failures.write(json.dumps({"line": line, "out": key, "error": error}) + "\n")
        self._failures.flush()

    def save(self, run: dict) -> None:
        self._journal.flush()
        text = json.dumps({"format": 1, "items": self.items, "run": run}, indent=1) + "\n"
        write_bytes_atomic(self.path, text.encode())
        self._journal.close()
        self._failures.close()
        try:
            os.unlink(self.journal_path)
        except OSError:
            pass


class _Progress:
    """tqdm on a terminal, a line every few seconds otherwise, nothing with --quiet."""

    def __init__(self, total: int, quiet: bool):
        self.total, self.quiet = total, quiet
        self.n = self.images = self.failed = 0
        self.t0 = self.last = time.monotonic()
        self.bar = None
        if not quiet and total and getattr(sys.stderr, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="furscene batch", unit="item", file=sys.stderr, dynamic_ncols=True)

    def update(self, result: dict) -> None:
        self.n += 1
        self.images += result["images"]
        self.failed += not result["ok"]
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, refresh=False)
        elif not self.quiet and time.monotonic() - self.last >= _REPORT_EVERY_S:
            self.last = time.monotonic()
            rate = self.images / max(self.last - self.t0, 1e-9)
            print(f"furscene batch: {self.n}/{self.total} items, {self.failed} failed, {rate:.2f} images/s",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _cleanup_temp(job) -> None:
    """Remove the temporary files a killed worker may have left beside ``job``'s outputs."""
    for path in job.all_files():
        p = Path(path)
        for tmp in p.parent.glob("." + p.name[:128] + ".*.tmp"):
            try:
                tmp.unlink()
            except OSError:
                pass


def _out_of(text: str) -> Optional[str]:
    """The ``out`` a refused line names, if it names one, for its failure record."""
    try:
        out = json.loads(text).get("out")
    except (ValueError, AttributeError):
        return None
    return out if isinstance(out, str) else None


def code_stamp() -> str:
    """The package's version and the sizes and times of its files (and the shaders beside it): the
    shortcut of :func:`quick_plan` holds only while none of them changed."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(__version__.encode())
    for top in (root, root.parent / "shaders"):
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for name in sorted(filenames):
                if not name.endswith(".pyc"):
                    st = os.stat(os.path.join(dirpath, name))
                    h.update(f"{os.path.relpath(dirpath, top)}/{name}:{st.st_size}:{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:32]


def line_key(stamp: str, manifest: Path, out_dir: Path, text: str) -> str:
    """What a manifest line means, short of parsing it: its text, where it is read from and written to
    (relative meshes, outputs, presets), and the code that reads it."""
    where = [stamp, str(manifest.resolve().parent), str(out_dir.resolve()), os.getcwd(), text.strip()]
    return hashlib.sha256(json.dumps(where).encode()).hexdigest()[:32]


def _mesh_unchanged(mesh) -> bool:
    if not isinstance(mesh, dict):
        return False
    if "builtin" in mesh:
        return True
    try:
        st = os.stat(mesh["path"])
    except (OSError, KeyError, TypeError):
        return False
    return st.st_size == mesh.get("size") and st.st_mtime_ns == mesh.get("mtime_ns")


def quick_plan(manifest: Path, out_dir: Path, items: Dict[str, dict]) -> Optional[int]:
    """The number of items when every line of ``manifest`` is done already, known without parsing a
    line (nothing but the standard library): each line's :func:`line_key` is a recorded item's, its
    mesh file has the recorded size and time and its files all exist. None otherwise: then every
    line is parsed and checked against its hash (:func:`_plan`)."""
    recorded: Dict[str, dict] = {}
    for rec in items.values():
        quick = rec.get("quick") if isinstance(rec, dict) else None
        if isinstance(quick, dict) and isinstance(quick.get("text"), str):
            recorded[quick["text"]] = quick
    if not recorded:
        return None
    stamp, seen, lines = code_stamp(), set(), 0
    with open(manifest, encoding="utf-8") as f:
        for text in f:
            if not text.strip() or text.lstrip().startswith("#"):
                continue
            lines += 1
            key = line_key(stamp, manifest, out_dir, text)
            quick = recorded.get(key)
            if quick is None or key in seen:     # a repeated line: the parser reports its duplicate 'out'
                return None
            seen.add(key)
            files = quick.get("files")
            if not files or not _mesh_unchanged(quick.get("mesh")) or \
                    not all(os.path.exists(out_dir / p) for p in files):
                return None
    return lines


def _quick_record(job, stamp: str, manifest: Path, out_dir: Path, text: str) -> dict:
    return {"text": line_key(stamp, manifest, out_dir, text), "mesh": job.meta,
            "files": [Path(p).resolve().relative_to(out_dir.resolve()).as_posix() for p in job.all_files()]}


def _plan(args, build_parser, state: _State, out_dir: Path):
    from .batch_manifest import BatchItemError, ManifestParser

    manifest = Path(args.manifest)
    parser = ManifestParser(build_parser, manifest, out_dir)
    stamp = code_stamp()
    todo, skipped, lines = [], 0, 0
    quick: Dict[str, dict] = {}
    with open(args.manifest, encoding="utf-8") as f:
        for number, text in enumerate(f, start=1):
            if not text.strip() or text.lstrip().startswith("#"):
                continue
            lines += 1
            try:
                job = parser.parse(text, number)
            except BatchItemError as exc:
                state.fail(number, _out_of(text), str(exc))
                continue
            quick[job.key] = _quick_record(job, stamp, manifest, out_dir, text)
            if state.done(job.key, job.hash) and all(os.path.exists(p) for p in job.all_files()):
                skipped += 1
                state.items[job.key]["quick"] = quick[job.key]   # the next rerun needs no parse
            else:
                todo.append(job)
    return todo, skipped, lines, quick


class _Refused(Exception):
    pass


class _QuietParser(argparse.ArgumentParser):
    def error(self, message):
        raise _Refused(message)


def quick_rerun(argv: Sequence[str]) -> Optional[int]:
    """``furscene batch ARGS`` when everything is done already (:func:`quick_plan`), importing nothing
    beyond the standard library; None when it is not (or the arguments are not plain): then the
    command line goes to the full CLI, which parses every line."""
    argv = list(argv)
    if any(a in ("-h", "--help") for a in argv):
        return None
    top = _QuietParser(prog="furscene", add_help=False)
    add_batch_parser(top.add_subparsers(dest="command"))
    try:
        args = top.parse_args(["batch", *argv])
        return run_batch(args, None, quick_only=True)
    except (_Refused, ValueError, OSError):
        return None


def run_batch(args, build_parser: Optional[Callable[[Optional[str]], argparse.ArgumentParser]],
              quick_only: bool = False) -> Optional[int]:
    """Run ``furscene batch`` (``args`` from :func:`add_batch_parser`); returns the exit code (with
    ``quick_only``: None, having changed nothing, unless every item is done already)."""
    manifest = Path(args.manifest)
    if not manifest.is_file():
        raise ValueError(f"manifest {args.manifest!r} is not a file")
    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    out_dir = Path(args.out)
    t_start = time.perf_counter()
    items = read_items(out_dir) if out_dir.is_dir() else {}
    done = quick_plan(manifest, out_dir, items) if items else None
    if done is None and quick_only:
        return None
    out_dir.mkdir(parents=True, exist_ok=True)
    state = _State(out_dir, items)
    if done is not None:
        todo, skipped, n_items, quick = [], done, done, {}
    else:
        todo, skipped, n_items, quick = _plan(args, build_parser, state, out_dir)
    bad_lines = state.n_failed
    progress = _Progress(len(todo), args.quiet)
    run = {"manifest": str(manifest), "engine": args.engine, "workers": workers, "items": n_items,
           "skipped": skipped, "rendered": 0, "failed": 0, "interrupted": False}
    stats = {"images": 0, "ms": 0.0, "render_ms": 0.0, "warm_images": 0, "warm_ms": 0.0, "warm_render_ms": 0.0,
             "warm_cpu_ms": 0.0}
    t_engine = time.perf_counter()
    inflight: Dict[object, object] = {}
    engine = None
    interrupted = killed = False
    try:
        if todo:
            from .batch_engines import make_engine

            engine = make_engine(args.engine, workers, args.address)
            cap = 2 * engine.workers
            queue = iter(todo)
            exhausted = False
            while True:
                try:
                    while not interrupted and not exhausted and len(inflight) < cap:
                        job = next(queue, None)
                        if job is None:
                            exhausted = True
                            break
                        inflight[engine.submit(asdict(job))] = job
                    if not inflight:
                        break
                    for handle, result in engine.done(list(inflight), 0.5):
                        job = inflight.pop(handle)
                        if result["ok"]:
                            state.record(result, quick.get(job.key))
                            run["rendered"] += 1
                            stats["images"] += result["images"]
                            stats["ms"] += result["ms"]
                            stats["render_ms"] += result["render_ms"]
                            if not result["cold"]:
                                stats["warm_images"] += result["images"]
                                stats["warm_ms"] += result["ms"]
                                stats["warm_render_ms"] += result["render_ms"]
                                stats["warm_cpu_ms"] += result["cpu_ms"]
                        else:
                            state.fail(job.line, job.key, result["error"])
                        progress.update(result)
                except KeyboardInterrupt:
                    if interrupted:      # the second Ctrl-C: stop the workers now
                        killed = True
                        engine.kill()
                        for job in inflight.values():
                            _cleanup_temp(job)
                        inflight.clear()
                        break
                    interrupted = True
                    print(f"\nfurscene batch: interrupted: finishing the {len(inflight)} items in progress "
                          "(Ctrl-C again to stop them)", file=sys.stderr, flush=True)
    finally:
        progress.close()
        if engine is not None and not killed:
            try:
                engine.close()
            except BaseException:  # noqa: BLE001  (a Ctrl-C during the shutdown: the record comes first)
                pass
        seconds = time.perf_counter() - t_start
        images, warm = stats["images"], stats["warm_images"]
        run.update({
            "failed": state.n_failed, "interrupted": interrupted, "images": images,
            "seconds": round(seconds, 3), "engine_seconds": round(time.perf_counter() - t_engine, 3),
            "job_ms_per_image": round(stats["ms"] / images, 3) if images else None,
            "render_ms_per_image": round(stats["render_ms"] / images, 3) if images else None,
            # the same without the jobs that started a worker's renderer: the steady cost of an item
            "warm_job_ms_per_image": round(stats["warm_ms"] / warm, 3) if warm else None,
            "warm_render_ms_per_image": round(stats["warm_render_ms"] / warm, 3) if warm else None,
            # CPU time (all of a worker's threads) per image: what an image costs whatever the load
            "warm_cpu_ms_per_image": round(stats["warm_cpu_ms"] / warm, 3) if warm else None,
            "images_per_s": round(images / seconds, 3) if images else 0.0,
            "ms_per_image": round(seconds * 1e3 / images, 3) if images else None,
        })
        state.save(run)
    failed = state.n_failed
    if not args.quiet:
        print(f"furscene batch: {n_items} items: {run['rendered']} rendered ({images} images), {skipped} skipped, "
              f"{failed} failed ({bad_lines} in the manifest); {run['images_per_s']:g} images/s "
              f"({out_dir / STATE_FILE})", file=sys.stderr)
    if interrupted:
        print("furscene batch: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    if failed:
        print(f"furscene: error: {failed} of {n_items} items failed (see {out_dir / FAILURES_FILE})",
              file=sys.stderr)
        return 1
    return 0
