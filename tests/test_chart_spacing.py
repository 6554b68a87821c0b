"""Even hair on every UV chart: the same spacing in the world whatever a chart's texel density, and
the same as the solid fur's."""
from __future__ import annotations

import numpy as np
import pytest

from asset_builders import character_like, checker_box
from furscene import load_mesh
from furscene.fur.params import FurParams
from furscene.fur.strands import strand_cells_uv
from furscene.geometry.uvspread import face_uv_frequency, uv_charts
from diagnostics import guard_hairs_resolved


def _chart_frequency(mesh, uvs, p):
    """Per chart, the strand lattice's hairs per unit length in the world (bounding radii): the square
    root of its cells per world area, cells_s cells_t (uv area) / (world area)."""
    cells = strand_cells_uv(p.strand_density)
    labels, count = uv_charts(mesh.positions, mesh.uvs, mesh.faces)
    area, freq = face_uv_frequency(mesh.positions, uvs, mesh.faces)
    world = np.bincount(labels, area, minlength=count) / mesh.radius ** 2
    uva = np.bincount(labels, area * freq ** 2, minlength=count)
    return np.sqrt(cells[0] * cells[1] * uva / world)


def test_every_chart_of_an_atlas_gets_the_same_hair_spacing():
    mesh = load_mesh(character_like())
    p = FurParams()
    before = _chart_frequency(mesh, mesh.uvs, p)
    after = _chart_frequency(mesh, mesh.fur_uvs, p)
    assert before.max() / before.min() > 5.0          # the stand-in is as uneven as a real character's atlas
    # and after each chart's scale the hairs are equally far apart everywhere (bound: 1.3)
    assert after.max() / after.min() < 1.3, after
    # as far apart as the solid fur's (sqrt(density) hairs per bounding radius)
    np.testing.assert_allclose(after, np.sqrt(p.strand_density), rtol=0.25)
    assert np.array_equal(mesh.color_uvs if mesh.texture is not None else mesh.uvs, mesh.uvs)


def test_designed_uvs_are_kept_as_they_are():
    for name in ("sphere", "teapot"):
        mesh = load_mesh(name)
        assert np.array_equal(mesh.fur_uvs, mesh.uvs), name


def test_uv_and_solid_fur_on_a_textured_cube_are_equally_fine(gl, tmp_path):
    path = tmp_path / "cube.glb"
    checker_box(subdiv=2).export(path)
    mesh = load_mesh(path)
    hairs = {space: guard_hairs_resolved(gl, mesh, space) for space in ("uv", "solid")}   # the +z face
    # spacing is one over the square root of the hairs per area; measured: 263 and 250 hairs (a
    # ratio of 1.03); before each chart was scaled to the design's density the uv hairs were ~4 x
    # finer than a pixel's filter keeps (0 resolved)
    assert min(hairs.values()) > 50, hairs
    assert np.sqrt(max(hairs.values()) / min(hairs.values())) <= 1.25, hairs
