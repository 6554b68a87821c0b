"""Built-in test shapes with analytic normals, tangents and UVs.

:func:`uv_sphere` (Y up) and :func:`utah_teapot` (Newell's 32 bicubic Bezier
patches, converted to Y up). Both are pure numpy and fully vectorised.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .meshdata import MeshData
from .tangents import face_normals, orthonormal_frame, vertex_normals

__all__ = ["uv_sphere", "utah_teapot", "read_bpt", "TEAPOT_ASSET"]

#: File name of the bundled teapot patch data (in ``furscene.assets``).
TEAPOT_ASSET = "newell-teapot.bpt"


def uv_sphere(radius=1.0, segments=64, rings=32):
    """Latitude/longitude sphere centred at the origin, axis along +Y.

    The parametrisation is, with ``phi = 2 pi s`` and ``theta = pi t``::

        P(s, t) = r * (sin(theta) cos(phi), -cos(theta), -sin(theta) sin(phi))

    so ``t = 0`` is the south pole ``y = -r`` and ``t = 1`` the north pole
    ``y = +r``; ``s`` runs once around in [0, 1] with the seam column
    duplicated (``s = 0`` and ``s = 1`` are separate vertices at the same
    position) so textures are continuous across it.

    Normals are ``P / r``; tangents are ``normalize(dP/ds) =
    (-sin phi, 0, -cos phi)`` with ``w = +1`` (``cross(n, t)`` is along
    ``dP/dt``). Each pole is ``segments`` coincident vertices, one per
    segment at ``s = (j + 0.5) / segments``, carrying the tangent of that
    meridian (the analytic limit), and the pole rings are triangles, so
    there is no degenerate face and nothing is NaN. Faces are CCW seen from
    outside.

    Parameters
    ----------
    radius : float, optional
        Sphere radius, > 0.
    segments : int, optional
        Number of longitude segments, >= 3.
    rings : int, optional
        Number of latitude bands from pole to pole, >= 2.

    Returns
    -------
    MeshData
        ``(segments + 1) * (rings - 1) + 2 * segments`` vertices and
        ``2 * segments * (rings - 1)`` faces, ``uv_source="mesh"``.
    """
    r = float(radius)
    if not (np.isfinite(r) and r > 0):
        raise ValueError(f"radius must be a finite number > 0, got {radius!r}")
    if int(segments) != segments or segments < 3:
        raise ValueError(f"segments must be an integer >= 3, got {segments!r}")
    if int(rings) != rings or rings < 2:
        raise ValueError(f"rings must be an integer >= 2, got {rings!r}")
    S, R = int(segments), int(rings)

    # Middle rows i = 1 .. R-1, columns j = 0 .. S (seam duplicated).
    s_mid = np.arange(S + 1) / S
    t_mid = np.arange(1, R) / R
    phi = 2.0 * np.pi * s_mid
    cphi, sphi = np.cos(phi), np.sin(phi)
    cphi[S], sphi[S] = cphi[0], sphi[0]  # bit-identical seam
    theta = np.pi * t_mid
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    n_mid = np.stack(np.broadcast_arrays(st * cphi, -ct, -st * sphi), axis=-1).reshape(-1, 3)
    t_tan_mid = np.tile(np.stack([-sphi, np.zeros(S + 1), -cphi], axis=1), (R - 1, 1))
    uv_mid = np.stack(np.broadcast_arrays(s_mid[None, :], t_mid[:, None]), axis=-1).reshape(-1, 2)

    # Poles: one vertex per segment, at the segment's middle longitude.
    s_pole = (np.arange(S) + 0.5) / S
    pphi = 2.0 * np.pi * s_pole
    pole_t = np.stack([-np.sin(pphi), np.zeros(S), -np.cos(pphi)], axis=1)
    south_n = np.tile([0.0, -1.0, 0.0], (S, 1))
    north_n = np.tile([0.0, 1.0, 0.0], (S, 1))

    normals = np.concatenate([south_n, n_mid, north_n])
    tangents3 = np.concatenate([pole_t, t_tan_mid, pole_t])
    uvs = np.concatenate([np.stack([s_pole, np.zeros(S)], 1), uv_mid,
                          np.stack([s_pole, np.ones(S)], 1)])
    positions = r * normals
    tangents = np.concatenate([tangents3, np.ones((len(normals), 1))], axis=1)

    def mid(i, j):  # vertex index of middle row i (1-based ring), column j
        return S + (i - 1) * (S + 1) + j

    j = np.arange(S)
    north0 = S + (R - 1) * (S + 1)
    bottom = np.stack([j, mid(1, j + 1), mid(1, j)], axis=1)
    top = np.stack([mid(R - 1, j), mid(R - 1, j + 1), north0 + j], axis=1)
    quads = []
    if R > 2:
        ii, jj = np.meshgrid(np.arange(1, R - 1), j, indexing="ij")
        ii, jj = ii.ravel(), jj.ravel()
        a, b = mid(ii, jj), mid(ii, jj + 1)
        c, d = mid(ii + 1, jj + 1), mid(ii + 1, jj)
        quads = [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    faces = np.concatenate([bottom, *quads, top]).astype(np.int32)
    return MeshData(positions, normals, tangents, uvs, faces, name="sphere", uv_source="mesh")


# --------------------------------------------------------------------------
# Utah teapot
# --------------------------------------------------------------------------

def _read_asset_text(name):
    from ..io.resources import asset_dir

    path = asset_dir() / name
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"cannot read asset {name!r} in {path.parent}: {exc.strerror}") from None


def read_bpt(text, source="<bpt>"):
    """Parse Bezier-patch text (Newell teapot ``.bpt`` format).

    Format: line 1 the number of patches ``P``; then ``P`` lines of 16
    comma-separated 1-based control-point indices (4 rows of 4,
    row-major); then the number of points ``K``; then ``K`` lines ``x,y,z``.
    Blank lines are ignored.

    Parameters
    ----------
    text : str
        File content.
    source : str, optional
        Name used in error messages.

    Returns
    -------
    (P, 4, 4, 3) ndarray of float64
        Control points per patch, ``[patch, row, column, xyz]``, as in the
        file (no axis conversion).

    Raises
    ------
    ValueError
        On any malformed line, count mismatch or out-of-range index.
    """
    lines = [(i + 1, ln.strip()) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    pos = 0

    def take(what):
        nonlocal pos
        if pos >= len(lines):
            raise ValueError(f"{source}: unexpected end of file, expected {what}")
        item = lines[pos]
        pos += 1
        return item

    def parse_count(what):
        lineno, ln = take(what)
        try:
            value = int(ln)
        except ValueError:
            raise ValueError(f"{source}:{lineno}: expected {what}, got {ln!r}") from None
        if value <= 0:
            raise ValueError(f"{source}:{lineno}: {what} must be > 0, got {value}")
        return value

    n_patches = parse_count("the number of patches")
    index_rows = []
    for _ in range(n_patches):
        lineno, ln = take("a patch line of 16 indices")
        try:
            idx = [int(x) for x in ln.split(",")]
        except ValueError:
            raise ValueError(f"{source}:{lineno}: expected 16 comma-separated integers, got {ln!r}") from None
        if len(idx) != 16:
            raise ValueError(f"{source}:{lineno}: expected 16 control-point indices, got {len(idx)}")
        index_rows.append((lineno, idx))
    n_points = parse_count("the number of control points")
    points = []
    for _ in range(n_points):
        lineno, ln = take("a control point 'x,y,z'")
        try:
            xyz = [float(x) for x in ln.split(",")]
        except ValueError:
            raise ValueError(f"{source}:{lineno}: expected 'x,y,z', got {ln!r}") from None
        if len(xyz) != 3 or not np.isfinite(xyz).all():
            raise ValueError(f"{source}:{lineno}: expected 3 finite coordinates, got {ln!r}")
        points.append(xyz)
    if pos != len(lines):
        lineno, ln = lines[pos]
        raise ValueError(f"{source}:{lineno}: unexpected content after the last control point: {ln!r}")
    for lineno, idx in index_rows:
        bad = [i for i in idx if not 1 <= i <= n_points]
        if bad:
            raise ValueError(f"{source}:{lineno}: control-point index {bad[0]} out of range 1..{n_points}")
    idx = np.array([row for _, row in index_rows], dtype=np.int64) - 1
    return np.array(points, dtype=np.float64)[idx].reshape(n_patches, 4, 4, 3)


def _bernstein(u):
    """Cubic Bernstein basis and its derivative at `u` (k,) -> two (k, 4)."""
    u = np.asarray(u, dtype=np.float64)
    w = 1.0 - u
    b = np.stack([w ** 3, 3 * u * w ** 2, 3 * u ** 2 * w, u ** 3], axis=1)
    db = np.stack([-3 * w ** 2, 3 * w ** 2 - 6 * u * w, 6 * u * w - 3 * u ** 2, 3 * u ** 2], axis=1)
    return b, db


def _eval_patches(cp, u, v):
    """Positions and partials of patches `cp` (P,4,4,3) on the grid u x v.

    Rows of the control grid follow ``u``, columns follow ``v``. Returns
    three (P, len(u), len(v), 3) arrays: P, dP/du, dP/dv.
    """
    bu, dbu = _bernstein(u)
    bv, dbv = _bernstein(v)
    pos = np.einsum("ai,bj,pijk->pabk", bu, bv, cp)
    du = np.einsum("ai,bj,pijk->pabk", dbu, bv, cp)
    dv = np.einsum("ai,bj,pijk->pabk", bu, dbv, cp)
    return pos, du, dv


def _eval_points(cp, u, v):
    """Partials of patch ``cp[p]`` at scattered params, all (k,) -> (k, 3)."""
    bu, dbu = _bernstein(u)
    bv, dbv = _bernstein(v)
    du = np.einsum("ki,kj,kijc->kc", dbu, bv, cp)
    dv = np.einsum("ki,kj,kijc->kc", bu, dbv, cp)
    return du, dv


def _grid_faces(k):
    """Triangles of a (k+1) x (k+1) vertex grid, CCW in the (u, v) plane."""
    a, b = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    a, b = a.ravel(), b.ravel()
    v00 = a * (k + 1) + b
    v10 = v00 + (k + 1)
    v11 = v10 + 1
    v01 = v00 + 1
    return np.concatenate([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)])


def _ray_hits(origins, dirs, tri):
    """Number of triangles `tri` (T,3,3) hit by each ray at distance > 0.

    Plane intersection plus three edge half-plane tests, all written as
    (k, T) matrix products; each triangle's own winding defines its normal,
    so the count does not depend on orientation.
    """
    v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
    nrm = np.cross(v1 - v0, v2 - v0)                        # (T, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = dirs @ nrm.T                                 # (k, T)
        dist = (np.einsum("tc,tc->t", v0, nrm)[None] - origins @ nrm.T) / denom
        hit = np.isfinite(dist) & (dist > 0)
        for a, b in ((v0, v1), (v1, v2), (v2, v0)):
            m = np.cross(nrm, b - a)                         # inward edge normal
            side = origins @ m.T + dist * (dirs @ m.T) - np.einsum("tc,tc->t", a, m)[None]
            hit &= side >= 0
    return hit.sum(axis=1)


def _outward_flags(cp):
    """For each patch, whether ``cross(dP/du, dP/dv)`` points outward.

    Orientation-free inside test on a coarse tessellation: a point just off
    each of 9 interior triangles of the patch, on the side its parametric
    normal points to, is outside when most of 7 rays in fixed, generic
    directions cross the surface an even number of times (ray parity does
    not depend on how the other patches are oriented). The patch then
    follows the majority of its 9 points. Voting outweighs rays that slip
    through the teapot's openings (lid/body gap, spout tip) or graze an edge.
    """
    k = 7
    g = np.linspace(0.0, 1.0, k + 1)
    pos, _, _ = _eval_patches(cp, g, g)
    n_p = len(cp)
    gf = _grid_faces(k)
    tri = pos.reshape(n_p, -1, 3)[:, gf]                    # (P, F, 3, 3)
    flat = tri.reshape(-1, 3)
    fn, valid = face_normals(flat, np.arange(len(flat)).reshape(-1, 3))
    fn = fn.reshape(n_p, len(gf), 3)
    valid = valid.reshape(n_p, len(gf))
    all_tri = tri.reshape(-1, 3, 3)[valid.ravel()]
    scale = float(np.ptp(flat, axis=0).max())

    a, b = np.meshgrid([1, 3, 5], [1, 3, 5], indexing="ij")
    cells = (a * k + b).ravel()
    sel = np.broadcast_to(cells, (n_p, len(cells)))
    ok = np.take_along_axis(valid, sel, axis=1)
    owner = np.broadcast_to(np.arange(n_p)[:, None], sel.shape)[ok]
    cen = np.take_along_axis(tri, sel[:, :, None, None], axis=1).mean(axis=2)[ok]
    nrm = np.take_along_axis(fn, sel[:, :, None], axis=1)[ok]
    origins = cen + 1e-6 * scale * nrm

    # Fixed generic directions: no axis- or symmetry-plane-aligned rays.
    dirs = np.random.default_rng(20240611).normal(size=(7, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    o = np.repeat(origins, len(dirs), axis=0)
    d = np.tile(dirs, (len(origins), 1))
    even = np.empty(len(o), dtype=bool)
    for i in range(0, len(o), 512):
        even[i:i + 512] = _ray_hits(o[i:i + 512], d[i:i + 512], all_tri) % 2 == 0
    point_out = even.reshape(len(origins), len(dirs)).sum(axis=1) * 2 > len(dirs)
    votes_out = np.bincount(owner, weights=point_out.astype(float), minlength=n_p)
    votes = np.bincount(owner, minlength=n_p)
    return votes_out * 2 > votes


def utah_teapot(subdivisions=10, path=None):
    """Newell's Utah teapot tessellated from its 32 bicubic Bezier patches.

    Reads ``newell-teapot.bpt`` (see :func:`read_bpt`) from the installed
    ``furscene.assets`` package, else from ``assets/`` of the source tree,
    or from `path`. Points are converted from Z up to Y up with
    ``(x, y, z) -> (x, z, -y)`` (a rotation), so the teapot stands on
    ``y = 0`` with the spout towards +X. Original units (height 3.15).

    Geometry is analytic: positions, ``dP/du`` and ``dP/dv`` from the
    Bernstein basis, normal ``cross(dP/du, dP/dv)`` normalised. Each patch's
    orientation is tested with an orientation-free ray-parity inside test
    and patches whose normal points inward get their ``v`` reversed (all 32
    of Newell's patches, as it happens, after the axis change), so every
    normal points outward, every face is CCW seen from outside and every
    patch chart is right-handed (``w = +1``). Where an edge collapses to a
    point (lid knob top, bottom centre) a partial is zero on that edge; the
    partials there are evaluated at the nearest parameter ``1e-5`` inside
    the patch, i.e. the analytic limit up to O(1e-5), never NaN. Triangles
    that collapse to a segment there are dropped.

    UVs: patch ``p`` maps its ``(u, v)`` to::

        s = (p % 8) + u * len_u / (2 L0)
        t = (p // 8) + v * len_v / L0

    where ``len_u`` / ``len_v`` are the patch's mean arc lengths along
    ``u`` / ``v`` and ``L0 = pi * radius`` (radius = bounding-sphere radius
    of the teapot). One unit of t is ``L0`` of surface and one unit of s is
    ``2 L0`` on every patch, as on :func:`uv_sphere` (the fur function
    carries ``2 f`` on s), so the hairs are round and their density roughly
    uniform and equal to the sphere's for a sphere of the same radius, and each patch sits in
    its own unit cell of an 8 x 4 atlas so patches never share UVs.
    Tangents are ``normalize(dP/du)`` (= ``dP/ds`` by the chain rule).
    Vertices on shared patch borders are not merged (each patch keeps its
    own UVs), so fur seams show along patch borders; that is inherent to
    per-patch UVs. The lid and body have Newell's small gaps/overlaps.

    Vertex layout: vertex ``p * (k+1)**2 + a * (k+1) + b`` (``k`` =
    `subdivisions`) is patch ``p`` at ``(u, v) = (a / k, b / k)`` of its
    (possibly ``v``-reversed) parametrisation; vertices used only by the
    dropped collapsed triangles stay in the arrays, unreferenced.

    Parameters
    ----------
    subdivisions : int, optional
        Grid cells per patch side, >= 1.
    path : str or os.PathLike, optional
        Alternative ``.bpt`` file.

    Returns
    -------
    MeshData
        ``name="teapot"``, ``uv_source="mesh"``.
    """
    if int(subdivisions) != subdivisions or subdivisions < 1:
        raise ValueError(f"subdivisions must be an integer >= 1, got {subdivisions!r}")
    k = int(subdivisions)
    if path is None:
        text, source = _read_asset_text(TEAPOT_ASSET), TEAPOT_ASSET
    else:
        source = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ValueError(f"cannot read teapot patches {source!r}: {exc}") from None
    cp = read_bpt(text, source)
    cp = cp[..., [0, 2, 1]] * np.array([1.0, 1.0, -1.0])  # Z up -> Y up
    n_p = len(cp)

    flip = ~_outward_flags(cp)
    cp = np.where(flip[:, None, None, None], cp[:, :, ::-1], cp)

    g = np.linspace(0.0, 1.0, k + 1)
    pos, du, dv = _eval_patches(cp, g, g)                  # (P, k+1, k+1, 3)
    scale = float(np.ptp(pos.reshape(-1, 3), axis=0).max())
    nrm = np.cross(du, dv)
    dul, dvl, nl = (np.linalg.norm(x, axis=-1) for x in (du, dv, nrm))
    degenerate = ~((dul > 1e-9 * scale) & (dvl > 1e-9 * scale) & (nl > 1e-9 * dul * dvl))
    if degenerate.any():
        pi, ai, bi = np.nonzero(degenerate)
        eps = 1e-5
        uu = np.clip(g[ai], eps, 1.0 - eps)
        vv = np.clip(g[bi], eps, 1.0 - eps)
        du2, dv2 = _eval_points(cp[pi], uu, vv)
        du[pi, ai, bi], dv[pi, ai, bi] = du2, dv2
        nrm = np.cross(du, dv)
        nl = np.linalg.norm(nrm, axis=-1)
        dul = np.linalg.norm(du, axis=-1)

    positions = pos.reshape(-1, 3)
    local_faces = _grid_faces(k)
    faces = (np.arange(n_p)[:, None, None] * (k + 1) ** 2 + local_faces[None]).reshape(-1, 3)
    _, valid = face_normals(positions, faces)
    faces = faces[valid]

    nrm = nrm.reshape(-1, 3)
    nl = nl.reshape(-1)
    ok = nl > 1e-12 * scale * scale
    normals = np.zeros_like(nrm)
    normals[ok] = nrm[ok] / nl[ok, None]
    if not ok.all():
        # Not expected for Newell's data; keeps other .bpt files finite.
        normals[~ok] = vertex_normals(positions, faces)[~ok]

    t = du.reshape(-1, 3)
    t = t - normals * np.einsum("ij,ij->i", normals, t)[:, None]
    tl = np.linalg.norm(t, axis=1)
    tok = tl > 1e-9 * np.maximum(dul.reshape(-1), 1e-300)
    tangents3, _ = orthonormal_frame(normals)
    tangents3[tok] = t[tok] / tl[tok, None]
    side = np.einsum("ij,ij->i", np.cross(normals, tangents3), dv.reshape(-1, 3))
    w = np.where(side < 0, -1.0, 1.0)
    tangents = np.concatenate([tangents3, w[:, None]], axis=1)

    # Patch sizes: mean arc length along u (over the v columns) and along v.
    len_u = np.linalg.norm(np.diff(pos, axis=1), axis=-1).sum(axis=1).mean(axis=1)  # (P,)
    len_v = np.linalg.norm(np.diff(pos, axis=2), axis=-1).sum(axis=2).mean(axis=1)  # (P,)
    centre = 0.5 * (positions.min(axis=0) + positions.max(axis=0))
    L0 = np.pi * float(np.linalg.norm(positions - centre, axis=1).max())
    cols, rows = np.arange(n_p) % 8, np.arange(n_p) // 8
    shape = (n_p, k + 1, k + 1)
    # s carries 2 f in the fur function and t carries f: half the UV per
    # unit length along s keeps the hairs round (as on the sphere, whose
    # s spans 2 pi r and t spans pi r)
    s = np.broadcast_to(cols[:, None, None] + g[None, :, None] * (len_u / (2.0 * L0))[:, None, None], shape)
    tt = np.broadcast_to(rows[:, None, None] + g[None, None, :] * (len_v / L0)[:, None, None], shape)
    uvs = np.stack([s, tt], axis=-1).reshape(-1, 2)

    return MeshData(positions, normals, tangents, uvs, faces, name="teapot", uv_source="mesh")
