"""A lattice's mark in an image: axis-aligned peaks of the luminance spectrum.

Hairs on a (jittered) square lattice whose cells line up with the image, as the strands' cells do in a
head-on close-up of a UV-mapped sphere's equator, put energy on the spectrum's kx = 0 and ky = 0 axes at
the cell pitch's frequency and its harmonics; fur without a visible lattice does not. Pure numpy.
"""
from __future__ import annotations

from typing import Dict

import numpy as np

AXIS_HALF_WIDTH = 1
"""Spectrum bins within this of an axis (kx = 0 or ky = 0) count as on it (the window's leakage)."""

OFF_AXIS_MARGIN = 3
"""The radial average around an on-axis bin takes the bins of its radius farther than this from both axes."""



AXIS_NEIGHBOURS = 6
""":func:`lattice_peak` compares an axis's energy at r with the median of its own at the radii 2 to this far."""


def _power(img) -> np.ndarray:
    """The Hann-windowed luminance power spectrum of (H, W, >= 3) ``img``, DC in the centre; of a list of
    images of one size (renders of one view with different seeds), the mean of theirs."""
    if isinstance(img, (list, tuple)):
        return np.mean([_power(i) for i in img], axis=0)
    lum = np.asarray(img, np.float64)[..., :3].mean(-1)
    lum = lum - lum.mean()
    win = np.outer(np.hanning(lum.shape[0]), np.hanning(lum.shape[1]))
    return np.abs(np.fft.fftshift(np.fft.fft2(lum * win))) ** 2


def axis_profile(img):
    """(radii, qx, qy): for each integer spectral radius r from the first with a full off-axis ring, the
    mean power of the bins at r on the kx axis (ky = 0), and on the ky axis, over the mean of the
    off-axis bins at r (the radial average around them): about 1 for isotropic noise, high where a
    lattice's pitch (or a harmonic) lies (its two pitches need not be equal); hairs that all lie one way
    streak the image and raise one axis, broadly. ``img``: an image or a list (their mean power)."""
    P = _power(img)
    H, W = P.shape
    y, x = np.mgrid[0:H, 0:W]
    y, x = y - H // 2, x - W // 2
    r = np.rint(np.hypot(x, y)).astype(int)
    rmax = min(H, W) // 2 - 1
    n = rmax + 1
    inside = r <= rmax

    def ring_mean(mask):
        mask = mask & inside
        s = np.bincount(r[mask], P[mask], minlength=n)[:n]
        c = np.bincount(r[mask], minlength=n)[:n]
        return s / np.maximum(c, 1), c

    on_kx, _ = ring_mean(np.abs(y) <= AXIS_HALF_WIDTH)
    on_ky, _ = ring_mean(np.abs(x) <= AXIS_HALF_WIDTH)
    around, count = ring_mean((np.abs(x) > OFF_AXIS_MARGIN) & (np.abs(y) > OFF_AXIS_MARGIN))
    radii = np.arange(n)
    keep = radii >= int(np.argmax(count >= 8))      # rings with enough off-axis bins for an average
    b = np.maximum(around[keep], 1e-300)
    return radii[keep], on_kx[keep] / b, on_ky[keep] / b


def _check_size(img, name) -> None:
    shape = (img[0] if isinstance(img, (list, tuple)) else img).shape
    if min(shape[:2]) < 64:
        raise ValueError(f"{name} needs an image of at least 64 pixels a side, got {shape[1]} x {shape[0]}")


def axis_peak(img) -> Dict[str, object]:
    """The strongest axis-aligned peak of ``img``'s spectrum.

    Returns ``{'peak': max over r and both axes of q, 'radius': its r, 'axis': 'kx' or 'ky'}`` with q as
    :func:`axis_profile` (an axis's energy at r over the radial average around it). Hairs placed at random
    stay below about 5 (the largest of some 250 noisy ratios); a lattice's pitch stands well above.
    """
    _check_size(img, "axis_peak")
    radii, qx, qy = axis_profile(img)
    i, j = int(np.argmax(qx)), int(np.argmax(qy))
    if qx[i] >= qy[j]:
        return {"peak": float(qx[i]), "radius": int(radii[i]), "axis": "kx"}
    return {"peak": float(qy[j]), "radius": int(radii[j]), "axis": "ky"}


def _over_own_neighbours(q: np.ndarray) -> np.ndarray:
    """q at each radius over the median of q at the radii 2 to AXIS_NEIGHBOURS away (the window spreads a
    peak over r +- 1): about 1 along a broad ridge, high at a peak of the axis's own."""
    n = len(q)
    out = np.ones(n)
    for i in range(n):
        d = np.abs(np.arange(n) - i)
        out[i] = q[i] / max(float(np.median(q[(d > 1) & (d <= AXIS_NEIGHBOURS)])), 1e-300)
    return out


def lattice_peak(imgs) -> Dict[str, object]:
    """A lattice's peak in the mean spectrum of ``imgs`` (renders of one view with different seeds): the
    largest over radii and both axes of the smaller of two ratios, the axis's energy at r over the radial
    average around it (:func:`axis_profile`) and over the axis's own energy at the radii beside it.

    A lattice's pitch is a peak on an axis at one radius, at the same place whatever the seed, so it is
    high on both. Hairs that all lie one way lift one axis at every radius: a ridge, high against the ring
    but not against its neighbours once the seeds' mean takes its noise out (one image's ridge is a 1-D
    spectrum, noisy enough to reach 10 over its neighbours). Returns ``{'peak', 'radius', 'axis',
    'over_ring', 'over_neighbours'}``.
    """
    _check_size(imgs, "lattice_peak")
    radii, qx, qy = axis_profile(imgs)
    best = None
    for name, q in (("kx", qx), ("ky", qy)):
        local = _over_own_neighbours(q)
        both = np.minimum(q, local)
        i = int(np.argmax(both))
        if best is None or both[i] > best["peak"]:
            best = {"peak": float(both[i]), "radius": int(radii[i]), "axis": name,
                    "over_ring": float(q[i]), "over_neighbours": float(local[i])}
    return best
