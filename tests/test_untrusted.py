"""Loading untrusted mesh files: nothing outside the mesh's folder is read, nothing is
fetched, nothing is written, and oversized files are refused before they are parsed.

Which files were opened is observed with a Python audit hook (every
``open()`` raises an ``"open"`` audit event, whoever calls it) and with the
:class:`furscene.geometry.safety.FolderResolver` the loader hands to trimesh; network
use is observed with the ``socket.*`` audit events and by replacing
``socket.socket.connect`` and ``socket.getaddrinfo``.
"""
from __future__ import annotations

import base64
import hashlib
import json
import os
import socket
import sys
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from furscene.geometry import counts, safety
from furscene.app.cli import main
from furscene.geometry.loading import MeshLoadError, load_mesh
from furscene.geometry.safety import (
    FolderResolver,
    MeshReferenceWarning,
    ReferenceRefused,
    check_reference,
)

# ------------------------------------------------------------ observation
_EVENTS = []
_RECORDING = threading.Event()


def _audit(event, args):
    if not _RECORDING.is_set():
        return
    if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        _EVENTS.append(("open", os.fsdecode(args[0]), args[1] if len(args) > 1 else None))
    elif event.startswith("socket."):
        _EVENTS.append((event, repr(args), None))


sys.addaudithook(_audit)  # hooks cannot be removed; it records only while a test asks


class Observed:
    """What one load did: files opened (with modes) and network calls."""

    def __init__(self, events):
        self.opened = [(p, m) for e, p, m in events if e == "open"]
        self.network = [(e, a) for e, a, _ in events if e.startswith("socket.")]

    def paths_under(self, folder):
        folder = str(Path(folder).resolve())
        return [os.path.realpath(p) for p, _ in self.opened
                if os.path.realpath(p).startswith(folder + os.sep) or os.path.realpath(p) == folder]


@pytest.fixture
def observe(monkeypatch):
    """Context manager recording opens and sockets; sockets also fail loudly."""
    calls = []

    def no_network(*args, **kwargs):
        calls.append(args)
        raise OSError("network use during a mesh load")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    monkeypatch.setattr(socket.socket, "connect_ex", no_network)
    monkeypatch.setattr(socket, "getaddrinfo", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)

    class _Ctx:
        def __enter__(self):
            _EVENTS.clear()
            _RECORDING.set()
            return self

        def __exit__(self, *exc):
            _RECORDING.clear()
            self.seen = Observed(list(_EVENTS))
            self.seen.network += [("patched", repr(c)) for c in calls]

    return _Ctx


# ------------------------------------------------------------------ files
OBJ_BODY = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
            "usemtl m\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 1/1 4/4 2/2\nf 2/2 4/4 3/3\n")


@pytest.fixture
def site(tmp_path):
    """A mesh folder ``model/`` with a subfolder, next to secrets it must never read."""
    model = tmp_path / "model"
    (model / "textures").mkdir(parents=True)
    (tmp_path / "secret.mtl").write_text("newmtl m\nKd 1 0 0\n")
    (tmp_path / "secret.png").write_bytes(b"not for you")
    (tmp_path / "secret.bin").write_bytes(b"\0" * 4096)
    (model / "inside.mtl").write_text("newmtl m\nKd 0 1 0\nmap_Kd textures/fur.png\n")
    (model / "escaping.mtl").write_text("newmtl m\nKd 0 1 0\nmap_Kd ../secret.png\n")
    (model / "textures" / "fur.png").write_bytes(_png())
    (model / "textures" / "nested.mtl").write_text("newmtl m\nKd 0 0 1\n")
    os.symlink(tmp_path / "secret.mtl", model / "link.mtl")
    return tmp_path


def _png():
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (2, 2), (200, 100, 50)).save(buf, format="PNG")
    return buf.getvalue()


