"""Fur on real assets: the asset's colours, even hair size, no axis lines, no cracks."""
import re

import numpy as np
import pytest
import trimesh
from PIL import Image

from furscene.fur.domain import DOMAIN_ROTATION, fur_value_even, hairs_per_area_solid
from furscene.geometry.loading import load_mesh
from furscene.geometry.meshdata import mesh_fur_space
from furscene.geometry.uvspread import UV_SPREAD_LIMIT, uv_frequency_spread
from furscene.io.resources import shader_dir

from asset_builders import BLUE, RED, checker_box, flat_box, two_part_scene, vertex_colored_sphere
from diagnostics import shell_positions


@pytest.fixture
def gl(gl):
    """The session's renderer, its caches emptied afterwards: these tests build fins and
    colour textures that later tests (which count what a frame built) must not find."""
    yield gl
    gl.resources.delete()


# ------------------------------------------------------------ colour extraction
def test_checker_box_keeps_its_texture_and_uvs(tmp_path):
    path = tmp_path / "checker.glb"
    checker_box().export(path)
    mesh = load_mesh(path)
    assert mesh.has_own_color
    assert mesh.texture is not None and mesh.texture.shape == (64, 64, 3)
    assert tuple(mesh.texture[5, 5]) == RED and tuple(mesh.texture[5, 60]) == BLUE
    np.testing.assert_allclose(mesh.color_uvs, mesh.uvs)


def test_vertex_colours_become_linear_per_vertex_factors():
    mesh = load_mesh(vertex_colored_sphere())
    up = mesh.positions[:, 1] > 0
    np.testing.assert_allclose(mesh.colors[up][0], (np.array(RED) / 255.0) ** 2.2)
    np.testing.assert_allclose(mesh.colors[~up][0], (np.array(BLUE) / 255.0) ** 2.2)
    assert mesh.texture is None


def test_each_part_keeps_its_material(tmp_path):
    path = tmp_path / "two.glb"
    two_part_scene().export(path)
    mesh = load_mesh(path)
    left = mesh.positions[:, 0] < 0
    # glTF base colour factors are linear: kept as they are
    np.testing.assert_allclose(mesh.colors[left], np.tile(np.array(RED) / 255.0, (left.sum(), 1)), atol=1e-6)
    np.testing.assert_allclose(mesh.colors[~left], np.tile(np.array(BLUE) / 255.0, ((~left).sum(), 1)),
                               atol=1e-6)


def test_two_textured_parts_are_packed_into_one_atlas():
    scene = trimesh.Scene()
    a, b = checker_box(), checker_box()
    b.visual.material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=Image.new("RGB", (32, 32), (0, 200, 0)))
    scene.add_geometry(a)
    scene.add_geometry(b, transform=trimesh.transformations.translation_matrix([2, 0, 0]))
    mesh = load_mesh(scene)
    h, w = mesh.texture.shape[:2]
    assert w == 64 and h > 64 + 32
    # every vertex of the second part samples the green tile
    right = mesh.positions[:, 0] > 1
    rows = np.clip(((1.0 - mesh.color_uvs[right, 1]) * h).astype(int), 0, h - 1)
    cols = np.clip((mesh.color_uvs[right, 0] * w).astype(int), 0, w - 1)
    assert (mesh.texture[rows, cols, 1] == 200).all()


def test_a_mesh_without_colour_has_none():
    mesh = load_mesh(trimesh.creation.icosphere())
    assert not mesh.has_own_color and mesh.colors is None and mesh.texture is None
    assert not load_mesh("sphere").has_own_color


# ------------------------------------------------------------ hard edges
def _flat(mesh):
    return trimesh.Trimesh(mesh.vertices[mesh.faces].reshape(-1, 3),
                           np.arange(3 * len(mesh.faces)).reshape(-1, 3), process=False)


def test_offset_normals_agree_at_a_location_and_keep_the_fur_length():
    mesh = load_mesh(_flat(trimesh.creation.box()))
    off = mesh.offset_normals
    corner = np.all(np.isclose(mesh.positions, 0.5), axis=1)
    np.testing.assert_allclose(off[corner, :3], np.tile(np.ones(3) / np.sqrt(3), (corner.sum(), 1)))
    np.testing.assert_allclose(off[corner, 3], np.sqrt(3))
    # every vertex's shell moves a full fur length along its own face's normal
    along = np.einsum("ij,ij->i", off[:, :3] * off[:, 3:], mesh.normals)
    np.testing.assert_allclose(along, 1.0)


