"""Immutable triangle-mesh container with per-vertex tangent frames and UVs.

:class:`MeshData` is what every loader and primitive in furscene produces and
what the renderer consumes. It is pure numpy: no GL objects live here.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import cached_property
from typing import Mapping, Optional

import numpy as np

from .meshcheck import check_attributes, check_colors, check_emissive_scale, check_geometry

__all__ = ["MeshData", "UV_SOURCES", "mesh_fur_space"]

#: Allowed values of :attr:`MeshData.uv_source`.
UV_SOURCES = ("mesh", "generated")

@dataclass(frozen=True, eq=False)
class MeshData:
    """A triangle mesh with unit normals, tangent frames and texture coordinates.

    All arrays are copied on construction, cast to float64 / int32,
    C-contiguous and read-only, so a ``MeshData`` can be shared and cached
    safely (see :meth:`fingerprint`).

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    normals : (n, 3) array_like of float
        Unit vertex normals.
    tangents : (n, 4) array_like of float
        ``xyz`` is a unit tangent orthogonal to the normal (pointing along
        increasing texture ``s``); ``w`` is the handedness, +1 or -1, so that
        the binormal (along increasing ``t``) is ``B = w * cross(n, t)``.
    uvs : (n, 2) array_like of float
        Texture coordinates ``(s, t)``.
    faces : (m, 3) array_like of int
        Vertex indices per triangle, counter-clockwise seen from the front.
        ``m >= 1``.
    name : str, optional
        Display name.
    uv_source : {"mesh", "generated"}, optional
        ``"mesh"`` when the UVs came with the file or are analytic,
        ``"generated"`` when furscene invented them (see
        :func:`furscene.geometry.uvgen.generate_uvs`); the renderer then uses a solid
        (3-D) fur function instead of the UVs.
    colors : (n, 3) array_like of float, optional
        The asset's own linear RGB albedo factor per vertex (vertex colours
        times the material's base colour factor), in [0, 1]; None: white.
    texture : (h, w, 3) array_like of uint8, optional
        The asset's base colour texture, display-encoded, row 0 at the top
        (as an image file stores it); None: no texture.
    color_uvs : (n, 2) array_like of float, optional
        Where ``texture`` is sampled (the mesh's own UVs, or their place in a
        packed atlas); given exactly when ``texture`` is.
    emissive : (h, w, 3) array_like of uint8, optional
        The asset's emissive colour (its emissive texture times its factor),
        sRGB-encoded, sampled at ``color_uvs`` like ``texture`` (the same
        layout); None: nothing glows. Needs ``texture``.
    emissive_scale : float, optional
        The linear factor on ``emissive``'s decoded texels (> 0, default 1):
        the glow above 1 that an 8-bit image cannot hold (glTF's
        ``KHR_materials_emissive_strength``).
    attributes : mapping of str to (n,) or (n, k) array_like of float, optional
        Named per-vertex values (trimesh's ``vertex_attributes``), e.g. for
        fur maps (:mod:`furscene.fur.maps`); stored read-only.

    Raises
    ------
    ValueError
        If a field has the wrong shape or type, holds non-finite values, the
        frames are not unit / orthogonal, ``w`` is not +-1, a face index is
        out of range, there is no face, or all vertices coincide.
    """

    positions: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray
    name: str = "mesh"
    uv_source: str = "mesh"
    colors: Optional[np.ndarray] = None
    texture: Optional[np.ndarray] = None
    color_uvs: Optional[np.ndarray] = None
    attributes: Optional[Mapping[str, np.ndarray]] = None
    emissive: Optional[np.ndarray] = None
    emissive_scale: float = 1.0

    def __post_init__(self):
        arrays = check_geometry(self.positions, self.normals, self.tangents, self.uvs, self.faces)
        n = arrays["positions"].shape[0]
        if not isinstance(self.name, str):
            raise ValueError(f"name: expected a str, got {type(self.name).__name__}")
        if self.uv_source not in UV_SOURCES:
            raise ValueError(f"uv_source: expected one of {UV_SOURCES}, got {self.uv_source!r}")
        arrays.update(check_colors(n, self.colors, self.texture, self.color_uvs, self.emissive))
        object.__setattr__(self, "emissive_scale", check_emissive_scale(self.emissive_scale))
        arrays["attributes"] = check_attributes(n, self.attributes)
        for fname, arr in arrays.items():
            object.__setattr__(self, fname, arr)

    @property
    def has_own_color(self) -> bool:
        """bool : The asset brought a colour (vertex colours, material factor or texture)."""
        return self.colors is not None or self.texture is not None

    @cached_property
    def uv_spread(self) -> float:
        """float : How unevenly the UVs size the fur: area-weighted coefficient of variation of
        its world-space frequency (:func:`furscene.geometry.uvspread.uv_frequency_spread`)."""
        from .uvspread import uv_frequency_spread
        return uv_frequency_spread(self.positions, self.uvs, self.faces)

    @cached_property
    def fur_uvs(self) -> np.ndarray:
        """(n, 2) ndarray : The UVs the fur pattern runs on: :attr:`uvs` with each chart scaled so that
        its hairs are as far apart in the world as on every other chart, and as the solid fur's
        (:func:`furscene.geometry.uvspread.chart_scales`); the texture keeps :attr:`color_uvs`."""
        from .uvspread import chart_scales
        scale, _ = chart_scales(self.positions, self.uvs, self.faces, self.radius)
        out = self.uvs * scale[:, None] if np.any(scale != 1.0) else self.uvs
        out.setflags(write=False)
        return out

    @cached_property
    def latlong_uvs(self) -> bool:
        """bool : :attr:`fur_uvs` are a lat-long layout (:func:`furscene.geometry.uvpoles.latlong_uvs`):
        the strands get a cap lattice at its poles."""
        from .uvpoles import latlong_uvs
        return self.uv_source == "mesh" and latlong_uvs(self.positions, self.fur_uvs)

    def body_axis(self, down) -> np.ndarray:
        """(3,) ndarray : The long axis of an elongated mesh, from its higher end to its lower, with ``down``
        its vertical (:func:`furscene.geometry.bodyaxis.body_axis`; zeros for a round or level mesh);
        worked out once per direction."""
        from .bodyaxis import body_axis
        key = tuple(float(v) for v in down)
        got = self._body_axes.get(key)
        if got is None:
            got = body_axis(self.positions, self.faces, key)
            got.setflags(write=False)
            self._body_axes[key] = got
        return got

    @cached_property
    def _body_axes(self) -> dict:
        return {}

    @cached_property
    def sphere_like(self) -> bool:
        """bool : Round and convex (:func:`furscene.geometry.shape.sphere_like`): the report's
        silhouette polygon fits its outline."""
        from .shape import sphere_like
        return sphere_like(self.positions, self.faces)

    @cached_property
    def hard_edges(self) -> bool:
        """bool : Some vertices at one location have different normals (the shells need
        :attr:`offset_normals` to stay closed there)."""
        off = self.offset_normals
        return bool(np.any(off[:, 3] != 1.0) or np.any(off[:, :3] != self.normals))

    @cached_property
    def offset_normals(self) -> np.ndarray:
        """(n, 4) ndarray : Shell offset direction and scale per vertex, equal for all vertices
        at one location, so hard edges do not crack (see :mod:`furscene.geometry.offsets`)."""
        from .offsets import offset_normals
        out = offset_normals(self.positions, self.normals, self.faces)
        out.setflags(write=False)
        return out

    @property
    def n_vertices(self) -> int:
        """int : Number of vertices ``n``."""
        return int(self.positions.shape[0])

    @property
    def n_faces(self) -> int:
        """int : Number of triangles ``m``."""
        return int(self.faces.shape[0])

    @cached_property
    def bounds(self) -> np.ndarray:
        """(2, 3) ndarray of float64 : Axis-aligned bounding box, rows min and max (read-only)."""
        b = np.stack([self.positions.min(axis=0), self.positions.max(axis=0)])
        b.setflags(write=False)
        return b

    @cached_property
    def view_samples(self):
        """Points spread over the surface with their normals, for how squarely a camera sees it
        (:func:`furscene.geometry.viewcos.view_samples`; made once, on first use)."""
        from .viewcos import view_samples
        return view_samples(self.positions, self.faces)

    @cached_property
    def center(self) -> np.ndarray:
        """(3,) ndarray of float64 : Centre of the bounding box (read-only)."""
        c = self.bounds.mean(axis=0)
        c.setflags(write=False)
        return c

    @cached_property
    def radius(self) -> float:
        """float : Largest distance of a vertex from :attr:`center` (> 0)."""
        return float(np.linalg.norm(self.positions - self.center, axis=1).max())

    def fingerprint(self) -> str:
        """Content hash, usable as a cache key for GPU buffers and derived data.

        Returns
        -------
        str
            Hex SHA-1 over the shape and bytes of every array plus
            ``uv_source`` (which changes how the renderer treats the UVs).
            ``name`` is not included: renaming a mesh does not invalidate
            its caches.
        """
        cached = self.__dict__.get("_fingerprint")
        if cached is None:
            h = hashlib.sha1()
            for arr in (self.positions, self.normals, self.tangents, self.uvs, self.faces):
                h.update(repr((arr.dtype.str, arr.shape)).encode())
                h.update(arr.tobytes())
            for tag, arr in (("colors", self.colors), ("texture", self.texture),
                             ("color_uvs", self.color_uvs), ("emissive", self.emissive)):
                if arr is not None:  # absent colours leave the hash as it always was
                    h.update(repr((tag, arr.dtype.str, arr.shape)).encode())
                    h.update(arr.tobytes())
            if self.emissive_scale != 1.0:
                h.update(repr(("emissive_scale", self.emissive_scale)).encode())
            h.update(self.uv_source.encode())
            cached = h.hexdigest()
            # Frozen dataclass: write the memo straight into the instance dict.
            self.__dict__["_fingerprint"] = cached
        return cached

    def attribute_digest(self, name: str) -> Optional[str]:
        """Content hash of the vertex attribute ``name`` (None if the mesh has none of that name),
        computed once per mesh and attribute: part of the cache key of a map read from it (the
        :meth:`fingerprint` leaves the attributes out)."""
        memo = self.__dict__.setdefault("_attribute_digests", {})
        if name not in memo:
            arr = (self.attributes or {}).get(name)
            if arr is None:
                return None
            arr = np.ascontiguousarray(arr)
            memo[name] = hashlib.sha1(repr((arr.dtype.str, arr.shape)).encode() + arr.tobytes()).hexdigest()
        return memo[name]

    def __repr__(self) -> str:
        return (f"MeshData(name={self.name!r}, n_vertices={self.n_vertices}, "
                f"n_faces={self.n_faces}, uv_source={self.uv_source!r}, "
                f"radius={self.radius:.6g})")


def mesh_fur_space(mesh: MeshData, fur_space: str = "auto") -> str:
    """'uv' or 'solid': where the fur function is evaluated for ``mesh`` (``fur_space='auto'``:
    its own texture coordinates if it has them and they size the fur evenly
    (:attr:`MeshData.uv_spread` at most ``UV_SPREAD_LIMIT``), else the even solid function)."""
    if fur_space == "auto":
        from .uvspread import UV_SPREAD_LIMIT
        return "uv" if mesh.uv_source == "mesh" and mesh.uv_spread <= UV_SPREAD_LIMIT else "solid"
    return fur_space
