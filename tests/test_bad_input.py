"""Bad input: every way a user can get it wrong gets one clear line, and nothing is lost.

On the command line (``furscene.app.cli.main`` in-process, and a few real
subprocesses to prove there is no traceback): exit code 2, exactly one line
``furscene: error: ...`` on stderr that names the problem and the offending
value, nothing on stdout, no file left in the output folder (temporary files
included) and the input files untouched. In Python: a ``ValueError``-family
exception whose message is the same line.
"""
from __future__ import annotations

import hashlib
import os
import struct
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import trimesh

from furscene.app.cli import main
from furscene.io.imageio import check_output_path, read_image, write_image
from furscene.geometry.loading import MeshLoadError, load_mesh
from furscene.fur.params import FurParams, ParameterError

ROOT = Path(__file__).resolve().parents[1]


# --------------------------------------------------------------- inputs
def _ico():
    return trimesh.creation.icosphere(subdivisions=1)


def _bytes(kind):
    ico = _ico()
    return {
        "obj": ico.export(file_type="obj").encode(),
        "ply": ico.export(file_type="ply"),
        "stl": ico.export(file_type="stl"),
        "glb": ico.export(file_type="glb"),
    }[kind]


def make_inputs(folder: Path) -> None:
    """Every broken input file the cases below name, written into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    obj, ply, stl, glb = (_bytes(k) for k in ("obj", "ply", "stl", "glb"))
    first_face = obj.index(b"\nf ")
    files = {
        "empty.obj": b"",
        "vertices-only.obj": obj[:first_face // 2],           # cut inside the vertex list
        "garbage.obj": bytes(range(256)) * 8,
        "bad-index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        "flat.obj": b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",  # its only face has no area
        "nan.obj": b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "truncated.ply": ply[: len(ply) // 2],
        "corrupt.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n2\n3\n",
        "points.ply": trimesh.PointCloud(np.random.default_rng(0).random((10, 3))).export(file_type="ply"),
        "truncated.stl": stl[:50],
        "corrupt.glb": b"glTF" + struct.pack("<II", 2, 64) + struct.pack("<I", 12) + b"JSON" + b"{broken json!",
        "truncated.glb": glb[: len(glb) // 2],
        "broken.gltf": b'{"asset": {"version": "2.0"}, "meshes": [',
        "really-ply.obj": ply,                                  # right data, wrong extension
        "mesh.txt": obj,
        "no-extension": obj,
        "good.obj": obj,
    }
    for name, data in files.items():
        (folder / name).write_bytes(data)
    (folder / "a-folder.obj").mkdir()


# ---------------------------------------------------------------- cases
@dataclass
class Case:
    id: str
    args: list                    # CLI arguments after "render"; {in} / {out} are folders
    words: str                    # a regex the line must contain
    value: str                    # the offending value, which the line must name
    api: Callable | None = None  # the same mistake in Python: (in, out) -> raises
    env: dict = field(default_factory=dict)
    # run as a real process: the mistake is caught after an EGL context exists,
    # and (defect 7) that breaks every other EGL context of the process
    subprocess: bool = False


def _mesh(name, *extra):
    return ["{in}/" + name, "-o", "{out}/x.png", "--size", "64x48", *extra]


def _sphere(*extra, out="{out}/x.png"):
    return ["sphere", "-o", out, "--size", "64x48", *extra]


def _load(name):
    return lambda i, o: load_mesh(i / name)


def _file_case(case_id, name, words):
    """A mesh file that must be refused, from the CLI and from load_mesh, naming the file."""
    return Case(case_id, _mesh(name), words, name, _load(name))


def _params(**kw):
    return lambda i, o: FurParams(**kw)


def _check_size(w, h):
    def call(i, o):
        from furscene.render.renderer import check_size

        check_size(w, h)
    return call


CASES = [
    # ---- the mesh
    _file_case("missing-file", "nope.obj", "file not found"),
    _file_case("directory", "a-folder.obj", "is a directory"),
    _file_case("empty-file", "empty.obj", "file is empty"),
    _file_case("truncated-obj", "vertices-only.obj", "no faces"),
    _file_case("corrupt-obj", "garbage.obj", "no geometry found"),
    _file_case("obj-index-out-of-range", "bad-index.obj", "not a valid OBJ file.*index 8"),
    _file_case("obj-only-degenerate", "flat.obj", r"no faces \(after removing 1 degenerate\)"),
    _file_case("obj-nan-vertex", "nan.obj", "not finite"),
    _file_case("truncated-ply", "truncated.ply", "not a valid PLY file"),
    _file_case("corrupt-ply", "corrupt.ply", "not a valid PLY file"),
    _file_case("point-cloud", "points.ply", "10 points and no faces"),
    _file_case("truncated-stl", "truncated.stl", "no geometry found.*STL"),
    _file_case("corrupt-glb", "corrupt.glb", "not a valid GLB file"),
    _file_case("truncated-glb", "truncated.glb", "not a valid GLB file"),
    _file_case("broken-gltf-json", "broken.gltf", "not valid glTF JSON"),
    _file_case("wrong-extension", "really-ply.obj", "not an OBJ file"),
    Case("unsupported-extension", _mesh("mesh.txt"), r"unsupported format '\.txt'", ".txt", _load("mesh.txt")),
    _file_case("no-extension", "no-extension", "no file extension"),
    Case("over-face-limit", _mesh("good.obj"), "over the limit of 10 .*FURSCENE_MAX_FACES", "80 faces",
         _load("good.obj"), env={"FURSCENE_MAX_FACES": "10"}),
    Case("bad-face-limit-variable", _mesh("good.obj"), "FURSCENE_MAX_FACES must be an integer", "'lots'",
         _load("good.obj"), env={"FURSCENE_MAX_FACES": "lots"}),
    # ---- fur parameters
    Case("layers-zero", _sphere("--layers", "0"), "layers must be >= 1", "got 0", _params(layers=0)),
    Case("layers-too-many", _sphere("--layers", "2000"), "layers must be <= 1024", "got 2000",
         _params(layers=2000)),
    Case("layers-not-a-number", _sphere("--layers", "abc"), "invalid int value", "'abc'"),
    Case("layers-fraction", _sphere("--layers", "2.5"), "invalid int value", "'2.5'"),
    Case("frequency-zero", _sphere("--frequency", "0"), "frequency must be > 0", "got 0.0",
         _params(frequency=0.0)),
    Case("frequency-too-big", _sphere("--frequency", "1e7"), "frequency must be <= 1e", "got 10000000.0",
         _params(frequency=1e7)),
    Case("frequency-nan", _sphere("--frequency", "nan"), "expected a finite number", "'nan'"),
    Case("length-negative", _sphere("--length", "-1"), "length must be >= 0", "got -1.0", _params(length=-1.0)),
    Case("softness-below-one", _sphere("--softness", "0.5"), "softness must be >= 1", "got 0.5",
         _params(softness=0.5)),
    Case("seed-negative", _sphere("--seed", "-1"), "seed must be >= 0", "got -1", _params(seed=-1)),
    Case("wind-strength-huge", _sphere("--wind-strength", "1e9"), "wind_strength must be <= ", "1000000000.0",
         _params(wind_strength=1e9)),
    Case("tilt-negative", _sphere("--tilt", "-0.5"), "tilt must be >= 0", "got -0.5", _params(tilt=-0.5)),
    Case("colour-out-of-range", _sphere("--base-color", "2,0,0"), r"base_color must lie in \[0, 1\]",
         "(2.0, 0.0, 0.0)", _params(base_color=(2.0, 0.0, 0.0))),
    Case("colour-two-numbers", _sphere("--tip-color", "1,1"), "colour must be R,G,B", "'1,1'"),
    Case("bad-choice", _sphere("--tilt-mode", "sideways"), "invalid choice", "'sideways'"),
    Case("unknown-option", _sphere("--furr", "1"), "unrecognized arguments", "--furr"),
    # ---- output and size
    Case("unsupported-output", _sphere(out="{out}/x.jpg"), r"unsupported extension '\.jpg'", "x.jpg",
         lambda i, o: check_output_path(o / "x.jpg")),
    Case("output-without-extension", _sphere(out="{out}/x"), "missing extension", "x",
         lambda i, o: check_output_path(o / "x")),
    Case("output-folder-missing", _sphere(out="{out}/no/such/dir/x.png"), "does not exist", "no/such/dir",
         lambda i, o: check_output_path(o / "no/such/dir/x.png")),
    Case("output-under-a-file", _sphere(out="{in}/good.obj/x.png"), "is not a directory", "good.obj",
         lambda i, o: check_output_path(i / "good.obj" / "x.png")),
    Case("output-is-a-folder", _sphere(out="{in}/a-folder.obj"), "unsupported extension '.obj'", "a-folder.obj",
         lambda i, o: check_output_path(i / "a-folder.obj")),
    Case("two-frame-fields", _sphere(out="{out}/x%d%d.png"), "2 %d-style frame-number fields", "x%d%d.png"),
    Case("frames-without-field", _sphere("--frames", "3"), "needs a %d-style frame number for 3 frames", "x.png"),
    Case("frames-zero", _sphere("--frames", "0"), "frames must be >= 1", "got 0"),
    Case("size-zero", _sphere("--size", "0x48"), "size must be positive", "'0x48'"),
    Case("size-garbage", _sphere("--size", "big"), "size must look like 640x480", "'big'"),
    Case("size-over-gl-limit", _sphere("--size", "20000x100"), r"width must be <= 16384", "got 20000",
         _check_size(20000, 100)),
    Case("size-over-pixel-limit", _sphere("--size", "9000x9000"), "over the limit of 67108864 pixels.*MAX_PIXELS",
         "9000x9000", _check_size(9000, 9000)),
    Case("supersample-over-pixel-limit", _sphere("--size", "4000x3000", "--supersample", "3"),
         "over the limit of 67108864 pixels", "12000x9000", _check_size(12000, 9000)),
    Case("supersample-zero", _sphere("--supersample", "0"), "supersample must be", "got 0",
         lambda i, o: _render_api(supersample=0)),
    Case("time-nan", _sphere("--time", "nan"), "expected a finite number", "'nan'"),
    Case("msaa-negative", _sphere("--msaa", "-1"), r"msaa must be an integer in \[0, 16\]", "got -1",
         lambda i, o: _fur_renderer(msaa=-1), subprocess=True),
    # ---- the command itself
    Case("missing-mesh-argument", [], "the following arguments are required: mesh, -o/--output", "mesh"),
]

# Mistakes the CLI once accepted or answered with a traceback (found by this
# suite, now fixed): --msaa above GL_MAX_SAMPLES ended in an
# OpenGL error from glRenderbufferStorageMultisample; --background was not
# checked, so nan,0,0 rendered NaN pixels and 2,0,0 was accepted.
CLI_DEFECTS = [
    Case("msaa-over-gl-limit", _sphere("--msaa", "16"), "msaa", "16"),
    Case("background-nan", _sphere("--background", "nan,0,0"), "colour", "nan"),
    Case("background-out-of-range", _sphere("--background", "2,0,0"), "colour", "2"),
]


def _render_api(**kw):
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    with OffscreenRenderer(16, 12, msaa=0) as r:
        scene, _ = default_scene(load_mesh("sphere"), FurParams(layers=2), 16, 12)
        r.render_rgba(scene, **kw)


def _fur_renderer(**kw):
    from furscene.render.renderer import FurRenderer

    FurRenderer(16, 12, **kw)  # validates before touching GL


# -------------------------------------------------------------- helpers
def _snapshot(folder: Path):
    """{relative path: sha1} of every file below ``folder``."""
    return {str(p.relative_to(folder)): hashlib.sha1(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _fill(args, i, o):
    return [a.replace("{in}", str(i)).replace("{out}", str(o)) for a in args]


@pytest.fixture
def folders(tmp_path):
    i, o = tmp_path / "in", tmp_path / "out"
    make_inputs(i)
    o.mkdir()
    (o / "keep.png").write_bytes(b"an earlier render, not to be touched")
    return i, o


def run_cli(case, folders, capsys, monkeypatch):
    i, o = folders
    for k, v in case.env.items():
        monkeypatch.setenv(k, v)
    before_in, before_out = _snapshot(i), _snapshot(o)
    if case.subprocess:
        p = _furscene("render", *_fill(case.args, i, o), env=case.env)
        rc, out, err = p.returncode, p.stdout, p.stderr
    else:
        rc = main(["render", *_fill(case.args, i, o)])
        out, err = capsys.readouterr()
    lines = err.splitlines()
    assert rc == 2, (rc, err)
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("furscene: error: "), line
    assert "Traceback" not in err and out == ""
    assert _snapshot(o) == before_out, "a file was left behind or changed in the output folder"
    assert _snapshot(i) == before_in, "an input file was changed"
    return line


# ---------------------------------------------------------------- tests
@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_cli_bad_input(case, folders, capsys, monkeypatch):
    import re

    line = run_cli(case, folders, capsys, monkeypatch)
    assert re.search(case.words, line), line
    assert case.value in line, f"the line does not name the value {case.value!r}: {line}"


_API = [c for c in CASES if c.api is not None]


@pytest.mark.parametrize("case", _API, ids=[c.id for c in _API])
def test_python_api_gives_the_same_message(case, folders, capsys, monkeypatch):
    """The same mistake made in Python raises a ValueError whose text is the CLI's line."""
    line = run_cli(case, folders, capsys, monkeypatch)
    i, o = folders
    with pytest.raises(ValueError) as info:
        case.api(i, o)
    text = " ".join(str(info.value).split())
    assert "\n" not in str(info.value)
    assert line == f"furscene: error: {text}"


