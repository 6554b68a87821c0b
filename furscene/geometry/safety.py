"""Limits and the file-reference policy for loading meshes from untrusted files.

Mesh files come from the internet, so :func:`furscene.geometry.loading.load_mesh`
treats them as untrusted:

* only the formats in :data:`MESH_SUFFIXES` are read (each has a parser in
  trimesh itself; archives and formats needing extra packages are not);
* a file is sized up from its header or a streaming count of its face lines
  (:func:`estimate_counts`) and refused *before* it is parsed when it holds
  more than :func:`max_faces` faces (default :data:`DEFAULT_MAX_FACES`, raised
  with the environment variable :data:`MAX_FACES_ENV` or the ``max_faces=``
  argument), so a huge or lying file cannot exhaust memory;
* a glTF's JSON (:func:`gltf_json`, at most :data:`MAX_GLTF_JSON_BYTES`) is
  priced by :func:`price_gltf` before any buffer is read: every accessor
  (whatever it holds: positions, normals, UVs, colours, joints, weights,
  morph targets, indices, animation keys) and every image, so a tiny file
  that declares a huge array is refused before anything is allocated;
* a texture larger than :data:`MAX_TEXTURE_PIXELS` (sized from its header,
  :func:`image_size`) is left out with a :class:`TextureTooLargeWarning`;
* files a mesh refers to (an OBJ ``mtllib`` and its ``map_Kd`` textures, a
  glTF buffer or image URI, a PLY ``TextureFile``) are served only by
  :class:`FolderResolver`: relative paths that stay inside the mesh's own
  folder, to regular files. A URL, an absolute path, a ``..`` component or a
  symbolic link leading out of the folder is refused with a
  :class:`MeshReferenceWarning`; nothing is ever fetched from the network.

Coordinates are limited too, because the renderer works in float32: vertices
further than :data:`MAX_COORDINATE` from the origin are treated like
non-finite ones, and a mesh smaller than :data:`MIN_RADIUS` is refused
(docs/LIMITS.md has the measurements).
"""
from __future__ import annotations

import base64
import json
import numbers
import os
import re
import stat
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Optional, Tuple

import trimesh

from .sources import MESH_SUFFIXES  # defined beside the quick path checks; kept importable here

__all__ = [
    "DEFAULT_MAX_FACES",
    "MAX_COORDINATE",
    "MAX_FACES_ENV",
    "MESH_SUFFIXES",
    "MIN_RADIUS",
    "FolderResolver",
    "MeshReferenceWarning",
    "ReferenceRefused",
    "TextureTooLargeWarning",
    "ACCESSOR_BYTES_PER_FACE",
    "MAX_GLTF_JSON_BYTES",
    "MAX_TEXTURE_PIXELS",
    "MAX_TEXTURE_TOTAL_PIXELS",
    "GltfPrice",
    "check_counts",
    "check_reference",
    "estimate_counts",
    "gltf_json",
    "image_size",
    "max_faces",
    "price_gltf",
]

DEFAULT_MAX_FACES = 5_000_000
"""Most triangles a loaded mesh may have unless raised (about 1 GB of work
memory while loading, and more faces than pixels in a 4K image)."""

MAX_FACES_ENV = "FURSCENE_MAX_FACES"
"""Environment variable that overrides :data:`DEFAULT_MAX_FACES`."""

MAX_COORDINATE = 1e15
"""Largest |coordinate| of a usable vertex. A sphere renders the same at any
radius from 1e-12 to 3e16 (measured on llvmpipe); from 1e17 edges move and
beyond ~1e19 float32 squared lengths overflow in the shaders."""

MIN_RADIUS = 1e-10
"""Smallest bounding radius of a loadable mesh. Below ~3e-13 the view vector
is shorter than the shaders' normalize guard (1e-12) and shading changes."""

ACCESSOR_BYTES_PER_FACE = 96
"""Bytes of glTF accessor data (all accessors together, as decoded) a file may
declare per allowed face: 480 MB at the default face limit, room for indexed
positions, normals, UVs, tangents, colours, joints and weights of a mesh at
the limit, while a 1 KB file that declares 3e8 vertices is refused unread."""

MAX_GLTF_JSON_BYTES = 64 << 20
"""Largest glTF JSON (a ``.gltf`` file, or a GLB's JSON chunk) that is parsed."""

