"""Image error metrics: NVIDIA FLIP (perceptual) and RMSE / PSNR.

FLIP comes from the ``flip-evaluator`` package. It silently misjudges uint8
and RGBA arrays and calls ``sys.exit`` on bad arguments, so every input is
checked and converted here first: float32 RGB in [0, 1], display-encoded
(sRGB-like), the same shape for both images.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

__all__ = ["to_flip_rgb", "flip_error", "rmse"]


def to_flip_rgb(img: np.ndarray, background=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(H, W, 3) float32 in [0, 1]: RGBA is composited over ``background``.

    The renderer's RGB is already composited over the scene's background
    colour; with a transparent background (alpha 0, colour black) the
    default black background reproduces it.
    """
    a = np.asarray(img)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"image must be (H, W, 3) or (H, W, 4), got shape {a.shape}")
    if a.dtype == np.uint8:
        a = a.astype(np.float32) / 255.0
    a = np.nan_to_num(a.astype(np.float32), nan=0.0, posinf=1.0, neginf=0.0)
    rgb = a[..., :3]
    if a.shape[2] == 4:
        bg = np.asarray(background, np.float32)
        rgb = rgb + (1.0 - a[..., 3:4]) * bg
    return np.ascontiguousarray(np.clip(rgb, 0.0, 1.0), dtype=np.float32)


def flip_error(reference: np.ndarray, test: np.ndarray, mask: Optional[np.ndarray] = None,
               ppd: float = 67.0) -> Tuple[float, np.ndarray]:
    """Mean LDR-FLIP error of ``test`` against ``reference`` (over ``mask`` if given).

    Returns
    -------
    mean : float
    error_map : (H, W) float32 in [0, 1]
    """
    import flip_evaluator as flip

    ref = to_flip_rgb(reference)
    tst = to_flip_rgb(test)
    if ref.shape != tst.shape:
        raise ValueError(f"images differ in shape: {ref.shape} vs {tst.shape}")
    if ref.shape[0] < 2 or ref.shape[1] < 2:
        raise ValueError(f"images too small for FLIP: {ref.shape}")
    emap, mean, _ = flip.evaluate(ref, tst, "LDR", applyMagma=False, parameters={"ppd": float(ppd)})
    emap = np.asarray(emap, np.float32).reshape(ref.shape[:2])
    if mask is not None:
        m = np.asarray(mask, bool)
        if m.shape != emap.shape:
            raise ValueError(f"mask shape {m.shape} does not match image {emap.shape}")
        return (float(emap[m].mean()) if m.any() else 0.0), emap
    return float(mean), emap


def rmse(reference: np.ndarray, test: np.ndarray, mask: Optional[np.ndarray] = None) -> float:
    """Root-mean-square error of the display-encoded RGB (composited as for FLIP)."""
    d = to_flip_rgb(reference) - to_flip_rgb(test)
    if mask is not None:
        d = d[np.asarray(mask, bool)]
    return float(np.sqrt(np.mean(d.astype(np.float64) ** 2))) if d.size else 0.0
