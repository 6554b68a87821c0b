"""Furry objects of one mesh and parameters drawn in one instanced call (FUR_BATCH in fur_shell.vert).

The skins (and the shells) of a run of objects that the frame draws one after another, with the same
mesh, parameters, layer range and program, are one call: instance i draws object i / (layers per
object), whose placement (model and normal matrices, view-projection and camera relative to it, fur
length and radius in world units) the vertex stage reads from the ``u_batch`` uniform array. The
values are the very float32 numbers the per-object path uploads as uniforms, and the GL processes an
instanced call's primitives in instance order, so the image is the per-object path's, byte for byte.

Only what is the same for every object of a run may be a uniform: objects whose uniforms follow more
of their placement (comb map, spring lag, a pose or a rig, a point or spot light's
position relative to the object) are drawn one by one, as are fins, the report's polygon,
``draw='layers'`` and ``draw='march'`` shells and shells split in two programs (the undercoat's
reach): their draw order among other objects is kept.
"""
from __future__ import annotations

import ctypes
from typing import Callable, List, Optional

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from . import uniforms
from .frame import FrameState

__all__ = ["BATCH_TEXELS", "MAX_BATCH_OBJECTS", "batch_size", "placement", "placements", "run_key", "upload_vec4", "Runs"]

BATCH_TEXELS = 15
"""vec4 of ``u_batch`` per object: u_model's 4 columns, u_normal_matrix's 3, u_view_proj's 4,
(u_cam_pos, u_length), (u_radius_world, u_radius, 0, 0), (u_center, 0), (u_lean_dir, 0) (the wind's
and the lean's)."""

MAX_BATCH_OBJECTS = 64
"""Objects per call at most (the ``u_batch`` array's length is this times :data:`BATCH_TEXELS`)."""

RESERVED_VECTORS = 384
"""Vertex-stage uniform vectors left to the shell program's other uniforms (lights, strands, bend)."""


def batch_size() -> int:
    """Objects per call the current GL's vertex uniforms hold (at most :data:`MAX_BATCH_OBJECTS`;
    below 2: no batching)."""
    vectors = int(GL.glGetIntegerv(GL.GL_MAX_VERTEX_UNIFORM_COMPONENTS)) // 4
    return max(0, min(MAX_BATCH_OBJECTS, (vectors - RESERVED_VECTORS) // BATCH_TEXELS))


def _entries(block) -> dict:
    return {name: value for name, value, _ in block}


_KEPT: dict = {}      # id(block) -> (block, (15, 4) float32): a still object's placement converted once


def placement(block, cam_pos) -> np.ndarray:
    """One object's ``u_batch`` rows from its placement block (:func:`furscene.render.passes.placement_block`)
    and camera position relative to it, as the uniforms would carry them (float32)."""
    key = id(block)
    kept = _KEPT.get(key)
    cam = np.asarray(cam_pos, np.float32)
    if kept is not None and kept[0] is block:
        rows = kept[1].copy()
    else:
        u = _entries(block)
        rows = np.zeros((BATCH_TEXELS, 4), np.float32)
        rows[0:4] = np.asarray(u["u_model"], np.float32).T
        rows[4:7, :3] = np.asarray(u["u_normal_matrix"], np.float32).T
        rows[7:11] = np.asarray(u["u_view_proj"], np.float32).T
        rows[11, 3] = np.float32(u["u_length"])
        rows[12, 0] = np.float32(u["u_radius_world"])
        if "u_center" in u:                   # the wind's
            rows[12, 1] = np.float32(u["u_radius"])
            rows[13, :3] = np.asarray(u["u_center"], np.float32)
        if "u_lean_dir" in u:
            rows[14, :3] = np.asarray(u["u_lean_dir"], np.float32)
        if len(_KEPT) > 4 * MAX_BATCH_OBJECTS * 64:
            _KEPT.clear()
        _KEPT[key] = (block, rows.copy())
    rows[11, :3] = cam
    return rows


def placements(frame: FrameState, scene, nodes, block_of: Callable) -> np.ndarray:
    """``u_batch`` of ``nodes``: (len(nodes) * :data:`BATCH_TEXELS`, 4) float32."""
    out = np.empty((len(nodes), BATCH_TEXELS, 4), np.float32)
    for i, node in enumerate(nodes):
        obj = frame.object(scene, node)
        out[i] = placement(block_of(node, obj), frame.cam_pos - obj.origin)
    return out.reshape(-1, 4)


def run_key(frame: FrameState, node, opaque: bool, n_layers: int, shells) -> Optional[tuple]:
    """What objects drawn in one call share besides equal parameters (:class:`Runs`), or None: the object
    is drawn alone (its uniforms follow more of its placement than ``u_batch`` carries, or its pass is not
    the shells' one program: ``shells.run_drop``, :class:`furscene.render.passes.ShellPass`)."""
    params = node.params
    if opaque:
        first, count = 0, min(1, n_layers)
    else:
        first, count = 1, (n_layers - 1 if node.length_object > 0.0 else 0)
        if node.silhouette != "none":
            return None
    if (count <= 0 or params.comb_map is not None or frame.lags.get(node) is not None
            or frame.poses.get(node) is not None or getattr(node, "rig", None) is not None):
        return None
    drop = shells.run_drop(frame, node, n_layers, first, count, opaque)
    if drop is None:
        return None
    return (id(node.mesh_data), node.fur_space, n_layers, first, count, drop)


def upload_vec4(location: int, data: np.ndarray) -> None:
    """``data`` ((n, 4) float32) into the bound program's vec4 array at ``location`` (the driver's entry
    point called straight, as :mod:`furscene.render.uniforms` calls it)."""
    if location is None or location < 0:
        raise RuntimeError("the batched shell program has no u_batch array")
    data = np.ascontiguousarray(data, np.float32)
    fn = uniforms.direct("glUniform4fv", ctypes.c_int, ctypes.c_int, ctypes.c_void_p)
    if fn is None:
        GL.glUniform4fv(location, len(data), data)
    else:
        fn(location, len(data), data.ctypes.data)


class Runs:
    """The objects handed to the frame's passes, gathered into runs of equal keys.

    :meth:`add` an object with its key (None: drawn alone, now) or :meth:`flush` (before anything else
    draws): a run of one is drawn by ``draw_one(node, opaque)``, a longer one by ``draw_run(nodes,
    opaque, key)``; the order of the objects is kept."""

    def __init__(self, draw_one: Callable, draw_run: Callable) -> None:
        self.draw_one, self.draw_run = draw_one, draw_run
        self.nodes: List = []
        self.key: Optional[tuple] = None
        self.params = None
        self.opaque = True

    def add(self, node, opaque: bool, key: Optional[tuple]) -> None:
        if key is None:
            self.flush()
            self.draw_one(node, opaque)
            return
        params = node.params
        if self.nodes and (key != self.key or opaque != self.opaque
                           or not (params is self.params or params == self.params)):
            self.flush()
        if not self.nodes:
            self.key, self.params, self.opaque = key, params, opaque
        self.nodes.append(node)

    def flush(self) -> None:
        nodes, self.nodes = self.nodes, []
        if len(nodes) == 1:
            self.draw_one(nodes[0], self.opaque)
        elif nodes:
            self.draw_run(nodes, self.opaque, self.key)
