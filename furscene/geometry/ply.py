"""A small PLY reader for what trimesh's does not parse: faces stored as triangle strips.

A PLY file may store its surface as an element ``tristrips`` holding one or
more ``list <count> <int> vertex_indices`` rows: each row is a sequence of
strips separated by ``-1``, and a strip ``v0 v1 v2 v3 ...`` is the triangles
``(v0 v1 v2), (v2 v1 v3), (v2 v3 v4), ...`` (every other one reversed, so all
keep the strip's winding). trimesh reads such a file as a point cloud.
:func:`read_ply` reads ``ascii``, ``binary_little_endian`` and
``binary_big_endian`` files with ``vertex``, ``face`` and ``tristrips``
elements (others are skipped); pure numpy, no GL.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np

__all__ = ["PlyHeader", "parse_header", "strip_triangles", "read_ply"]

_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
_MAX_HEADER = 65536


@dataclass
class _Property:
    name: str
    dtype: str                     # item type code, e.g. "f4"
    count_dtype: Optional[str]     # None for a scalar property


@dataclass
class _Element:
    name: str
    count: int
    properties: List[_Property]


@dataclass
class PlyHeader:
    """A parsed PLY header: its format, elements, and where the data starts."""

    format: str
    elements: List[_Element]
    data_start: int

    def count(self, name: str) -> int:
        """Rows of element ``name`` (0 when absent)."""
        return sum(e.count for e in self.elements if e.name == name)

    def describe(self) -> str:
        """``'vertex 120, edge 30'``: the elements the header declares, for messages."""
        return ", ".join(f"{e.name} {e.count:,}" for e in self.elements) or "no elements"


def parse_header(data: bytes) -> PlyHeader:
    """The header of a PLY file; ValueError naming the first bad line."""
    if not data.startswith(b"ply"):
        raise ValueError("does not start with 'ply'")
    end = data.find(b"end_header", 0, _MAX_HEADER)
    if end < 0:
        raise ValueError(f"no end_header in the first {_MAX_HEADER} bytes")
    newline = data.find(b"\n", end)
    data_start = len(data) if newline < 0 else newline + 1
    fmt, elements = None, []
    for line in data[:end].decode("latin-1").splitlines()[1:]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) == 3 and words[1] in _FORMATS:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append(_Element(words[1], int(words[2]), []))
        elif words[0] == "property" and elements and len(words) == 3 and words[1] in _TYPES:
            elements[-1].properties.append(_Property(words[2], _TYPES[words[1]], None))
        elif (words[0] == "property" and elements and len(words) == 5 and words[1] == "list"
              and words[2] in _TYPES and words[3] in _TYPES):
            elements[-1].properties.append(_Property(words[4], _TYPES[words[3]], _TYPES[words[2]]))
        else:
            raise ValueError(f"bad header line {line.strip()!r}")
    if fmt is None:
        raise ValueError("the header has no 'format ascii|binary_little_endian|binary_big_endian 1.0' line")
    return PlyHeader(fmt, elements, data_start)


def strip_triangles(indices: np.ndarray) -> np.ndarray:
    """(m, 3) triangles of strips given as one index sequence with -1 between strips.

    Triangle i of a strip is ``(s[i], s[i+1], s[i+2])`` for even i and
    ``(s[i+1], s[i], s[i+2])`` for odd i.  Repeated indices (the usual way
    to join strips) give degenerate triangles, which the loader drops.
    """
    idx = np.asarray(indices, dtype=np.int64).ravel()
    n = len(idx)
    if n == 0:
        return np.zeros((0, 3), np.int64)
    # each index's position within its strip: strips start at 0 and after every -1
    is_start = np.zeros(n, dtype=bool)
    is_start[0] = True
    after = np.flatnonzero(idx < 0) + 1
    is_start[after[after < n]] = True
    start_of = np.maximum.accumulate(np.where(is_start, np.arange(n), 0))
    pos = np.arange(n) - start_of
    # a triangle ends at each index that is third or later in its strip
    i = np.flatnonzero((pos >= 2) & (idx >= 0))
    a, b, c = idx[i - 2], idx[i - 1], idx[i]
    odd = (pos[i] % 2) == 1          # pos 2 ends the strip's triangle 0
    a, b = np.where(odd, b, a), np.where(odd, a, b)
    return np.stack([a, b, c], axis=1)


def _fan(polygons: List[np.ndarray]) -> np.ndarray:
    """Triangles of polygons (lists of vertex indices), as fans."""
    tris = [np.stack([np.full(len(p) - 2, p[0]), p[1:-1], p[2:]], axis=1) for p in polygons if len(p) >= 3]
    return np.concatenate(tris).astype(np.int64) if tris else np.zeros((0, 3), np.int64)


class _Reader:
    """Sequential access to the body, as ascii tokens or binary bytes."""

    def __init__(self, data: bytes, header: PlyHeader):
        self.order = _FORMATS[header.format]
        self.body = memoryview(data)[header.data_start:]
        self.pos = 0
        if self.order is None:
            self.tokens = data[header.data_start:].split()

    def take(self, dtype: str, n: int) -> np.ndarray:
        if n < 0:
            raise ValueError("a negative list length")
        if self.order is None:
            if self.pos + n > len(self.tokens):
                raise ValueError("the file ends before its last element")
            words = self.tokens[self.pos:self.pos + n]
            self.pos += n
            kind = np.float64 if dtype.startswith("f") else np.int64
            try:
                return np.asarray(words, dtype="S").astype(kind)
            except ValueError:
                raise ValueError("a value that is not a number") from None
        dt = np.dtype(self.order + dtype)
        size = dt.itemsize * n
        if self.pos + size > len(self.body):
            raise ValueError("the file ends before its last element")
        out = np.frombuffer(self.body, dtype=dt, count=n, offset=self.pos)
        self.pos += size
        return out


def _read_element(reader: _Reader, element: _Element, on_list_total: Callable[[int], None]):
    """{property name: array}; list properties as a list of arrays (one per row)."""
    props = element.properties
    if all(p.count_dtype is None for p in props):
        if reader.order is None:
            table = reader.take("f8", element.count * len(props)).reshape(element.count, len(props))
            # a 'float' property holds float32 values, written or read as text
            return {p.name: table[:, k].astype(p.dtype) for k, p in enumerate(props)}
        dt = np.dtype([(f"p{k}", reader.order + p.dtype) for k, p in enumerate(props)])
        if reader.pos + dt.itemsize * element.count > len(reader.body):
            raise ValueError(f"the file ends inside its {element.name} element")
        rows = np.frombuffer(reader.body, dtype=dt, count=element.count, offset=reader.pos)
        reader.pos += dt.itemsize * element.count
        return {p.name: rows[f"p{k}"] for k, p in enumerate(props)}
    out = {p.name: [] for p in props}
    bound = 0   # a list of n indices (a polygon or strips) gives at most n - 2 triangles
    for _ in range(element.count):
        for p in props:
            if p.count_dtype is None:
                out[p.name].append(reader.take(p.dtype, 1)[0])
            else:
                n = int(reader.take(p.count_dtype, 1)[0])
                bound += max(n - 2, 0)
                on_list_total(bound)
                out[p.name].append(reader.take(p.dtype, n).astype(np.int64))
    return out


def read_ply(data: bytes, check_faces: Callable[[int], None]) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Positions (n, 3), triangles (m, 3) and uvs (n, 2) or None, from ``face`` and ``tristrips``.

    ``check_faces(count)`` is called with a running upper bound on the
    triangles (from the list lengths read so far) and must raise to refuse
    the file, so a file whose lists are too long stops being read early.
    """
    header = parse_header(data)
    reader = _Reader(data, header)
    vertex, faces = None, []
    for element in header.elements:
        values = _read_element(reader, element, check_faces)
        if element.name == "vertex":
            vertex = values
        elif element.name in ("face", "tristrips"):
            lists = values.get("vertex_indices", values.get("vertex_index"))
            if lists is None:
                raise ValueError(f"its {element.name} element has no vertex_indices list")
            if element.name == "face":
                faces.append(_fan(lists))
            else:
                # each row is its own strip (or strips): a restart between rows
                joined = [x for row in lists for x in (row, np.array([-1], np.int64))]
                faces.append(strip_triangles(np.concatenate(joined) if joined else np.zeros(0, np.int64)))
    if vertex is None or not all(k in vertex for k in "xyz"):
        raise ValueError("no vertex element with x, y, z")
    positions = np.stack([np.asarray(vertex[k], dtype=np.float64) for k in "xyz"], axis=1)
    tris = np.concatenate(faces) if faces else np.zeros((0, 3), np.int64)
    check_faces(len(tris))
    uvs = None
    for su, sv in _UV_NAMES:
        if su in vertex and sv in vertex:
            uvs = np.stack([np.asarray(vertex[su], np.float64), np.asarray(vertex[sv], np.float64)], axis=1)
            break
    return positions, tris, uvs