def _hash_tree(folder):
    return {str(p): (hashlib.sha1(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
            for p in sorted(Path(folder).rglob("*")) if p.is_file() and not p.is_symlink()}


def _assert_contained(seen, site):
    """Opened nothing under ``site`` outside ``site/model``, never for writing, no network."""
    model = str((site / "model").resolve())
    for path in seen.paths_under(site):
        assert path.startswith(model + os.sep), f"read outside the mesh's folder: {path}"
    writes = [(p, m) for p, m in seen.opened if m and any(c in str(m) for c in "wax+")
              and os.path.realpath(p).startswith(str(site.resolve()))]
    assert not writes, writes
    assert not seen.network, seen.network


# ------------------------------------------------------------------- OBJ
OBJ_REFUSED = {
    "parent": ("../secret.mtl", "'..' leads outside"),
    "absolute": ("{site}/secret.mtl", "absolute paths are not followed"),
    "file-url": ("file://{site}/secret.mtl", "URLs are never fetched"),
    "http-url": ("http://127.0.0.1:9/secret.mtl", "URLs are never fetched"),
    "https-url": ("https://example.com/secret.mtl", "URLs are never fetched"),
    "windows-parent": ("..\\secret.mtl", "'..' leads outside"),
    "windows-drive": ("C:\\secret.mtl", "absolute paths are not followed"),
    "sneaky-parent": ("textures/../../secret.mtl", "'..' leads outside"),
    "symlink-out": ("link.mtl", "links outside the mesh's folder"),
}


@pytest.mark.parametrize("ref, reason", list(OBJ_REFUSED.values()), ids=list(OBJ_REFUSED))
def test_obj_mtllib_outside_the_folder_is_ignored_with_a_warning(site, observe, ref, reason):
    path = site / "model" / "m.obj"
    path.write_text(f"mtllib {ref.format(site=site)}\n" + OBJ_BODY)
    with observe() as o, pytest.warns(MeshReferenceWarning, match=reason):
        mesh = load_mesh(path)
    assert mesh.n_faces == 4          # the geometry loads; only the material is skipped
    _assert_contained(o.seen, site)
    assert not any("secret" in p for p, _ in o.seen.opened)


def test_obj_material_inside_the_folder_is_read(site, observe):
    path = site / "model" / "m.obj"
    path.write_text("mtllib inside.mtl\n" + OBJ_BODY)
    with observe() as o, warnings.catch_warnings():
        warnings.simplefilter("error", MeshReferenceWarning)
        mesh = load_mesh(path)
    assert mesh.n_faces == 4
    opened = o.seen.paths_under(site / "model")
    assert str((site / "model" / "inside.mtl").resolve()) in opened
    assert str((site / "model" / "textures" / "fur.png").resolve()) in opened  # a subfolder is inside
    _assert_contained(o.seen, site)


def test_obj_texture_escaping_from_an_inside_material_is_refused(site, observe):
    path = site / "model" / "m.obj"
    path.write_text("mtllib escaping.mtl\n" + OBJ_BODY)
    with observe() as o, pytest.warns(MeshReferenceWarning, match="secret.png"):
        assert load_mesh(path).n_faces == 4
    _assert_contained(o.seen, site)


def test_a_fifo_reference_is_refused_without_blocking(site, observe):
    """Opening a FIFO blocks until a writer comes: it must be refused, not read."""
    os.mkfifo(site / "model" / "pipe.mtl")
    path = site / "model" / "m.obj"
    path.write_text("mtllib pipe.mtl\n" + OBJ_BODY)
    result = {}

    def load():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result["mesh"] = load_mesh(path)
            result["warnings"] = [str(w.message) for w in caught]

    t = threading.Thread(target=load, daemon=True)
    t.start()
    t.join(timeout=30)
    assert not t.is_alive(), "loading blocked on a FIFO"
    assert result["mesh"].n_faces == 4
    assert any("not a regular file" in w for w in result["warnings"])


def test_a_fifo_or_device_as_the_mesh_is_refused(site):
    os.mkfifo(site / "model" / "pipe.obj")
    with pytest.raises(MeshLoadError, match="not a regular file"):
        load_mesh(site / "model" / "pipe.obj")
    with pytest.raises(MeshLoadError, match="not a regular file"):
        load_mesh("/dev/zero")


# ------------------------------------------------------------------ glTF
def _gltf_tree(buffer_uri, image_uris=()):
    """A box as a glTF JSON tree with a single buffer at ``buffer_uri``, and that buffer."""
    box = trimesh.creation.box()
    files = trimesh.Scene([box]).export(file_type="gltf")
    tree = json.loads(files["model.gltf"])
    # merge trimesh's buffers into one, so a single URI decides
    blob, starts = b"", []
    for b in tree["buffers"]:
        starts.append(len(blob))
        data = files[b["uri"]]
        blob += data + b"\0" * (-len(data) % 4)
    for view in tree["bufferViews"]:
        view["byteOffset"] = view.get("byteOffset", 0) + starts[view["buffer"]]
        view["buffer"] = 0
    tree["buffers"] = [{"uri": buffer_uri, "byteLength": len(blob)}]
    if image_uris:
        tree["images"] = [{"uri": u} for u in image_uris]
        tree["textures"] = [{"source": k} for k in range(len(image_uris))]
        tree["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        for mesh in tree["meshes"]:
            for prim in mesh["primitives"]:
                prim["material"] = 0
    return tree, blob


GLTF_REFUSED = {
    "parent": "../secret.bin",
    "absolute": "{site}/secret.bin",
    "http": "http://127.0.0.1:9/secret.bin",
    "https": "https://example.com/secret.bin",
    "file-url": "file://{site}/secret.bin",
}


@pytest.mark.parametrize("uri", list(GLTF_REFUSED.values()), ids=list(GLTF_REFUSED))
def test_gltf_buffer_outside_the_folder_is_refused(site, observe, uri):
    tree, blob = _gltf_tree(uri.format(site=site))
    (site / "secret.bin").write_bytes(blob)   # a valid buffer, so only the policy can refuse it
    path = site / "model" / "scene.gltf"
    path.write_text(json.dumps(tree))
    with observe() as o, pytest.warns(MeshReferenceWarning), \
            pytest.raises(MeshLoadError, match="refused to read") as info:
        load_mesh(path)
    assert "scene.gltf" in str(info.value) and "\n" not in str(info.value)
    _assert_contained(o.seen, site)


def test_gltf_buffer_beside_it_and_embedded_buffers_load(site, observe):
    tree, blob = _gltf_tree("buffers/scene.bin")
    (site / "model" / "buffers").mkdir()
    (site / "model" / "buffers" / "scene.bin").write_bytes(blob)
    (site / "model" / "beside.gltf").write_text(json.dumps(tree))
    tree["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    (site / "model" / "embedded.gltf").write_text(json.dumps(tree))
    with observe() as o, warnings.catch_warnings():
        warnings.simplefilter("error", MeshReferenceWarning)
        a = load_mesh(site / "model" / "beside.gltf")
        b = load_mesh(site / "model" / "embedded.gltf")
    assert a.n_faces == b.n_faces == 12
    _assert_contained(o.seen, site)


def test_gltf_images_outside_the_folder_are_ignored_with_a_warning(site, observe):
    tree, blob = _gltf_tree("scene.bin", ["../secret.png", "http://127.0.0.1:9/a.png",
                                          f"{site}/secret.png", "textures/fur.png"])
    (site / "model" / "scene.bin").write_bytes(blob)
    path = site / "model" / "scene.gltf"
    path.write_text(json.dumps(tree))
    with observe() as o, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    assert mesh.n_faces == 12
    refused = [str(w.message) for w in caught if issubclass(w.category, MeshReferenceWarning)]
    assert len(refused) == 3, refused
    assert str((site / "model" / "textures" / "fur.png").resolve()) in o.seen.paths_under(site)
    _assert_contained(o.seen, site)


def test_glb_with_an_external_image_url_never_connects(site, observe):
    tree, blob = _gltf_tree("x.bin", ["https://example.com/tracker.png"])
    del tree["buffers"][0]["uri"]   # GLB: the buffer is the binary chunk
    js = json.dumps(tree).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = (len(js).to_bytes(4, "little") + b"JSON" + js + len(blob).to_bytes(4, "little") + b"BIN\0" + blob)
    glb = b"glTF" + (2).to_bytes(4, "little") + (12 + len(body)).to_bytes(4, "little") + body
    path = site / "model" / "scene.glb"
    path.write_bytes(glb)
    with observe() as o, pytest.warns(MeshReferenceWarning, match="URLs are never fetched"):
        assert load_mesh(path).n_faces == 12
    _assert_contained(o.seen, site)


def test_ply_texture_file_outside_the_folder_is_ignored(site, observe):
    ply = trimesh.creation.box().export(file_type="ply", encoding="ascii").decode()
    ply = ply.replace("ply\nformat ascii 1.0\n", "ply\nformat ascii 1.0\ncomment TextureFile ../secret.png\n", 1)
    path = site / "model" / "box.ply"
    path.write_text(ply)
    with observe() as o, pytest.warns(MeshReferenceWarning, match="secret.png"):
        assert load_mesh(path).n_faces == 12
    _assert_contained(o.seen, site)


# ------------------------------------------------------- never written to
def test_loading_and_rendering_never_write_the_inputs(site, observe, tmp_path, capsys):
    path = site / "model" / "m.obj"
    path.write_text("mtllib inside.mtl\n" + OBJ_BODY)
    before = _hash_tree(site / "model")
    out = tmp_path / "render.png"
    with observe() as o:
        load_mesh(path)
    rc = main(["render", str(path), "-o", str(out), "--size", "32x24", "--layers", "3"])
    assert rc == 0, capsys.readouterr().err
    assert _hash_tree(site / "model") == before
    _assert_contained(o.seen, site)


def test_resolver_refuses_to_write_and_to_widen():
    res = FolderResolver("/tmp")
    with pytest.raises(ReferenceRefused, match="never writes"):
        res.write("x.png", b"data")
    with pytest.raises(ReferenceRefused, match="outside"):
        res.namespaced("../etc")
    with pytest.raises(ReferenceRefused, match="outside"):
        res.namespaced("/etc")


@pytest.mark.parametrize("name, words", [
    ("", "empty"), ("   ", "empty"), ("../x", "'..'"), ("a/../../x", "'..'"), ("/etc/passwd", "absolute"),
    ("\\\\server\\share\\x", "absolute"), ("D:/x", "absolute"), ("http://h/x", "URL"), ("ftp://h/x", "URL"),
    ("data:;base64,AAAA", "URL"),
])
def test_check_reference_policy(tmp_path, name, words):
    with pytest.raises(ReferenceRefused, match=words) as info:
        check_reference(tmp_path, name)
    assert "\n" not in str(info.value)


def test_check_reference_serves_files_inside(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.bin").write_bytes(b"x")
    assert check_reference(tmp_path, "sub/a.bin") == (tmp_path / "sub" / "a.bin").resolve()
    assert check_reference(tmp_path, "sub\\a.bin") == (tmp_path / "sub" / "a.bin").resolve()
    with pytest.raises(FileNotFoundError, match="'missing.bin' not found"):
        check_reference(tmp_path, "missing.bin")


# ------------------------------------------------------------------ limits
def test_face_limit_from_argument_environment_and_default(tmp_path, monkeypatch):
    path = tmp_path / "ico.obj"
    trimesh.creation.icosphere(subdivisions=2).export(path)   # 320 faces
    monkeypatch.delenv(safety.MAX_FACES_ENV, raising=False)
    assert safety.max_faces() == safety.DEFAULT_MAX_FACES == 5_000_000
    assert load_mesh(path).n_faces == 320
    with pytest.raises(MeshLoadError, match=r"has 320 faces, over the limit of 319 \(set FURSCENE_MAX_FACES "
                                            r"or pass max_faces= to load_mesh to raise it\)"):
        load_mesh(path, max_faces=319)
    monkeypatch.setenv(safety.MAX_FACES_ENV, "100")
    with pytest.raises(MeshLoadError, match="over the limit of 100"):
        load_mesh(path)
    assert load_mesh(path, max_faces=320).n_faces == 320   # the argument wins over the variable
    monkeypatch.setenv(safety.MAX_FACES_ENV, "1_000")
    assert load_mesh(path).n_faces == 320


@pytest.mark.parametrize("name, content, claimed", [
    ("liar.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 b"property float z\nelement face 2000000000\nproperty list uchar int vertex_indices\n"
                 b"end_header\n" + b"\0" * 64, "2,000,000,000 faces"),
    ("liar.off", b"OFF\n3 999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "999,999,999,999 faces"),
    ("liar.stl", b"\0" * 80 + (10 ** 9).to_bytes(4, "little") + b"\0" * 50 * 20, "20 faces"),
    ("many.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * 50, "50 faces"),
    ("points.obj", b"v 0 0 0\n" * 200, "200 vertices"),
])
def test_oversized_files_are_refused_before_parsing(tmp_path, monkeypatch, name, content, claimed):
    """Header counts (or face lines) are checked before trimesh sees the file."""
    path = tmp_path / name
    path.write_bytes(content)

    def parse(*a, **k):
        raise AssertionError("trimesh was asked to parse a file over the limit")

    monkeypatch.setattr(trimesh, "load", parse)
    limit = 10
    if name == "liar.stl":
        # a binary STL cannot hold more triangles than its bytes: 20, not a billion
        with pytest.raises(MeshLoadError, match=f"has {claimed}, over the limit of {limit}"):
            load_mesh(path, max_faces=limit)
        return
    with pytest.raises(MeshLoadError, match=claimed) as info:
        load_mesh(path, max_faces=limit if "vertices" not in claimed else 40)
    assert "max_faces" in str(info.value) and "\n" not in str(info.value)


def test_instanced_scene_is_refused_before_it_is_concatenated(tmp_path):
    """A glTF may place one small mesh many times: the count after instancing decides."""
    tree, blob = _gltf_tree("boxes.bin")
    tree["nodes"] = [{"mesh": 0, "translation": [2.0 * k, 0.0, 0.0]} for k in range(50)]
    tree["scenes"] = [{"nodes": list(range(50))}]
    tree["scene"] = 0
    (tmp_path / "boxes.bin").write_bytes(blob)
    path = tmp_path / "boxes.gltf"
    path.write_text(json.dumps(tree))
    assert counts.estimate_counts(path)[0] == 12          # the file holds one mesh...
    with pytest.raises(MeshLoadError, match="has 600 faces, over the limit of 500"):
        load_mesh(path, max_faces=500)                   # ...placed 50 times
    assert load_mesh(path, max_faces=600).n_faces == 600


def test_estimate_counts_matches_the_files(tmp_path):
    ico = trimesh.creation.icosphere(subdivisions=2)
    for kind in ("obj", "ply", "stl", "off", "glb"):
        path = tmp_path / f"ico.{kind}"
        ico.export(path)
        faces, vertices = counts.estimate_counts(path)
        assert faces == 320, kind
        assert vertices in (None, 162, 960), (kind, vertices)
    # ASCII STL: counted from its facets
    path = tmp_path / "ascii.stl"
    path.write_bytes(ico.export(file_type="stl_ascii").encode())
    assert counts.estimate_counts(path)[0] == 320


def test_pixel_limit_is_refused_before_allocating():
    from furscene.render.renderer import MAX_PIXELS, FurRenderer, check_size

    side = int(np.sqrt(MAX_PIXELS)) + 1
    with pytest.raises(ValueError, match=f"over the limit of {MAX_PIXELS} pixels"):
        check_size(side, side)
    with pytest.raises(ValueError, match="over the limit"):
        FurRenderer(side, side)   # checked before any GL object exists


# ------------------------------------------------------- PLY triangle strips
_STRIP_HEAD = (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               b"property float z\nelement tristrips %d\nproperty list int int vertex_indices\nend_header\n")
_STRIP_VERTS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4").tobytes()


def _strip_row(indices):
    return np.array([len(indices), *indices], "<i4").tobytes()


@pytest.mark.parametrize("name, content, words", [
    # one strip of 100 indices is 98 triangles: refused while the list is read
    ("long.ply", _STRIP_HEAD % 1 + _STRIP_VERTS + _strip_row([0, 1, 2] * 33 + [0]),
     "has 98 faces, over the limit of 10"),
    # a list that claims 2e9 indices is refused from its length, before it is read
    ("liar-list.ply", _STRIP_HEAD % 1 + _STRIP_VERTS + np.array([2_000_000_000], "<i4").tobytes(),
     "has 1,999,999,998 faces, over the limit of 10"),
    # a header that claims a billion strips ends at the end of the file
    ("liar-rows.ply", _STRIP_HEAD % 10 ** 9 + _STRIP_VERTS + _strip_row([0, 1, 2]),
     r"not a valid PLY file \(triangle strips: the file ends before its last element\)"),
    ("cut.ply", _STRIP_HEAD % 1 + _STRIP_VERTS + _strip_row([0, 1, 2])[:-2],
     r"not a valid PLY file \(triangle strips: the file ends before its last element\)"),
])
def test_ply_strips_are_read_within_the_limits(tmp_path, name, content, words):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshLoadError, match=words) as info:
        load_mesh(path, max_faces=10)
    assert name in str(info.value) and "\n" not in str(info.value)
