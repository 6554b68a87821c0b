"""Small coloured test assets built with trimesh, numpy and Pillow (shared by tests and docs scripts)."""
from __future__ import annotations

import numpy as np
import trimesh
from PIL import Image

RED = (230, 20, 20)
BLUE = (20, 40, 230)


def checker_image(size=64, a=RED, b=BLUE) -> Image.Image:
    """2 x 2 checker: top-left and bottom-right `a`, the others `b` (image rows top down)."""
    img = np.zeros((size, size, 3), np.uint8)
    h = size // 2
    img[:h, :h] = a
    img[h:, h:] = a
    img[:h, h:] = b
    img[h:, :h] = b
    return Image.fromarray(img)


def flat_box(extent=1.0, subdiv=0) -> trimesh.Trimesh:
    """An axis-aligned box whose six faces have their own vertices and UVs spanning [0, 1]^2
    (flat shaded: hard edges), each face cut into (subdiv + 1)^2 quads."""
    k = subdiv + 1
    g = np.linspace(0.0, 1.0, k + 1)
    uu, vv = np.meshgrid(g, g, indexing="xy")
    uv = np.stack([uu.ravel(), vv.ravel()], axis=1)
    quads = []
    for j in range(k):
        for i in range(k):
            a = j * (k + 1) + i
            quads.append([a, a + 1, a + k + 2])
            quads.append([a, a + k + 2, a + k + 1])
    quads = np.array(quads)
    pos, faces, uvs = [], [], []
    h = extent / 2
    # (normal axis, sign): right-handed (u, v) so faces wind outward
    for axis in range(3):
        for sign in (1.0, -1.0):
            u_ax, v_ax = (axis + 1) % 3, (axis + 2) % 3
            p = np.zeros((len(uv), 3))
            p[:, axis] = sign * h
            p[:, u_ax] = (uv[:, 0] - 0.5) * extent * sign
            p[:, v_ax] = (uv[:, 1] - 0.5) * extent
            faces.append(quads + len(pos) * len(uv))
            pos.append(p)
            uvs.append(uv)
    pos = np.concatenate(pos)
    faces = np.concatenate(faces)
    return trimesh.Trimesh(pos, faces, process=False), np.concatenate(uvs)


def checker_box(subdiv=0) -> trimesh.Trimesh:
    """The flat box with a red/blue checker base colour texture (PBR material)."""
    mesh, uv = flat_box(subdiv=subdiv)
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=checker_image())
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    return mesh


def vertex_colored_sphere() -> trimesh.Trimesh:
    """An icosphere, red above y = 0 and blue below (vertex colours)."""
    s = trimesh.creation.icosphere(subdivisions=3)
    colors = np.where(s.vertices[:, 1:2] > 0, [*RED, 255], [*BLUE, 255]).astype(np.uint8)
    s.visual = trimesh.visual.ColorVisuals(s, vertex_colors=colors)
    return s


def two_part_scene() -> trimesh.Scene:
    """Two boxes side by side, each with its own base colour factor (red left, blue right)."""
    scene = trimesh.Scene()
    for dx, col in ((-0.8, RED), (0.8, BLUE)):
        box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
        box = trimesh.Trimesh(box.vertices, box.faces, process=False)
        mat = trimesh.visual.material.PBRMaterial(baseColorFactor=[c / 255 for c in col] + [1.0])
        uv = np.zeros((len(box.vertices), 2))
        box.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
        scene.add_geometry(box, transform=trimesh.transformations.translation_matrix([dx, 0, 0]))
    return scene


def bumpy_sphere(subdiv=3, amplitude=0.18, waves=4.0) -> trimesh.Trimesh:
    """An icosphere with radial bumps and dents (smooth normals, concave parts): a surface the
    one-slab march's local-sphere model does not follow."""
    m = trimesh.creation.icosphere(subdivisions=subdiv)
    v = m.vertices
    bump = np.sin(waves * v[:, 0]) * np.sin(waves * v[:, 1]) * np.sin(waves * v[:, 2])
    return trimesh.Trimesh(v * (1.0 + amplitude * bump)[:, None], m.faces, process=False)


# ---------------------------------------------------------------- stand-ins for published assets
YELLOW = (240, 200, 30)


