"""Per-object decisions the renderer makes before it draws: which objects the camera sees, the layers
an object gets, its springs' lag."""
from __future__ import annotations

import math
import weakref
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..fur import furmath, grazing
from ..fur.dynamics import MotionState, joint_lags, lag_matrix
from ..geometry.viewcos import visible_mean_cos
from . import _pyrender
from .frame import FrameState, pixel_radius
from .resources import LruCache
from .scene import FurNode, params_of, springy, sync_all
from .surface import posed_nodes

__all__ = ["Culler", "LodLayers", "Roster", "advance_springs", "drawn_objects", "frame_poses", "visible_objects"]


class Roster:
    """Each scene's furry objects, found once while its graph stays the same (no node added or removed).

    A frame then costs a test per object that it is in step with the scene (:func:`sync_all`), not a
    walk over the scene's nodes; :attr:`top` says whether all hang from the scene's root (their world
    poses are then their own matrices, read in one step). The last :attr:`SCENES` scenes are kept, so
    scenes rendered in turn keep theirs."""

    SCENES = 8

    def __init__(self) -> None:
        self._known: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # scene -> (stamp, roots, top)
        self.roots: List[FurNode] = []
        self.top = False

    def update(self, scene) -> List[FurNode]:
        """The furry objects of ``scene`` (each brought up to date with it: :meth:`FurNode.sync`); the
        same list object while the graph stays."""
        stamp = _pyrender.graph_stamp(scene)
        known = self._known.get(scene)
        if known is not None and known[0] is stamp:
            _, self.roots, self.top = known
            sync_all(scene, self.roots)
            return self.roots
        roots = [n for n in scene.mesh_nodes if isinstance(n, FurNode)]
        sync_all(scene, roots)               # may add layer nodes: the graph's stamp is taken after
        self.roots, self.top = roots, _pyrender.root_nodes(scene, roots)
        if len(self._known) >= self.SCENES and scene not in self._known:
            self._known.clear()
        self._known[scene] = (_pyrender.graph_stamp(scene), roots, self.top)
        return roots


class Culler:
    """Which furry objects the camera sees, tested for all objects at once.

    An object off screen costs its pose lookup and a share of a few array operations, nothing else
    (no program, no uniforms, no draw). The objects' bounding spheres (mesh centre, radius padded by
    the fur) are stacked once and kept while the same objects have the same parameters and meshes.
    """

    SETS = 8
    """Sets of objects whose stacked spheres are kept (scenes rendered in turn keep theirs)."""

    def __init__(self) -> None:
        self._kept: dict = {}      # id(node list) -> [node list, its params, local centres, reach, last test]

    def _entry(self, nodes: Sequence) -> list:
        # a node's mesh is fixed; its parameters may be replaced. List equality tests identity first
        params = params_of(nodes)
        kept = self._kept.get(id(nodes))
        if kept is not None and kept[0] == nodes and kept[1] == params:   # C loops: no call per object
            return kept
        if len(self._kept) >= self.SETS:
            self._kept = {}
        local = np.array([(*n.mesh_data.center, 1.0) for n in nodes]).reshape(-1, 4)
        reach = np.array([n.mesh_data.radius + n.length_object for n in nodes])
        kept = self._kept[id(nodes)] = [list(nodes), params, local, reach, None]
        return kept

    def visible(self, frame: FrameState, scene, nodes: Sequence, roots: bool = False) -> List[Tuple[object, float, float]]:
        """``(node, camera distance, pixel radius)`` of each object whose fur-padded bounding sphere
        meets the view frustum (the frame's planes), in the order given (``roots``: all hang from the
        scene's root, :attr:`Roster.top`). The last test of a set of objects is kept: while neither
        they nor the camera move it is not worked out again."""
        if not nodes:
            return []
        entry = self._entry(nodes)
        poses = _pyrender.world_poses(scene, nodes, roots)                        # (N, 4, 4)
        key = None if frame.poses else (poses.tobytes(), frame.V.tobytes(), frame.P.tobytes(), frame.height)
        if key is not None and entry[4] is not None and entry[4][0] == key:
            seen, distance, r_px = entry[4][1]
        else:
            seen, distance, r_px = self._test(frame, nodes, poses, entry[2], entry[3])
            entry[4] = None if key is None else (key, (seen, distance, r_px))
        for i in seen:
            frame.world[nodes[i]] = poses[i]       # the passes read the pose this frame tested
        return [(nodes[i], float(distance[i]), float(r_px[i])) for i in seen]

    @staticmethod
    def _test(frame: FrameState, nodes, poses, local, reach):
        """(indices seen, camera distances, pixel radii) of the stacked test."""
        if frame.poses:           # posed objects (skinned, deformed): their surface's sphere this frame
            local, reach = local.copy(), reach.copy()
            for i, n in enumerate(nodes):
                posed = frame.poses.get(n)
                if posed is not None:
                    local[i, :3], reach[i] = posed.center, posed.radius + n.length_object
        scale = np.abs(np.linalg.det(poses[:, :3, :3])) ** (1.0 / 3.0)
        world = np.einsum("nij,nj->ni", poses, local)
        cam = world @ frame.V.T                                                   # camera space
        radius = reach * scale
        outside = np.any(cam[:, :3] @ frame.planes[:, :3].T + frame.planes[:, 3] < -1.05 * radius[:, None], axis=1)
        if outside.all():
            return (), None, None
        distance = np.linalg.norm(world[:, :3] - frame.cam_pos, axis=1)
        r_px = radius / np.maximum(-cam[:, 2], 1e-12) * abs(float(frame.P[1, 1])) * 0.5 * frame.height
        return np.flatnonzero(~outside), distance, r_px


