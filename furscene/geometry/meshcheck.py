"""What :class:`furscene.geometry.meshdata.MeshData` accepts: each field checked, copied and frozen.

Every check raises ``ValueError`` with one line naming the field, how many
rows are wrong and the first of them. The arrays come back C-contiguous and
read-only (float64, faces int32), so a mesh can be shared and cached safely.
"""
from __future__ import annotations

import math
from types import MappingProxyType
from typing import Dict, Mapping, Optional

import numpy as np

__all__ = ["check_geometry", "check_colors", "check_emissive_scale", "check_attributes"]

# Tolerance for "unit length" and "orthogonal" checks on stored frames. Loose
# enough for frames that went through float32 (files, GPU read-back).
_FRAME_TOL = 1e-3


def _as_array(name, value, dtype, width):
    """Return `value` as a C-contiguous copy of shape (k, width)."""
    try:
        arr = np.array(value, dtype=dtype, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot convert to {np.dtype(dtype).name} array ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name}: expected shape (k, {width}), got {arr.shape}")
    return arr


def _first_bad(bad: np.ndarray) -> int:
    return int(np.argmax(bad))


def _check_frames(normals: np.ndarray, tangents: np.ndarray) -> None:
    """Unit normals, unit tangents orthogonal to them, handedness +-1."""
    nlen = np.linalg.norm(normals, axis=1)
    bad = np.abs(nlen - 1.0) > _FRAME_TOL
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"normals: {int(bad.sum())} are not unit length (row {i} has length {nlen[i]:.6g})")
    tlen = np.linalg.norm(tangents[:, :3], axis=1)
    bad = np.abs(tlen - 1.0) > _FRAME_TOL
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"tangents: {int(bad.sum())} xyz are not unit length (row {i} has length {tlen[i]:.6g})")
    ndott = np.abs(np.einsum("ij,ij->i", normals, tangents[:, :3]))
    bad = ndott > _FRAME_TOL
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"tangents: {int(bad.sum())} are not orthogonal to the normal "
                         f"(row {i} has |n.t| = {ndott[i]:.6g})")
    bad = np.abs(tangents[:, 3]) != 1.0
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"tangents: w must be +1 or -1, row {i} has w = {tangents[i, 3]!r}")


def _check_faces(faces_in, n: int) -> np.ndarray:
    faces_in = np.asarray(faces_in)
    if faces_in.size and not np.issubdtype(faces_in.dtype, np.integer):
        raise ValueError(f"faces: expected an integer array, got dtype {faces_in.dtype}")
    faces = _as_array("faces", faces_in if faces_in.size else faces_in.reshape(-1, 3), np.int64, 3)
    if faces.shape[0] == 0:
        raise ValueError("faces: mesh has no faces")
    lo, hi = int(faces.min()), int(faces.max())
    if lo < 0 or hi >= n:
        raise ValueError(f"faces: index out of range [0, {n}): min {lo}, max {hi}")
    return faces.astype(np.int32)


def check_geometry(positions, normals, tangents, uvs, faces) -> Dict[str, np.ndarray]:
    """The five geometry fields, checked (one row each per vertex, finite, unit orthogonal frames,
    faces in range, some extent) and frozen, by field name."""
    arrays = {"positions": _as_array("positions", positions, np.float64, 3),
              "normals": _as_array("normals", normals, np.float64, 3),
              "tangents": _as_array("tangents", tangents, np.float64, 4),
              "uvs": _as_array("uvs", uvs, np.float64, 2)}
    n = arrays["positions"].shape[0]
    for fname in ("normals", "tangents", "uvs"):
        if arrays[fname].shape[0] != n:
            raise ValueError(f"{fname}: expected {n} rows (one per position), got {arrays[fname].shape[0]}")
    for fname, arr in arrays.items():
        bad = ~np.isfinite(arr).all(axis=1)
        if bad.any():
            raise ValueError(f"{fname}: {int(bad.sum())} rows hold non-finite values "
                             f"(first at row {_first_bad(bad)})")
    _check_frames(arrays["normals"], arrays["tangents"])
    arrays["faces"] = _check_faces(faces, n)
    if np.ptp(arrays["positions"], axis=0).max() <= 0.0:
        raise ValueError(f"positions: all {n} vertices coincide, the mesh has no extent")
    for arr in arrays.values():
        arr.setflags(write=False)
    return arrays


def check_emissive_scale(scale) -> float:
    """The emissive image's linear factor (see :class:`~furscene.geometry.meshdata.MeshData`), checked."""
    try:
        value = float(scale)
    except (TypeError, ValueError):
        raise ValueError(f"emissive_scale: expected a number, got {type(scale).__name__}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"emissive_scale: must be finite and > 0, got {value!r}")
    return value


def check_colors(n: int, colors, texture, color_uvs, emissive=None) -> Dict[str, Optional[np.ndarray]]:
    """The optional colour fields (see :class:`~furscene.geometry.meshdata.MeshData`), checked and
    frozen, by field name."""
    if colors is not None:
        colors = _as_array("colors", colors, np.float64, 3)
        if colors.shape[0] != n:
            raise ValueError(f"colors: expected {n} rows (one per position), got {colors.shape[0]}")
        if not (np.isfinite(colors).all() and colors.min() >= 0.0 and colors.max() <= 1.0):
            raise ValueError("colors: values must be finite and in [0, 1]")
    if (texture is None) != (color_uvs is None):
        raise ValueError("texture and color_uvs: give both or neither")
    if texture is not None:
        texture = np.array(texture, copy=True)
        if texture.dtype != np.uint8 or texture.ndim != 3 or texture.shape[2] != 3 or \
                min(texture.shape[:2]) < 1:
            raise ValueError(f"texture: expected an (h, w, 3) uint8 image, got {texture.dtype} "
                             f"{texture.shape}")
        texture = np.ascontiguousarray(texture)
        color_uvs = _as_array("color_uvs", color_uvs, np.float64, 2)
        if color_uvs.shape[0] != n:
            raise ValueError(f"color_uvs: expected {n} rows (one per position), got {color_uvs.shape[0]}")
        if not np.isfinite(color_uvs).all():
            raise ValueError("color_uvs: values must be finite")
    if emissive is not None:
        if texture is None:
            raise ValueError("emissive: needs a texture (it is sampled at color_uvs)")
        emissive = np.ascontiguousarray(np.array(emissive, copy=True))
        if emissive.dtype != np.uint8 or emissive.ndim != 3 or emissive.shape[2] != 3 or min(emissive.shape[:2]) < 1:
            raise ValueError(f"emissive: expected an (h, w, 3) uint8 image, got {emissive.dtype} {emissive.shape}")
    out = {"colors": colors, "texture": texture, "color_uvs": color_uvs, "emissive": emissive}
    for arr in out.values():
        if arr is not None:
            arr.setflags(write=False)
    return out


def check_attributes(n: int, attributes: Optional[Mapping]) -> Optional[Mapping[str, np.ndarray]]:
    """The named per-vertex attributes, checked ((n,) or (n, k), finite) and frozen; None stays None."""
    if attributes is None:
        return None
    attrs = {}
    for key, value in dict(attributes).items():
        arr = np.array(value, dtype=np.float64)
        if not isinstance(key, str) or arr.ndim not in (1, 2) or arr.shape[0] != n:
            raise ValueError(f"attributes: {key!r} must be (n,) or (n, k) with n = {n}, got shape {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"attributes: {key!r} holds non-finite values")
        arr.setflags(write=False)
        attrs[key] = arr
    return MappingProxyType(attrs)
