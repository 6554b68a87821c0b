"""A mesh file's face and vertex counts, read cheaply before it is parsed.

:func:`furscene.geometry.loading.load_mesh` refuses a file over the face
limit (:func:`furscene.geometry.safety.max_faces`) with these counts before
trimesh parses it: the header of a PLY, OFF, binary STL or glTF, else a
streaming count of an OBJ's or ASCII STL's face lines.
"""
from __future__ import annotations

import struct
from pathlib import Path

from .gltf_price import gltf_counts, gltf_json

__all__ = ["estimate_counts"]

_CHUNK = 1 << 20
"""Bytes read at a time by the streaming count."""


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
        return gltf_counts(tree)
    return None, None
