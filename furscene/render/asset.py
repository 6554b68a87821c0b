"""The asset's own look on the GPU: hard-edge offsets and colour attributes, the colour texture.

Each switch is decided by :func:`furscene.render.variant.asset_switches` and
costs nothing when off: no attribute uploaded, no texture bound, no define.
"""
from __future__ import annotations

from typing import List, Tuple

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from ..fur.tint import tint_colors
from ..geometry.fins import edge_adjacency
from ..geometry.meshdata import MeshData

__all__ = ["asset_columns", "fin_vertex_ids", "upload_color_texture", "set_asset_uniforms",
           "OFFSET_LOCATION", "COLOR_LOCATION", "COLOR_UV_LOCATION", "COLOR_TEXTURE_UNIT",
           "EMISSIVE_TEXTURE_UNIT"]

# attribute locations in fur_shell.vert and fur_fin.vert (past both stages' own)
OFFSET_LOCATION, COLOR_LOCATION, COLOR_UV_LOCATION = 8, 9, 10
COLOR_TEXTURE_UNIT = 2  # 0 noise, 1 coverage
EMISSIVE_TEXTURE_UNIT = 4  # 3 the skin's joints


def fin_vertex_ids(mesh: MeshData) -> np.ndarray:
    """The mesh vertex under each fin vertex, in :func:`furscene.geometry.fins.fin_geometry`'s
    order (a, b, b, a per edge; tests/test_assets.py holds the two together)."""
    e = edge_adjacency(mesh.positions, mesh.faces).edges
    return np.stack([e[:, 0], e[:, 1], e[:, 1], e[:, 0]], axis=1).ravel()


def asset_columns(mesh: MeshData, vertex_ids=None) -> List[Tuple[int, np.ndarray]]:
    """(location, column) of the optional attributes this mesh needs, per mesh vertex or,
    with ``vertex_ids``, per vertex of another vertex list made from it (the fins)."""
    pick = (lambda a: a) if vertex_ids is None else (lambda a: a[vertex_ids])
    cols = []
    if mesh.hard_edges:
        cols.append((OFFSET_LOCATION, pick(mesh.offset_normals)))
    if mesh.colors is not None:
        cols.append((COLOR_LOCATION, pick(mesh.colors)))
    if mesh.texture is not None:
        cols.append((COLOR_UV_LOCATION, pick(mesh.color_uvs)))
    return cols


def upload_color_texture(image: np.ndarray) -> int:
    """An sRGB texture (so the sampler returns linear colour) with mipmaps, repeating."""
    img = np.ascontiguousarray(np.asarray(image, np.uint8)[::-1])  # GL's row 0 is the bottom (t = 0)
    tid = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_SRGB8, img.shape[1], img.shape[0], 0, GL.GL_RGB,
                    GL.GL_UNSIGNED_BYTE, img)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    GL.glGenerateMipmap(GL.GL_TEXTURE_2D)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR_MIPMAP_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S, GL.GL_REPEAT)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T, GL.GL_REPEAT)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tid


def set_asset_uniforms(program, switches, params, mesh: MeshData, resources, n_layers=None) -> None:
    """The tint (for the ``n_layers`` drawn), the colour and emissive textures, for the switches that are on
    (nothing when none is)."""
    if "FUR_COLOR_VERTEX" not in switches and "FUR_COLOR_TEXTURE" not in switches:
        return
    root, tip = tint_colors(params, n_layers)
    program.set_uniform("u_tint_root", root)
    program.set_uniform("u_tint_tip", tip)
    if "FUR_COLOR_TEXTURE" in switches:
        GL.glActiveTexture(GL.GL_TEXTURE0 + COLOR_TEXTURE_UNIT)
        GL.glBindTexture(GL.GL_TEXTURE_2D, resources.color_texture(mesh))
        GL.glActiveTexture(GL.GL_TEXTURE0)
        program.set_uniform("u_color_texture", COLOR_TEXTURE_UNIT)
    if "FUR_EMISSIVE" in switches:
        GL.glActiveTexture(GL.GL_TEXTURE0 + EMISSIVE_TEXTURE_UNIT)
        GL.glBindTexture(GL.GL_TEXTURE_2D, resources.color_texture(mesh, "emissive"))
        GL.glActiveTexture(GL.GL_TEXTURE0)
        program.set_uniform("u_emissive_texture", EMISSIVE_TEXTURE_UNIT)
        program.set_uniform("u_emissive_scale", float(mesh.emissive_scale))
