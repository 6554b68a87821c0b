"""Turn files, trimesh objects and built-in names into :class:`MeshData`.

Meshes are loaded with ``process=False`` so vertices stay split at UV seams
as the file has them; only invalid data (degenerate faces, unused vertices)
is removed. Normals and tangents are always recomputed with
:mod:`furscene.geometry.tangents`. Every failure to read a source raises
:class:`MeshLoadError` with one line naming the source and the problem.

Files are untrusted (see :mod:`furscene.geometry.safety`): only the formats in
:data:`furscene.geometry.safety.MESH_SUFFIXES` are read, a file over the face limit is
refused before it is parsed, referenced files (materials, textures, glTF
buffers) are read only from inside the mesh's own folder, nothing is fetched
from the network, and no file is ever written.
"""
from __future__ import annotations

import io
import json
import os
import struct
import threading
import warnings

import numpy as np
import trimesh

from . import counts, gltf_price, ply, safety
from ..io.gltf_uv_sets import prepare_tree
from .colors import merge_part_colors, part_color
from .sources import BUILTIN_MESHES, check_mesh_file
from .meshdata import MeshData
from .primitives import utah_teapot, uv_sphere
from .tangents import corner_tangents_by_block, face_normals, vertex_normals, vertex_tangents
from .uvgen import generate_uvs, unwrap_seam

__all__ = ["BUILTIN_MESHES", "MeshLoadError", "MeshWarning", "from_trimesh", "load_mesh", "load_mesh_tracked"]



class MeshLoadError(ValueError):
    """A mesh source could not be read or holds no usable triangles."""


class MeshWarning(UserWarning):
    """Faces were dropped because their vertices are not finite or out of range."""


# While :func:`load_mesh_tracked` runs: the scene parts read and the source vertices kept,
# so per-vertex data read beside trimesh (a glTF skin) lines up with the MeshData's vertices.
_TRACK = threading.local()


class _BadFile(ValueError):
    """A file found malformed here, before trimesh parses it; the message is complete."""


# Name of each format in messages.
_FORMAT_NAMES = {".obj": "OBJ", ".ply": "PLY", ".stl": "STL", ".off": "OFF",
                 ".glb": "GLB", ".gltf": "glTF"}
# Text formats: decoded here, so a file in a legacy encoding loads even
# without charset-normalizer (trimesh needs it for anything but UTF-8).
_TEXT_FORMATS = (".obj", ".off")   # (a .gltf's JSON is decoded by gltf_price.gltf_json)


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
    # beyond float32's range a UV would reach the shader as inf (sin(inf) = NaN)
    if not np.isfinite(uv).all() or np.abs(uv).max(initial=0.0) > safety.MAX_COORDINATE:
        return None
    return uv


