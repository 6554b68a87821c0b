"""The moving half of a furry object: its rig's animation played, or its vertex positions replaced.

:class:`SurfacePose` is what a :class:`furscene.render.scene.FurNode` is given
to move its surface off the rest mesh (the node itself is the scene graph's
part: parameters, layer nodes, bounds). Each frame :meth:`SurfacePose.pose_at`
says what moves the surface at that scene time, as a :class:`NodePose` the
renderer uploads (:mod:`furscene.render.posing`). Pure numpy: no GL.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from ..fur.params import ParameterError
from ..geometry.renormal import Renormal
from ..geometry.safety import MAX_COORDINATE

__all__ = ["NodePose", "SurfacePose", "posed_nodes"]


@dataclass(eq=False)
class NodePose:
    """What moves one furry object's surface in one frame (centred object coordinates: the rest
    mesh's centre at the origin, as its vertices are uploaded).

    ``matrices`` (J, 4, 4): the skin's palette (None: not skinned); ``positions`` and ``normals``
    (n, 3): replaced or morphed positions (None: the rest mesh's), ``version`` changes whenever
    they do; ``center``, ``radius``: a bounding sphere of the posed surface; ``lags`` (J, 3, 4):
    each palette entry's spring lag in fur lengths (the renderer sets it, with secondary motion)."""

    matrices: Optional[np.ndarray]
    positions: Optional[np.ndarray]
    normals: Optional[np.ndarray]
    version: int
    influences: int
    center: np.ndarray
    radius: float
    serial: int
    lags: Optional[np.ndarray] = None


def _centred(matrices: np.ndarray, c: np.ndarray) -> np.ndarray:
    """T(-c) M T(c) for each M: the palette in centred coordinates."""
    out = np.array(matrices, float)
    out[:, :3, 3] = np.einsum("jik,k->ji", out[:, :3, :3], c) + out[:, :3, 3] - c
    return out


class SurfacePose:
    """Playing a rig's animation, or replacing the vertex positions, of the rest mesh ``self._mesh_data``
    (a mixin of :class:`furscene.render.scene.FurNode`, which calls :meth:`_init_pose` first)."""

    def _init_pose(self, rig) -> None:
        self._rig = rig
        self._playing = None        # (animation index, start, speed, loop)
        self._positions = None      # replaced positions and normals, centred, float32
        self._normals = None
        self._version = 0
        self._rest_spheres = None
        self._renormal = None       # recomputes normals of replaced positions

    @property
    def rig(self):
        """The skeleton and animations (None: the mesh does not move by itself)."""
        return self._rig

    @property
    def animations(self) -> list:
        """Names of the rig's animations (empty without a rig)."""
        return [] if self._rig is None else [a.name for a in self._rig.animations]

    @property
    def animation(self) -> Optional[str]:
        """Name of the animation playing, or None (the rest pose)."""
        return None if self._playing is None else self._rig.animations[self._playing[0]].name

    def play(self, animation: Union[str, int], start: float = 0.0, speed: float = 1.0,
             loop: bool = True) -> None:
        """Play the rig's ``animation`` (a name or an index): at scene time ``t`` the object shows
        animation time ``(t - start) * speed`` (modulo its duration when ``loop``)."""
        if self._rig is None:
            raise ParameterError(f"{self.name!r} has no rig to animate (load it with furscene.load_animated)")
        try:
            index = self._rig.animation_index(animation)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        for what, v in (("start", start), ("speed", speed)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise ParameterError(f"{what} must be a finite number, got {v!r}")
        self._playing = (index, float(start), float(speed), bool(loop))

    def stop(self) -> None:
        """Back to the rest pose."""
        self._playing = None

    def animation_time(self, time: float) -> Optional[float]:
        """The animation time shown at scene time ``time`` (None when nothing plays)."""
        if self._playing is None:
            return None
        _, start, speed, _ = self._playing
        return (float(time) - start) * speed

    def set_positions(self, positions, normals=None) -> None:
        """Replace the vertex positions (n, 3) the surface has from now on (object coordinates, one
        per vertex of :attr:`mesh_data`, in its order); ``normals`` (n, 3) too, else recomputed.
        O(vertices), no rebuild: the fur stays placed by the rest mesh. While set they take the
        place of the animation; :meth:`clear_positions` gives it back."""
        n = self._mesh_data.n_vertices
        p = np.asarray(positions, dtype=np.float64)
        if p.shape != (n, 3):
            raise ParameterError(f"positions must have shape ({n}, 3), got {p.shape}")
        if not np.isfinite(p).all() or np.abs(p).max() > MAX_COORDINATE:
            raise ParameterError(f"positions must be finite and within +-{MAX_COORDINATE:g}")
        if normals is None:
            if self._renormal is None:
                self._renormal = Renormal(self._mesh_data.faces, n)
            nr = self._renormal(p)
        else:
            nr = np.asarray(normals, dtype=np.float64)
            if nr.shape != (n, 3) or not np.isfinite(nr).all():
                raise ParameterError(f"normals must be finite with shape ({n}, 3), got {nr.shape}")
        self._positions = (p - self._mesh_data.center).astype(np.float32)
        self._normals = nr.astype(np.float32)
        self._version += 1

    def clear_positions(self) -> None:
        """Forget replaced positions (the rest mesh, or the animation, again)."""
        self._positions = self._normals = None
        self._version += 1

    @property
    def posed(self) -> bool:
        """Whether the surface moves off the rest mesh (positions replaced, or an animation plays)."""
        return self._positions is not None or self._playing is not None

    def pose_at(self, time: float) -> Optional[NodePose]:
        """The pose at scene time ``time`` (None: the rest mesh, unposed)."""
        mesh = self._mesh_data
        c = mesh.center
        if self._positions is not None:
            p = self._positions
            lo, hi = p.min(axis=0), p.max(axis=0)
            center = 0.5 * (lo + hi)
            return NodePose(None, p, self._normals, self._version, 0, center + c,
                            float(np.linalg.norm(p - center, axis=1).max()), self.serial)
        if self._playing is None:
            return None
        index, _, _, loop = self._playing
        pose = self._rig.pose(index, self.animation_time(time), loop=loop)
        M = _centred(pose.matrices, c)
        positions = normals = None
        version = 0
        if self._rig.morphs:
            off = np.zeros((mesh.n_vertices, 3)) if pose.positions is None else pose.positions
            positions = (mesh.positions - c + off).astype(np.float32)
            nr = mesh.normals if pose.normals is None else mesh.normals + pose.normals
            normals = (nr / np.maximum(np.linalg.norm(nr, axis=1, keepdims=True), 1e-30)).astype(np.float32)
            version = ("morph", float(self.animation_time(time)), index)
        center, radius = self._posed_sphere(M, positions)
        return NodePose(M, positions, normals, version, self._rig.influences, center + c, radius, self.serial)

    def _posed_sphere(self, M: np.ndarray, morphed=None):
        """A bounding sphere (centred coordinates) of the skinned surface: each palette entry's
        rest sphere of the vertices it moves, moved by it (a skinned vertex is a blend of those)."""
        if self._rest_spheres is None:
            rig, q = self._rig, self._mesh_data.positions - self._mesh_data.center
            centres = np.zeros((rig.n_palette, 3))
            radii = np.full(rig.n_palette, -1.0)
            for j in np.unique(rig.joints[rig.weights > 0]):
                pts = q[np.any((rig.joints == j) & (rig.weights > 0), axis=1)]
                lo, hi = pts.min(axis=0), pts.max(axis=0)
                centres[j] = 0.5 * (lo + hi)
                radii[j] = np.linalg.norm(pts - centres[j], axis=1).max()
            self._rest_spheres = (centres, radii)
        centres, radii = self._rest_spheres
        used = radii >= 0
        extra = 0.0
        if morphed is not None:   # morph offsets move vertices before the skin: pad by the largest
            extra = float(np.linalg.norm(morphed - (self._mesh_data.positions - self._mesh_data.center),
                                         axis=1).max())
        c = np.einsum("jik,jk->ji", M[used, :3, :3], centres[used]) + M[used, :3, 3]
        r = (radii[used] + extra) * np.linalg.norm(M[used, :3, :3], ord=2, axis=(1, 2))
        lo, hi = (c - r[:, None]).min(axis=0), (c + r[:, None]).max(axis=0)
        center = 0.5 * (lo + hi)
        return center, float(np.linalg.norm(hi - center))


def posed_nodes(nodes) -> list:
    """The nodes whose surface moves off the rest mesh (:attr:`SurfacePose.posed`), read without a
    Python call per node."""
    return [n for n in nodes if n._positions is not None or n._playing is not None]
