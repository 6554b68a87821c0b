"""Hostile mesh files: tiny files that declare huge arrays are priced from their
JSON and refused before anything is allocated, under a real memory limit.

Each bomb is built here (a few hundred bytes of glTF with a bufferless
accessor of 1e8..4e8 elements, Latin-1 bytes in its JSON, a GLB whose JSON
chunk header claims more than the JSON limit...) and loaded in a fresh
Python process whose address space is capped with ``resource.setrlimit``
(RLIMIT_AS), so a parser that allocated what the file declares would fail
with MemoryError instead of being refused by its price.
"""
from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
import trimesh

from furscene.geometry import gltf_price, safety
from furscene.geometry.loading import MeshLoadError, load_mesh

ROOT = Path(__file__).resolve().parents[1]
MEMORY_LIMIT = 500 << 20
"""Address space of the process that loads a bomb (the bound: 500 MB)."""

_TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4").tobytes()


def _gltf(attributes, *, accessors, targets=None, indices=None, extra=None, generator="furscene tests"):
    """A glTF tree whose mesh 0 has ``attributes`` (name -> accessor index); accessor 0 is a real triangle."""
    prim = {"attributes": attributes}
    if targets is not None:
        prim["targets"] = targets
    if indices is not None:
        prim["indices"] = indices
    tree = {
        "asset": {"version": "2.0", "generator": generator},
        "buffers": [{"byteLength": len(_TRIANGLE)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(_TRIANGLE)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}] + accessors,
        "meshes": [{"primitives": [prim]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0,
    }
    tree.update(extra or {})
    return tree


def _bufferless(count, kind="VEC3", ctype=5126):
    return {"componentType": ctype, "count": count, "type": kind}


def _glb(json_bytes, binary=_TRIANGLE, claim=None):
    """GLB bytes (``binary`` None: no BIN chunk); ``claim`` overrides the length the JSON chunk header gives."""
    json_bytes += b" " * (-len(json_bytes) % 4)
    bin_chunk = b"" if binary is None else struct.pack("<II", len(binary), 0x004E4942) + binary
    body = struct.pack("<II", len(json_bytes) if claim is None else claim, 0x4E4F534A) + json_bytes + bin_chunk
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def _glb_tree(tree, **kw):
    return _glb(json.dumps(tree).encode(), **kw)


def _latin1(tree):
    """The tree's JSON with one Latin-1 byte (not UTF-8) in a string."""
    data = json.dumps(tree).replace("furscene tests", "caf\u00e9").encode("latin-1")
    with pytest.raises(UnicodeDecodeError):
        data.decode("utf-8")
    return data


def _bombs():
    """name -> (file bytes, words the refusal must hold)."""
    pos = {"POSITION": 0}
    out = {}
    # a .gltf with one Latin-1 byte and a bufferless POSITION of 3e8 vertices (no buffer needed)
    t = _gltf({"POSITION": 1}, accessors=[_bufferless(300_000_000)])
    t["buffers"], t["bufferViews"], t["accessors"] = [], [], t["accessors"][1:]
    t["meshes"][0]["primitives"][0]["attributes"] = {"POSITION": 0}
    out["latin1-position.gltf"] = (_latin1(t), "100,000,000 faces")
    # the same as a GLB with Latin-1 JSON (trimesh would guess its encoding with charset-normalizer)
    t = _gltf({"POSITION": 1}, accessors=[_bufferless(100_000_000)])
    out["latin1-position.glb"] = (_glb(_latin1(t)), "33,333,333 faces")
    # a GLB whose JSON chunk header claims more than the JSON limit (the JSON itself is small, and
    # the file ends with it, so a reader that trusts the claim parses it)
    t = _gltf({"POSITION": 1}, accessors=[_bufferless(300_000_000)])
    t["buffers"], t["bufferViews"], t["accessors"] = [], [], t["accessors"][1:]
    t["meshes"][0]["primitives"][0]["attributes"] = {"POSITION": 0}
    out["huge-json-claim.glb"] = (_glb_tree(t, binary=None, claim=gltf_price.MAX_GLTF_JSON_BYTES + 4),
                                  f"JSON chunk claims {gltf_price.MAX_GLTF_JSON_BYTES + 4:,} bytes")
    # every kind of vertex attribute, morph target and index accessor, priced before it is allocated
    for name, acc in (("NORMAL", _bufferless(400_000_000)), ("TEXCOORD_0", _bufferless(400_000_000, "VEC2")),
                      ("COLOR_0", _bufferless(300_000_000, "VEC4")),
                      ("JOINTS_0", _bufferless(300_000_000, "VEC4", 5123)),
                      ("WEIGHTS_0", _bufferless(300_000_000, "VEC4"))):
        t = _gltf({**pos, name: 1}, accessors=[acc])
        out[f"{name.lower()}.glb"] = (_glb_tree(t), f"accessor 1 \\({name} of mesh 0\\) declares "
                                                    f"{acc['count']:,} elements")
    t = _gltf(pos, accessors=[_bufferless(400_000_000)], targets=[{"POSITION": 1}])
    out["morph-target.glb"] = (_glb_tree(t), r"accessor 1 \(morph target 0 POSITION of mesh 0\) declares")
    # indices of a primitive that draws points: no faces to count, still an array to allocate
    t = _gltf(pos, accessors=[_bufferless(400_000_000, "SCALAR", 5125)], indices=1)
    t["meshes"][0]["primitives"][0]["mode"] = 0
    out["indices.glb"] = (_glb_tree(t), r"accessor 1 \(indices of mesh 0\) declares 400,000,000")
    t = _gltf(pos, accessors=[_bufferless(400_000_000, "MAT4")])
    out["unused-accessor.glb"] = (_glb_tree(t), r"accessor 1 \(not used by a mesh\) declares 400,000,000")
    # many accessors, each under the element limit, over the byte budget together
    per = 4 * safety.DEFAULT_MAX_FACES
    t = _gltf(pos, accessors=[_bufferless(per, "VEC4") for _ in range(20)])
    out["many-accessors.glb"] = (_glb_tree(t), r"its 21 accessors declare 6.4 GB of data, over the limit of 480 MB")
    return out


_LOADER = r"""
import json, resource, sys, time
resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
from furscene.geometry.loading import MeshLoadError, load_mesh
import trimesh
parsed = []
_load = trimesh.load
def _counted(*args, **kwargs):   # trimesh parsing a file: what a refusal by its price never reaches
    parsed.append(1)
    return _load(*args, **kwargs)
trimesh.load = _counted
results = {{}}
for path in sys.argv[1:]:
    t0 = time.perf_counter()
    del parsed[:]
    try:
        results[path] = {{"loaded": load_mesh(path).n_faces}}
    except MeshLoadError as exc:
        results[path] = {{"error": str(exc)}}
    except MemoryError:
        results[path] = {{"error": "MemoryError"}}
    results[path]["seconds"] = time.perf_counter() - t0   # docs/measure_timing_goals.py reports it
    results[path]["parsed"] = len(parsed)
# this process's own peak: VmHWM belongs to its address space, which exec made new; ru_maxrss
# would not do -- Linux carries the launching (pytest) process's high-water mark across the
# fork/vfork and exec into it, so it grew with the tests that ran before this one
hwm = [line.split()[1] for line in open("/proc/self/status") if line.startswith("VmHWM:")]
results["peak_rss_mb"] = (int(hwm[0]) if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024
print(json.dumps(results))
"""


def _load_capped(paths):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    env.pop(safety.MAX_FACES_ENV, None)
    p = subprocess.run([sys.executable, "-c", _LOADER.format(limit=MEMORY_LIMIT), *map(str, paths)],
                       env=env, capture_output=True, text=True, timeout=300, check=False)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_memory_bombs_are_refused_by_their_price_under_a_memory_limit(tmp_path):
    bombs = _bombs()
    paths = []
    for name, (data, _) in bombs.items():
        (tmp_path / name).write_bytes(data)
        paths.append(tmp_path / name)
        assert len(data) < 2048, name   # tiny files...
    ok = tmp_path / "triangle.obj"          # the control: a real file is parsed, once
    ok.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    results = _load_capped(paths + [ok])
    assert results[str(ok)] == {"loaded": 1, "seconds": results[str(ok)]["seconds"], "parsed": 1}, results[str(ok)]
    for path in paths:
        got = results[str(path)]
        words = bombs[path.name][1]
        assert "error" in got, (path.name, got)
        import re
        assert re.search(words, got["error"]), (path.name, got["error"])
        assert path.name in got["error"] and "\n" not in got["error"]
        # ...refused from their JSON: trimesh never parses what they declare
        assert got["parsed"] == 0, (path.name, got)
    assert results["peak_rss_mb"] < MEMORY_LIMIT / 2 ** 20


def test_a_real_json_chunk_over_the_limit_is_refused_unread(tmp_path, monkeypatch):
    tree = _gltf({"POSITION": 0}, accessors=[])
    data = json.dumps(tree).encode()
    data += b" " * (gltf_price.MAX_GLTF_JSON_BYTES + 8 - len(data))   # JSON may hold any whitespace
    (tmp_path / "padded.glb").write_bytes(_glb(data))

    def parse(*a, **k):
        raise AssertionError("a JSON chunk over the limit was parsed")

    monkeypatch.setattr(json, "loads", parse)        # (safety.json was this module)
    monkeypatch.setattr(trimesh, "load", parse)
    with pytest.raises(MeshLoadError, match=f"claims {gltf_price.MAX_GLTF_JSON_BYTES + 8:,} bytes, over the limit"):
        load_mesh(tmp_path / "padded.glb")


def test_pricing_is_one_reusable_function_of_the_json():
    """``price_gltf`` needs only the JSON tree (a skin or animation reader can call it too)."""
    tree = _gltf({"POSITION": 0, "NORMAL": 1}, accessors=[_bufferless(3)])
    price = gltf_price.price_gltf(tree, 10)
    assert (price.faces, price.vertices, price.accessor_bytes, price.accessors) == (1, 3, 72, 2)
    tree["skins"] = [{"inverseBindMatrices": 2, "joints": [0]}]
    tree["accessors"].append(_bufferless(41, "MAT4"))
    with pytest.raises(safety.MeshLimitError, match=r"accessor 2 \(inverse bind matrices of skin 0\) declares "
                                                    r"41 elements, over the limit of 40"):
        gltf_price.price_gltf(tree, 10)
    for bad, words in (({"count": -1}, "count -1"), ({"count": 3.0}, "count 3.0"),
                       ({"componentType": 9}, "componentType 9"), ({"type": "VEC9"}, "type 'VEC9'")):
        tree = _gltf({"POSITION": 0}, accessors=[{**_bufferless(3), **bad}])
        with pytest.raises(safety.MeshFormatError, match=words):
            gltf_price.price_gltf(tree, 10)


def test_a_latin1_gltf_within_the_limits_still_loads(tmp_path):
    tree = _gltf({"POSITION": 0}, accessors=[])
    tree["buffers"][0]["uri"] = "tri.bin"
    (tmp_path / "tri.bin").write_bytes(_TRIANGLE)
    (tmp_path / "latin1.gltf").write_bytes(_latin1(tree))
    (tmp_path / "latin1.glb").write_bytes(_glb(_latin1(_gltf({"POSITION": 0}, accessors=[]))))
    assert load_mesh(tmp_path / "latin1.gltf").n_faces == 1
    assert load_mesh(tmp_path / "latin1.glb").n_faces == 1


# ------------------------------------------------------------------ textures
def _png_header(width, height):
    """A PNG that says it is width x height (its pixel data is cut short: only the header is ever read)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + \
        chunk(b"IEND", b"")


def _textured_tree(image):
    uv = np.array([[0, 0], [1, 0], [0, 1]], "<f4").tobytes()
    tree = _gltf({"POSITION": 0, "TEXCOORD_0": 1}, accessors=[
        {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}])
    tree["bufferViews"].append({"buffer": 0, "byteOffset": len(_TRIANGLE), "byteLength": len(uv)})
    tree["buffers"][0]["byteLength"] = len(_TRIANGLE) + len(uv)
    tree["images"] = [image]
    tree["textures"] = [{"source": 0}]
    tree["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    tree["meshes"][0]["primitives"][0]["material"] = 0
    return tree, _TRIANGLE + uv


@pytest.mark.parametrize("how", ["gltf-uri", "glb-bufferview", "obj-map_Kd"])
def test_a_texture_too_large_to_decode_is_left_out_with_one_warning(tmp_path, how):
    big = _png_header(30000, 30000)
    if how == "gltf-uri":
        tree, blob = _textured_tree({"uri": "huge.png"})
        tree["buffers"][0]["uri"] = "tri.bin"
        (tmp_path / "tri.bin").write_bytes(blob)
        (tmp_path / "huge.png").write_bytes(big)
        path, name = tmp_path / "mesh.gltf", "huge.png"
        path.write_text(json.dumps(tree))
    elif how == "glb-bufferview":
        tree, blob = _textured_tree({"bufferView": 2, "mimeType": "image/png", "name": "skin"})
        tree["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(big)})
        tree["buffers"][0]["byteLength"] = len(blob) + len(big)
        path, name = tmp_path / "mesh.glb", "skin"
        path.write_bytes(_glb_tree(tree, binary=blob + big))
    else:
        (tmp_path / "huge.png").write_bytes(big)
        (tmp_path / "m.mtl").write_text("newmtl fur\nKd 1 1 1\nmap_Kd huge.png\n")
        path, name = tmp_path / "mesh.obj", "huge.png"
        path.write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl fur\n"
                        "f 1/1 2/2 3/3\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    assert mesh.n_faces == 1                      # the fur still renders...
    texture = [w for w in caught if "30000x30000" in str(w.message)]
    assert len(texture) == 1, [str(w.message) for w in caught]
    assert texture[0].category.__name__ == "TextureTooLargeWarning"
    text = str(texture[0].message)                # ...and one line says why it is not textured
    assert f"'{name}' is 30000x30000 (900,000,000 pixels), over the limit of" in text and "\n" not in text


def test_image_size_reads_only_headers():
    from io import BytesIO

    from PIL import Image
    for fmt in ("PNG", "JPEG", "GIF", "WEBP", "BMP"):
        buf = BytesIO()
        Image.new("RGB", (37, 21)).save(buf, format=fmt)
        assert safety.image_size(buf.getvalue()[:4096]) == (37, 21), fmt
    assert safety.image_size(b"not an image") is None
    assert safety.image_size(_png_header(30000, 30000)) == (30000, 30000)


def test_the_cli_renders_without_the_huge_texture_and_says_so(tmp_path):
    """Exit 0 and an image, with a warning on stderr that names the texture and its size."""
    (tmp_path / "huge.png").write_bytes(_png_header(30000, 30000))
    (tmp_path / "m.mtl").write_text("newmtl fur\nKd 1 1 1\nmap_Kd huge.png\n")
    (tmp_path / "mesh.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                       "usemtl fur\nf 1/1 2/2 3/3\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = tmp_path / "fur.png"
    p = subprocess.run([sys.executable, "-m", "furscene", "render", str(tmp_path / "mesh.obj"), "-o", str(out),
                        "--size", "64x48", "--layers", "4"], env=env, capture_output=True, text=True,
                       timeout=120, check=False)
    assert p.returncode == 0 and out.is_file(), p.stderr[-1000:]
    lines = [line for line in p.stderr.splitlines() if "huge.png" in line]
    assert len(lines) == 1 and "30000x30000 (900,000,000 pixels)" in lines[0], p.stderr