def drawn_objects(culler: Culler, lod: "LodLayers", state_key, frame: FrameState, scene, roots: Sequence,
                  top: bool = False):
    """The objects in view as ``[(root, distance, state)]`` (``state_key(frame, root)``: sortable, equal
    for objects drawn with the same GL state) and ``{root: layers}``, each object's LOD asked once
    (``top``: :attr:`Roster.top`)."""
    drawn, layers = [], {}
    for node, distance, r_px in culler.visible(frame, scene, roots, top):
        layers[node] = lod.layers(frame, scene, node, node.n_layers, r_px)
        drawn.append((node, distance, state_key(frame, node)))
    return drawn, layers


def visible_objects(frame: FrameState, scene, nodes: Sequence) -> List[Tuple[object, float, float]]:
    """``(node, camera distance, pixel radius)`` of the objects in view (:meth:`Culler.visible`)."""
    return Culler().visible(frame, scene, nodes)


class LodLayers:
    """Layers to draw for an object: all, or what the LOD policy gives an object this small on screen,
    and more where its visible surface is seen at a grazing angle (:mod:`furscene.fur.grazing`).

    The object's pixel radius is quantised to 2^(1/8) steps and the policy's
    answer cached, so there are no policy lookups per frame. The view's mean |n . v| is kept per
    object while neither it nor the camera moves.
    """

    VIEWS = 1024
    """Objects whose last view's mean |n . v| is kept (then all are forgotten)."""
    HOLD = 0.06
    """Hysteresis of the view's count: an object keeps the count it drew last until the view asks
    for more than this share of its layers more or fewer (at least one layer): the mean |n . v| of
    a moving view jitters by a layer or two as samples enter and leave the frustum."""

    def __init__(self, policy=None, size: int = 256):
        self.policy = policy
        self._cache: LruCache[tuple, int] = LruCache(size, lambda n: None)
        self._views: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # node -> (mesh, key, mean cos)
        self._held: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()    # node -> (n, boost, drawn)

    def layers(self, frame: FrameState, scene, node, n_layers: int, radius_px: Optional[float] = None) -> int:
        """``radius_px``: the object's pixel radius where known (:func:`visible_objects`)."""
        n = self._lod(frame, scene, node, n_layers, radius_px)
        params = node.params
        if n < 2 or not grazing.acts(params):
            return n
        want = grazing.view_layers(n, self.view_cos(frame, scene, node), params.grazing_boost)
        held = self._held.get(node)
        if held is not None and held[:2] == (n, params.grazing_boost) and \
                abs(want - held[2]) <= max(1, round(self.HOLD * n)):
            return held[2]
        if len(self._held) >= self.VIEWS:
            self._held.clear()
        self._held[node] = (n, params.grazing_boost, want)
        return want

    def view_cos(self, frame: FrameState, scene, node) -> Optional[float]:
        """The mean |n . v| over the pixels of ``node`` this frame (None: none of its samples seen)."""
        pose = frame.pose(scene, node)
        mesh, key = node.mesh_data, (pose.tobytes(), frame.V.tobytes(), frame.P.tobytes())
        kept = self._views.get(node)
        if kept is not None and kept[0] is mesh and kept[1] == key:
            return kept[2]
        ortho = frame.P[3, 3] == 1.0 and frame.P[3, 2] == 0.0     # an orthographic projection
        cos = visible_mean_cos(mesh.view_samples, pose, frame.V, frame.planes, orthographic=bool(ortho))
        if len(self._views) >= self.VIEWS:
            self._views.clear()
        self._views[node] = (mesh, key, cos)
        return cos

    def _lod(self, frame: FrameState, scene, node, n_layers: int, radius_px: Optional[float]) -> int:
        params = node.params
        if self.policy is None or params.lod_error <= 0.0 or n_layers <= 2:
            return n_layers
        r_px = pixel_radius(frame, frame.pose(scene, node), node) if radius_px is None else radius_px
        q = int(round(8.0 * math.log2(max(r_px, 1e-3))))
        key = (q, params.lod_error, params.draw, params.opacity_mode, params.aa, params.silhouette, n_layers,
               frame.blur)
        n = self._cache.get(key)
        if n is None:
            n = self._cache.put(key, int(self.policy.layers(2.0 ** (q / 8.0), params, frame.blur, n_layers)))
        return n