MAX_TEXTURE_PIXELS = 1 << 26
"""Most pixels of one texture that is decoded (8192 x 8192: 256 MB as RGBA).
Textures are used at most 4096 pixels a side (``colors.MAX_TEXTURE_SIDE``), so a
larger one costs memory and time and adds nothing; it is left out with a
:class:`TextureTooLargeWarning` and the fur takes the parameters' colour."""

MAX_TEXTURE_TOTAL_PIXELS = 4 * MAX_TEXTURE_PIXELS
"""Most pixels of all the textures of one mesh file together."""

# A file may hold up to this many vertices per allowed face: three each
# (every triangle with its own corners) plus slack for unused ones.
_VERTICES_PER_FACE = 4
_CHUNK = 1 << 20
# "http:", "file:", "data:"... but not a one-letter Windows drive ("C:").
_SCHEME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]+:")


class MeshLimitError(ValueError):
    """A mesh is over a size limit; the message names the limit and how to raise it."""


class MeshReferenceWarning(UserWarning):
    """A mesh file refers to a file that was refused (outside its folder, a URL...)."""


class ReferenceRefused(PermissionError):
    """A referenced file was refused by :class:`FolderResolver`; the message is one line."""


class TextureTooLargeWarning(MeshReferenceWarning):
    """A texture was left out because it is over :data:`MAX_TEXTURE_PIXELS` (the message names it and its size)."""


class MeshFormatError(ValueError):
    """A mesh file is malformed in a way found before parsing; the message is one line."""


# ------------------------------------------------------------------ limits
def max_faces(limit=None) -> int:
    """The face limit in force: ``limit`` if given, else ``$FURSCENE_MAX_FACES``, else the default.

    Parameters
    ----------
    limit : int, optional
        Explicit limit, >= 1.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``limit`` or the environment variable is not an integer >= 1.
    """
    if limit is None:
        text = os.environ.get(MAX_FACES_ENV, "").strip()
        if not text:
            return DEFAULT_MAX_FACES
        try:
            limit = int(text.replace("_", ""))
        except ValueError:
            raise ValueError(f"{MAX_FACES_ENV} must be an integer >= 1, got {text!r}") from None
        if limit < 1:
            raise ValueError(f"{MAX_FACES_ENV} must be an integer >= 1, got {text!r}")
        return limit
    if isinstance(limit, bool) or not isinstance(limit, numbers.Integral) or limit < 1:
        raise ValueError(f"max_faces must be an integer >= 1, got {limit!r}")
    return int(limit)


def check_counts(faces, vertices, limit) -> None:
    """Refuse a mesh with more faces (or vertices) than the limit allows.

    Parameters
    ----------
    faces, vertices : int or None
        Counts (None: unknown, not checked).
    limit : int
        Face limit from :func:`max_faces`; vertices may be up to 4 x limit.

    Raises
    ------
    MeshLimitError
        One line naming the count, the limit and how to raise it.
    """
    how = f"set {MAX_FACES_ENV} or pass max_faces= to load_mesh to raise it"
    if faces is not None and faces > limit:
        raise MeshLimitError(f"has {faces:,} faces, over the limit of {limit:,} ({how})")
    vlimit = _VERTICES_PER_FACE * limit
    if vertices is not None and vertices > vlimit:
        raise MeshLimitError(f"has {vertices:,} vertices, over the limit of {vlimit:,} "
                             f"({_VERTICES_PER_FACE} per allowed face; {how})")


# --------------------------------------------------------- cheap counting
def _stream_count(path, needles, line_start=True):
    """Occurrences of each byte string (at a line start), streaming the file."""
    pats = [b"\n" + n if line_start else n for n in needles]
    counts = [0] * len(pats)
    carry = b"\n"  # the file's first line starts a line too
    longest = max(len(p) for p in pats) - 1
    with open(path, "rb") as f:
        while True:
            chunk = f.read(_CHUNK)
            if not chunk:
                break
            data = carry + chunk
            for i, p in enumerate(pats):
                # a match inside `carry` alone was counted with the last chunk
                counts[i] += data.count(p) - carry.count(p)
            carry = data[-longest:] if longest > 0 else b""
    return counts


def _ply_counts(path):
    with open(path, "rb") as f:
        head = f.read(65536)
    end = head.find(b"end_header")
    if not head.startswith(b"ply") or end < 0:
        return None, None
    counts = {}
    for line in head[:end].decode("latin-1").splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == "element" and parts[2].isdigit():
            counts[parts[1]] = int(parts[2])
    return counts.get("face"), counts.get("vertex")


