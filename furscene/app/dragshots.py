"""Frames captured while the user moves, and the full-quality frame of the same view.

``furscene view --capture-moving DIR`` saves, every :data:`EVERY` th frame drawn
while moving (up to :data:`LIMIT`), what the window shows (its framebuffer, read
before the text overlay is drawn) with everything that fixes the view: the
camera's pose and clip planes, the object's pose and the scene time.
:func:`full_quality` draws the full-quality frame of that same view in another
viewer (same mesh, parameters and size), read the same way, so
``python -m furscene.app.dragbench`` can measure how far a moving frame is
from the frame it stands in for (:func:`moving_error`).

No GL here beyond the viewer's own calls.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ..fur.params import ParameterError

__all__ = ["MovingCapture", "EVERY", "LIMIT", "load_shot", "full_quality", "moving_error", "fur_mask",
           "box_down", "stretch", "low_res_copy"]

EVERY = 6
"""A moving frame is saved every this many moving frames (the read-back costs a few ms)."""
LIMIT = 8
"""At most this many moving frames are saved per viewer."""


class MovingCapture:
    """Saves ``viewer``'s moving frames as ``moving_NNN.npz`` in ``folder`` (see the module's
    docstring); set it as ``viewer.presenter.after_show``."""

    def __init__(self, folder, viewer, every: int = EVERY, limit: int = LIMIT):
        self.viewer = viewer
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ParameterError(f"capture-moving must be a folder, got the file {folder}")
        self.folder.mkdir(parents=True, exist_ok=True)
        self.every, self.limit = int(every), int(limit)
        self.moving_frames = 0
        self.saved: List[Path] = []

    def __call__(self) -> Optional[Path]:
        """Called once a frame is in the window, before the overlay: saves it if it is a moving
        frame whose turn it is. Returns the file written, or None."""
        viewer = self.viewer
        if viewer.adaptive.kind != "moving":
            return None
        self.moving_frames += 1
        if self.moving_frames % self.every or len(self.saved) >= self.limit:
            return None
        path = self.folder / f"moving_{len(self.saved):03d}.npz"
        quality = viewer.adaptive.label(viewer.params)
        np.savez(path, image=viewer.read_window(), **view_state(viewer), quality=np.array(quality))
        self.saved.append(path)
        return path


def view_state(viewer) -> Dict[str, np.ndarray]:
    """Everything that fixes what ``viewer`` draws next, but its parameters and size."""
    cam = viewer.camera
    return {"camera_pose": np.asarray(viewer.scene.get_pose(viewer.camera_node), np.float64),
            "trackball_pose": np.asarray(viewer.trackball.pose, np.float64),
            "object_pose": np.asarray(viewer.scene.get_pose(viewer.fur), np.float64),
            "clip": np.array([cam.znear, cam.zfar], np.float64),
            "time": np.array(float(viewer.time))}


def load_shot(path) -> Dict[str, np.ndarray]:
    """A saved moving frame: ``image`` (H, W, 3) uint8 and its view (see :func:`view_state`)."""
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def full_quality(viewer, shot: Dict[str, np.ndarray]) -> np.ndarray:
    """The full-quality frame of ``shot``'s view, drawn by ``viewer`` (the same mesh, parameters
    and size) and read from its window as the shot was: (H, W, 3) uint8."""
    viewer.paused = True
    viewer.trackball.pose = np.array(shot["trackball_pose"])
    viewer.scene.set_pose(viewer.fur, np.array(shot["object_pose"]))
    viewer.time = float(shot["time"])
    grabbed = []
    hook, viewer.presenter.after_show = viewer.presenter.after_show, lambda: grabbed.append(viewer.read_window())
    try:
        viewer.draw_frame(full=True)
    finally:
        viewer.presenter.after_show = hook
    cam = viewer.camera
    drawn = np.asarray(viewer.scene.get_pose(viewer.camera_node))
    if not (np.allclose(drawn, shot["camera_pose"], atol=1e-9) and
            np.allclose([cam.znear, cam.zfar], shot["clip"], rtol=1e-12)):
        raise RuntimeError("the full-quality frame was not drawn from the shot's camera")
    return grabbed[0]


def fur_mask(*images: np.ndarray) -> np.ndarray:
    """Pixels that are not the (black) background in any of ``images``: where the object is."""
    return np.any([np.asarray(im)[..., :3].max(axis=-1) > 0 for im in images], axis=0)


def moving_error(moving: np.ndarray, full: np.ndarray) -> Dict[str, float]:
    """FLIP of a moving frame against the full-quality frame of its view: over the whole
    window and over the object's pixels only (the whole-window mean counts the exact
    background too, so it falls as the object gets smaller on screen)."""
    from ..eval.metrics import flip_error

    whole, emap = flip_error(full, moving)
    mask = fur_mask(full, moving)
    return {"flip": round(whole, 4), "flip_object": round(float(emap[mask].mean()) if mask.any() else 0.0, 4),
            "object_share": round(float(mask.mean()), 4)}


def box_down(img: np.ndarray, k: int) -> np.ndarray:
    """``img`` (H, W, C) averaged over k x k blocks (edge rows/columns that do not fill a block dropped)."""
    h, w = img.shape[0] // k * k, img.shape[1] // k * k
    if h == 0 or w == 0:
        raise ParameterError(f"an image of {img.shape[1]}x{img.shape[0]} has no {k}x{k} block")
    return img[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))


def stretch(img: np.ndarray, height: int, width: int) -> np.ndarray:
    """``img`` (h, w, C) stretched to ``height`` x ``width`` bilinearly, sampled at pixel centres
    as ``glBlitFramebuffer`` with ``GL_LINEAR`` does (the window's stretch of a reduced frame)."""
    h, w = img.shape[:2]
    ys = np.clip((np.arange(height) + 0.5) * h / height - 0.5, 0, h - 1)
    xs = np.clip((np.arange(width) + 0.5) * w / width - 0.5, 0, w - 1)
    y0, x0 = np.floor(ys).astype(int), np.floor(xs).astype(int)
    y1, x1 = np.minimum(y0 + 1, h - 1), np.minimum(x0 + 1, w - 1)
    fy, fx = (ys - y0)[:, None, None], (xs - x0)[None, :, None]
    top = img[y0][:, x0] * (1 - fx) + img[y0][:, x1] * fx
    bottom = img[y1][:, x0] * (1 - fx) + img[y1][:, x1] * fx
    return top * (1 - fy) + bottom * fy


def low_res_copy(full: np.ndarray, k: int) -> np.ndarray:
    """The full frame itself at 1/k resolution (box filter) stretched back as the window shows a
    reduced frame: what resolution alone costs, no render involved (black where no block fits)."""
    small = box_down(full, k)
    out = np.zeros_like(full)
    h, w = small.shape[0] * k, small.shape[1] * k
    out[:h, :w] = stretch(small, h, w)
    return out
