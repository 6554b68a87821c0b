"""Fur maps: length, density and combing direction from an image, an array or a vertex attribute.

A map is given to :class:`~furscene.fur.params.FurParams` as an image path
(sampled at the mesh's texture coordinates), an array (one value per vertex,
or an (H, W[, C]) image) or the name of a vertex attribute the mesh was
loaded with (trimesh's ``vertex_attributes``). :func:`map_columns` resolves
every map of a furry object to per-vertex values once, when its GPU mesh is
built: the shaders read them as vertex attributes, and a map that is off
adds no attribute and no define. Image values are data, read linearly
(8-bit / 255, no gamma).
"""
from __future__ import annotations

import hashlib
import os
from typing import Dict, Optional

import numpy as np

from .errors import ParameterError

__all__ = ["FurMap", "as_fur_map", "map_values", "length_fractions", "densities", "comb_vectors",
           "map_columns", "LENGTH_MAP_LOCATION", "COMB_LOCATION"]

# attribute locations in fur_shell.vert and fur_fin.vert (past the asset's 8..10)
LENGTH_MAP_LOCATION, COMB_LOCATION = 11, 12
_IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".tga", ".bmp", ".tif", ".tiff", ".webp", ".exr")


class FurMap:
    """One map as the parameters hold it: immutable, compared and hashed by content."""

    __slots__ = ("kind", "value", "key")

    def __init__(self, kind: str, value, key: str):
        object.__setattr__(self, "kind", kind)     # 'image', 'array' or 'attribute'
        object.__setattr__(self, "value", value)   # path, read-only float64 array, or name
        object.__setattr__(self, "key", key)

    def __setattr__(self, name, value):
        raise AttributeError("FurMap is immutable")

    def __eq__(self, other):
        return isinstance(other, FurMap) and (self.kind, self.key) == (other.kind, other.key)

    def __hash__(self):
        return hash((self.kind, self.key))

    def __repr__(self):
        if self.kind == "array":
            return f"FurMap(array{tuple(self.value.shape)})"
        return f"FurMap({self.kind}={self.value!r})"


