"""Measure how evenly each fur domain sizes the hairs over real meshes (issue 10).

    python docs/measure_spacing.py > docs/measure_spacing.md

The measure: the fur's world-space frequency on a face is the square root
of its hair density, hairs (local maxima of the fur value x) per unit of
world area. The *spread* is the area-weighted coefficient of variation
(standard deviation / mean) of that frequency over all faces of the mesh.

- UV domain: the UV fur function has exactly 2 hairs per (2 pi)^2 cell of
  its phases (2 f s, f t), so a face's density is proportional to its UV
  area over its world area (furscene.geometry.uvspread).
- Solid domain: a face cuts the 3-D lattice along its plane; the density
  is counted, for the face's normal, on a large sampled plane
  (furscene.fur.domain.hairs_per_area_solid), from a table of 400 normals.

"before" is what fur_space='auto' chose before issue 10 (the mesh's own UVs
whenever it has them, else the axis-aligned lattice), "after" what it
chooses now (the UVs only when their spread is at most UV_SPREAD_LIMIT,
else the turned lattice). Meshes: the built-in sphere and Utah teapot,
Spot (its own texture atlas), and, where the optional `xatlas` package is
installed, Spot and the Stanford bunny unwrapped into xatlas charts (a
stand-in for a textured asset's atlas; the duck glTF and pyrender's fuze
bottle named in the issue are not in this checkout). The bunny has no UVs.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from furscene.fur.domain import DOMAIN_ROTATION, hairs_per_area_solid  # noqa: E402
from furscene.geometry.loading import load_mesh  # noqa: E402
from furscene.geometry.meshdata import mesh_fur_space  # noqa: E402
from furscene.geometry.uvspread import UV_SPREAD_LIMIT, face_uv_frequency, weighted_cv  # noqa: E402

SHARED = ROOT.parent.parent / "shared" / "meshes"
if not SHARED.is_dir():
    SHARED = Path("/work/shared/meshes")


def _fibonacci_hemisphere(n):
    i = np.arange(n) + 0.5
    z = i / n  # z in (0, 1): a plane and its flip cut the lattice alike
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


_TABLES = {}


def _solid_table(rotation):
    key = rotation.tobytes()
    if key not in _TABLES:
        dirs = _fibonacci_hemisphere(400)
        dens = np.array([hairs_per_area_solid(d, rotation, periods=16, seed=k) for k, d in enumerate(dirs)])
        _TABLES[key] = (dirs, dens)
    return _TABLES[key]


def solid_spread(positions, faces, rotation):
    p = positions[faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    ok = area > 0
    n = cross[ok] / (2 * area[ok, None])
    dirs, dens = _solid_table(rotation)
    nearest = np.argmax(np.abs(n @ dirs.T), axis=1)
    return weighted_cv(np.sqrt(dens[nearest]), area[ok])


def uv_spread(positions, uvs, faces):
    area, freq = face_uv_frequency(positions, uvs, faces)
    return weighted_cv(freq, area)


def _xatlas(path):
    import trimesh
    import xatlas
    t = trimesh.load(path, process=False, force="mesh")
    vmap, faces, uvs = xatlas.parametrize(t.vertices, t.faces)
    return load_mesh(trimesh.Trimesh(t.vertices[vmap], faces, process=False,
                                     visual=trimesh.visual.TextureVisuals(uv=uvs)))


def meshes():
    yield "sphere (built-in)", load_mesh("sphere")
    yield "Utah teapot (built-in)", load_mesh("teapot")
    yield "Spot (own atlas)", load_mesh(SHARED / "spot.obj")
    yield "Stanford bunny (no UVs)", load_mesh(SHARED / "stanford-bunny.obj")
    try:
        import xatlas  # noqa: F401
    except ImportError:
        return
    yield "Spot (xatlas charts)", _xatlas(SHARED / "spot.obj")
    yield "Stanford bunny (xatlas charts)", _xatlas(SHARED / "stanford-bunny.obj")


def main():
    print("| mesh | UV spread | before: domain, spread | after: domain, spread |")
    print("| --- | --- | --- | --- |")
    for name, mesh in meshes():
        has_uv = mesh.uv_source == "mesh"
        uvs = uv_spread(mesh.positions, mesh.uvs, mesh.faces) if has_uv else None
        if has_uv:
            before = ("UVs", uvs)
        else:
            before = ("axis lattice", solid_spread(mesh.positions, mesh.faces, np.eye(3)))
        if mesh_fur_space(mesh) == "uv":
            after = ("UVs", uvs)
        else:
            after = ("turned lattice", solid_spread(mesh.positions, mesh.faces, DOMAIN_ROTATION))
        uv_text = f"{uvs:.3f}" if uvs is not None else "-"
        print(f"| {name} | {uv_text} | {before[0]}, {before[1]:.3f} | {after[0]}, {after[1]:.3f} |")
    print()
    print(f"auto keeps a mesh's UVs when their spread is at most {UV_SPREAD_LIMIT}.")


if __name__ == "__main__":
    main()
