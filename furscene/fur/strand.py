"""A strand bent by wind, gravity, combing and lag, in numpy: the same formulas as the shaders.

:func:`bend_offsets` is ``bend_offsets`` of ``shaders/fur_strand_pars.glsl``
(the shape of the bend, for the shells, fins and march); :func:`strand_bend`
and :func:`strand_offset` are those of ``shaders/fur_wind_pars_vertex.glsl``.
furmath and the ground truth place fur with these, the shaders with theirs,
and ``tests/test_fur_model.py`` holds the two together.

Every cause of bending is a *bend vector* (world, radians of tip angle per
unit): the wind's gusting tangential direction, gravity's pull down the surface, the
comb map's direction, the spring's lag. Their sum, projected on the tangent
plane, gives one bend: its direction is where the strand leans and its
length, saturated below :data:`~furscene.fur.constants.THETA_MAX`, the tip
angle. So the causes combine, and every strand keeps its length.
"""
from __future__ import annotations

import numpy as np

import math

from .constants import LEAN_POLE_FADE, THETA_MAX, THETA_SERIES, WIND_MIN_TANGENTIAL

__all__ = ["bend_offsets", "wind_vector", "strand_bend", "strand_offset", "gravity_vector", "GRAVITY_DOWN",
           "lean_strength", "lean_vector", "rest_flow_direction"]

GRAVITY_DOWN = np.array([0.0, -1.0, 0.0])
"""World down (pyrender's world is y-up)."""


def bend_offsets(theta, h, derivative: bool = False):
    """Offsets along the normal and along the bend, in fur lengths, of a strand bent to tip angle theta.

    ``sin(theta h) / theta`` and ``(1 - cos(theta h)) / theta`` (their series
    below :data:`~furscene.fur.constants.THETA_SERIES`). With ``derivative``
    also their derivatives in h, ``cos(theta h)`` and ``sin(theta h)`` (the
    ground truth's Newton steps).
    """
    theta, h = np.broadcast_arrays(np.asarray(theta, float), np.asarray(h, float))
    small = theta < THETA_SERIES
    safe = np.where(small, 1.0, theta)
    a = theta * h
    along_n = np.where(small, h, np.sin(a) / safe)
    along_w = np.where(small, 0.5 * theta * h * h, 2.0 * np.sin(0.5 * a) ** 2 / safe)
    if not derivative:
        return along_n, along_w
    return along_n, along_w, np.where(small, 1.0, np.cos(a)), np.where(small, a, np.sin(a))


def wind_vector(p0, n, wind):
    """The wind's bend vector (n, 3) at base points p0 with unit normals n: gusting strength
    times the wind direction's tangential part; zero with ``wind=None``."""
    n = np.asarray(n, float)
    if wind is None:
        return np.zeros_like(n)
    d = np.asarray(wind["direction"], float)
    wt = d[None, :] - n * (n @ d)[:, None]
    along = (np.asarray(p0, float) - np.asarray(wind["center"], float)) @ d / max(wind["radius"], 1e-30)
    gust = 0.5 + 0.5 * np.sin(wind["phase"] - wind["wavenumber"] * along)
    return (wind["strength"] * gust)[:, None] * wt


def gravity_vector(n, strength, down=GRAVITY_DOWN):
    """Gravity's bend vector (n, 3) at unit normals n: towards ``down`` along the surface, of length
    ``strength (1 - n.down) / 2`` (none hanging, half level, all pointing up: soft hair falls over)."""
    n = np.asarray(n, float)
    d = np.asarray(down, float)
    t = d[None, :] - n * (n @ d)[:, None]
    m = np.linalg.norm(t, axis=1)
    k = np.where(m > WIND_MIN_TANGENTIAL, strength * 0.5 * (1.0 - n @ d) / np.maximum(m, 1e-30), 0.0)
    return k[:, None] * t


def lean_strength(degrees: float) -> float:
    """The bend vector's length whose saturated tip angle, ``THETA_MAX tanh(m / THETA_MAX)``, is ``degrees``."""
    theta = math.radians(float(degrees))
    return THETA_MAX * math.atanh(min(theta / THETA_MAX, 1.0 - 1e-9))


def rest_flow_direction(params, mesh) -> np.ndarray:
    """The default flow's direction (3,) in the object's own axes, unit: ``params.lean_direction``, plus
    ``params.lean_body`` times its length along the mesh's body axis (:meth:`MeshData.body_axis`: an
    elongated body's coat runs from its higher end to its lower, so its back has a direction too)."""
    d = np.asarray(params.lean_direction, float)
    if params.lean_body > 0.0 and mesh is not None:
        d = d + (params.lean_body * float(np.linalg.norm(d))) * mesh.body_axis(d)
    return d / max(float(np.linalg.norm(d)), 1e-300)


def lean_vector(n, strength, direction):
    """The default flow's bend vector (n, 3) at unit normals n (GLSL ``lean_bend``): towards ``direction``
    (unit, world; (3,), or (n, 3): a skinned object's, carried by each vertex's skinning) along the
    surface, of length ``strength`` where the direction's tangential part is at least
    :data:`~furscene.fur.constants.LEAN_POLE_FADE`, fading linearly in it to none at the poles."""
    n = np.asarray(n, float)
    d = np.broadcast_to(np.asarray(direction, float), n.shape)
    t = d - n * np.sum(n * d, axis=1)[:, None]
    return (strength / np.maximum(np.linalg.norm(t, axis=1), LEAN_POLE_FADE))[:, None] * t


def strand_bend(p0, n, wind=None, bend=None):
    """The bend at base points p0 with unit normals n (n, 3): unit tangential direction (n, 3), tip angle (n,).

    ``wind`` as :func:`furscene.fur.furmath.wind_world` gives it (None: no
    wind); ``bend`` the other causes' bend vectors, (3,) or (n, 3), world.
    """
    n = np.asarray(n, float)
    v = wind_vector(p0, n, wind)
    if bend is not None:
        v = v + np.asarray(bend, float)
    vt = v - n * np.sum(n * v, axis=1)[:, None]
    m = np.linalg.norm(vt, axis=1)
    w = np.where(m[:, None] > WIND_MIN_TANGENTIAL, vt / np.maximum(m, 1e-30)[:, None], 0.0)
    return w, THETA_MAX * np.tanh(m / THETA_MAX)


def strand_offset(p0, n, h, length, wind=None, bend=None):
    """Offset of the shell point at height h from its base point, (n, 3).

    Parameters
    ----------
    p0, n : (n, 3) float
        Base points and unit normals (world).
    h : float
        Normalised height in [0, 1].
    length : float or (n,) float
        Fur length L (world); per point where a length map scales it.
    wind : dict, optional
        ``center, radius, direction (unit), strength, phase, wavenumber``;
        None means no wind.
    bend : (3,) or (n, 3) float, optional
        The other bend vectors (gravity, comb, lag), world; None: none.
    """
    n = np.asarray(n, float)
    length = np.asarray(length, float).reshape(-1, 1) if np.ndim(length) else float(length)
    if wind is None and bend is None:
        return length * h * n
    w, theta = strand_bend(np.asarray(p0, float), n, wind, bend)
    along_n, along_w = bend_offsets(theta, h)
    return length * (along_n[:, None] * n + along_w[:, None] * w)
