"""Turn files, trimesh objects and built-in names into :class:`MeshData`.

Meshes are loaded with ``process=False`` so vertices stay split at UV seams
as the file has them; only invalid data (degenerate faces, unused vertices)
is removed. Normals and tangents are always recomputed with
:mod:`furscene.tangents`. Every failure to read a source raises
:class:`MeshLoadError` with one line naming the source and the problem.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh

from .meshdata import MeshData
from .primitives import utah_teapot, uv_sphere
from .tangents import corner_tangents, face_normals, vertex_normals, vertex_tangents
from .uvgen import generate_uvs, unwrap_seam

__all__ = ["MeshLoadError", "from_trimesh", "load_mesh", "BUILTIN_MESHES"]

#: Names :func:`load_mesh` resolves to built-in shapes instead of files.
BUILTIN_MESHES = ("sphere", "teapot")


class MeshLoadError(ValueError):
    """A mesh source could not be read or holds no usable triangles."""


def _one_line(text):
    return " ".join(str(text).split())


def _texture_uvs(mesh):
    """The mesh's UVs as (n, 2) float64 when present and usable, else None."""
    visual = getattr(mesh, "visual", None)
    if not isinstance(visual, trimesh.visual.texture.TextureVisuals):
        return None
    uv = getattr(visual, "uv", None)
    if uv is None:
        return None
    uv = np.asarray(uv, dtype=np.float64)
    if uv.ndim != 2 or uv.shape[0] != len(mesh.vertices) or uv.shape[1] < 2:
        return None
    uv = uv[:, :2]
    if not np.isfinite(uv).all():
        return None
    return uv