@pytest.mark.parametrize("case", CLI_DEFECTS, ids=[c.id for c in CLI_DEFECTS])
def test_cli_mistakes_found_by_this_suite_are_caught(case, folders, capsys, monkeypatch):
    line = run_cli(case, folders, capsys, monkeypatch)
    assert case.value in line


# Mistakes only possible in Python: (call, exception type, words, value named).
API_CASES = [
    ("layers-as-text", lambda: FurParams(layers="30"), ParameterError, "layers must be an integer", "'30'"),
    ("layers-as-bool", lambda: FurParams(layers=True), ParameterError, "layers must be an integer", "True"),
    ("frequency-inf", lambda: FurParams(frequency=float("inf")), ParameterError, "frequency must be finite",
     "inf"),
    ("colour-as-text", lambda: FurParams(tip_color="red"), ParameterError, "tip_color must be 3 numbers",
     "'red'"),
    ("choice-unknown", lambda: FurParams(tilt_mode="sideways"), ParameterError,
     "tilt_mode must be one of analytic, derivatives", "'sideways'"),
    ("switch-as-int", lambda: FurParams(wind=1), ParameterError, "wind must be true or false", "1"),
    ("unknown-name", lambda: FurParams(furr=1), ParameterError, "unknown fur parameter", "'furr'"),
    ("misspelt-name", lambda: FurParams(lenght=0.1), ParameterError, "did you mean 'length'", "'lenght'"),
    ("replace-out-of-range", lambda: FurParams().replace(layers=0), ParameterError, "layers must be >= 1",
     "got 0"),
    ("mesh-of-wrong-type", lambda: load_mesh(42), MeshLoadError, "cannot load mesh from int", "int"),
    ("mesh-none", lambda: load_mesh(None), MeshLoadError, "cannot load mesh from NoneType", "NoneType"),
    ("nul-in-path", lambda: load_mesh("bad\0name.obj"), MeshLoadError, "embedded null byte", r"bad\x00name.obj"),
    ("face-limit-zero", lambda: load_mesh("sphere", max_faces=0), MeshLoadError,
     "max_faces must be an integer >= 1", "got 0"),
    ("trimesh-over-limit", lambda: load_mesh(trimesh.creation.icosphere(2), max_faces=100), MeshLoadError,
     "has 320 faces, over the limit of 100", "320"),
    ("empty-scene", lambda: load_mesh(trimesh.Scene()), MeshLoadError, "no geometry found", "<Scene>"),
    # (a trimesh.Trimesh is accepted and converted)
    ("not-meshdata", lambda: _fur_node(np.zeros((3, 3))), ParameterError,
     "mesh must be a furscene MeshData or a trimesh.Trimesh", "ndarray"),
    ("render-time-nan", lambda: _render_api(time=float("nan")), ParameterError,
     "time must be a finite number", "nan"),
    ("image-wrong-shape", lambda: write_image("/tmp/furscene-never-written.png", np.zeros((4, 4, 3))),
     ValueError, r"needs an \(H, W, 4\) RGBA array", "(4, 4, 3)"),
    ("image-integer", lambda: write_image("/tmp/furscene-never-written.png", np.zeros((4, 4, 4), np.uint8)),
     ValueError, "floating-point", "uint8"),
    ("read-unsupported", lambda: read_image("picture.jpg"), ValueError, "unsupported extension", "'.jpg'"),
    ("size-as-bool", lambda: _check_size(True, 10)(None, None), ParameterError, "width must be an integer", "True"),
]