def as_fur_map(name: str, value) -> Optional[FurMap]:
    """Validate a map field's value: None, an image path, a vertex attribute name, or an array."""

    if value is None or isinstance(value, FurMap):
        return value
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, str):
        if not value:
            raise ParameterError(f"{name} must be an image path, a vertex attribute name or an array, got ''")
        if os.path.isfile(value) or value.lower().endswith(_IMAGE_EXTS):
            if not os.path.isfile(value):
                raise ParameterError(f"{name}: no image file {value!r}")
            return FurMap("image", value, os.path.abspath(value))
        return FurMap("attribute", value, value)
    if isinstance(value, (bool, int, float)):
        raise ParameterError(f"{name} must be an image path, a vertex attribute name or an array, "
                             f"got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an image path, a vertex attribute name or an array of "
                             f"numbers, got {type(value).__name__}") from None
    if arr.ndim not in (1, 2, 3) or arr.size == 0:
        raise ParameterError(f"{name} array must be (n,) or (n, k) per vertex or an (H, W[, C]) image, "
                             f"got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ParameterError(f"{name} array must be finite (it holds NaN or inf)")
    arr.setflags(write=False)
    digest = hashlib.sha1(str(arr.shape).encode() + arr.tobytes()).hexdigest()
    return FurMap("array", arr, digest)


def _read_image(path: str) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        mode = "RGBA" if im.mode in ("RGBA", "LA", "P") else ("L" if im.mode in ("L", "I", "I;16", "1") else "RGB")
        arr = np.asarray(im.convert(mode), dtype=np.float64)
    scale = 65535.0 if arr.max() > 255.0 else 255.0
    return (arr / scale).reshape(arr.shape[0], arr.shape[1], -1)


def _sample(img: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear samples (n, C) of an (H, W, C) image (row 0 at the top, t = 1) at uv (n, 2), repeating."""
    h, w = img.shape[:2]
    x = np.mod(uv[:, 0], 1.0) * w - 0.5
    y = np.mod(1.0 - uv[:, 1], 1.0) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0, y0 = x0.astype(int), y0.astype(int)
    xs, ys = np.mod([x0, x0 + 1], w), np.mod([y0, y0 + 1], h)
    top = img[ys[0], xs[0]] * (1 - fx) + img[ys[0], xs[1]] * fx
    bottom = img[ys[1], xs[0]] * (1 - fx) + img[ys[1], xs[1]] * fx
    return top * (1 - fy) + bottom * fy


def map_values(fmap: FurMap, mesh, name: str) -> np.ndarray:
    """The map's values per vertex of ``mesh``, (n, C) float64."""

    n = mesh.n_vertices
    uv = mesh.color_uvs if getattr(mesh, "color_uvs", None) is not None else mesh.uvs
    if fmap.kind == "image":
        return _sample(_read_image(fmap.value), uv)
    if fmap.kind == "attribute":
        attrs = getattr(mesh, "attributes", None) or {}
        if fmap.value not in attrs:
            have = ", ".join(sorted(attrs)) or "none"
            raise ParameterError(f"{name}: the mesh has no vertex attribute {fmap.value!r} (it has: {have}) "
                                 "and no such image file")
        arr = np.asarray(attrs[fmap.value], np.float64)
    else:
        arr = fmap.value
    if arr.ndim == 3 or (arr.ndim == 2 and arr.shape[0] != n):
        img = arr if arr.ndim == 3 else arr[:, :, None]
        return _sample(img, uv)
    if arr.shape[0] != n:
        raise ParameterError(f"{name} has {arr.shape[0]} values, the mesh {n} vertices")
    return arr.reshape(n, -1)


def _in_unit(name: str, v: np.ndarray) -> np.ndarray:

    if v.min() < 0.0 or v.max() > 1.0:
        raise ParameterError(f"{name} values must lie in [0, 1], got {v.min():.3g}..{v.max():.3g}")
    return v


def length_fractions(fmap: FurMap, mesh) -> np.ndarray:
    """(n,) fraction of the fur length per vertex, from the map's first channel, in [0, 1]."""
    return _in_unit("length_map", map_values(fmap, mesh, "length_map")[:, 0])


def densities(fmap: FurMap, mesh) -> np.ndarray:
    """(n,) share of the hairs' coverage per vertex, from the map's first channel, in [0, 1]."""
    return _in_unit("density_map", map_values(fmap, mesh, "density_map")[:, 0])


def comb_vectors(fmap: FurMap, mesh) -> np.ndarray:
    """(n, 3) comb direction per vertex in object axes, tangential, length <= about 1.

    Two channels are a tangent-space direction (along the tangent, i.e. +s,
    and the binormal, +t); an image's red and green channels are that
    direction encoded as a flow map, ``2 c - 1`` (0.5, 0.5 is no combing);
    three channels of an array or attribute are an object-space direction.
    """

    v = map_values(fmap, mesh, "comb_map")
    if fmap.kind == "image" or (fmap.kind == "array" and fmap.value.ndim == 3):
        if v.shape[1] < 2:
            raise ParameterError("comb_map image needs red and green channels (a flow map), got one")
        v = 2.0 * v[:, :2] - 1.0
    n = mesh.normals
    if v.shape[1] == 2:
        t = mesh.tangents[:, :3]
        b = mesh.tangents[:, 3:4] * np.cross(n, t)
        d = v[:, :1] * t + v[:, 1:2] * b
    elif v.shape[1] == 3:
        d = v - n * np.sum(n * v, axis=1)[:, None]
    else:
        raise ParameterError(f"comb_map needs 2 (tangent space) or 3 (object space) values per vertex, "
                             f"got {v.shape[1]}")
    return d


def map_columns(params, mesh, vertex_ids=None) -> Dict[int, np.ndarray]:
    """{location: column} of the map attributes ``params`` turns on (none when every map is off),
    per mesh vertex or, with ``vertex_ids``, per vertex of a list made from it (the fins)."""
    cols: Dict[int, np.ndarray] = {}
    n = mesh.n_vertices
    from .hairscale import hair_scale, spacing_follows_scale, uses_hair_scale
    if params.length_map is not None or params.density_map is not None or uses_hair_scale(params, mesh):
        length = np.ones(n) if params.length_map is None else length_fractions(params.length_map, mesh)
        length = length * hair_scale(params, mesh)      # thin parts' hair: the asset's local scale
        density = np.ones(n) if params.density_map is None else densities(params.density_map, mesh)
        cols[LENGTH_MAP_LOCATION] = np.stack([length, density], axis=1)
        if spacing_follows_scale(params, mesh):     # and the strands' spacing (not the length map's)
            cols[LENGTH_MAP_LOCATION] = np.stack([length, density, hair_scale(params, mesh)], axis=1)
    if params.comb_map is not None:
        cols[COMB_LOCATION] = comb_vectors(params.comb_map, mesh)
    if vertex_ids is not None:
        cols = {k: c[vertex_ids] for k, c in cols.items()}
    return cols


_FILE_DIGESTS: "Dict[tuple, str]" = {}
_FILE_DIGESTS_MAX = 64


def file_digest(path: str) -> str:
    """SHA-1 of a file's bytes, read once per (path, inode, size, modification time): an image
    edited in place gets a new key, an unchanged one costs a ``stat`` (not a read) per call."""

    try:
        st = os.stat(path)
    except OSError as exc:
        raise ParameterError(f"map image {path!r} cannot be read any more: {exc.strerror or exc}") from None
    stamp = (path, st.st_ino, st.st_size, st.st_mtime_ns)
    digest = _FILE_DIGESTS.get(stamp)
    if digest is None:
        h = hashlib.sha1()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        digest = h.hexdigest()
        if len(_FILE_DIGESTS) >= _FILE_DIGESTS_MAX:
            _FILE_DIGESTS.pop(next(iter(_FILE_DIGESTS)))
        _FILE_DIGESTS[stamp] = digest
    return digest


def map_content_key(fmap: Optional[FurMap], mesh=None):
    """A map's cache key by content: an array's digest, an image file's bytes' digest, a vertex
    attribute's values' digest on ``mesh`` (without a mesh, the name alone)."""
    if fmap is None:
        return None
    if fmap.kind == "image":
        return ("image", fmap.key, file_digest(fmap.value))
    if fmap.kind == "attribute" and mesh is not None:
        return ("attribute", fmap.key, mesh.attribute_digest(fmap.value))
    return (fmap.kind, fmap.key)


def maps_key(params, mesh=None) -> tuple:
    """What the map attributes depend on, by content (part of the GPU mesh's cache key): two meshes
    whose attributes differ, or an image edited since, get different keys."""
    return tuple(map_content_key(m, mesh) for m in (params.length_map, params.density_map, params.comb_map))