def _build(positions, faces, uvs, name):
    """Clean arrays and compute frames; `uvs` None means generate them.

    Removes faces that are degenerate (zero area, non-finite vertex) and
    vertices no remaining face uses.
    """
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n_in = len(faces)
    if n_in:
        in_range = (faces >= 0).all(axis=1) & (faces < len(positions)).all(axis=1)
        faces = faces[in_range]
    if len(faces):
        _, valid = face_normals(positions, faces)
        faces = faces[valid]
    if len(faces) == 0:
        raise ValueError(f"mesh has no faces (after removing {n_in} degenerate)")
    used = np.zeros(len(positions), dtype=bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    positions = positions[used]
    faces = remap[faces]
    if uvs is not None:
        uvs = np.asarray(uvs, dtype=np.float64)[used]

    normals = vertex_normals(positions, faces)
    if uvs is None:
        uvs = generate_uvs(positions, normals, faces)
        # Faces across the projection seam see it unwrapped, so the seam
        # does not scramble the tangents of the vertices along it.
        tangents = corner_tangents(positions, normals, unwrap_seam(uvs, faces), faces)
        source = "generated"
    else:
        tangents = vertex_tangents(positions, normals, uvs, faces)
        source = "mesh"
    return MeshData(positions, normals, tangents, uvs, faces, name=name, uv_source=source)


def from_trimesh(mesh, name="mesh"):
    """Convert a :class:`trimesh.Trimesh` to :class:`MeshData`.

    UVs are taken from ``mesh.visual.uv`` when the visual is a
    ``TextureVisuals`` whose UVs are finite and one per vertex
    (``uv_source="mesh"``); otherwise they are generated with
    :func:`furscene.uvgen.generate_uvs` (``uv_source="generated"``).
    Degenerate faces (zero area, non-finite vertices) and unused vertices are
    dropped; vertices are never merged. Normals come from
    :func:`furscene.tangents.vertex_normals` (trimesh's are not used),
    tangents from :func:`furscene.tangents.vertex_tangents` (for generated
    UVs with the projection seam unwrapped per face).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Source mesh; not modified.
    name : str, optional
        Name of the result.

    Returns
    -------
    MeshData

    Raises
    ------
    ValueError
        ``"mesh has no faces (after removing N degenerate)"`` when nothing
        valid remains.
    """
    if not isinstance(mesh, trimesh.Trimesh):
        raise ValueError(f"expected a trimesh.Trimesh, got {type(mesh).__name__}")
    return _build(mesh.vertices, mesh.faces, _texture_uvs(mesh), name)


def _scene_parts(scene):
    """(positions, faces, uvs-or-None) of every Trimesh in the scene, in world space."""
    parts = []
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry.get(geom_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue  # point clouds, paths, empty meshes
        t = np.asarray(transform, dtype=np.float64)
        pos = np.asarray(geom.vertices, dtype=np.float64) @ t[:3, :3].T + t[:3, 3]
        faces = np.asarray(geom.faces, dtype=np.int64)
        if np.linalg.det(t[:3, :3]) < 0:
            faces = faces[:, ::-1]  # a mirroring transform flips the winding
        parts.append((pos, faces, _texture_uvs(geom)))
    return parts


def _from_scene(scene, name):
    parts = _scene_parts(scene)
    if not parts:
        raise ValueError("scene has no mesh geometry with faces")
    offsets = np.cumsum([0] + [len(p) for p, _, _ in parts])
    positions = np.concatenate([p for p, _, _ in parts])
    faces = np.concatenate([f + o for (_, f, _), o in zip(parts, offsets)])
    # One uv_source per mesh: if any part lacks UVs the whole mesh gets
    # generated ones, so the renderer treats it uniformly.
    if all(uv is not None for _, _, uv in parts):
        uvs = np.concatenate([uv for _, _, uv in parts])
    else:
        uvs = None
    return _build(positions, faces, uvs, name)


def _convert(obj, name):
    """MeshData from whatever trimesh returned; ValueError if it has no faces."""
    if isinstance(obj, trimesh.Trimesh):
        if len(obj.faces) == 0:
            raise ValueError("mesh has no faces")
        return from_trimesh(obj, name=name)
    if isinstance(obj, trimesh.Scene):
        if len(obj.geometry) == 0:
            raise ValueError("no geometry found (empty or truncated file?)")
        return _from_scene(obj, name)
    if isinstance(obj, (list, tuple)):
        return _from_scene(trimesh.Scene(list(obj)), name)
    raise ValueError(f"contains no faces (loaded as {type(obj).__name__})")


def load_mesh(source):
    """Load a mesh from a built-in name, a file or a trimesh object.

    Parameters
    ----------
    source : str, os.PathLike, trimesh.Trimesh or trimesh.Scene
        ``"sphere"`` or ``"teapot"`` (built-ins, checked before any file of
        that name), a path to any format trimesh reads, a ``Trimesh``, or a
        ``Scene`` (all mesh geometry concatenated with its scene-graph
        transforms; point clouds and paths are ignored).

    Returns
    -------
    MeshData
        Named after the built-in, the file stem, or ``"mesh"``.

    Raises
    ------
    MeshLoadError
        One line naming the source and the problem: missing file,
        directory, empty file, a file trimesh cannot parse (its exception
        type and message are included), or something without faces.
    """
    if isinstance(source, str) and source in BUILTIN_MESHES:
        return uv_sphere() if source == "sphere" else utah_teapot()
    if isinstance(source, (trimesh.Trimesh, trimesh.Scene)):
        label = f"<{type(source).__name__}>"
        try:
            return _convert(source, "mesh")
        except ValueError as exc:
            raise MeshLoadError(f"cannot use mesh {label}: {_one_line(exc)}") from exc
    if not isinstance(source, (str, os.PathLike)):
        raise MeshLoadError(
            f"cannot load mesh from {type(source).__name__}: expected 'sphere', 'teapot', "
            "a path, a trimesh.Trimesh or a trimesh.Scene")

    path = Path(source)
    label = f"cannot read mesh '{path}'"
    if not path.exists():
        raise MeshLoadError(f"{label}: file not found")
    if path.is_dir():
        raise MeshLoadError(f"{label}: is a directory, not a file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise MeshLoadError(f"{label}: {_one_line(exc.strerror or exc)}") from exc
    if size == 0:
        raise MeshLoadError(f"{label}: file is empty")
    try:
        loaded = trimesh.load(str(path), process=False, force=None)
    except Exception as exc:  # trimesh raises anything from any parser
        raise MeshLoadError(f"{label}: {type(exc).__name__}: {_one_line(exc)}") from exc
    try:
        return _convert(loaded, path.stem or "mesh")
    except ValueError as exc:
        raise MeshLoadError(f"{label}: {_one_line(exc)}") from exc
