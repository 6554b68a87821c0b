"""Orbit-camera math for the viewer: rotate, pan and zoom a camera pose.

Pure numpy, no window and no GL: every function takes a (4, 4) camera pose
(camera-to-world, OpenGL convention: the camera looks down its -Z axis) and
returns a new one. :class:`Trackball` is a thin stateful face over them that
turns mouse positions into poses.

Rotation is Shoemake's arcball: a window point maps to a point on a unit
sphere (or the hyperbolic sheet outside it, so dragging past the rim keeps
turning smoothly); dragging from p0 to p1 turns the object, as if grabbed,
by the rotation that takes p0 to p1, i.e. the camera orbits the target the
opposite way.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

__all__ = ["arcball_point", "arcball_rotation", "orbit", "turn_object", "pan", "zoom", "Trackball"]


def _check_pose(pose) -> np.ndarray:
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        raise ValueError(f"camera pose must be a finite (4, 4) matrix, got shape {pose.shape}")
    return pose


def _check_size(width, height) -> Tuple[float, float]:
    if not (width > 0 and height > 0):
        raise ValueError(f"window size must be positive, got {width}x{height}")
    return float(width), float(height)


def arcball_point(x: float, y: float, width: float, height: float) -> np.ndarray:
    """Map a window point to the arcball surface.

    Parameters
    ----------
    x, y : float
        Window coordinates in pixels, origin bottom left (pyglet's).
    width, height : float
        Window size in pixels.

    Returns
    -------
    (3,) float
        Unit vector in camera space (x right, y up, z towards the viewer);
        the ball's radius is half the window's smaller side.
    """
    width, height = _check_size(width, height)
    r = 0.5 * min(width, height)
    px, py = (x - 0.5 * width) / r, (y - 0.5 * height) / r
    d2 = px * px + py * py
    # inside: the sphere; outside: the hyperbola z = 1/(2 sqrt(d2)), which
    # meets the sphere smoothly at d2 = 1/2
    pz = math.sqrt(1.0 - d2) if d2 <= 0.5 else 0.5 / math.sqrt(d2)
    v = np.array([px, py, pz])
    return v / np.linalg.norm(v)


def arcball_rotation(p0, p1) -> np.ndarray:
    """(3, 3) rotation that takes unit vector ``p0`` to unit vector ``p1``
    (about their common normal; identity when they coincide)."""
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    axis = np.cross(p0, p1)
    s = float(np.linalg.norm(axis))
    c = float(np.clip(np.dot(p0, p1), -1.0, 1.0))
    if s < 1e-12:
        return np.eye(3)
    k = axis / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    # Rodrigues with sin = s, cos = c
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def orbit(pose, target, rotation_view) -> np.ndarray:
    """Orbit the camera about ``target`` so the scene appears turned by
    ``rotation_view``.

    Parameters
    ----------
    pose : (4, 4) float
        Camera-to-world pose.
    target : (3,) float
        World point the camera turns about (it keeps its place on screen).
    rotation_view : (3, 3) float
        Rotation of the scene as seen in camera space.

    Returns
    -------
    (4, 4) float
    """
    pose = _check_pose(pose)
    target = np.asarray(target, float)
    C = pose[:3, :3]
    # turning the scene by R in view space = turning the camera by R^T
    R = C @ np.asarray(rotation_view, float).T @ C.T
    out = np.eye(4)
    out[:3, :3] = R @ C
    out[:3, 3] = target + R @ (pose[:3, 3] - target)
    # re-orthonormalise so long drags do not drift
    u, _, vt = np.linalg.svd(out[:3, :3])
    out[:3, :3] = u @ vt
    return out


def turn_object(object_pose, center, camera_pose, rotation_view) -> np.ndarray:
    """Turn an object about its world point ``center`` so it appears turned by ``rotation_view``
    (camera space) from the camera at ``camera_pose``: the drag that orbits the camera, applied to
    the object instead (the camera stays; the object's pose changes, so its fur can lag)."""
    M = _check_pose(object_pose)
    C = _check_pose(camera_pose)[:3, :3]
    c = np.asarray(center, float)
    R = C @ np.asarray(rotation_view, float) @ C.T
    out = np.eye(4)
    out[:3, :3] = R @ M[:3, :3]
    out[:3, 3] = c + R @ (M[:3, 3] - c)
    u, _, vt = np.linalg.svd(out[:3, :3] / np.cbrt(abs(np.linalg.det(M[:3, :3]))))
    out[:3, :3] = (u @ vt) * np.cbrt(abs(np.linalg.det(M[:3, :3])))   # no drift over long drags
    return out


def pan(pose, target, dx: float, dy: float, height: float, yfov: float):
    """Slide camera and target in the view plane so the scene follows the mouse (grab and drag).

    Parameters
    ----------
    pose : (4, 4) float
    target : (3,) float
    dx, dy : float
        Mouse motion in pixels (y up).
    height : float
        Window height in pixels.
    yfov : float
        Vertical field of view in radians.

    Returns
    -------
    pose : (4, 4) float
    target : (3,) float
    """
    pose = _check_pose(pose).copy()
    target = np.asarray(target, float)
    dist = float(np.linalg.norm(pose[:3, 3] - target))
    # world units per pixel at the target's depth
    scale = 2.0 * dist * math.tan(0.5 * yfov) / float(height)
    shift = -scale * (dx * pose[:3, 0] + dy * pose[:3, 1])
    pose[:3, 3] += shift
    return pose, target + shift


def zoom(pose, target, steps: float, factor: float = 0.9, min_dist: float = 0.0,
         max_dist: float = math.inf) -> np.ndarray:
    """Move the camera towards the target (``steps`` > 0) or away from it.

    The distance is multiplied by ``factor ** steps`` and clamped to
    ``[min_dist, max_dist]``; the view direction is kept.
    """
    pose = _check_pose(pose).copy()
    target = np.asarray(target, float)
    offset = pose[:3, 3] - target
    dist = float(np.linalg.norm(offset))
    if dist == 0.0:
        return pose
    new = min(max(dist * factor ** float(steps), min_dist), max_dist)
    pose[:3, 3] = target + offset * (new / dist)
    return pose


class Trackball:
    """A camera pose driven by mouse drags and scrolls.

    Stateless between events: a drag is given as its two end points, as
    pyglet's ``on_mouse_drag`` reports them (``x - dx, y - dy`` to ``x, y``).

    Parameters
    ----------
    pose : (4, 4) float
        Starting camera-to-world pose (what :meth:`reset` goes back to).
    target : (3,) float
        The point the camera orbits (the object's centre).
    size : (int, int)
        Window size in pixels.
    yfov : float
        Vertical field of view in radians (for panning at the right speed).
    """

    def __init__(self, pose, target, size, yfov: float):
        self._home = (_check_pose(pose).copy(), np.asarray(target, float).copy())
        self.pose = self._home[0].copy()
        self.target = self._home[1].copy()
        self.size = _check_size(*size)
        self.yfov = float(yfov)
        home_dist = float(np.linalg.norm(self.pose[:3, 3] - self.target))
        self.min_dist, self.max_dist = 0.1 * home_dist, 20.0 * home_dist

    def resize(self, width: float, height: float) -> None:
        """Window size in pixels (the arcball's radius follows it)."""
        self.size = _check_size(width, height)

    def reset(self) -> None:
        """Back to the starting pose and target."""
        self.pose, self.target = self._home[0].copy(), self._home[1].copy()

    def rotate(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """A rotating drag from window point (x0, y0) to (x1, y1)."""
        w, h = self.size
        R = arcball_rotation(arcball_point(x0, y0, w, h), arcball_point(x1, y1, w, h))
        self.pose = orbit(self.pose, self.target, R)

    def drag_rotation(self, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
        """The (3, 3) view-space rotation of a drag from window point (x0, y0) to (x1, y1)."""
        w, h = self.size
        return arcball_rotation(arcball_point(x0, y0, w, h), arcball_point(x1, y1, w, h))

    def pan(self, dx: float, dy: float) -> None:
        """A panning drag by (dx, dy) pixels."""
        self.pose, self.target = pan(self.pose, self.target, dx, dy, self.size[1], self.yfov)

    def scroll(self, steps: float) -> None:
        """Zoom in by ``steps`` wheel clicks (negative: out)."""
        self.pose = zoom(self.pose, self.target, steps, min_dist=self.min_dist, max_dist=self.max_dist)

    def clip_planes(self, center, radius: float, length: float,
                    home: Tuple[float, float, float]) -> Tuple[float, float]:
        """(near, far) hugging an object of ``radius`` at ``center`` with fur ``length`` (a fraction
        of it) as frame_camera's do; at the home pose with the home length, ``home`` = (near, far,
        length) exactly, so the default view matches ``furscene render`` bit for bit."""
        near, far, home_length = home
        if np.array_equal(self.pose, self._home[0]) and length == home_length:
            return near, far
        d = float(np.linalg.norm(self.pose[:3, 3] - np.asarray(center, float)))
        r = radius * (1.0 + length)
        return max(d - 2.0 * r, d * 1e-3), d + 2.0 * r

    @property
    def distance(self) -> float:
        """Distance from the camera to the target."""
        return float(np.linalg.norm(self.pose[:3, 3] - self.target))

    def __repr__(self) -> str:
        eye = ", ".join(f"{v:.3g}" for v in self.pose[:3, 3])
        tgt = ", ".join(f"{v:.3g}" for v in self.target)
        return f"Trackball(eye=({eye}), target=({tgt}), size={self.size[0]:g}x{self.size[1]:g})"