def duck_like() -> trimesh.Trimesh:
    """A duck's stand-in: a yellow-textured ellipsoid (an orange band on top), PBR, not metallic."""
    s = trimesh.creation.icosphere(subdivisions=4)
    s = trimesh.Trimesh(s.vertices * [1.0, 0.8, 0.7], s.faces, process=False)
    d = s.vertices / np.linalg.norm(s.vertices, axis=1, keepdims=True)
    uv = np.stack([0.5 + 0.5 * np.arctan2(d[:, 2], d[:, 0]) / np.pi, 0.5 + 0.5 * d[:, 1]], 1)
    img = np.zeros((64, 64, 3), np.uint8)
    img[:] = YELLOW
    img[:8] = (250, 120, 20)
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(img), metallicFactor=0.0,
                                              roughnessFactor=1.0)
    s.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    return s


def vertex_colored_box(color=(40, 170, 60)) -> trimesh.Trimesh:
    """A smooth-cornered box in one vertex colour (a CAD-like part coloured per vertex)."""
    b = trimesh.creation.box(extents=(1.4, 1.0, 1.0)).subdivide().subdivide().subdivide()
    v = b.vertices / np.abs(b.vertices).max(axis=1, keepdims=True) * np.array([0.7, 0.5, 0.5])
    b = trimesh.Trimesh(v, b.faces, process=False)
    b.visual = trimesh.visual.ColorVisuals(b, vertex_colors=np.tile([*color, 255], (len(v), 1)).astype(np.uint8))
    return b


def factor_box(factor=(0.75, 0.12, 0.1)) -> trimesh.Trimesh:
    """An icosphere with only a PBR base colour factor (linear), no texture, no vertex colour."""
    s = trimesh.creation.icosphere(subdivisions=3)
    s = trimesh.Trimesh(s.vertices, s.faces, process=False)
    mat = trimesh.visual.material.PBRMaterial(baseColorFactor=[*factor, 1.0], metallicFactor=0.0,
                                              roughnessFactor=1.0)
    s.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(s.vertices), 2)), material=mat)
    return s


MAROON = (110, 15, 30)


def bottle_like(cap_only=False) -> trimesh.Trimesh:
    """A small-parts asset: a bottle (cylinder body) with a cap (a thinner cylinder on top) whose
    texture is one atlas: the cap's chart a small maroon square in a corner, the rest a yellow and
    olive label (so a texture read that strays out of the cap's chart shows as yellow specks).
    ``cap_only``: just the cap (centred), with the whole atlas."""
    size = 512
    img = np.zeros((size, size, 3), np.uint8)
    img[:] = (200, 190, 40)
    img[::16] = (90, 110, 20)                       # olive stripes on the label
    img[:32, :32] = MAROON                          # the cap's chart: the top-left 1/16 x 1/16
    parts = []
    for radius, height, z0, chart in ((0.35, 1.4, -0.7, (0.0, 1.0, 0.0, 1.0)),
                                      (0.16, 0.3, 0.7, (0.004, 0.059, 0.941, 0.996))):
        c = trimesh.creation.cylinder(radius=radius, height=height, sections=32)
        c = trimesh.Trimesh(c.vertices + [0.0, 0.0, z0 + height / 2], c.faces, process=True)
        v = c.vertices
        a = (np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi)) % 1.0
        w = (v[:, 2] - z0) / height
        u0, u1, v0, v1 = chart
        parts.append((c, np.stack([u0 + (u1 - u0) * a, v0 + (v1 - v0) * w], 1)))
    if cap_only:
        parts = [(trimesh.Trimesh(parts[1][0].vertices - [0.0, 0.0, 0.85], parts[1][0].faces, process=False),
                  parts[1][1])]
    verts = np.concatenate([p.vertices for p, _ in parts])
    faces = np.concatenate([p.faces + o for (p, _), o in zip(parts, np.cumsum([0] + [len(p.vertices) for p, _ in parts]))])
    uv = np.concatenate([u for _, u in parts])
    m = trimesh.Trimesh(verts @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]).T, faces, process=False)
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(img), metallicFactor=0.0,
                                              roughnessFactor=1.0)
    m.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    return m