def _off_counts(path):
    with open(path, "rb") as f:
        head = f.read(4096).decode("latin-1")
    tokens = []
    for line in head.splitlines():
        tokens += line.split("#", 1)[0].split()
        if len(tokens) >= 4:
            break
    if not tokens or not tokens[0].upper().endswith("OFF"):
        return None, None
    try:
        return int(tokens[2]), int(tokens[1])
    except (IndexError, ValueError):
        return None, None


def _stl_counts(path, size):
    with open(path, "rb") as f:
        head = f.read(84)
    if len(head) == 84:
        (n,) = struct.unpack("<I", head[80:84])
        if size == 84 + 50 * n or not head.lstrip().lower().startswith(b"solid"):
            # binary: no more triangles than the file has bytes for
            return min(n, max(size - 84, 0) // 50), None
    # ASCII: keywords are indented, so count them anywhere in the line
    (n,) = _stream_count(path, [b"endfacet"], line_start=False)
    return n, 3 * n


def _gltf_counts(tree):
    """Faces and vertices of every mesh primitive in a glTF JSON tree (each mesh once)."""
    try:
        accessors = tree.get("accessors", [])
        faces = vertices = 0
        for mesh in tree.get("meshes", []):
            for prim in mesh.get("primitives", []):
                nv = int(accessors[prim["attributes"]["POSITION"]]["count"])
                ni = int(accessors[prim["indices"]]["count"]) if "indices" in prim else nv
                mode = prim.get("mode", 4)
                faces += ni // 3 if mode == 4 else max(ni - 2, 0) if mode in (5, 6) else 0
                vertices += nv
        return faces, vertices
    except (AttributeError, KeyError, IndexError, TypeError, ValueError):
        return None, None  # malformed: trimesh's parser reports it


# ------------------------------------------------------------ glTF pricing
_GLB_MAGIC, _CHUNK_JSON, _CHUNK_BIN = b"glTF", 0x4E4F534A, 0x004E4942
_COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_IMAGE_HEAD = 1 << 16   # bytes read to size an image from its header


@dataclass
class GltfJson:
    """The JSON of a ``.gltf`` or ``.glb`` file, read by :func:`gltf_json`.

    Attributes
    ----------
    tree : dict
        The parsed JSON.
    binary : (int, int) or None
        A GLB's BIN chunk as (file offset, length); None for ``.gltf`` or a GLB without one.
    rest : int
        A GLB's file offset just past its JSON chunk (0 for ``.gltf``).
    """

    tree: dict
    binary: Optional[Tuple[int, int]] = None
    rest: int = 0


def _json_text(raw):
    """JSON bytes as text: UTF-8 (a BOM allowed), else Latin-1, which maps any byte and
    keeps every ASCII byte, so the structure -- and so the price -- cannot depend on a
    guessed encoding (the loader hands trimesh this same text, as UTF-8)."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def gltf_json(path, suffix=None) -> GltfJson:
    """Read and parse the JSON of a glTF file, refusing one too large to parse.

    Parameters
    ----------
    path : str or os.PathLike
    suffix : str, optional
        ``".gltf"`` or ``".glb"``; default: the path's suffix.

    Returns
    -------
    GltfJson

    Raises
    ------
    MeshLimitError
        The JSON (a ``.gltf`` file, or the length a GLB's JSON chunk header
        claims) is over :data:`MAX_GLTF_JSON_BYTES`; nothing is read then.
    MeshFormatError
        Not a GLB, a GLB that ends inside its JSON chunk, or JSON that does
        not parse to an object.
    """
    path = Path(path)
    suffix = (suffix or path.suffix).lower()
    size = path.stat().st_size
    limit = f"over the limit of {MAX_GLTF_JSON_BYTES >> 20} MiB"
    binary, rest = None, 0
    if suffix == ".glb":
        with open(path, "rb") as f:
            head = f.read(20)
            if len(head) < 20 or head[:4] != _GLB_MAGIC:
                raise MeshFormatError("not a valid GLB file (it does not start with a 'glTF' header)")
            length, kind = struct.unpack("<II", head[12:20])
            if kind != _CHUNK_JSON:
                raise MeshFormatError("not a valid GLB file (its first chunk is not JSON)")
            if length > MAX_GLTF_JSON_BYTES:
                raise MeshLimitError(f"its JSON chunk claims {length:,} bytes, {limit}")
            if 20 + length > size:
                raise MeshFormatError(f"not a valid GLB file (its JSON chunk claims {length:,} bytes, "
                                      f"the file ends after {size - 20:,})")
            raw = f.read(length)
            rest = 20 + length
            chunk = f.read(8)
            if len(chunk) == 8:
                blen, bkind = struct.unpack("<II", chunk)
                if bkind == _CHUNK_BIN:
                    binary = (rest + 8, max(0, min(blen, size - rest - 8)))
    else:
        if size > MAX_GLTF_JSON_BYTES:
            raise MeshLimitError(f"its JSON is {size:,} bytes, {limit}")
        raw = path.read_bytes()
    bad = "not a valid GLB file (its JSON chunk: {})" if suffix == ".glb" else "not valid glTF JSON ({})"
    try:
        tree = json.loads(_json_text(raw))
    except ValueError as exc:
        raise MeshFormatError(bad.format(" ".join(str(exc).split()))) from None
    if not isinstance(tree, dict):
        raise MeshFormatError(bad.format(f"the top level is a {type(tree).__name__}, not an object"))
    return GltfJson(tree, binary, rest)


@dataclass
class GltfPrice:
    """What :func:`price_gltf` found: counts and the bytes every accessor declares."""

    faces: Optional[int]
    vertices: Optional[int]
    accessor_bytes: int
    accessors: int


def _accessor_roles(tree):
    """Accessor index -> what it holds ("NORMAL of mesh 0"), for messages."""
    roles = {}

    def put(i, text):
        if isinstance(i, int) and not isinstance(i, bool):
            roles.setdefault(i, text)

    try:
        for m, mesh in enumerate(tree.get("meshes") or []):
            for prim in mesh.get("primitives") or []:
                for name, i in (prim.get("attributes") or {}).items():
                    put(i, f"{name} of mesh {m}")
                put(prim.get("indices"), f"indices of mesh {m}")
                for t, target in enumerate(prim.get("targets") or []):
                    for name, i in target.items():
                        put(i, f"morph target {t} {name} of mesh {m}")
        for k, skin in enumerate(tree.get("skins") or []):
            put(skin.get("inverseBindMatrices"), f"inverse bind matrices of skin {k}")
        for k, anim in enumerate(tree.get("animations") or []):
            for sampler in anim.get("samplers") or []:
                put(sampler.get("input"), f"key times of animation {k}")
                put(sampler.get("output"), f"key values of animation {k}")
    except (AttributeError, TypeError):
        pass   # malformed beyond naming: the accessors are still priced
    return roles


def _size_text(n):
    return f"{n / 1e9:.1f} GB" if n >= 1e9 else f"{n / 1e6:.0f} MB" if n >= 1e6 else f"{n:,} bytes"


def price_gltf(tree, limit) -> GltfPrice:
    """Price a glTF from its JSON alone, before any buffer is read or array allocated.

    Every accessor is priced, whatever it holds (positions, normals, UVs,
    colours, joints, weights, morph targets, indices, skins, animation keys)
    and whether it is used or not: parsers allocate each one (a bufferless
    accessor becomes an array of zeros of its declared size).

    Parameters
    ----------
    tree : dict
        The glTF JSON (:attr:`GltfJson.tree`).
    limit : int
        The face limit (:func:`max_faces`).

    Returns
    -------
    GltfPrice

    Raises
    ------
    MeshLimitError
        More faces or vertices than :func:`check_counts` allows, an accessor
        of more than ``4 x limit`` elements, or accessors that declare more
        than :data:`ACCESSOR_BYTES_PER_FACE` ``x limit`` bytes together; the
        message names the accessor and what it holds.
    MeshFormatError
        An accessor without a valid integer ``count``, ``componentType`` or ``type``.
    """
    faces, vertices = _gltf_counts(tree)
    check_counts(faces, vertices, limit)
    accessors = tree.get("accessors", [])
    if not isinstance(accessors, list):
        raise MeshFormatError("not a valid glTF file ('accessors' is not a list)")
    roles = _accessor_roles(tree)
    how = f"set {MAX_FACES_ENV} or pass max_faces= to load_mesh to raise it"
    most = _VERTICES_PER_FACE * limit
    total = 0
    for i, acc in enumerate(accessors):
        what = f"accessor {i} ({roles.get(i, 'not used by a mesh')})"
        if not isinstance(acc, dict):
            raise MeshFormatError(f"not a valid glTF file ({what} is not an object)")
        count, ctype, kind = acc.get("count"), acc.get("componentType"), acc.get("type")
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise MeshFormatError(f"not a valid glTF file ({what} has count {count!r}, not an integer >= 0)")
        if ctype not in _COMPONENT_BYTES or isinstance(ctype, bool):
            raise MeshFormatError(f"not a valid glTF file ({what} has componentType {ctype!r})")
        if kind not in _TYPE_COMPONENTS:
            raise MeshFormatError(f"not a valid glTF file ({what} has type {kind!r})")
        if count > most:
            raise MeshLimitError(f"{what} declares {count:,} elements, over the limit of {most:,} "
                                 f"({_VERTICES_PER_FACE} per allowed face; {how})")
        total += count * _TYPE_COMPONENTS[kind] * _COMPONENT_BYTES[ctype]
    budget = ACCESSOR_BYTES_PER_FACE * limit
    if total > budget:
        raise MeshLimitError(f"its {len(accessors)} accessors declare {_size_text(total)} of data, over the "
                             f"limit of {_size_text(budget)} ({ACCESSOR_BYTES_PER_FACE} bytes per allowed "
                             f"face; {how})")
    return GltfPrice(faces, vertices, total, len(accessors))


# ------------------------------------------------------------ image sizes
def image_size(head) -> Optional[Tuple[int, int]]:
    """(width, height) of a PNG, JPEG, GIF, WebP or BMP from its first bytes, or None.

    Only the header is looked at (nothing is decoded), so a 30000 x 30000
    image is sized from a few dozen bytes.
    """
    head = bytes(head)
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR" and len(head) >= 24:
        w, h = struct.unpack(">II", head[16:24])
        return w, h
    if head[:2] == b"\xff\xd8":
        i = 2
        while i + 9 <= len(head):
            if head[i] != 0xFF:
                i += 1
                continue
            marker = head[i + 1]
            if marker == 0xFF:
                i += 1
                continue
            if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:
                i += 2
                continue
            (seg,) = struct.unpack(">H", head[i + 2:i + 4])
            if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
                h, w = struct.unpack(">HH", head[i + 5:i + 9])
                return w, h
            i += 2 + seg
        return None
    if head[:4] in (b"GIF8",) and len(head) >= 10:
        return struct.unpack("<HH", head[6:10])
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP" and len(head) >= 30:
        kind = head[12:16]
        if kind == b"VP8X":
            return (int.from_bytes(head[24:27], "little") + 1, int.from_bytes(head[27:30], "little") + 1)
        if kind == b"VP8 ":
            w, h = struct.unpack("<HH", head[26:30])
            return w & 0x3FFF, h & 0x3FFF
        if kind == b"VP8L":
            bits = int.from_bytes(head[21:25], "little")
            return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
        return None
    if head[:2] == b"BM" and len(head) >= 26:
        w, h = struct.unpack("<ii", head[18:26])
        return abs(w), abs(h)
    return None


def texture_too_large(name, size, used=0) -> Optional[str]:
    """Why a texture of ``size`` = (w, h) must be left out (one line), or None.

    ``used``: pixels of the file's textures already accepted (for
    :data:`MAX_TEXTURE_TOTAL_PIXELS`).
    """
    if size is None:
        return None
    w, h = size
    n = w * h
    if n > MAX_TEXTURE_PIXELS:
        return (f"texture '{name}' is {w}x{h} ({n:,} pixels), over the limit of {MAX_TEXTURE_PIXELS:,} "
                "pixels: left out, the fur takes the parameters' colour")
    if used + n > MAX_TEXTURE_TOTAL_PIXELS:
        return (f"texture '{name}' ({w}x{h}) would bring the mesh's textures to {used + n:,} pixels, over "
                f"the limit of {MAX_TEXTURE_TOTAL_PIXELS:,}: left out, the fur takes the parameters' colour")
    return None


def _data_uri_head(uri):
    """The first bytes a base64 ``data:`` URI holds (None when it is not base64)."""
    mark = uri.find(";base64,")
    if not uri.startswith("data:") or mark < 0:
        return None
    text = uri[mark + 8:mark + 8 + 4 * (_IMAGE_HEAD // 3)]
    text = text[:len(text) - len(text) % 4]
    try:
        return base64.b64decode(text, validate=False)
    except ValueError:
        return None


def _read_at(path, offset, length):
    with open(path, "rb") as f:
        f.seek(offset)
        return f.read(max(0, min(length, _IMAGE_HEAD)))


def _image_head(info, folder, glb_path, img):
    """The first bytes of one glTF image, or None when they cannot be found cheaply."""
    tree = info.tree
    try:
        if "bufferView" in img:
            view = tree["bufferViews"][img["bufferView"]]
            buffer = tree["buffers"][view["buffer"]]
            offset, length = int(view.get("byteOffset", 0)), int(view["byteLength"])
            uri = buffer.get("uri")
            if uri is None:
                if info.binary is None:
                    return None
                return _read_at(glb_path, info.binary[0] + offset, min(length, info.binary[1] - offset))
            if str(uri).startswith("data:"):
                return None   # an embedded buffer: its size is bounded by the file's own
            return _read_at(check_reference(folder, uri), offset, length)
        uri = img.get("uri")
        if uri is None:
            return None
        if str(uri).startswith("data:"):
            return _data_uri_head(str(uri))
        return _read_at(check_reference(folder, uri), 0, _IMAGE_HEAD)
    except (OSError, LookupError, TypeError, ValueError, AttributeError):
        return None   # refused or missing: the resolver says so when the parser asks


def drop_large_images(info, path, label=None) -> int:
    """Leave out (from ``info.tree``) every image over the texture limits, with a warning each.

    Images are sized from their headers only: a file in the folder, a
    ``data:`` URI, or a GLB's BIN chunk. Returns how many were left out.
    """
    images = info.tree.get("images")
    if not isinstance(images, list):
        return 0
    path = Path(path)
    used = dropped = 0
    for i, img in enumerate(images):
        if not isinstance(img, dict):
            continue
        head = _image_head(info, path.parent, path, img)
        size = image_size(head) if head else None
        name = img.get("uri") if not str(img.get("uri", "data:")).startswith("data:") else None
        name = name or img.get("name") or f"image {i}"
        why = texture_too_large(name, size, used)
        if why is None:
            used += size[0] * size[1] if size else 0
            continue
        warnings.warn(f"{label or path.name}: {why}", TextureTooLargeWarning, stacklevel=2)
        images[i] = {"name": img["name"]} if "name" in img else {}
        dropped += 1
    return dropped


def estimate_counts(path, suffix=None):
    """Cheap (faces, vertices) of a mesh file, without parsing its geometry.

    Reads the header (PLY, OFF, binary STL, glTF/GLB JSON) or streams the
    file counting face and vertex lines (OBJ, ASCII STL). Polygons count as
    one face, so the result is a lower bound on triangles for OBJ; the
    loader checks the exact count after parsing as well.

    Parameters
    ----------
    path : str or os.PathLike
    suffix : str, optional
        Format, e.g. ``".obj"``; default: the path's suffix.

    Returns
    -------
    faces, vertices : int or None
        None where the file does not say (the parser then decides).
    """
    path = Path(path)
    suffix = (suffix or path.suffix).lower()
    if suffix == ".obj":
        f1, f2, v1, v2 = _stream_count(path, [b"f ", b"f\t", b"v ", b"v\t"])
        return f1 + f2, v1 + v2
    if suffix == ".ply":
        return _ply_counts(path)
    if suffix == ".off":
        return _off_counts(path)
    if suffix == ".stl":
        return _stl_counts(path, path.stat().st_size)
    if suffix in (".glb", ".gltf"):
        try:
            tree = gltf_json(path, suffix).tree
        except ValueError:   # too big or malformed: load_mesh refuses it with the reason
            return None, None
        return _gltf_counts(tree)
    return None, None


# ----------------------------------------------------- referenced files
def check_reference(folder, name) -> Path:
    """The file a mesh in ``folder`` may read for the reference ``name``.

    Parameters
    ----------
    folder : str or os.PathLike
        The mesh file's folder.
    name : str
        The reference as written in the file (``mtllib``, a glTF ``uri``).
        Backslashes count as separators.

    Returns
    -------
    pathlib.Path
        Resolved path of an existing regular file inside ``folder``.

    Raises
    ------
    ReferenceRefused
        For a URL (any ``scheme:``), an absolute path, a ``..`` component,
        a path whose real location (after symbolic links) is outside the
        folder, or something that is not a regular file (a FIFO could
        block forever).
    FileNotFoundError
        If the reference is allowed but no such file exists.
    """
    text = str(name).strip()
    shown = text if len(text) <= 80 else text[:77] + "..."
    if not text:
        raise ReferenceRefused("refused to read an empty file reference")
    if _SCHEME_RE.match(text):
        raise ReferenceRefused(f"refused to read '{shown}': URLs are never fetched")
    rel = PurePosixPath(text.replace("\\", "/"))
    if rel.is_absolute() or re.match(r"^[A-Za-z]:", text):
        raise ReferenceRefused(f"refused to read '{shown}': absolute paths are not followed "
                               "(only files in the mesh's folder are read)")
    if ".." in rel.parts:
        raise ReferenceRefused(f"refused to read '{shown}': '..' leads outside the mesh's folder")
    root = Path(folder).resolve()
    target = (root / Path(*rel.parts)).resolve()
    if target != root and root not in target.parents:
        raise ReferenceRefused(f"refused to read '{shown}': it links outside the mesh's folder")
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        raise FileNotFoundError(f"referenced file '{shown}' not found next to the mesh") from None
    if not stat.S_ISREG(mode):
        raise ReferenceRefused(f"refused to read '{shown}': not a regular file")
    return target


class FolderResolver(trimesh.resolvers.Resolver):
    """A trimesh resolver that serves only files inside one folder, read-only.

    Refused references raise :class:`ReferenceRefused` (trimesh then skips
    an optional asset such as a material or texture, or fails for a
    required one such as a glTF buffer) after a :class:`MeshReferenceWarning`.

    Parameters
    ----------
    folder : str or os.PathLike
        The mesh file's folder.

    Attributes
    ----------
    requested : list of str
        Every reference asked for, in order.
    served : list of pathlib.Path
        Files actually read.
    refused : list of str
        One-line reasons for the refusals.
    """

    def __init__(self, folder):
        self.folder = Path(folder).resolve()
        self.requested = []
        self.served = []
        self.refused = []
        self.texture_pixels = 0
        # trimesh's OBJ loader names materials after this
        self.file_name = None

    def get(self, name):
        self.requested.append(str(name))
        try:
            path = check_reference(self.folder, name)
        except ReferenceRefused as exc:
            self.refused.append(str(exc))
            warnings.warn(str(exc), MeshReferenceWarning, stacklevel=2)
            raise
        with open(path, "rb") as f:
            head = f.read(_IMAGE_HEAD)
            size = image_size(head)   # a texture is sized from its header before it is read
            why = texture_too_large(str(name), size, self.texture_pixels)
            if why is not None:
                self.refused.append(why)
                warnings.warn(f"{self.file_name or self.folder.name}: {why}", TextureTooLargeWarning,
                              stacklevel=2)
                raise ReferenceRefused(why)
            if size is not None:
                self.texture_pixels += size[0] * size[1]
            data = head + f.read()
        self.served.append(path)
        return data

    def write(self, name, data):
        raise ReferenceRefused(f"refused to write '{name}': loading never writes files")

    def namespaced(self, namespace):
        # a sub-resolver may narrow the folder, never widen it
        sub = FolderResolver(_folder_inside(self.folder, namespace))
        sub.requested, sub.served, sub.refused = self.requested, self.served, self.refused
        sub.texture_pixels, sub.file_name = self.texture_pixels, self.file_name
        return sub

    def keys(self):
        return iter(sorted(p.name for p in self.folder.iterdir() if p.is_file()))

    def __repr__(self):
        return f"FolderResolver({str(self.folder)!r}, served={len(self.served)}, refused={len(self.refused)})"


def _folder_inside(root, name) -> Path:
    """``root / name`` if it is a folder inside ``root`` (same rules as :func:`check_reference`)."""
    text = str(name).replace("\\", "/").strip()
    rel = PurePosixPath(text)
    if _SCHEME_RE.match(text) or rel.is_absolute() or ".." in rel.parts:
        raise ReferenceRefused(f"refused to look in '{text}': outside the mesh's folder")
    root = Path(root).resolve()
    target = (root / Path(*rel.parts)).resolve()
    if target != root and root not in target.parents:
        raise ReferenceRefused(f"refused to look in '{text}': it links outside the mesh's folder")
    return target
