"""Limits and the file-reference policy for loading meshes from untrusted files.

Mesh files come from the internet, so :func:`furscene.geometry.loading.load_mesh`
treats them as untrusted:

* only the formats in :data:`MESH_SUFFIXES` are read (each has a parser in
  trimesh itself; archives and formats needing extra packages are not);
* a file is sized up from its header or a streaming count of its face lines
  (:func:`furscene.geometry.counts.estimate_counts`) and refused *before* it is parsed when it holds
  more than :func:`max_faces` faces (default :data:`DEFAULT_MAX_FACES`, raised
  with the environment variable :data:`MAX_FACES_ENV` or the ``max_faces=``
  argument), so a huge or lying file cannot exhaust memory;
* a glTF's JSON (:func:`furscene.geometry.gltf_price.gltf_json`) is priced by
  :func:`furscene.geometry.gltf_price.price_gltf` before any buffer is read: every accessor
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

import numbers
import os
import re
import stat
import warnings
from pathlib import Path, PurePosixPath

import trimesh

from .imagesize import (  # noqa: F401  (kept importable here)
    IMAGE_HEAD, MAX_TEXTURE_PIXELS, MAX_TEXTURE_TOTAL_PIXELS, image_size, texture_too_large)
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
    "MeshFormatError",
    "MeshLimitError",
    "MAX_TEXTURE_PIXELS",
    "MAX_TEXTURE_TOTAL_PIXELS",
    "check_counts",
    "check_reference",
    "image_size",
    "max_faces",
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

# A file may hold up to this many vertices per allowed face: three each
# (every triangle with its own corners) plus slack for unused ones.
_VERTICES_PER_FACE = 4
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
        self._pixels = [0]   # textures served so far (shared with namespaced resolvers)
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
            head = f.read(IMAGE_HEAD)
            size = image_size(head)   # a texture is sized from its header before it is read
            why = texture_too_large(str(name), size, self._pixels[0])
            if why is not None:
                self.refused.append(why)
                warnings.warn(f"{self.file_name or self.folder.name}: {why}", TextureTooLargeWarning,
                              stacklevel=2)
                raise ReferenceRefused(why)
            if size is not None:
                self._pixels[0] += size[0] * size[1]
            data = head + f.read()
        self.served.append(path)
        return data

    def write(self, name, data):
        raise ReferenceRefused(f"refused to write '{name}': loading never writes files")

    def namespaced(self, namespace):
        # a sub-resolver may narrow the folder, never widen it
        sub = FolderResolver(_folder_inside(self.folder, namespace))
        sub.requested, sub.served, sub.refused = self.requested, self.served, self.refused
        sub._pixels, sub.file_name = self._pixels, self.file_name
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