def test_offset_normals_leave_smooth_meshes_alone():
    mesh = load_mesh("teapot")
    sphere = load_mesh(trimesh.creation.icosphere())
    np.testing.assert_array_equal(sphere.offset_normals[:, :3], sphere.normals)
    np.testing.assert_array_equal(sphere.offset_normals[:, 3], 1.0)
    # the teapot's patch borders split vertices: only those move
    moved = np.any(mesh.offset_normals[:, :3] != mesh.normals, axis=1)
    assert 0 < moved.mean() < 0.3


# ------------------------------------------------------------ the even domain
def test_glsl_domain_rotation_is_the_python_one():
    text = (shader_dir() / "fur_domain_pars.glsl").read_text()
    body = re.search(r"mat3\(([^;]*)\);", text).group(1)
    numbers = np.array([float(v) for v in re.findall(r"-?\d+\.\d+", body)])
    # GLSL's mat3 takes columns: the transpose of the row-major Python matrix
    np.testing.assert_allclose(numbers.reshape(3, 3).T, DOMAIN_ROTATION, atol=1e-10)


def test_domain_rotation_is_a_rotation_off_the_axes():
    np.testing.assert_allclose(DOMAIN_ROTATION @ DOMAIN_ROTATION.T, np.eye(3), atol=1e-9)
    assert np.linalg.det(DOMAIN_ROTATION) > 0
    # no lattice direction within 45 degrees of a coordinate axis
    assert np.abs(DOMAIN_ROTATION).max() < np.cos(np.radians(45))


def test_even_value_gradient_matches_finite_differences():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(50, 3)) * 0.3
    f = 40.0
    x, g = fur_value_even(q, f)
    eps = 1e-6
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = eps
        num = (fur_value_even(q + dq, f)[0] - fur_value_even(q - dq, f)[0]) / (2 * eps)
        ok = np.abs(x) > 1e-3  # |S| has a kink at S = 0
        np.testing.assert_allclose(num[ok] / (f / np.pi), g[ok, k], atol=1e-5)


def test_axis_faces_of_the_even_domain_have_typical_hair_density():
    # the unrotated lattice on an axis face has the most hairs of any orientation;
    # turned, the axis faces sit in the middle of the range
    dens = [hairs_per_area_solid(n, periods=16) for n in np.eye(3)]
    spread = [hairs_per_area_solid(n, periods=16) for n in ((1, 1, 1), (1, 2, 3), (0, 1, 1))]
    assert max(dens) < 1.8 and min(dens) > 1.2, dens
    assert max(spread) < 2.1 and min(spread) > 1.0, spread


# ------------------------------------------------------------ auto: when UVs distort the fur
def test_designed_uvs_are_even_and_kept():
    for name in ("sphere", "teapot"):
        mesh = load_mesh(name)
        assert mesh.uv_spread <= UV_SPREAD_LIMIT, (name, mesh.uv_spread)
        assert mesh_fur_space(mesh) == "uv"


def test_an_atlas_with_charts_of_different_scale_gets_the_even_domain():
    box, uv = flat_box()
    # two faces' charts are 5 x smaller in UV than the others: their hairs would be 5 x bigger
    uv = uv.copy()
    uv[:8] *= 0.2
    box.visual = trimesh.visual.TextureVisuals(uv=uv)
    mesh = load_mesh(box)
    assert mesh.uv_source == "mesh"
    assert uv_frequency_spread(mesh.positions, mesh.uvs, mesh.faces) > UV_SPREAD_LIMIT
    assert mesh_fur_space(mesh) == "solid"
    assert mesh_fur_space(mesh, "uv") == "uv"  # asked for: kept


# ------------------------------------------------------------ renders
def _head_on_scene(mesh, params, eye=(0.0, 0.0, 3.2), size=160):
    import pyrender

    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    add_fur(scene, mesh, params)
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(30.0), aspectRatio=1.0),
              pose=look_at(np.asarray(eye, float), np.zeros(3)), name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0),
              pose=look_at(np.asarray(eye, float) + (1.0, 1.5, 0.0), np.zeros(3)), name="light")
    return scene