def _fur_node(mesh):
    from furscene.render.scene import FurNode

    FurNode(mesh)


@pytest.mark.parametrize("call, kind, words, value", [c[1:] for c in API_CASES], ids=[c[0] for c in API_CASES])
def test_python_api_bad_input(call, kind, words, value):
    import re

    with pytest.raises(kind) as info:
        call()
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "\n" not in msg and re.search(words, msg), msg
    assert value in msg, f"the message does not name {value!r}: {msg}"
    assert not os.path.exists("/tmp/furscene-never-written.png")


# ---------------------------------------------------- real subprocesses
def _furscene(*args, env=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.run([sys.executable, "-m", "furscene.app.cli", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=120, check=False)


@pytest.mark.parametrize("args, env, words", [
    (["render", "{in}/truncated.ply", "-o", "{out}/x.png"], None, "not a valid PLY file"),
    (["render", "sphere", "-o", "{out}/x.png", "--layers", "0"], None, "layers must be >= 1, got 0"),
    (["render", "{in}/good.obj", "-o", "{out}/x.png"], {"FURSCENE_MAX_FACES": "5"}, "over the limit of 5"),
], ids=["corrupt-ply", "bad-parameter", "face-limit"])
def test_subprocess_prints_one_line_and_no_traceback(folders, args, env, words):
    i, o = folders
    before = _snapshot(o)
    p = _furscene(*_fill(args, i, o), env=env)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("furscene: error: ") and words in p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""
    assert _snapshot(o) == before


# ----------------------------------------------------------- nothing lost
def test_failed_render_keeps_the_existing_output_byte_for_byte(folders, capsys):
    i, o = folders
    target = o / "render.png"
    assert main(["render", "sphere", "-o", str(target), "--size", "32x24", "--layers", "2"]) == 0
    good = target.read_bytes()
    capsys.readouterr()
    for args in (["{in}/truncated.ply"], ["sphere", "--layers", "0"], ["sphere", "--size", "9000x9000"]):
        rc = main(["render", *_fill(args, i, o), "-o", str(target), "--size", "32x24"]
                  if "--size" not in args else ["render", *_fill(args, i, o), "-o", str(target)])
        assert rc == 2
        assert target.read_bytes() == good
    assert sorted(p.name for p in o.iterdir()) == ["keep.png", "render.png"]


@pytest.mark.parametrize("ext", [".png", ".npy"])
def test_write_failing_halfway_leaves_the_old_file_and_no_temporary(folders, capsys, monkeypatch, ext):
    """The disk fills up while the image is written: the old file survives, the temporary goes."""
    _, o = folders
    target = o / f"render{ext}"
    target.write_bytes(b"the previous render")

    def half_then_fail(*args, **kwargs):
        f = next(a for a in args if hasattr(a, "write"))
        f.write(b"\x89PNG half a file")
        raise OSError(28, "No space left on device")

    if ext == ".png":
        import PIL.Image

        monkeypatch.setattr(PIL.Image.Image, "save", lambda self, f, **kw: half_then_fail(f))
    else:
        import furscene.io.imageio

        monkeypatch.setattr(furscene.io.imageio.np, "save", lambda f, a, **kw: half_then_fail(f))
    rc = main(["render", "sphere", "-o", str(target), "--size", "32x24", "--layers", "2"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "No space left on device" in err, err
    assert target.read_bytes() == b"the previous render"
    assert sorted(p.name for p in o.iterdir()) == sorted(["keep.png", target.name])


_EGL_CHECK = """
import furscene.render._gl_platform
from furscene.geometry.loading import load_mesh
from furscene.fur.params import ParameterError
from furscene.render.offscreen import OffscreenRenderer
from furscene.render.scene import default_scene
gl = OffscreenRenderer(32, 24, msaa=0)
scene, _ = default_scene(load_mesh("sphere"), None, 32, 24)
gl.render_rgba(scene)
try:
    OffscreenRenderer(32, 24, msaa=-1)
except ParameterError:
    pass
import gc
gc.collect()
gl.render_rgba(scene)   # the first renderer's context must still work
print("ok")
"""


def test_a_refused_renderer_leaves_other_contexts_alone():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.run([sys.executable, "-c", _EGL_CHECK], env=env, capture_output=True, text=True, timeout=120, check=False)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr[-500:]


# ------------------------------------------------------------- encodings
_TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.mark.parametrize("missing", [False, True], ids=["with-charset-normalizer", "without"])
def test_legacy_encodings_load_or_fail_cleanly(tmp_path, monkeypatch, missing):
    """trimesh needs charset-normalizer for anything but UTF-8; the loader does not."""
    if missing:
        monkeypatch.setitem(sys.modules, "charset_normalizer", None)  # import now raises ImportError
    files = {
        "latin1.obj": ("# caf\xe9, \xe0 la cr\xe8me\n" + _TRIANGLE).encode("latin-1"),
        "bom.obj": b"\xef\xbb\xbf" + _TRIANGLE.encode(),   # a BOM must not eat the first vertex
        "cp1252.obj": ("o \u201cquoted\u201d\n" + _TRIANGLE).encode("cp1252"),
        "utf16.obj": _TRIANGLE.encode("utf-16"),
    }
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
        if name == "utf16.obj" and missing:
            # without detection UTF-16 reads as Latin-1 noise: a clear error, not a crash
            with pytest.raises(MeshLoadError, match="no geometry found") as info:
                load_mesh(tmp_path / name)
            assert "utf16.obj" in str(info.value)
            continue
        assert load_mesh(tmp_path / name).n_faces == 1, name


def test_missing_mesh_is_reported_before_the_slow_imports(tmp_path):
    """A missing file is refused before pyrender, trimesh, PyOpenGL or pyglet is imported (importing
    pyrender alone takes longer than the refusal should: docs/measure_timing_goals.py, missing_mesh)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    missing = tmp_path / "missing.obj"
    slow = {"pyrender", "trimesh", "OpenGL", "pyglet"}
    for command, extra in (("render", ["-o", str(tmp_path / "x.png")]), ("view", [])):
        p = subprocess.run([sys.executable, "-X", "importtime", "-m", "furscene", command, str(missing), *extra],
                           env=env, capture_output=True, text=True, timeout=120, check=False)
        lines = p.stderr.strip().splitlines()
        said = [line for line in lines if not line.startswith("import time:")]
        assert p.returncode == 2 and said == [f"furscene: error: cannot read mesh '{missing}': file not found"], \
            said
        imported = {line.rsplit("|", 1)[-1].strip().split(".")[0] for line in lines if line.startswith("import time:")}
        assert "furscene" in imported and imported.isdisjoint(slow), f"{command}: {sorted(imported & slow)}"
