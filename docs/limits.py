"""Write docs/LIMITS.md from the code: its constants, its defaults, and a few tiny renders.

    python docs/limits.py            # measure (64x48 renders, a few seconds) and write LIMITS.md
    python docs/limits.py --check    # exit 1 when LIMITS.md disagrees with the code
    python docs/limits.py --measure-json   # print the measurements only

Every number on that page comes from here: limits and defaults are read from
the modules that enforce them (``FurParams._LIMITS``, ``safety``,
``renderer``), and what only a render can tell (the time and offset
invariance, GL_MAX_SAMPLES and the message above it) is measured. The
measured values are kept in the page's last line, so ``--check`` (and
``tests/test_stress.py``) can regenerate the page from the current code and
compare it without a GL context.
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

PAGE = ROOT / "docs" / "LIMITS.md"
_MEASURED_RE = re.compile(r"^<!-- measured: (\{.*\}) -->$", re.M)
W, H = 64, 48

# what a parameter's row says besides its range (no number that the code holds)
_NOTES = {
    "layers": "The draw cost grows linearly with it; it bounds the only input-dependent loop of a "
              "render (one instance per layer).",
    "grazing_boost": "An object seen at a grazing angle draws up to this many times `layers`, never more "
                     "than `layers` may ask for.",
    "frequency": "See \"Hair frequency\" below.",
    "length": "In bounding radii. At 0 only the skin is drawn.",
    "march_slabs": "'march' only; more than the layers above the skin draws one slab per layer (the instanced "
                   "shells' image). One instanced call whatever the count.",
    "softness": "1 (or anything float32 rounds to 1) gives a hard step: the shaders never pass "
                "equal edges to `smoothstep`, which GLSL leaves undefined.",
    "wind_strength": "The tip bend saturates smoothly, so no strength bends a strand into the skin.",
    "seed": "",
    "clumping": "Strands only. 0 is the unclumped pattern bit for bit; at 1 a clump's tips meet at its centre.",
}


def code_facts() -> dict:
    """Limits and defaults, read from the code (no GL)."""
    from furscene.fur.lights import MAX_LIGHTS
    from furscene.fur.params import FurParams
    from furscene.geometry import gltf_price, safety, sources

    d = FurParams()
    ranges = {}
    for name, (lo, hi, lo_incl) in FurParams._LIMITS.items():
        ranges[name] = {"low": lo, "high": hi, "low_inclusive": lo_incl, "default": getattr(d, name)}
    return {
        "ranges": ranges,
        "choices": {name: {"choices": list(c), "default": getattr(d, name)}
                    for name, c in FurParams._CHOICES.items()},
        "switches": {name: getattr(d, name) for name in ("aa", "noise", "wind", "double_sided")},
        "max_lights": MAX_LIGHTS,
        "max_coordinate": safety.MAX_COORDINATE,
        "min_radius": safety.MIN_RADIUS,
        "default_max_faces": safety.DEFAULT_MAX_FACES,
        "max_faces_env": safety.MAX_FACES_ENV,
        "vertices_per_face": safety._VERTICES_PER_FACE,
        "accessor_bytes_per_face": gltf_price.ACCESSOR_BYTES_PER_FACE,
        "max_gltf_json_bytes": gltf_price.MAX_GLTF_JSON_BYTES,
        "max_texture_pixels": safety.MAX_TEXTURE_PIXELS,
        "max_texture_total_pixels": safety.MAX_TEXTURE_TOTAL_PIXELS,
        "mesh_suffixes": list(sources.MESH_SUFFIXES),
        "max_side": _renderer_const("MAX_SIDE"),
        "max_pixels": _renderer_const("MAX_PIXELS"),
        "msaa_range": _msaa_range(),
    }


def _renderer_const(name):
    from furscene.render import renderer

    return getattr(renderer, name)


def _msaa_range():
    """The msaa range FurRenderer checks before it touches GL, read from its refusal."""
    from furscene.fur.params import ParameterError
    from furscene.render.renderer import FurRenderer

    try:
        FurRenderer(16, 12, msaa=-1)
    except ParameterError as exc:
        found = re.search(r"in \[(\d+), (\d+)\]", str(exc))
        if found:
            return [int(found.group(1)), int(found.group(2))]
        raise RuntimeError(f"unexpected msaa message: {exc}") from None
    raise RuntimeError("FurRenderer accepted msaa=-1")


def measure() -> dict:
    """What only a render tells: 64x48 sphere renders on this GL."""
    import numpy as np
    from OpenGL import GL

    from furscene.fur.params import FurParams, ParameterError
    from furscene.geometry import safety
    from furscene.geometry.meshdata import MeshData
    from furscene.geometry.primitives import uv_sphere
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    s = uv_sphere(segments=24, rings=12)

    def moved(scale, offset):
        return MeshData(s.positions * scale + offset, s.normals, s.tangents, s.uvs, s.faces)

    out = {}
    with OffscreenRenderer(W, H, msaa=0) as r:
        out["renderer"] = r.renderer_name
        r.activate()
        max_samples = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
        out["gl_max_samples"] = max_samples

        def img(mesh, params, t=0.0):
            return r.render_rgba(default_scene(mesh, params, W, H)[0], time=t)

        p = FurParams(layers=24)
        speed = p.wind_speed
        t_big = 1e6 / speed                     # a whole number of gust periods
        a0, a1 = img(s, p), img(s, p, t_big)
        out["time_big"] = t_big
        out["time_big_max_diff"] = float(np.abs(a1 - a0).max())
        step0 = float(np.abs(img(s, p, 1 / 30) - a0).mean())
        step_big = float(np.abs(img(s, p, t_big + 1 / 30) - a1).mean())
        out["frame_step_ratio_at_time_big"] = round(step_big / step0, 3)
        offsets = {}
        for sil in ("none", "fins"):
            q = p.replace(silhouette=sil)
            ref = img(s, q)
            for scale, offset in ((1.0, 1e5), (1e-3, 1e5)):
                offsets[f"{sil} {scale:g} {offset:g}"] = float(np.abs(img(moved(scale, offset), q) - ref).max())
            for scale in (2 * safety.MIN_RADIUS, 0.5 * safety.MAX_COORDINATE):
                offsets[f"{sil} {scale:g} 0"] = float(np.abs(img(moved(scale, 0.0), q) - ref).max())
        out["invariance_max_diff"] = offsets
    try:
        OffscreenRenderer(16, 12, msaa=max_samples + 1).delete()
        out["msaa_over_limit"] = "accepted"
    except ParameterError as exc:
        out["msaa_over_limit"] = str(exc)
    return out


def _g(x) -> str:
    """A number as the page writes it."""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, int) and x == 2 ** 32 - 1:
        return "2^32 - 1"
    if isinstance(x, int) and abs(x) >= 10000:
        return f"{x:,}"
    if isinstance(x, float) and x != 0 and (abs(x) >= 1e4 or abs(x) < 1e-4):
        return f"{x:.0e}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
    return f"{x:g}"


def _range(r) -> str:
    op = "" if r["low_inclusive"] else "> "
    return f"{op}{_g(r['low'])} to {_g(r['high'])}"


def render_page(code: dict, measured: dict) -> str:
    """The text of LIMITS.md."""
    c, m = code, measured
    aa = "on" if c["switches"]["aa"] else "off"
    lines = [
        "# Numeric limits",
        "",
        "<!-- generated by docs/limits.py from the code and a few 64x48 renders: edit that, not this -->",
        "",
        "The ranges furscene accepts, what happens at and past their edges, and where",
        "float32 precision runs out. Limits and defaults are read from the code that",
        f"enforces them; the measured lines come from 64x48 renders on {m['renderer']}.",
        "A GPU may round differently near the edges.",
        "",
        "## Fur parameters",
        "",
        "`FurParams` refuses anything outside these ranges with one line",
        f"(`layers must be <= {_g(c['ranges']['layers']['high'])}, got {2 * c['ranges']['layers']['high']}`);"
        " on the command line that is",
        "`furscene: error: ...` and exit code 2.",
        "",
        "| parameter | default | accepted | notes |",
        "| --- | --- | --- | --- |",
    ]
    for name, r in c["ranges"].items():
        lines.append(f"| `{name}` | {_g(r['default'])} | {_range(r)} | {_NOTES.get(name, '')} |")
    lines += [
        "| colours | | each channel in [0, 1] | |",
        "",
        "| switch | default | choices |",
        "| --- | --- | --- |",
    ]
    for name, v in c["switches"].items():
        lines.append(f"| `{name}` | {'on' if v else 'off'} | on, off |")
    for name, ch in c["choices"].items():
        lines.append(f"| `{name}` | {ch['default']} | {', '.join(ch['choices'])} |")
    lines += [
        "",
        f"The fur shades with at most {c['max_lights']} scene lights (the first by name); more are",
        "left out of the fur's lighting.",
        "",
        "## Time",
        "",
        "Any finite time is accepted. The gust phase `2 pi speed t` is reduced modulo",
        "2 pi on the CPU in float64 before it reaches the shader. Measured: at",
        f"t = {_g(m['time_big'])} s (a whole number of gusts at the default speed) the image",
        f"differs from t = 0 by at most {m['time_big_max_diff']:.1e}, and one frame step (1/30 s)",
        f"there changes the image {m['frame_step_ratio_at_time_big']:g} times as much as one step at t = 0,",
        "so the animation still moves smoothly. Nothing becomes non-finite at any time.",
        "",
        "## Hair frequency (float32 `sin` arguments)",
        "",
        "The fur function is `|sin(2 f s) + sin(f t)|`, evaluated in float32. Its",
        "argument is rounded to about 6e-8 of itself, so the phase error is about",
        "`2 f |uv| * 6e-8` radians.",
        "",
        f"* Anti-aliasing (`aa`, {aa} by default): with it on, hairs smaller than a pixel",
        "  fade to the shell's mean coverage, so very high frequencies look the same as",
        "  merely high ones (`test_trap_sin_precision_with_antialiasing` holds a plane's",
        "  image at f = 1e4, 1e5 and 1e6 to 2e-3).",
        "* With it off, pixels flip near hair edges as the phase error grows; the mean",
        "  coverage stays the formula's (`test_trap_sin_precision_at_large_frequency`",
        "  holds 99.9 % of pixels to 0.1 in alpha at f = 1e4, 99.5 % at 1e5, 90 % at 1e6).",
        "  It never shows NaN or banding. Keep `f * |uv|` below about 1e6.",
        "",
        "Texture coordinates far from 0 are shifted by a whole number before they are",
        "cast to float32 (for |uv| > 1e3), so UVs offset by 1e6 render like the",
        "originals; a UV *range* of 1e6 (UVs scaled by 1e6) is beyond that. UVs that",
        f"are not finite, or beyond {_g(c['max_coordinate'])}, are ignored, and furscene generates its own",
        "(`uv_source = \"generated\"`, solid fur).",
        "",
        "## Mesh size and position",
        "",
        "Positions are uploaded relative to the object's centre (in float64, then",
        "float32), and the model matrix is composed in float64 relative to the",
        "object, so neither size nor distance from the origin costs precision.",
        "Measured, largest difference from the unit sphere at the origin (64x48,",
        "1/255 = 0.0039):",
        "",
        "| silhouette | scale | offset | max difference |",
        "| --- | --- | --- | --- |",
    ]
    for key, v in m["invariance_max_diff"].items():
        sil, scale, offset = key.split()
        lines.append(f"| {sil} | {_g(float(scale))} | {_g(float(offset))} | {v:.4f} |")
    lines += [
        "",
        "The loader keeps a margin from where float32 shading breaks down:",
        "",
        f"* vertices with a coordinate beyond ±{_g(c['max_coordinate'])} "
        "(`furscene.geometry.safety.MAX_COORDINATE`)",
        "  are treated like NaN vertices (below);",
        f"* a mesh with a radius under {_g(c['min_radius'])} (`furscene.geometry.safety.MIN_RADIUS`)",
        "  is refused with `mesh is too small to render ... scale it up`.",
        "* **NaN, infinite or out-of-range vertices.** Every face that uses one is",
        "  dropped with a `furscene.geometry.loading.MeshWarning` that gives the count.",
        "  Vertices that no face uses are removed silently. When no face remains,",
        "  loading fails with a `MeshLoadError` that names the cause. No NaN reaches",
        "  the GPU: `MeshData` refuses non-finite arrays outright.",
        "* **Degenerate faces.** A face is dropped when twice its area is below 1e-10",
        "  of its longest edge squared (zero-area faces, repeated indices).",
        "",
        "## Mesh files",
        "",
        f"* **Formats.** {', '.join('`' + s + '`' for s in c['mesh_suffixes'])}. Other extensions are",
        "  refused by name, before anything slow is imported. PLY faces stored as",
        "  triangle strips (`tristrips`) are read by furscene's own reader.",
        f"* **Face limit.** {c['default_max_faces']:,} triangles by default",
        "  (`furscene.geometry.safety.DEFAULT_MAX_FACES`), and at most",
        f"  {c['vertices_per_face']} vertices per allowed face. Raise it with the environment",
        f"  variable `{c['max_faces_env']}`, or `load_mesh(path, max_faces=N)`. A file is sized",
        "  up from its header or a streaming count of its lines before it is parsed",
        "  (a triangle strip from each list's length before the list is read), so",
        "  a huge file, or one whose header lies, is refused before it can exhaust memory.",
        "* **glTF is priced from its JSON** (`furscene.geometry.gltf_price.price_gltf`), before",
        "  any buffer is read or array allocated. Priced: the faces and vertices of every",
        "  primitive (the face limit above); *every* accessor, used or not, whatever it",
        "  holds (positions, normals, UVs, colours, joints, weights, morph targets, indices,",
        f"  skins, animation keys), each at most {c['vertices_per_face']} elements per allowed face and all together",
        f"  at most {c['accessor_bytes_per_face']} bytes per allowed face "
        f"({c['accessor_bytes_per_face'] * c['default_max_faces'] / 1e6:.0f} MB at the default limit;",
        "  `furscene.geometry.gltf_price.ACCESSOR_BYTES_PER_FACE`); and every image, sized from",
        "  its header (below). The JSON itself, a `.gltf` file or a GLB's JSON chunk, may be",
        f"  at most {c['max_gltf_json_bytes'] >> 20} MiB (`MAX_GLTF_JSON_BYTES`): a larger one, or a chunk header that",
        "  claims more, is refused unread. JSON that is not UTF-8 is read as Latin-1, never",
        "  by a guessed encoding, and the parser is handed the very tree that was priced,",
        "  so no encoding, chunk size or unused accessor slips past the price. A tiny",
        "  file that declares 4e8 normals is refused in milliseconds, under 500 MB",
        "  (`tests/test_hostile_files.py` loads such bombs with the address space capped).",
        f"* **Textures.** One texture may have at most {c['max_texture_pixels']:,} pixels",
        f"  (`MAX_TEXTURE_PIXELS`), a mesh's textures together {c['max_texture_total_pixels']:,}; each is sized",
        "  from its header (PNG, JPEG, GIF, WebP, BMP) before it is read, and one over the limit",
        "  is left out with a `TextureTooLargeWarning` that names it and its size; the fur",
        "  then takes the parameters' colour.",
        "* **Referenced files.** A material, texture or glTF buffer is read only from",
        "  inside the mesh's own folder; nothing is fetched from the network, and",
        "  loading never writes a file.",
        "",
        "## Output",
        "",
        f"* **Image size.** Each side is 1 to {c['max_side']:,} pixels (`furscene.render.renderer.MAX_SIDE`),",
        f"  and an image may hold at most {c['max_pixels']:,} pixels",
        "  (`furscene.render.renderer.MAX_PIXELS`), supersampling included; a larger",
        "  request is refused before anything is allocated.",
        "* **Files.** `.png`: 8-bit, straight alpha, display-encoded. `.npy`: float32,",
        "  premultiplied, linear. Every file (animations too) is written to a temporary file,",
        "  read back (a PNG's IEND, an NPY's header and size, a GIF's trailer, a WebP's RIFF",
        "  length, an MP4's frame count, and ffmpeg's exit status) and only then renamed",
        "  into place, so a full disk never replaces a good file with a broken one.",
        "  SIGTERM removes the temporary file as Ctrl-C does. A read-only target is refused",
        "  unless `--force` (`force=True`). GIF and WebP frames wait in an unlinked",
        "  temporary file beside the target, not in memory (docs/animation_memory.md).",
        f"* **MSAA.** `msaa` accepts {c['msaa_range'][0]} to {c['msaa_range'][1]}; this GL supports at most",
        f"  {m['gl_max_samples']} samples (`GL_MAX_SAMPLES`). Above that: "
        f"`{m['msaa_over_limit']}`.",
        "",
        f"<!-- measured: {json.dumps(m)} -->",
        "",
    ]
    return "\n".join(lines)


def parse_measured(text: str) -> dict:
    """The measured values kept in the page's last line."""
    found = _MEASURED_RE.search(text)
    if found is None:
        raise ValueError(f"{PAGE.name} has no '<!-- measured: ... -->' line (regenerate it)")
    return json.loads(found.group(1))


def check(text: str) -> list:
    """Lines where ``text`` and the page regenerated from the current code differ."""
    want = render_page(code_facts(), parse_measured(text))
    import difflib

    return [d for d in difflib.unified_diff(text.splitlines(), want.splitlines(), "LIMITS.md",
                                            "from the code", lineterm="", n=0)]


def main(argv) -> int:
    if "--measure-json" in argv:   # for the test: measure here, print, write nothing
        print(json.dumps(measure()))
        return 0
    if "--check" in argv:
        diff = check(PAGE.read_text())
        if diff:
            print("\n".join(diff[:40]))
            return 1
        return 0
    PAGE.write_text(render_page(code_facts(), measure()))
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
