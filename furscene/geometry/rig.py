"""A mesh's skeleton, skin weights, morph targets and animations, and the pose they give at a time.

Pure numpy. A :class:`Rig` is read from a glTF file by :mod:`furscene.geometry.gltf_rig`;
it holds, per vertex of the :class:`~furscene.geometry.meshdata.MeshData` it came with,
up to 8 (palette entry, weight) pairs. A palette entry is a skin's joint (its world matrix
times its inverse bind matrix) or a rigidly animated mesh node (its world matrix now
times its world matrix at rest), so one linear blend skinning moves every part. Every
matrix here maps the mesh's own coordinates (as :func:`furscene.load_mesh` gives them)
to where the pose puts them.

Sampling follows the glTF 2.0 specification: LINEAR (quaternions by shortest-path slerp),
STEP and CUBICSPLINE (Hermite, quaternions normalised after) samplers, times clamped to
each sampler's keys, an animation's time taken modulo its duration when looping.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple, Union

import numpy as np

__all__ = ["Rig", "Sampler", "Channel", "Animation", "MorphTargets", "Pose", "skin_points",
           "trs_matrix", "quat_slerp", "MAX_JOINTS", "MAX_INFLUENCES"]

MAX_JOINTS = 4096
"""Most palette entries (joints plus animated nodes) a rig may have: the shader packs two
joint indices into one float32 (12 bits each)."""

MAX_INFLUENCES = 8
"""Most joints one vertex follows (glTF's JOINTS_0 and JOINTS_1)."""


def quat_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation of unit quaternions (..., 4) in glTF's (x, y, z, w) order."""
    q = np.asarray(q, float)
    q = q / np.maximum(np.linalg.norm(q, axis=-1, keepdims=True), 1e-300)
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def trs_matrix(t, r, s) -> np.ndarray:
    """(4, 4) matrix T R S of a translation, an (x, y, z, w) quaternion and a scale."""
    M = np.eye(4)
    M[:3, :3] = quat_matrix(r) * np.asarray(s, float)[None, :]
    M[:3, 3] = t
    return M


def quat_slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    """Spherical interpolation from unit quaternion ``a`` to ``b`` (the shorter way), ``u`` in [0, 1]."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 0.9995:          # nearly equal: lerp (and normalise) is exact to rounding
        q = a + u * (b - a)
    else:
        theta = np.arccos(min(d, 1.0))
        q = (np.sin((1.0 - u) * theta) * a + np.sin(u * theta) * b) / np.sin(theta)
    return q / max(float(np.linalg.norm(q)), 1e-300)


@dataclass(frozen=True)
class Sampler:
    """Key times (k,) and values: (k, w) for LINEAR and STEP, (k, 3, w) for CUBICSPLINE
    (in-tangent, value, out-tangent)."""

    times: np.ndarray
    values: np.ndarray
    interpolation: str = "LINEAR"

    def sample(self, t: float, rotation: bool = False) -> np.ndarray:
        times, values = self.times, self.values
        k = len(times)
        cubic = self.interpolation == "CUBICSPLINE"
        value = (lambda i: values[i, 1]) if cubic else (lambda i: values[i])
        if k == 1 or t <= times[0]:
            out = value(0)
        elif t >= times[-1]:
            out = value(k - 1)
        else:
            i = int(np.searchsorted(times, t, side="right")) - 1
            t0, t1 = float(times[i]), float(times[i + 1])
            dt = t1 - t0
            u = (t - t0) / dt if dt > 0 else 0.0
            if self.interpolation == "STEP":
                out = value(i)
            elif cubic:
                u2, u3 = u * u, u * u * u
                out = ((2 * u3 - 3 * u2 + 1) * values[i, 1] + (u3 - 2 * u2 + u) * dt * values[i, 2]
                       + (-2 * u3 + 3 * u2) * values[i + 1, 1] + (u3 - u2) * dt * values[i + 1, 0])
            elif rotation:
                return quat_slerp(values[i], values[i + 1], u)
            else:
                out = (1.0 - u) * values[i] + u * values[i + 1]
        out = np.array(out, float)
        if rotation:
            out /= max(float(np.linalg.norm(out)), 1e-300)
        return out


@dataclass(frozen=True)
class Channel:
    """One animated property: node index, path (translation, rotation, scale, weights), sampler."""

    node: int
    path: str
    sampler: Sampler


@dataclass(frozen=True)
class Animation:
    """A named set of channels; ``duration`` is the last key time (seconds)."""

    name: str
    channels: Tuple[Channel, ...]

    @property
    def duration(self) -> float:
        return max((float(c.sampler.times[-1]) for c in self.channels), default=0.0)


@dataclass(frozen=True)
class MorphTargets:
    """One mesh part's morph targets: its node (whose weights drive them), the mesh vertices they
    move (m,), the position and normal offsets (K, m, 3) in the mesh's coordinates, the default
    weights (K,)."""

    node: int
    vertices: np.ndarray
    positions: np.ndarray
    normals: Optional[np.ndarray]
    weights: np.ndarray


@dataclass
class Pose:
    """What a rig gives at one time: palette matrices (J, 4, 4) and, where morph targets moved
    vertices, the morphed rest positions and normals (n, 3), else None."""

    matrices: np.ndarray
    positions: Optional[np.ndarray] = None
    normals: Optional[np.ndarray] = None


@dataclass(frozen=True, eq=False)
class Rig:
    """A skeleton and skin for one MeshData (see the module docstring).

    Attributes
    ----------
    parents : (N,) int
        Each node's parent, -1 for a root; parents come before their children in ``order``.
    order : (N,) int
        The nodes in an order where every parent precedes its children.
    rest : (N, 10) float
        Each node's rest translation, rotation (x, y, z, w) and scale.
    rest_matrix : (N,) object or None
        A node's fixed local matrix where it has one instead of TRS (never animated).
    palette_nodes : (J,) int
        The node each palette entry follows.
    palette_bind : (J, 4, 4) float
        What the entry's node's world matrix is multiplied by: a joint's inverse bind matrix
        times the inverse of its mesh node's world matrix at rest... (see :mod:`gltf_rig`).
    joints, weights : (n, k) int32 and float64
        Each vertex's palette entries and weights (summing to 1), k = 4 or 8.
    animations : tuple of Animation
    morphs : tuple of MorphTargets
    """

    parents: np.ndarray
    order: np.ndarray
    rest: np.ndarray
    rest_matrix: tuple
    palette_nodes: np.ndarray
    palette_bind: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    animations: Tuple[Animation, ...] = ()
    morphs: Tuple[MorphTargets, ...] = ()
    skins: int = 0
    names: Tuple[str, ...] = field(default=())

    @property
    def n_palette(self) -> int:
        return int(len(self.palette_nodes))

    @property
    def influences(self) -> int:
        return int(self.joints.shape[1])

    def animation_index(self, which: Union[int, str, None]) -> Optional[int]:
        """The index of animation ``which`` (a name or an index), None for None; ValueError naming
        the animations there are otherwise."""
        if which is None:
            return None
        names = [a.name for a in self.animations]
        if isinstance(which, (int, np.integer)) and not isinstance(which, bool):
            if 0 <= int(which) < len(names):
                return int(which)
        elif isinstance(which, str):
            if which in names:
                return names.index(which)
            if which.strip().isdigit() and int(which) < len(names):
                return int(which)
        have = ", ".join(f"{i}: {n}" for i, n in enumerate(names)) or "none"
        raise ValueError(f"no animation {which!r} (the file has {have})")

    def local_transforms(self, animation: Optional[int], t: float):
        """(N, 4, 4) local matrices and {node: morph weights} at animation time ``t``."""
        trs = self.rest.copy()
        weights = {}
        if animation is not None:
            for ch in self.animations[animation].channels:
                if ch.path == "translation":
                    trs[ch.node, 0:3] = ch.sampler.sample(t)
                elif ch.path == "rotation":
                    trs[ch.node, 3:7] = ch.sampler.sample(t, rotation=True)
                elif ch.path == "scale":
                    trs[ch.node, 7:10] = ch.sampler.sample(t)
                else:
                    weights[ch.node] = ch.sampler.sample(t)
        local = np.empty((len(trs), 4, 4))
        R = quat_matrix(trs[:, 3:7])
        local[:] = np.eye(4)
        local[:, :3, :3] = R * trs[:, None, 7:10]
        local[:, :3, 3] = trs[:, 0:3]
        for i, m in enumerate(self.rest_matrix):
            if m is not None:
                local[i] = m
        return local, weights

    def world_transforms(self, local: np.ndarray) -> np.ndarray:
        world = np.empty_like(local)
        for i in self.order:
            p = self.parents[i]
            world[i] = local[i] if p < 0 else world[p] @ local[i]
        return world

    def pose(self, animation: Union[int, str, None] = None, t: float = 0.0, loop: bool = True) -> Pose:
        """The pose of ``animation`` (index or name; None: every node at rest) at time ``t`` seconds
        (modulo the duration when ``loop``)."""
        index = self.animation_index(animation)
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"animation time must be finite, got {t!r}")
        if index is not None and loop:
            d = self.animations[index].duration
            t = float(np.mod(t, d)) if d > 0 else 0.0
        local, weights = self.local_transforms(index, t)
        world = self.world_transforms(local)
        matrices = world[self.palette_nodes] @ self.palette_bind
        positions = normals = None
        for m in self.morphs:
            w = weights.get(m.node, m.weights)
            w = np.asarray(w, float)[: len(m.positions)]
            if not np.any(w):
                continue
            if positions is None:
                positions = np.zeros((len(self.joints), 3))
                normals = np.zeros((len(self.joints), 3))
            positions[m.vertices] += np.tensordot(w, m.positions, axes=1)
            if m.normals is not None:
                normals[m.vertices] += np.tensordot(w, m.normals, axes=1)
        return Pose(matrices, positions, normals)

    def skin(self, pose: Pose, positions: np.ndarray, normals: Optional[np.ndarray] = None):
        """The numpy reference of the GPU's skinning: posed (positions, normals) of rest ``positions``
        (n, 3) (the morph offsets of ``pose`` added first) and ``normals`` (unit, or None)."""
        p = np.asarray(positions, float)
        n = None if normals is None else np.asarray(normals, float)
        if pose.positions is not None:
            p = p + pose.positions
            if n is not None:
                n = n + pose.normals
        return skin_points(pose.matrices, self.joints, self.weights, p, n)


def skin_points(matrices, joints, weights, positions, normals=None):
    """Linear blend skinning: ``sum_k w_k M_{j_k} p``; normals by the blended matrix's cofactor, unit."""
    S = np.einsum("nk,nkij->nij", weights, np.asarray(matrices, float)[joints])
    p = np.einsum("nij,nj->ni", S[:, :3, :3], positions) + S[:, :3, 3]
    if normals is None:
        return p, None
    a, b, c = S[:, :3, 0], S[:, :3, 1], S[:, :3, 2]
    cof = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=2)   # columns
    n = np.einsum("nij,nj->ni", cof, normals)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    return p, n


def skin_directions(matrices, joints, weights, vectors):
    """Tangent-like ``vectors`` (n, 3) or (3,) carried by each vertex's blended skinning matrix's linear
    part, unit (GLSL ``fur_pose_direction``, normalised: how a skinned vertex's flow direction turns)."""
    S = np.einsum("nk,nkij->nij", weights, np.asarray(matrices, float)[joints])
    v = np.broadcast_to(np.asarray(vectors, float), (S.shape[0], 3))
    d = np.einsum("nij,nj->ni", S[:, :3, :3], v)
    return d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