def _line_strength(gray):
    """Share of the pixel variance in the row means and in the column means: straight
    rows (or columns) of hairs put a large share there, an isotropic pattern a small one."""
    r = gray - gray.mean()
    return float(r.mean(axis=1).var() / r.var()), float(r.mean(axis=0).var() / r.var())


def test_no_axis_lines_on_an_axis_aligned_box_with_noise(gl):
    from furscene.fur.params import FurParams
    box = trimesh.creation.box().subdivide().subdivide().subdivide()
    mesh = load_mesh(trimesh.Trimesh(box.vertices, box.faces, process=False))
    assert mesh_fur_space(mesh) == "solid"
    gl.resize(160, 160)
    img = gl.render_rgba(_head_on_scene(mesh, FurParams(noise=True, layers=16)))
    face = img[45:115, 45:115, :3].mean(axis=2)  # inside the +z face
    rows, cols = _line_strength(face)
    # measured: rows 0.24 before the domain was turned off the axes (and its jitter taken from
    # the blended sample), 0.05 after
    assert rows < 0.1 and cols < 0.1, (rows, cols)


def _cad_part():
    """A flat-shaded cylinder: every vertex split, hard rims and facet edges (a CAD export)."""
    return _flat(trimesh.creation.cylinder(radius=0.6, height=1.0, sections=12))


@pytest.mark.parametrize("make", [lambda: flat_box(subdiv=2)[0], _cad_part], ids=["flat box", "CAD part"])
@pytest.mark.parametrize("wind", [False, True])
def test_shells_stay_closed_along_hard_edges(gl, make, wind):
    from furscene.fur.params import FurParams
    from furscene.geometry.offsets import location_groups
    from furscene.render.scene import default_scene
    mesh = load_mesh(make())
    assert mesh.hard_edges
    # bent (the wind and the default lean) the shells must stay closed; straight (no wind, no lean)
    # each face's shell must also keep its full height
    params = FurParams(layers=4, wind=wind, length=0.1, lean=FurParams().lean if wind else 0.0)
    scene, fur = default_scene(mesh, params, 64, 48)
    pos = shell_positions(gl, scene, fur).astype(float)
    group = location_groups(mesh.positions)
    top = pos[-1]
    # every copy of a location sits where the location's first copy sits: no crack
    first = np.full(group.max() + 1, -1)
    first[group[::-1]] = np.arange(len(group))[::-1]
    gap = np.linalg.norm(top - top[first[group]], axis=1).max()
    length = fur.length_object
    assert gap < 1e-4 * length, f"shells of neighbouring faces {gap / length:.3f} fur lengths apart"
    if not wind:
        # and every face's shell keeps at least the full height above its own face (a box's
        # corners exactly; where more than three faces meet the mitre is the smallest that
        # does it for all, so some get a little more)
        height = np.einsum("ij,ij->i", top - pos[0], mesh.normals) / (0.75 * length)
        assert height.min() > 1.0 - 1e-4 and height.max() < 1.2, (height.min(), height.max())


def _window(img, x, y, r=6):
    """Mean RGB of a (2r)^2 window around pixel column x, row y."""
    return img[y - r:y + r, x - r:x + r, :3].reshape(-1, 3).mean(axis=0)


def _is(rgb, want):
    """The channel `want` ('red', 'blue', 'green') clearly dominates the others."""
    k = {"red": 0, "green": 1, "blue": 2}[want]
    others = np.delete(rgb, k)
    return rgb[k] > 1.5 * others.max()


def test_checker_box_renders_red_and_blue_fur_in_the_right_places(gl, tmp_path):
    from furscene.fur.params import FurParams
    path = tmp_path / "checker.glb"
    checker_box(subdiv=2).export(path)
    mesh = load_mesh(path)
    gl.resize(160, 160)
    img = gl.render_rgba(_head_on_scene(mesh, FurParams()))
    # the +z face seen head-on: texture's top-left quadrant (red) at the top left
    for (x, y), want in (((52, 52), "red"), ((108, 52), "blue"), ((52, 108), "blue"), ((108, 108), "red")):
        rgb = _window(img, x, y)
        assert _is(rgb, want), (x, y, want, rgb)


