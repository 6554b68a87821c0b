"""Render a scene over time into one animated file (or a ``%d`` image sequence).

Frame ``k`` shows scene time ``start_time + k / fps``; with a turntable the
camera (and the lights not riding on it) orbits the fur about the world's
vertical axis through its centre, ``turntable * k / frames`` degrees, so the
last frame leads back into the first and the framing never changes. The scene
is given back as it came (poses, background).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence

import numpy as np

from ..fur.params import ParameterError
from ..io.animation import AnimationWriter, check_animation_path, is_animation_path, keeps_alpha
from ..io.imageio import check_output_path, frame_paths, write_image
from ..io.interrupt import terminate_as_exit
from ..io.progress import progress as _progress
from .scene import FurNode

__all__ = ["render_animation", "AnimationResult", "VIDEO_BACKGROUND", "turntable_pose"]

VIDEO_BACKGROUND = (0.1, 0.12, 0.15)
"""Display-encoded background for formats without partial alpha (GIF, MP4) when the scene's is transparent."""


@dataclass
class AnimationResult:
    """What :func:`render_animation` wrote: the file (or the frame files) and each frame's render time."""

    paths: List[str]
    frames: int
    fps: float
    frame_ms: List[float] = field(default_factory=list)

    @property
    def path(self) -> str:
        return self.paths[0]