def sphere_with_rod(rod_radius=0.04, rod_length=1.2):
    """A body (an icosphere of radius 1) with a thin leg: a capsule of ``rod_radius`` along +x from
    inside the sphere (fur as long as the body's would bury the leg)."""
    body = trimesh.creation.icosphere(subdivisions=4)
    rod = trimesh.creation.capsule(height=rod_length, radius=rod_radius, count=[24, 24])
    rod.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    rod.apply_translation([0.9 + rod_length / 2, 0.0, 0.0])
    return trimesh.Trimesh(np.concatenate([body.vertices, rod.vertices]),
                           np.concatenate([body.faces, rod.faces + len(body.vertices)]), process=False)


def character_like(head_uv=1.8, side_divisor=3.0):
    """A character's stand-in atlas: a body (a box, each side its own chart at the atlas's scale) and
    a head (a sphere on top) whose chart spans ``head_uv`` units of UV (1.8: about 6 x the body's
    texel density), two sides ``side_divisor`` x less dense than the others."""
    body, uv = flat_box(extent=1.0, subdiv=2)
    uv = uv.copy() * 0.3
    per_face = len(uv) // 6
    uv[:2 * per_face] /= side_divisor                  # two sides less dense
    head = trimesh.creation.uv_sphere(radius=0.3, count=[16, 16])
    d = head.vertices / 0.3
    huv = np.stack([0.5 + 0.5 * np.arctan2(d[:, 2], d[:, 0]) / np.pi, 0.5 + 0.5 * d[:, 1]], 1) * head_uv
    verts = np.concatenate([body.vertices, head.vertices + [0.0, 0.8, 0.0]])
    faces = np.concatenate([body.faces, head.faces + len(body.vertices)])
    m = trimesh.Trimesh(verts, faces, process=False)
    img = np.zeros((64, 64, 3), np.uint8)
    img[:] = (235, 235, 230)                          # a white character (one that turned grey)
    img[:, ::8] = (200, 60, 50)                       # with red stripes
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(img), metallicFactor=0.0,
                                              roughnessFactor=1.0)
    m.visual = trimesh.visual.TextureVisuals(uv=np.concatenate([uv, huv]), material=mat)
    return m


CYAN = (0, 230, 230)


def emissive_box(factor=(1.0, 1.0, 1.0)) -> trimesh.Trimesh:
    """A dull blue box (base colour factor) whose faces each glow cyan in their middle square: an
    emissive texture (black around the square) times ``factor`` (a helmet's glowing ring's stand-in)."""
    mesh, uv = flat_box(subdiv=2)
    img = np.zeros((64, 64, 3), np.uint8)
    img[16:48, 16:48] = CYAN
    mat = trimesh.visual.material.PBRMaterial(baseColorFactor=[0.08, 0.1, 0.3, 1.0], emissiveFactor=list(factor),
                                              emissiveTexture=Image.fromarray(img), metallicFactor=0.0,
                                              roughnessFactor=1.0)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    return mesh


