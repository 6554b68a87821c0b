"""Robust per-vertex normals and MikkTSpace-style tangent frames (pure numpy).

Every function here is vectorised over faces/vertices and never returns NaN:
degenerate faces contribute nothing, and vertices left without a usable
direction get a documented finite fallback.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "vertex_curvature",
    "face_normals",
    "corner_angles",
    "vertex_normals",
    "vertex_tangents",
    "corner_tangents",
    "corner_tangents_by_block",
    "orthonormal_frame",
]

# A triangle is degenerate when twice its area is below this fraction of its
# longest edge squared (height < 1e-10 * length): its normal would be noise.
_AREA_REL_EPS = 1e-10
# Same test for the UV triangle; looser because UVs often come from float32.
_UV_REL_EPS = 1e-9
# An accumulated direction is unusable when it has cancelled to below this
# fraction of the total weight that went into it.
_CANCEL_REL_EPS = 1e-6
# Rounds of neighbour-to-neighbour propagation for vertices without normals.
_NEIGHBOUR_ROUNDS = 16
FACE_CHUNK = 1 << 15
"""Faces per block of the per-face work, so its float64 temporaries (~750 bytes a face) stay near
25 MB for any mesh size. The blocks add into the per-vertex sums in face order (``np.add.at``, as
``np.bincount`` does), so normals and tangents are bit-identical to one block of every face."""


def _chunks(m):
    """Slices of ``range(m)`` of at most :data:`FACE_CHUNK` faces (one empty slice for m = 0)."""
    return [slice(a, min(a + FACE_CHUNK, m)) for a in range(0, max(m, 1), FACE_CHUNK)]


def _check_positions(positions, name="positions"):
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (n, 3), got {p.shape}")
    return p


def _check_faces(faces, n):
    f = np.asarray(faces)
    if f.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"faces: expected an integer array, got dtype {f.dtype}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces: expected shape (m, 3), got {f.shape}")
    f = f.astype(np.int64, copy=False)
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= n:
        raise ValueError(f"faces: index out of range [0, {n}): min {lo}, max {hi}")
    return f


def _norm(v):
    return np.sqrt(np.einsum("...i,...i->...", v, v))


def _add_rows(out, index, values):
    """``out[index[k]] += values[k]`` in order of k (O(len(index)), unlike a bincount of length n)."""
    for axis in range(values.shape[1]):
        np.add.at(out[:, axis], index, values[:, axis])


def _scatter_add(index, values, n):
    """Sum rows of `values` (k, d) into an (n, d) array at rows `index` (k,)."""
    out = np.empty((n, values.shape[1]), dtype=np.float64)
    for axis in range(values.shape[1]):
        out[:, axis] = np.bincount(index, weights=values[:, axis], minlength=n)
    return out


def _face_geometry(p, f):
    """Edge vectors, raw cross product, validity mask of each face."""
    tri = p[f]  # (m, 3, 3)
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    e3 = tri[:, 2] - tri[:, 1]
    with np.errstate(invalid="ignore", over="ignore"):
        cross = np.cross(e1, e2)
        clen = _norm(cross)
        lmax2 = np.maximum(np.maximum(np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e2, e2)),
                           np.einsum("ij,ij->i", e3, e3))
        valid = np.isfinite(tri).all(axis=(1, 2)) & np.isfinite(clen) & (lmax2 > 0) \
            & (clen > _AREA_REL_EPS * lmax2)
    return tri, cross, clen, valid


def face_normals(positions, faces):
    """Unit normal of every triangle, with a mask of the non-degenerate ones.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    faces : (m, 3) array_like of int
        Triangles, counter-clockwise seen from the front.

    Returns
    -------
    normals : (m, 3) ndarray of float64
        ``normalize(cross(p1 - p0, p2 - p0))``; zeros for degenerate faces.
    valid : (m,) ndarray of bool
        False for faces with zero (or numerically negligible) area or
        non-finite vertex positions.
    """
    p = _check_positions(positions)
    f = _check_faces(faces, len(p))
    normals = np.zeros((len(f), 3), dtype=np.float64)
    valid = np.zeros(len(f), dtype=bool)
    for s in _chunks(len(f)):
        _, cross, clen, ok = _face_geometry(p, f[s])
        normals[s][ok] = cross[ok] / clen[ok, None]
        valid[s] = ok
    return normals, valid


def corner_angles(positions, faces):
    """Interior angle of every triangle corner.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    faces : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    (m, 3) ndarray of float64
        Angle in radians at ``faces[:, k]``; 0 for degenerate faces.
    """
    p = _check_positions(positions)
    f = _check_faces(faces, len(p))
    tri, _, _, valid = _face_geometry(p, f)
    return _corner_angles(tri, valid)


def _corner_angles(tri, valid):
    a = np.roll(tri, -1, axis=1) - tri  # edge to next corner
    b = np.roll(tri, -2, axis=1) - tri  # edge to previous corner
    with np.errstate(invalid="ignore", over="ignore"):
        ang = np.arctan2(_norm(np.cross(a, b)), np.einsum("mki,mki->mk", a, b))
    return np.where(valid[:, None] & np.isfinite(ang), ang, 0.0)


def _centre_directions(p):
    """Unit direction of each vertex from the bounding-box centre, +Z fallback."""
    out = np.zeros_like(p)
    out[:, 2] = 1.0
    finite = np.isfinite(p).all(axis=1)
    if finite.any():
        q = p[finite]
        lo, hi = q.min(axis=0), q.max(axis=0)
        d = q - 0.5 * (lo + hi)
        dlen = _norm(d)
        scale = float(np.max(hi - lo))
        ok = dlen > 1e-12 * scale if scale > 0 else np.zeros(len(q), dtype=bool)
        sub = out[finite]
        sub[ok] = d[ok] / dlen[ok, None]
        out[finite] = sub
    return out


def vertex_normals(positions, faces):
    """Angle-weighted vertex normals that are always finite and unit length.

    Each valid face adds its unit normal weighted by the corner angle at the
    vertex (Thurmer & Wuthrich 1998), which is independent of how a surface
    is split into triangles. Degenerate faces (zero area, non-finite) add
    nothing.

    A vertex with no usable sum (isolated, only degenerate faces, or
    cancelling opposite faces) falls back, in order, to the average normal
    of its edge neighbours (propagated over up to 16 rings), then to the
    direction from the bounding-box centre, then to +Z.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    faces : (m, 3) array_like of int
        Triangles, counter-clockwise seen from the front.

    Returns
    -------
    (n, 3) ndarray of float64
        Unit normals.
    """
    p = _check_positions(positions)
    n = len(p)
    f = _check_faces(faces, n)
    acc = np.zeros((n, 3), dtype=np.float64)
    wsum = np.zeros(n, dtype=np.float64)
    for s in _chunks(len(f)):
        fs = f[s]
        tri, cross, clen, valid = _face_geometry(p, fs)
        fn = np.zeros((len(fs), 3), dtype=np.float64)
        fn[valid] = cross[valid] / clen[valid, None]
        w = _corner_angles(tri, valid)  # (m, 3)
        idx = fs.ravel()
        _add_rows(acc, idx, (w[:, :, None] * fn[:, None, :]).reshape(-1, 3))
        np.add.at(wsum, idx, w.ravel())
    alen = _norm(acc)
    good = (wsum > 0) & (alen > _CANCEL_REL_EPS * wsum)
    normals = np.zeros((n, 3), dtype=np.float64)
    normals[good] = acc[good] / alen[good, None]

    if not good.all() and len(f):
        # Directed edges in both directions, including degenerate faces:
        # they still tell which vertices are next to each other.
        src = np.concatenate([f[:, 0], f[:, 1], f[:, 2], f[:, 1], f[:, 2], f[:, 0]])
        dst = np.concatenate([f[:, 1], f[:, 2], f[:, 0], f[:, 0], f[:, 1], f[:, 2]])
        for _ in range(_NEIGHBOUR_ROUNDS):
            bad = ~good
            sel = good[src] & bad[dst]
            if not sel.any():
                break
            s = _scatter_add(dst[sel], normals[src[sel]], n)
            cnt = np.bincount(dst[sel], minlength=n)
            slen = _norm(s)
            new = bad & (cnt > 0) & (slen > _CANCEL_REL_EPS * np.maximum(cnt, 1))
            if not new.any():
                break
            normals[new] = s[new] / slen[new, None]
            good = good | new
    if not good.all():
        normals[~good] = _centre_directions(p)[~good]
    return normals


def orthonormal_frame(normals):
    """Tangent and binormal completing each normal to a right-handed basis.

    Uses the branchless construction of Duff et al. 2017, "Building an
    Orthonormal Basis, Revisited" (JCGT 6(1)), which is continuous except
    across the ``z = 0`` sign switch and stable for every direction,
    including ``n = (0, 0, -1)``.

    Parameters
    ----------
    normals : (n, 3) array_like of float
        Normals; they are normalised first and must be finite and non-zero.

    Returns
    -------
    tangents : (n, 3) ndarray of float64
        Unit vectors orthogonal to the normals.
    binormals : (n, 3) ndarray of float64
        ``cross(n, t)``, so the frame has handedness ``w = +1``.

    Raises
    ------
    ValueError
        If a normal is zero or not finite.
    """
    nrm = _unit_normals(normals)
    x, y, z = nrm[:, 0], nrm[:, 1], nrm[:, 2]
    sign = np.copysign(1.0, z)
    a = -1.0 / (sign + z)
    b = x * y * a
    t = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=1)
    bn = np.stack([b, sign + y * y * a, -y], axis=1)
    return t, bn


def _unit_normals(normals):
    nrm = _check_positions(normals, name="normals")
    nlen = _norm(nrm)
    bad = ~(np.isfinite(nlen) & (nlen > 0))
    if bad.any():
        raise ValueError(f"normals: {int(bad.sum())} are zero or non-finite (first at row {int(np.argmax(bad))})")
    return nrm / nlen[:, None]


def vertex_tangents(positions, normals, uvs, faces):
    """MikkTSpace-style per-vertex tangent frames from texture coordinates.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    normals : (n, 3) array_like of float
        Vertex normals (normalised here; must be finite and non-zero).
    uvs : (n, 2) array_like of float
        Texture coordinates ``(s, t)``.
    faces : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    (n, 4) ndarray of float64
        ``xyz`` unit tangent along increasing ``s``, orthogonal to the
        normal; ``w`` in {-1, +1} such that ``w * cross(n, t)`` points
        along increasing ``t``.

    See Also
    --------
    corner_tangents : the same from per-corner UVs (for wrapped UVs).
    """
    p = _check_positions(positions)
    f = _check_faces(faces, len(p))
    uv = np.asarray(uvs, dtype=np.float64)
    if uv.ndim != 2 or uv.shape != (len(p), 2):
        raise ValueError(f"uvs: expected shape ({len(p)}, 2), got {uv.shape}")
    return _tangents(p, normals, f, lambda s: uv[f[s]])


def corner_tangents(positions, normals, corner_uvs, faces):
    """Per-vertex tangent frames from UVs given per face corner.

    Like :func:`vertex_tangents`, but each face carries its own three UVs,
    so a face can see a UV seam unwrapped (e.g. ``s = 0.98`` next to
    ``s = 1.02`` instead of ``0.02``) without splitting vertices.

    Per face, the tangent ``dP/ds`` and bitangent ``dP/dt`` are solved from
    the UV triangle. A face whose 3-D triangle is degenerate, or whose UV
    triangle has ``|det|`` below ``1e-9`` of its longest UV edge squared
    (or is not finite), contributes nothing. At every corner the face
    tangent is projected onto the vertex's tangent plane, normalised and
    added with the corner angle as weight; the bitangents are accumulated
    the same way. The sum is Gram-Schmidt-orthogonalised against the normal
    and ``w = sign(dot(cross(n, t), b_sum))`` (+1 when zero). Vertices whose
    tangent is still degenerate get ``orthonormal_frame(n)`` with ``w = +1``.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    normals : (n, 3) array_like of float
        Vertex normals (normalised here; must be finite and non-zero).
    corner_uvs : (m, 3, 2) array_like of float
        UV of each face corner.
    faces : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    (n, 4) ndarray of float64
        Tangent ``xyz`` and handedness ``w``, as in :func:`vertex_tangents`.
    """
    p = _check_positions(positions)
    f = _check_faces(faces, len(p))
    cuv = np.asarray(corner_uvs, dtype=np.float64)
    if cuv.shape != (len(f), 3, 2):
        raise ValueError(f"corner_uvs: expected shape ({len(f)}, 3, 2), got {cuv.shape}")
    return _tangents(p, normals, f, lambda s: cuv[s])


def corner_tangents_by_block(positions, normals, faces, corner_uvs):
    """:func:`corner_tangents` with the corner UVs made per block of faces: ``corner_uvs(s)`` gives the
    (k, 3, 2) UVs of ``faces[s]``, so the (m, 3, 2) array of every corner is never held at once."""
    p = _check_positions(positions)
    f = _check_faces(faces, len(p))

    def block(s):
        cuv = np.asarray(corner_uvs(s), dtype=np.float64)
        if cuv.shape != (len(f[s]), 3, 2):
            raise ValueError(f"corner_uvs: expected shape ({len(f[s])}, 3, 2) for a block, got {cuv.shape}")
        return cuv

    return _tangents(p, normals, f, block)


def _tangents(p, normals, f, corner_uvs):
    """:func:`corner_tangents` with the corner UVs of faces ``f[s]`` given by ``corner_uvs(s)``, per block."""
    n = len(p)
    nrm = _unit_normals(normals)
    if nrm.shape[0] != n:
        raise ValueError(f"normals: expected {n} rows (one per position), got {nrm.shape[0]}")
    acc_t = np.zeros((n, 3), dtype=np.float64)
    acc_b = np.zeros((n, 3), dtype=np.float64)
    wsum = np.zeros(n, dtype=np.float64)
    for s in _chunks(len(f)):
        _accumulate_tangents(p, nrm, f[s], corner_uvs(s), acc_t, acc_b, wsum)

    t = acc_t - nrm * np.einsum("ij,ij->i", nrm, acc_t)[:, None]
    tlen = _norm(t)
    good = (wsum > 0) & (tlen > _CANCEL_REL_EPS * wsum)
    out_t, _ = orthonormal_frame(nrm)
    out_t[good] = t[good] / tlen[good, None]
    out_t -= nrm * np.einsum("ij,ij->i", nrm, out_t)[:, None]
    out_t /= _norm(out_t)[:, None]

    side = np.einsum("ij,ij->i", np.cross(nrm, out_t), acc_b)
    w = np.where(good & (side < 0), -1.0, 1.0)
    return np.concatenate([out_t, w[:, None]], axis=1)


def _accumulate_tangents(p, nrm, f, cuv, acc_t, acc_b, wsum):
    """Add one block of faces' angle-weighted corner tangents and bitangents into the sums."""
    tri, _, _, valid = _face_geometry(p, f)
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    d1 = cuv[:, 1] - cuv[:, 0]
    d2 = cuv[:, 2] - cuv[:, 0]
    d3 = cuv[:, 2] - cuv[:, 1]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        ext2 = np.maximum(np.maximum((d1 * d1).sum(1), (d2 * d2).sum(1)), (d3 * d3).sum(1))
        ok = valid & np.isfinite(det) & np.isfinite(ext2) & (ext2 > 0) \
            & (np.abs(det) > _UV_REL_EPS * ext2)
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        ft = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv[:, None]  # dP/ds
        fb = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv[:, None]  # dP/dt
        ok &= np.isfinite(ft).all(1) & np.isfinite(fb).all(1)
    ft[~ok] = 0.0
    fb[~ok] = 0.0
    ftlen = _norm(ft)
    fblen = _norm(fb)
    ok &= (ftlen > 0) & (fblen > 0)
    fb_unit = np.zeros_like(fb)
    fb_unit[ok] = fb[ok] / fblen[ok, None]
    ang = _corner_angles(tri, valid)  # (m, 3)

    idx = f.ravel()
    nc = nrm[f]  # (m, 3, 3) vertex normal at each corner
    tc = ft[:, None, :] - nc * np.einsum("mki,mi->mk", nc, ft)[:, :, None]
    tclen = _norm(tc)
    cok = ok[:, None] & (tclen > _CANCEL_REL_EPS * ftlen[:, None])
    wc = np.where(cok, ang, 0.0)
    tc_unit = np.where(cok[:, :, None], tc / np.where(cok, tclen, 1.0)[:, :, None], 0.0)
    _add_rows(acc_t, idx, (wc[:, :, None] * tc_unit).reshape(-1, 3))
    _add_rows(acc_b, idx, (wc[:, :, None] * fb_unit[:, None, :]).reshape(-1, 3))
    np.add.at(wsum, idx, wc.ravel())


