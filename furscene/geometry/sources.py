"""Checks on a mesh source that need no mesh library: built-in names, the path, the suffix.

Kept free of trimesh (and of everything else slow to import) so that the
command line can refuse a missing or unsupported file at once, before it
imports the loaders and the GL stack.
"""
from __future__ import annotations

import difflib
import os
import stat
from pathlib import Path
from typing import Optional

__all__ = ["BUILTIN_MESHES", "MESH_SUFFIXES", "check_mesh_file", "check_mesh_source"]

#: Names :func:`furscene.geometry.loading.load_mesh` resolves to built-in shapes instead of files.
BUILTIN_MESHES = ("sphere", "teapot")

#: File suffixes :func:`furscene.geometry.loading.load_mesh` reads (lower case).
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")


def _one_line(text) -> str:
    return " ".join(str(text).split())


def _builtin_hint(path: Path) -> str:
    """'; did you mean the built-in 'teapot'?' for a missing bare name close to a built-in one, else ''."""
    if path.suffix or len(path.parts) != 1:
        return ""
    close = difflib.get_close_matches(path.name.lower(), BUILTIN_MESHES, n=1, cutoff=0.6)
    return f"; did you mean the built-in '{close[0]}'?" if close else \
        f" (built in: {', '.join(repr(n) for n in BUILTIN_MESHES)})"


def check_mesh_file(source) -> Path:
    """The path of a mesh file that exists, is a non-empty regular file and has a known suffix.

    Raises
    ------
    ValueError
        One line naming the path and the problem (file not found, a
        directory, not a regular file, empty, unsupported format).
    """
    try:
        path = Path(source)
    except TypeError as exc:  # an os.PathLike returning bytes or garbage
        raise ValueError(f"cannot load mesh from {source!r}: {_one_line(exc)}") from None
    label = f"cannot read mesh '{path}'"
    try:
        st = path.stat()
    except FileNotFoundError:
        raise ValueError(f"{label}: file not found{_builtin_hint(path)}") from None
    except OSError as exc:  # permission, a file used as a folder, a name too long
        raise ValueError(f"{label}: {_one_line(exc.strerror or exc)}") from None
    except ValueError as exc:  # an embedded NUL byte
        raise ValueError(f"cannot read mesh {str(path)!r}: {_one_line(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ValueError(f"{label}: is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        # a FIFO or device would block or never end
        raise ValueError(f"{label}: not a regular file")
    if st.st_size == 0:
        raise ValueError(f"{label}: file is empty")
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        what = f"unsupported format '{path.suffix}'" if path.suffix else "no file extension"
        names = ", ".join(MESH_SUFFIXES[:-1]) + " or " + MESH_SUFFIXES[-1]
        raise ValueError(f"{label}: {what} (use {names})")
    return path


def check_mesh_source(source) -> Optional[Path]:
    """None for a built-in name, else :func:`check_mesh_file` (for str and os.PathLike sources)."""
    if isinstance(source, str) and source in BUILTIN_MESHES:
        return None
    if not isinstance(source, (str, os.PathLike)):
        raise ValueError(
            f"cannot load mesh from {type(source).__name__}: expected 'sphere', 'teapot', "
            "a path, a trimesh.Trimesh or a trimesh.Scene")
    return check_mesh_file(source)