def test_color_from_params_ignores_the_asset_and_binds_nothing(gl):
    from furscene.fur.params import FurParams
    from furscene.render.variant import shader_defines
    mesh = load_mesh(checker_box(subdiv=2))
    params = FurParams(color_from="params")
    defines = shader_defines(params, mesh_fur_space(mesh), skin=False, mesh=mesh)
    assert not {"FUR_COLOR_VERTEX", "FUR_COLOR_TEXTURE"} & set(defines)
    assert "FUR_COLOR_TEXTURE" in shader_defines(FurParams(), "uv", skin=False, mesh=mesh)
    gl.resources.colors.clear()
    gl.resize(160, 160)
    img = gl.render_rgba(_head_on_scene(mesh, params))
    assert len(gl.resources.colors) == 0  # no colour texture uploaded, so none bound
    rgb = _window(img, 52, 52)
    assert np.ptp(rgb) < 0.02 * rgb.max(), rgb  # the params' grey


def test_vertex_coloured_mesh_renders_its_colours(gl):
    from furscene.fur.params import FurParams
    mesh = load_mesh(vertex_colored_sphere())
    gl.resize(160, 160)
    img = gl.render_rgba(_head_on_scene(mesh, FurParams(specular=0.0), eye=(0.0, 0.0, 4.0)))
    assert _is(_window(img, 80, 50), "red") and _is(_window(img, 80, 110), "blue")


def test_textured_gltf_with_an_atlas_renders_each_chart_in_its_colour(gl, tmp_path):
    from furscene.fur.params import FurParams
    tiles = [(220, 30, 30), (30, 200, 30), (30, 30, 220), (220, 30, 30), (30, 200, 30), (30, 30, 220)]
    atlas = np.zeros((64, 96, 3), np.uint8)
    box, uv = flat_box(subdiv=2)
    uv = uv.copy()
    per_face = len(uv) // 6
    for i, col in enumerate(tiles):
        r, c = divmod(i, 3)
        atlas[r * 32:(r + 1) * 32, c * 32:(c + 1) * 32] = col
        # chart i fills tile (r, c), 2 texels inside its border; image row r is UV v from the top
        tu = (c * 32 + 2 + uv[i * per_face:(i + 1) * per_face, 0] * 28) / 96
        tv = 1.0 - (r * 32 + 2 + (1.0 - uv[i * per_face:(i + 1) * per_face, 1]) * 28) / 64
        uv[i * per_face:(i + 1) * per_face] = np.stack([tu, tv], axis=1)
    box.visual = trimesh.visual.TextureVisuals(
        uv=uv, material=trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(atlas)))
    path = tmp_path / "atlas.glb"
    box.export(path)
    mesh = load_mesh(path)
    gl.resize(160, 160)
    # faces in flat_box order: +x, -x, +y, -y, +z, -z; +z is chart 4 (green), +x chart 0 (red)
    img = gl.render_rgba(_head_on_scene(mesh, FurParams()))
    assert _is(_window(img, 80, 80), "green")
    img = gl.render_rgba(_head_on_scene(mesh, FurParams(), eye=(3.2, 0.0, 0.0)))
    assert _is(_window(img, 80, 80), "red")


def test_obj_colours_come_from_its_mtl_and_only_from_it(tmp_path):
    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
    # UVs and no material: trimesh makes one up (grey diffuse, 2 x 2 image); it is not the file's
    (tmp_path / "bare.obj").write_text(tri + "f 1/1 2/2 3/3\n")
    assert not load_mesh(tmp_path / "bare.obj").has_own_color
    Image.new("RGB", (8, 8), (0, 255, 0)).save(tmp_path / "tex.png")
    (tmp_path / "m.mtl").write_text("newmtl a\nKd 1 0 0\nmap_Kd tex.png\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\n" + tri + "usemtl a\nf 1/1 2/2 3/3\n")
    mesh = load_mesh(tmp_path / "m.obj")
    assert tuple(mesh.texture[0, 0]) == (0, 255, 0)
    np.testing.assert_allclose(mesh.colors[0], (1.0, 0.0, 0.0))  # Kd times the texture