def _rotation(axis, degrees: float, center) -> np.ndarray:
    """(4, 4) rotation by ``degrees`` about the line through ``center`` along ``axis``."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = math.radians(degrees)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    r = np.eye(3) + math.sin(t) * k + (1.0 - math.cos(t)) * (k @ k)
    m = np.eye(4)
    m[:3, :3] = r
    c = np.asarray(center, float)
    m[:3, 3] = c - r @ c
    return m


def turntable_pose(pose, degrees: float, center, axis=(0.0, 1.0, 0.0)) -> np.ndarray:
    """A world pose orbited ``degrees`` about ``axis`` through ``center`` (distance and aim kept)."""
    return _rotation(axis, degrees, center) @ np.asarray(pose, float)


def _fur_center(scene) -> np.ndarray:
    nodes = [n for n in scene.nodes if isinstance(n, FurNode)]
    if not nodes:
        raise ParameterError("the scene holds no fur: add some with furscene.add_fur(scene, mesh)")
    centers = [(scene.get_pose(n) @ np.append(n.mesh_data.center, 1.0))[:3] for n in nodes]
    return np.mean(centers, axis=0)


class _Orbit:
    """The camera and the free lights, posed for each turntable angle and restored at the end."""

    def __init__(self, scene, center, axis):
        self.scene, self.center, self.axis = scene, center, axis
        if scene.main_camera_node is None:
            raise ParameterError("a turntable needs a camera in the scene")
        parents = {id(c): n for n in scene.nodes for c in n.children}
        cam = scene.main_camera_node
        riding = set()
        stack = list(cam.children)
        while stack:  # lights under the camera follow it already
            n = stack.pop()
            riding.add(id(n))
            stack.extend(n.children)
        self.nodes = [cam] + [n for n in scene.light_nodes if id(n) not in riding]
        self.world = [scene.get_pose(n) for n in self.nodes]
        self.local = [n.matrix.copy() for n in self.nodes]
        self.parent = [parents.get(id(n)) for n in self.nodes]

    def set(self, degrees: float) -> None:
        m = _rotation(self.axis, degrees, self.center)
        for node, world, parent in zip(self.nodes, self.world, self.parent):
            new = m @ world
            if parent is not None:
                new = np.linalg.inv(self.scene.get_pose(parent)) @ new
            self.scene.set_pose(node, new)

    def restore(self) -> None:
        for node, local in zip(self.nodes, self.local):
            self.scene.set_pose(node, local)


def _check(frames, fps, turntable, start_time) -> None:
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise ParameterError(f"frames must be an integer >= 1, got {frames!r}")
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)) \
            or not math.isfinite(fps) or not 0.0 < fps <= 1000.0:
        raise ParameterError(f"fps must be a number in (0, 1000], got {fps!r}")
    for name, value in (("turntable", turntable), ("start_time", start_time)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float, np.number))
                                  or not math.isfinite(value)):
            raise ParameterError(f"{name} must be a finite number, got {value!r}")


def render_animation(scene, path, frames: int, fps: float = 30.0, *, turntable: Optional[float] = None,
                     start_time: float = 0.0, renderer, supersample: int = 1, background: Optional[Sequence[float]] = None,
                     axis=(0.0, 1.0, 0.0), progress: Optional[bool] = None,
                     on_frame: Optional[Callable[[int, np.ndarray], None]] = None,
                     force: bool = False,
                     before_frame: Optional[Callable[[int, float], None]] = None) -> AnimationResult:
    """Render ``frames`` frames of ``scene`` at ``fps`` into ``path``.

    Parameters
    ----------
    scene : pyrender.Scene
        Any scene holding fur (:func:`furscene.add_fur`) and a camera.
    path : str or path
        ``.gif``, ``.webp`` or ``.mp4`` (``pip install 'furscene[video]'``): one
        animated file; anything else: a ``%d`` pattern, one image per frame.
    frames : int
    fps : float
        Both the scene time step (1 / fps s) and the file's frame rate.
    turntable : float, optional
        Degrees the camera orbits over the whole animation (360: once round).
    start_time : float
        Scene time of the first frame, seconds.
    renderer : OffscreenRenderer or FurRenderer
        What draws the frames (``furscene.render_animation`` makes one when not given it).
    supersample : int
        As :meth:`OffscreenRenderer.render_rgba` (an OffscreenRenderer only).
    background : (r, g, b), optional
        Display-encoded, opaque, for these frames only. Default: the scene's own;
        GIF and MP4 hold no partial alpha, so a transparent scene gets
        :data:`VIDEO_BACKGROUND` there.
    axis : 3 floats
        The turntable's axis (world up by default).
    progress : bool, optional
        A progress bar on stderr; None: for several frames, when stderr is a terminal.
    on_frame : callable, optional
        ``on_frame(k, image)`` after frame ``k`` is rendered, before it is written.
    force : bool
        Replace read-only targets (refused by default, as ``cp`` would).
    before_frame : callable, optional
        ``before_frame(k, t)`` before frame ``k`` (scene time ``t``) is rendered: move what the
        scene time does not (e.g. ``FurNode.set_positions`` of a simulation).

    Returns
    -------
    AnimationResult
    """
    _check(frames, fps, turntable, start_time)
    animated = is_animation_path(path)
    if animated:
        check_animation_path(path, fps, force)
        paths = [str(path)]
    else:
        paths = frame_paths(path, frames)
        for p in paths:
            check_output_path(p, force=force)
    if background is not None:
        bg = tuple(float(c) for c in background)
        if len(bg) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in bg):
            raise ParameterError(f"background must be R,G,B each in [0, 1], got {background!r}")
        bg = (*bg, 1.0)
    elif float(scene.bg_color[3]) < 1.0 and animated and not keeps_alpha(path):
        bg = (*VIDEO_BACKGROUND, 1.0)
    else:
        bg = None
    orbit = _Orbit(scene, _fur_center(scene), axis) if turntable else None
    if supersample != 1 and not hasattr(renderer, "render_rgba"):
        raise ParameterError("supersample needs an OffscreenRenderer")
    old_bg = np.array(scene.bg_color, copy=True)
    result = AnimationResult(paths=paths, frames=frames, fps=float(fps))
    writer = None
    with terminate_as_exit():   # SIGTERM unwinds through the cleanup below, as Ctrl-C does
        try:
            if bg is not None:
                scene.bg_color = bg
            alpha = float(scene.bg_color[3]) < 1.0
            if animated:
                writer = AnimationWriter(path, fps, alpha=alpha and keeps_alpha(path), force=force)
            for k in _progress(range(frames), total=frames, desc=f"furscene {paths[0] if animated else 'frames'}",
                               enabled=False if frames == 1 and progress is None else progress):
                if orbit is not None:
                    orbit.set(turntable * k / frames)
                t = start_time + k / fps
                if before_frame is not None:
                    before_frame(k, t)
                t0 = _time.perf_counter()
                if hasattr(renderer, "render_rgba"):
                    image = renderer.render_rgba(scene, time=t, supersample=supersample)
                else:
                    renderer.draw(scene, time=t)
                    image = renderer.read()
                result.frame_ms.append((_time.perf_counter() - t0) * 1e3)
                if on_frame is not None:
                    on_frame(k, image)
                if writer is not None:
                    writer.append(image)
                else:
                    write_image(paths[k], image, alpha=alpha, force=force)
            if writer is not None:
                writer.close()
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
        finally:
            scene.bg_color = old_bg
            if orbit is not None:
                orbit.restore()
    return result