def _build(positions, faces, uvs, name, colors=None, attributes=None):
    """Clean arrays and compute frames; `uvs` None means generate them;
    `colors` (a :class:`furscene.geometry.colors.MeshColors` or None) rides along.

    Removes faces that are degenerate (zero area, index out of range), faces
    with a vertex that is non-finite or beyond ``safety.MAX_COORDINATE``
    (with a :class:`MeshWarning`), and vertices no remaining face uses.
    """
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n_in = len(faces)
    if n_in:
        in_range = (faces >= 0).all(axis=1) & (faces < len(positions)).all(axis=1)
        faces = faces[in_range]
    n_bad_vertex = 0
    if len(faces):
        with np.errstate(invalid="ignore"):
            usable = (np.abs(positions) <= safety.MAX_COORDINATE).all(axis=1)  # False for NaN
        keep = usable[faces].all(axis=1)
        n_bad_vertex = int(len(faces) - keep.sum())
        faces = faces[keep]
    if len(faces):
        _, valid = face_normals(positions, faces)
        faces = faces[valid]
    if len(faces) == 0:
        if n_bad_vertex:
            with np.errstate(invalid="ignore"):
                finite = positions[np.isfinite(positions).all(axis=1)]
            big = float(np.abs(finite).max()) if len(finite) else 0.0
            hint = (f"; coordinates reach {big:.3g}: scale the mesh down"
                    if big > safety.MAX_COORDINATE else "")
            what = f"all {n_in}" if n_bad_vertex == n_in else f"{n_bad_vertex} of {n_in} (the rest degenerate)"
            raise ValueError(f"mesh has no faces ({what} have a vertex that is not finite or beyond "
                             f"+-{safety.MAX_COORDINATE:g}{hint})")
        raise ValueError(f"mesh has no faces (after removing {n_in} degenerate)")
    if n_bad_vertex:
        warnings.warn(f"{name}: dropped {n_bad_vertex} of {n_in} faces with a vertex that is not "
                      f"finite or beyond +-{safety.MAX_COORDINATE:g}", MeshWarning, stacklevel=3)
    used = np.zeros(len(positions), dtype=bool)
    used[faces.ravel()] = True
    if getattr(_TRACK, "record", None) is not None:
        _TRACK.record["kept"] = np.flatnonzero(used)
    remap = np.cumsum(used) - 1
    positions = positions[used]
    faces = remap[faces]
    if uvs is not None:
        uvs = np.asarray(uvs, dtype=np.float64)[used]
    if colors is not None:
        colors = colors.select(used)
    if attributes:
        attributes = {k: v[used] for k, v in attributes.items()}

    normals = vertex_normals(positions, faces)
    extent = float(np.linalg.norm(positions - 0.5 * (positions.min(axis=0) + positions.max(axis=0)),
                                  axis=1).max())
    if extent < safety.MIN_RADIUS:
        raise ValueError(f"mesh is too small to render: radius {extent:.3g} is below "
                         f"{safety.MIN_RADIUS:g} (float32 shading breaks down); scale it up")
    if uvs is None:
        uvs = generate_uvs(positions, normals, faces)
        # Faces across the projection seam see it unwrapped, so the seam
        # does not scramble the tangents of the vertices along it.
        # (per block of faces: the unwrapped UVs of every corner would be 48 bytes a face at once)
        tangents = corner_tangents_by_block(positions, normals, faces, lambda s: unwrap_seam(uvs, faces[s]))
        source = "generated"
    else:
        tangents = vertex_tangents(positions, normals, uvs, faces)
        source = "mesh"
    mesh = MeshData(positions, normals, tangents, uvs, faces, name=name, uv_source=source,
                    attributes=attributes or None)
    return mesh if colors is None else colors.attach(mesh)


def from_trimesh(mesh, name="mesh"):
    """Convert a :class:`trimesh.Trimesh` to :class:`MeshData`.

    UVs are taken from ``mesh.visual.uv`` when the visual is a
    ``TextureVisuals`` whose UVs are finite and one per vertex
    (``uv_source="mesh"``); otherwise they are generated with
    :func:`furscene.geometry.uvgen.generate_uvs` (``uv_source="generated"``).
    Degenerate faces (zero area, non-finite vertices or beyond
    :data:`furscene.geometry.safety.MAX_COORDINATE`, the latter two with a
    :class:`MeshWarning`) and unused vertices are dropped; vertices are never
    merged. Normals come from
    :func:`furscene.geometry.tangents.vertex_normals` (trimesh's are not used),
    tangents from :func:`furscene.geometry.tangents.vertex_tangents` (for generated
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
    uvs = _texture_uvs(mesh)
    return _build(mesh.vertices, mesh.faces, uvs, name, _mesh_colors([(mesh, uvs)]), _vertex_attributes(mesh))


def _vertex_attributes(mesh):
    """trimesh's numeric ``vertex_attributes`` with one row per vertex (for fur maps), or None."""
    n = len(mesh.vertices)
    out = {}
    for key, value in getattr(mesh, "vertex_attributes", {}).items():
        arr = np.asarray(value)
        if arr.dtype.kind in "fiu" and arr.ndim in (1, 2) and arr.shape[0] == n and np.isfinite(arr).all():
            out[str(key)] = arr.astype(np.float64)
    return out or None


def _mesh_colors(geoms_uvs):
    """The asset's colour from (trimesh part, usable uvs) pairs, or None when it has none."""
    return merge_part_colors([part_color(g, uv) for g, uv in geoms_uvs])


