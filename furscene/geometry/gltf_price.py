"""Price a glTF from its JSON alone, before any buffer is read or array allocated.

:func:`gltf_json` reads the JSON of a ``.gltf`` or ``.glb`` (refusing one over
:data:`MAX_GLTF_JSON_BYTES` unread), :func:`price_gltf` checks every accessor
it declares against the face limit, and :func:`drop_large_images` leaves out
the images over the texture limits. Anything that reads glTF (the mesh loader,
a skin or animation reader) calls these three on the same tree and then parses
exactly that tree, so what was priced is what is allocated.
"""
from __future__ import annotations

import base64
import json
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Tuple

from .imagesize import IMAGE_HEAD, image_size, texture_too_large
from .safety import (MAX_FACES_ENV, MeshFormatError, MeshLimitError, TextureTooLargeWarning, _VERTICES_PER_FACE,
                     check_counts, check_reference)

__all__ = ["ACCESSOR_BYTES_PER_FACE", "MAX_GLTF_JSON_BYTES", "GltfJson", "GltfPrice", "drop_large_images",
           "gltf_counts", "gltf_json", "price_gltf"]

ACCESSOR_BYTES_PER_FACE = 96
"""Bytes of glTF accessor data (all accessors together, as decoded) a file may
declare per allowed face: 480 MB at the default face limit, room for indexed
positions, normals, UVs, tangents, colours, joints and weights of a mesh at
the limit, while a 1 KB file that declares 3e8 vertices is refused unread."""

MAX_GLTF_JSON_BYTES = 64 << 20
"""Largest glTF JSON (a ``.gltf`` file, or a GLB's JSON chunk) that is parsed."""


def gltf_counts(tree):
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


_GLB_MAGIC, _CHUNK_JSON, _CHUNK_BIN = b"glTF", 0x4E4F534A, 0x004E4942
_COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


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
        The face limit (:func:`furscene.geometry.safety.max_faces`).

    Returns
    -------
    GltfPrice

    Raises
    ------
    MeshLimitError
        More faces or vertices than :func:`furscene.geometry.safety.check_counts` allows, an accessor
        of more than ``4 x limit`` elements, or accessors that declare more
        than :data:`ACCESSOR_BYTES_PER_FACE` ``x limit`` bytes together; the
        message names the accessor and what it holds.
    MeshFormatError
        An accessor without a valid integer ``count``, ``componentType`` or ``type``.
    """
    faces, vertices = gltf_counts(tree)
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


def _data_uri_head(uri):
    """The first bytes a base64 ``data:`` URI holds (None when it is not base64)."""
    mark = uri.find(";base64,")
    if not uri.startswith("data:") or mark < 0:
        return None
    text = uri[mark + 8:mark + 8 + 4 * (IMAGE_HEAD // 3)]
    text = text[:len(text) - len(text) % 4]
    try:
        return base64.b64decode(text, validate=False)
    except ValueError:
        return None


def _read_at(path, offset, length):
    with open(path, "rb") as f:
        f.seek(offset)
        return f.read(max(0, min(length, IMAGE_HEAD)))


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
        return _read_at(check_reference(folder, uri), 0, IMAGE_HEAD)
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