def advance_springs(motion: MotionState, scene, nodes: Sequence, time: float, poses=None) -> dict:
    """Secondary motion: each springy object's lag matrix at ``time`` (the springs advance once per draw).
    A skinned object (in ``poses``) gets a spring per palette entry instead: its (J, 3, 4) lags, also set
    on its pose; one with replaced positions a spring per vertex: (n, 3) lags, world, in fur lengths."""
    lags = {}
    for node in springy(nodes):
        p = node.params
        pose = scene.get_pose(node)
        posed = (poses or {}).get(node)
        if posed is not None and posed.matrices is not None:
            posed.lags = lags[node] = joint_lags(
                motion, node, pose, posed.matrices, node.mesh_data.center, time, p.stiffness, p.damping,
                node.length_object * furmath.uniform_scale(pose))[:, :3, :4]
            continue
        if posed is not None and posed.positions is not None:
            # replaced positions: a spring per vertex on where it is in the world
            world = (posed.positions.astype(float) + node.mesh_data.center) @ pose[:3, :3].T + pose[:3, 3]
            L = node.length_object * furmath.uniform_scale(pose)
            posed.lags = lags[node] = motion.lag(node, world[:, :, None], time, p.stiffness,
                                                 p.damping)[:, :, 0] / max(L, 1e-30)
            continue
        lag = motion.lag(node, pose, time, p.stiffness, p.damping)
        lags[node] = lag_matrix(lag, node.mesh_data.center, node.length_object * furmath.uniform_scale(pose))
    return lags


def frame_poses(nodes: Sequence, time: float, lags=None) -> dict:
    """The pose of each posed object at scene time ``time`` (played animations, replaced positions);
    ``lags``: skinned objects' spring lags to keep (a draw's, for a later read-back)."""
    poses = {}
    for node in posed_nodes(nodes):
        pose = node.pose_at(time)
        if pose is not None:
            poses[node] = pose
            lag = (lags or {}).get(node)
            if lag is not None and lag.shape != (4, 4) and (pose.matrices is not None or
                                                            lag.shape == pose.positions.shape):
                pose.lags = lag
    return poses