def _scene_parts(scene, linear_colors=False):
    """(positions, faces, uvs-or-None, part colour) of every Trimesh in the scene, in world space
    (``linear_colors``: its vertex colours are linear, a glTF's)."""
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
        uvs = _texture_uvs(geom)
        parts.append((pos, faces, uvs, part_color(geom, uvs, linear_colors)))
        if getattr(_TRACK, "record", None) is not None:
            _TRACK.record.setdefault("parts", []).append((t, np.asarray(geom.vertices, dtype=np.float64)))
    return parts


def _from_scene(scene, name, linear_colors=False):
    parts = _scene_parts(scene, linear_colors)
    if not parts:
        raise ValueError("scene has no mesh geometry with faces")
    offsets = np.cumsum([0] + [len(p) for p, _, _, _ in parts])
    positions = np.concatenate([p for p, _, _, _ in parts])
    faces = np.concatenate([f + o for (_, f, _, _), o in zip(parts, offsets)])
    # One uv_source per mesh: if any part lacks UVs the whole mesh gets
    # generated ones, so the renderer treats it uniformly.
    if all(uv is not None for _, _, uv, _ in parts):
        uvs = np.concatenate([uv for _, _, uv, _ in parts])
    else:
        uvs = None
    # each part keeps its own material (the texture's UVs stay the part's own)
    return _build(positions, faces, uvs, name, merge_part_colors([c for _, _, _, c in parts]))


def _instanced_counts(scene):
    """(faces, vertices) of a scene once every node's instance is concatenated."""
    faces = vertices = 0
    for node in scene.graph.nodes_geometry:
        geom = scene.geometry.get(scene.graph[node][1])
        if isinstance(geom, trimesh.Trimesh):
            faces += len(geom.faces)
            vertices += len(geom.vertices)
    return faces, vertices


def _convert(obj, name, limit, fmt=None):
    """MeshData from whatever trimesh returned; ValueError if it has no faces or is too big.

    ``fmt`` names the file format the object was parsed from (None: in memory).
    """
    if isinstance(obj, trimesh.Trimesh):
        if len(obj.faces) == 0:
            raise ValueError("mesh has no faces")
        safety.check_counts(len(obj.faces), len(obj.vertices), limit)
        return from_trimesh(obj, name=name)
    if isinstance(obj, (list, tuple)):
        obj = trimesh.Scene(list(obj))
    if isinstance(obj, trimesh.Scene):
        if len(obj.geometry) == 0:
            if fmt is None:
                raise ValueError("no geometry found (empty scene)")
            # parsers return an empty scene for text that is not their format
            article = "an" if fmt in ("OBJ", "OFF", "STL") else "a"  # by sound
            raise ValueError(f"no geometry found (empty or truncated file, or not {article} {fmt} file?)")
        # a scene may instance one mesh many times: check before concatenating
        safety.check_counts(*_instanced_counts(obj), limit)
        return _from_scene(obj, name, linear_colors=fmt in ("GLB", "glTF"))
    if isinstance(obj, trimesh.PointCloud):
        raise ValueError(f"holds {len(obj.vertices)} points and no faces (a point cloud, "
                         "or a file truncated before its faces)")
    raise ValueError(f"contains no faces (loaded as {type(obj).__name__})")