def emissive_box_glb(path, uv_set=1, strength=None, factor=(1.0, 1.0, 1.0), base_texture=False,
                     drop_set=False):
    """:func:`emissive_box` as a GLB whose emissive texture reads TEXCOORD_``uv_set`` (glTF's texCoord,
    which trimesh cannot write: pygltflib sets it), with ``KHR_materials_emissive_strength`` when
    ``strength`` is given. With ``uv_set=1`` the box's TEXCOORD_1 is its faces' [0, 1]^2 and its
    TEXCOORD_0 a fifth of that (the emissive texture's black corner: sampled there, nothing glows).
    ``base_texture``: a grey base colour texture too, on TEXCOORD_0 (two UV sets for one material);
    ``drop_set``: the primitive lacks the TEXCOORD_1 its material reads (an invalid file)."""
    import struct

    import pygltflib
    mesh = emissive_box(factor)
    uv = np.asarray(mesh.visual.uv, np.float64)
    if uv_set == 1:
        mesh.visual = trimesh.visual.TextureVisuals(uv=uv * 0.2, material=mesh.visual.material)
    if base_texture:
        mesh.visual.material.baseColorTexture = Image.new("RGB", (8, 8), (120, 120, 120))
    mesh.export(path)
    g = pygltflib.GLTF2().load(str(path))
    blob = bytearray(g.binary_blob())
    mat = g.materials[0]
    if uv_set == 1:
        # glTF's v runs down the image: the flip trimesh applies to TEXCOORD_0 on load
        data = np.stack([uv[:, 0], 1.0 - uv[:, 1]], 1).astype(np.float32).tobytes()
        blob += b"\0" * (-len(blob) % 4)
        g.bufferViews.append(pygltflib.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data)))
        blob += data
        g.accessors.append(pygltflib.Accessor(bufferView=len(g.bufferViews) - 1, componentType=pygltflib.FLOAT,
                                              count=len(uv), type=pygltflib.VEC2,
                                              max=[float(uv[:, 0].max()), 1.0], min=[float(uv[:, 0].min()), 0.0]))
        if not drop_set:
            g.meshes[0].primitives[0].attributes.TEXCOORD_1 = len(g.accessors) - 1
        mat.emissiveTexture.texCoord = 1
    if strength is not None:
        mat.extensions = {"KHR_materials_emissive_strength": {"emissiveStrength": float(strength)}}
        g.extensionsUsed = sorted(set(g.extensionsUsed or []) | {"KHR_materials_emissive_strength"})
    g.buffers[0].byteLength = len(blob)
    g.set_binary_blob(bytes(blob))
    g.save_binary(str(path))
    assert struct.unpack("<4s", open(path, "rb").read(4))[0] == b"glTF"
    return path


def box_and_plank(plank_half=0.04, subdiv=11):
    """A thick part and a thin one side by side in one mesh: a cube of side 1.6 centred at x = -1 and a
    plank 1.6 x 2 ``plank_half`` x 1.6 centred at x = +1 (its top face at y = ``plank_half``), both
    flat-faced grids fine enough for a per-vertex hair scale."""
    box, _ = flat_box(extent=1.0, subdiv=subdiv)
    cube = box.vertices * 1.6 + [-1.0, 0.0, 0.0]
    plank = box.vertices * [1.6, 2 * plank_half, 1.6] + [1.0, 0.0, 0.0]
    return trimesh.Trimesh(np.concatenate([cube, plank]), np.concatenate([box.faces, box.faces + len(cube)]),
                           process=False)


def two_chart_sheet(density_ratio=3.0, subdiv=24):
    """A flat 2 x 1 sheet (in the x-y plane, facing +z, on a 0.2 thick slab so it has a back) whose two
    halves are two UV charts meeting at x = 0: the right one ``density_ratio`` x the left's texel
    density and turned 90 degrees (a chart boundary on a flat surface)."""
    g = np.linspace(0.0, 1.0, subdiv + 1)
    uu, vv = np.meshgrid(g, g, indexing="xy")
    uv = np.stack([uu.ravel(), vv.ravel()], axis=1)
    k = subdiv + 1
    quads = []
    for j in range(subdiv):
        for i in range(subdiv):
            a = j * k + i
            quads += [[a, a + 1, a + k + 1], [a, a + k + 1, a + k]]
    quads = np.array(quads)
    left = np.stack([uv[:, 0] - 1.0, uv[:, 1] - 0.5, np.zeros(len(uv))], 1)
    right = left + [1.0, 0.0, 0.0]
    uv_l = uv * 0.4
    uv_r = np.stack([1.0 - uv[:, 1], uv[:, 0]], 1) * 0.4 / density_ratio + 0.5
    back, _ = flat_box(extent=1.0, subdiv=4)
    bv = back.vertices * [2.0, 1.0, 0.2] - [0.0, 0.0, 0.1 + 1e-3]
    v = np.concatenate([left, right, bv])
    f = np.concatenate([quads, quads + len(uv), back.faces + 2 * len(uv)])
    uvs = np.concatenate([uv_l, uv_r, np.full((len(bv), 2), 0.95)])
    m = trimesh.Trimesh(v, f, process=False)
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.new("RGB", (8, 8), (200, 200, 200)),
                                              metallicFactor=0.0, roughnessFactor=1.0)
    m.visual = trimesh.visual.TextureVisuals(uv=uvs, material=mat)
    return m