def vertex_curvature(positions, normals, faces):
    """Mean curvature per vertex from the normal field, (n,) float64 (1 / length).

    Along each edge (i, j) the normal turns by ``(n_j - n_i) . (p_j - p_i) /
    |p_j - p_i|^2`` per unit length (the normal curvature in that
    direction); a vertex takes the mean over its edges. Positive where the
    surface bends away from its normals (a convex sphere of radius R gives
    1/R), negative in hollows, 0 for a vertex without edges. Finite always.
    """
    p = np.asarray(positions, np.float64)
    nrm = np.asarray(normals, np.float64)
    f = np.asarray(faces, np.int64)
    total = np.zeros(len(p))
    count = np.zeros(len(p))
    for s in _chunks(len(f)):
        fs = f[s]
        i = np.concatenate([fs[:, 0], fs[:, 1], fs[:, 2]])
        j = np.concatenate([fs[:, 1], fs[:, 2], fs[:, 0]])
        e = p[j] - p[i]
        l2 = np.einsum("ij,ij->i", e, e)
        ok = l2 > 1e-30
        i, j, e, l2 = i[ok], j[ok], e[ok], l2[ok]
        k = np.einsum("ij,ij->i", nrm[j] - nrm[i], e) / l2
        for a in (i, j):  # each edge counts for both of its ends
            np.add.at(total, a, k)
            np.add.at(count, a, 1.0)
    out = np.where(count > 0, total / np.maximum(count, 1.0), 0.0)
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0)
