"""Error and flicker measurements shared by the tests and the benchmark.

Everything here works on rendered arrays (numpy), plus small helpers that
drive a renderer through a list of configurations.
"""
from __future__ import annotations

import math
import time
from typing import Callable, Dict, Iterable, List, Optional

import numpy as np

from .metrics import flip_error, rmse

__all__ = ["silhouette_band", "errors", "flicker", "rotation_pose", "time_frames"]


def silhouette_band(alpha: np.ndarray, width: int = 3, threshold: float = 0.5) -> np.ndarray:
    """Pixels within ``width`` pixels of the outline of ``alpha > threshold``, (H, W) bool."""
    from scipy.ndimage import binary_dilation, binary_erosion

    inside = np.asarray(alpha) > threshold
    grow = binary_dilation(inside, iterations=width)
    shrink = binary_erosion(inside, iterations=width, border_value=1)
    return grow & ~shrink


def errors(reference: np.ndarray, test: np.ndarray, band: Optional[np.ndarray] = None) -> Dict[str, float]:
    """FLIP and RMSE of ``test`` against ``reference``, whole image and (optionally) a band."""
    f, emap = flip_error(reference, test)
    out = {"flip": f, "rmse": rmse(reference, test)}
    if band is not None:
        out["flip_band"] = float(emap[band].mean()) if band.any() else 0.0
        out["rmse_band"] = rmse(reference, test, band)
    return out


def rotation_pose(angle: float, axis=(0.0, 1.0, 0.0), center=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) rotation by ``angle`` radians about ``axis`` through ``center``."""
    axis = np.asarray(axis, float)
    axis /= np.linalg.norm(axis)
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    R = np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                  [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                  [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])
    M = np.eye(4)
    M[:3, :3] = R
    center = np.asarray(center, float)
    M[:3, 3] = center - R @ center
    return M


def flicker(render: Callable[[int], np.ndarray], frames: int) -> float:
    """Mean absolute difference of consecutive frames (display-encoded RGB)."""
    prev = None
    diffs: List[float] = []
    for k in range(frames):
        img = render(k)[..., :3]
        if prev is not None:
            diffs.append(float(np.abs(img - prev).mean()))
        prev = img
    return float(np.mean(diffs)) if diffs else 0.0


def time_frames(render: Callable[[float], object], times: Iterable[float], finish: Callable[[], None]) -> List[float]:
    """Milliseconds of each ``render(t)`` followed by ``finish()``."""
    out = []
    for t in times:
        t0 = time.perf_counter()
        render(t)
        finish()
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def timed_frames(renderer, scene, times) -> List[float]:
    """Milliseconds per frame (draw + finish, no readback) of a furscene renderer for each scene time."""
    return time_frames(lambda t: renderer.draw(scene, t), times, renderer.finish)