def _decode_text(data):
    """Text of a legacy-encoded file: UTF-8 (with or without BOM), a detected
    encoding, or Latin-1 (which accepts any bytes; OBJ keywords are ASCII)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        pass
    try:
        from charset_normalizer import from_bytes
    except ImportError:  # optional here: Latin-1 still reads every OBJ keyword
        from_bytes = None
    if from_bytes is not None:
        best = from_bytes(data[:65536]).best()
        if best is not None:
            try:
                return data.decode(best.encoding)
            except (UnicodeDecodeError, LookupError):
                pass
    return data.decode("latin-1")


def _gltf_data(path, suffix, info):
    """The bytes trimesh parses for a glTF: the JSON that was priced, as UTF-8.

    Re-serialising the tree that :func:`gltf_price.price_gltf` priced (with any
    texture over the limit left out) means trimesh cannot read a different
    structure, whatever encoding it would have guessed. The colour's UV sets and
    emissive strengths, which trimesh does not read, are written into it
    (:func:`furscene.io.gltf_uv_sets.prepare_tree`).
    """
    text = json.dumps(prepare_tree(info.tree), ensure_ascii=False).encode("utf-8")
    if suffix == ".gltf":
        return text
    raw = path.read_bytes()
    text += b" " * (-len(text) % 4)   # chunks are 4-byte aligned, padded with spaces
    rest = raw[info.rest:]
    return (raw[:8] + struct.pack("<III", 20 + len(text) + len(rest), len(text), 0x4E4F534A)
            + text + rest)


def _parse_file(path, suffix, data=None):
    """trimesh's result for a file, reading only through our own handles.

    The file is read once here (or ``data`` is what to parse) and handed to
    trimesh as a stream; every other file trimesh asks for goes through a
    :class:`safety.FolderResolver`.
    """
    data = path.read_bytes() if data is None else data
    if suffix in _TEXT_FORMATS and suffix != ".gltf":
        data = _decode_text(data).encode("utf-8")
    resolver = safety.FolderResolver(path.parent)
    resolver.file_name = path.name
    return trimesh.load(io.BytesIO(data), file_type=suffix[1:], resolver=resolver,
                        process=False, force=None)


def _ply_header(path):
    """The PLY header of ``path``, or None when it does not parse (trimesh then reports)."""
    with open(path, "rb") as f:
        head = f.read(65536)
    try:
        return ply.parse_header(head)
    except ValueError:
        return None


def _from_ply_strips(path, label, limit):
    """MeshData of a PLY whose faces (some or all) are triangle strips, which trimesh skips."""
    def check(n_triangles):
        safety.check_counts(n_triangles, None, limit)

    try:
        positions, faces, uvs = ply.read_ply(path.read_bytes(), check)
    except safety.MeshLimitError:
        raise
    except ValueError as exc:
        raise _BadFile(f"not a valid PLY file (triangle strips: {_one_line(exc)})") from None
    if uvs is not None and (not np.isfinite(uvs).all()
                            or np.abs(uvs).max(initial=0.0) > safety.MAX_COORDINATE):
        uvs = None
    if len(faces) == 0:
        raise MeshLoadError(f"{label}: holds {len(positions):,} points and no faces (its header declares "
                            f"{ply.parse_header(path.read_bytes()[:65536]).describe()}, with empty strips)")
    try:
        return _build(positions, faces, uvs, path.stem or "mesh")
    except ValueError as exc:
        raise MeshLoadError(f"{label}: {_one_line(exc)}") from exc


def _parse_error(fmt, exc):
    """One line for an exception raised while parsing a file of format ``fmt``."""
    if isinstance(exc, (safety.ReferenceRefused, FileNotFoundError)):
        return _one_line(exc)  # from safety.check_reference: names the reference
    if isinstance(exc, MemoryError):
        return "out of memory while parsing it"
    text = _one_line(exc)
    if len(text) > 200:
        text = text[:197] + "..."
    return f"not a valid {fmt} file ({type(exc).__name__}: {text})" if text else \
        f"not a valid {fmt} file ({type(exc).__name__})"


def load_mesh_tracked(source, *, max_faces=None):
    """:func:`load_mesh`, and what it kept: ``(mesh, parts, kept)``: the scene parts read as
    (transform, local vertices) in the order their vertices were concatenated (None for a
    single mesh), and the indices of the concatenated source vertices the mesh kept."""
    _TRACK.record = {}
    try:
        mesh = load_mesh(source, max_faces=max_faces)
        record = _TRACK.record
    finally:
        _TRACK.record = None
    kept = record.get("kept")
    return mesh, record.get("parts"), (np.arange(mesh.n_vertices) if kept is None else kept)


def load_mesh(source, *, max_faces=None):
    """Load a mesh from a built-in name, a file or a trimesh object.

    Parameters
    ----------
    source : str, os.PathLike, trimesh.Trimesh or trimesh.Scene
        ``"sphere"`` or ``"teapot"`` (built-ins, checked before any file of
        that name), a path to an OBJ, PLY, STL, OFF, GLB or glTF file, a
        ``Trimesh``, or a ``Scene`` (all mesh geometry concatenated with its
        scene-graph transforms; point clouds and paths are ignored).
    max_faces : int, optional
        Refuse meshes with more triangles (or more than 4 x as many
        vertices). Default: ``$FURSCENE_MAX_FACES``, else
        :data:`furscene.geometry.safety.DEFAULT_MAX_FACES` (5 million). A file is
        sized up from its header or its face lines before it is parsed.

    Returns
    -------
    MeshData
        Named after the built-in, the file stem, or ``"mesh"``.

    Raises
    ------
    MeshLoadError
        One line naming the source and the problem: missing file,
        directory or other non-regular file, empty file, unsupported format,
        over the face limit, a file trimesh cannot parse (its exception type
        and message are included), a refused reference to a required file
        (a glTF buffer outside the folder), or something without faces.

    Warns
    -----
    furscene.geometry.safety.MeshReferenceWarning
        For each refused optional reference (material, texture) that was
        ignored.
    MeshWarning
        When faces with non-finite or out-of-range vertices were dropped.
    """
    try:
        limit = safety.max_faces(max_faces)
    except ValueError as exc:
        raise MeshLoadError(_one_line(exc)) from None
    if isinstance(source, str) and source in BUILTIN_MESHES:
        return uv_sphere() if source == "sphere" else utah_teapot()
    if isinstance(source, (trimesh.Trimesh, trimesh.Scene)):
        label = f"<{type(source).__name__}>"
        try:
            return _convert(source, "mesh", limit)
        except ValueError as exc:
            raise MeshLoadError(f"cannot use mesh {label}: {_one_line(exc)}") from exc
    if not isinstance(source, (str, os.PathLike)):
        raise MeshLoadError(
            f"cannot load mesh from {type(source).__name__}: expected 'sphere', 'teapot', "
            "a path, a trimesh.Trimesh or a trimesh.Scene")
    try:
        path = check_mesh_file(source)
    except ValueError as exc:
        raise MeshLoadError(str(exc)) from None
    label = f"cannot read mesh '{path}'"
    suffix = path.suffix.lower()
    fmt = _FORMAT_NAMES[suffix]
    header = None
    try:
        data = None
        if suffix in (".gltf", ".glb"):
            # priced from its JSON alone: every accessor and every image, before any buffer is read
            info = gltf_price.gltf_json(path, suffix)
            gltf_price.price_gltf(info.tree, limit)
            gltf_price.drop_large_images(info, path)
            data = _gltf_data(path, suffix, info)
        else:
            safety.check_counts(*counts.estimate_counts(path, suffix), limit)
        if suffix == ".ply":
            header = _ply_header(path)
            if header is not None and header.count("tristrips") > 0:
                return _from_ply_strips(path, label, limit)
        loaded = _parse_file(path, suffix, data)
    except MeshLoadError:
        raise
    except OSError as exc:
        if isinstance(exc, (safety.ReferenceRefused, FileNotFoundError)) or exc.filename is None:
            raise MeshLoadError(f"{label}: {_parse_error(fmt, exc)}") from exc
        raise MeshLoadError(f"{label}: {_one_line(exc.strerror or exc)}") from exc
    except (safety.MeshLimitError, safety.MeshFormatError, _BadFile) as exc:
        raise MeshLoadError(f"{label}: {_one_line(exc)}") from exc
    except Exception as exc:  # trimesh raises anything from any parser
        raise MeshLoadError(f"{label}: {_parse_error(fmt, exc)}") from exc
    if header is not None and not isinstance(loaded, trimesh.Trimesh) and \
            isinstance(getattr(loaded, "vertices", None), np.ndarray):   # a point cloud, a path
        raise MeshLoadError(f"{label}: holds {len(loaded.vertices):,} points and no faces (its header "
                            f"declares {header.describe()}: a point cloud, or a file truncated "
                            "before its faces)")
    try:
        return _convert(loaded, path.stem or "mesh", limit, fmt)
    except ValueError as exc:
        raise MeshLoadError(f"{label}: {_one_line(exc)}") from exc
    except Exception as exc:  # malformed data trimesh accepted (ragged arrays...)
        raise MeshLoadError(f"{label}: {_parse_error(fmt, exc)}") from exc