def test_spots_texture_atlas_gets_the_even_domain():
    from conftest import shared_mesh
    mesh = load_mesh(shared_mesh("spot.obj"))
    # measured 0.544 (docs/measure_spacing.md): its charts size the hairs unevenly
    assert mesh.uv_spread > UV_SPREAD_LIMIT
    assert mesh_fur_space(mesh) == "solid"


def test_fin_vertices_sit_on_the_mesh_vertices_fin_vertex_ids_names():
    from furscene.geometry.fins import fin_geometry
    from furscene.render.asset import fin_vertex_ids
    for mesh in (load_mesh(checker_box(subdiv=1)), load_mesh("teapot")):
        vid = fin_vertex_ids(mesh)
        fins = fin_geometry(mesh)
        # fin_geometry may keep float32 or float64: compare at float32's precision
        np.testing.assert_allclose(mesh.positions[vid], fins.positions, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(mesh.uvs[vid], fins.uvs, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("draw", ["instanced", "march"])
def test_fins_and_the_march_take_the_asset_colour_too(gl, draw):
    from furscene.fur.params import FurParams
    mesh = load_mesh(checker_box(subdiv=2))
    gl.resize(160, 160)
    # the report's pattern: a fin cuts the strands whose roots lie within a hair's radius of its
    # edge, and this box's edges lie on its UV square's border, between strand cells (no hair)
    plain = gl.render_rgba(_head_on_scene(mesh, FurParams(draw=draw, pattern="report")))
    params = FurParams(draw=draw, silhouette="fins", pattern="report")
    img = gl.render_rgba(_head_on_scene(mesh, params))
    assert np.isfinite(img).all()
    for (x, y), want in (((52, 52), "red"), ((108, 52), "blue")):
        assert _is(_window(img, x, y), want) and _is(_window(plain, x, y), want)
    if draw == "instanced":
        # the fins stand on the outline (seen head-on: the box's side faces' edges); where
        # they change the image it is coloured, not grey (measured: 0.73 of those pixels,
        # 0.46 with grey fins; the march's outer shell covers its fins more, 0.77 vs 0.69)
        rim = np.abs(img - plain)[:, :, :3].sum(axis=2) > 0.05
        changed = img[rim, :3]
        assert rim.sum() > 50
        share = (changed.max(axis=1) > 1.5 * np.median(changed, axis=1)).mean()
        assert share > 0.6, share


_STRESS_MESHES = {
    "checker box": lambda: checker_box(subdiv=1),
    "vertex colours": vertex_colored_sphere,
    "two parts": two_part_scene,
    "CAD part": _cad_part,
    "one-texel texture": lambda: _one_texel_box(),
}
_STRESS_PARAMS = {
    "default": {},
    "march aa": {"draw": "march", "aa": True},
    "fins wind": {"silhouette": "fins", "wind_strength": 50.0},
    "volume 128": {"opacity": "volume", "layers": 128},
    "black tips": {"tip_color": (0.0, 0.0, 0.0), "base_color": (1.0, 1.0, 1.0)},
}


def _one_texel_box():
    box, uv = flat_box()
    box.visual = trimesh.visual.TextureVisuals(
        uv=uv * 1e3, material=trimesh.visual.material.PBRMaterial(baseColorTexture=Image.new("RGB", (1, 1), (9, 250, 3))))
    return box


@pytest.mark.parametrize("pname", list(_STRESS_PARAMS))
@pytest.mark.parametrize("mname", list(_STRESS_MESHES))
def test_coloured_and_hard_edged_meshes_render_finite(gl, mname, pname):
    from furscene.fur.params import FurParams
    from furscene.render.scene import default_scene
    mesh = load_mesh(_STRESS_MESHES[mname]())
    assert mesh.has_own_color or mesh.hard_edges
    gl.resize(64, 48)
    scene, _ = default_scene(mesh, FurParams(**_STRESS_PARAMS[pname]), 64, 48)
    img = gl.render_rgba(scene)
    assert np.isfinite(img).all() and img.min() >= 0.0 and img.max() <= 1.0
    assert img[..., 3].max() > 0.5  # something was drawn
