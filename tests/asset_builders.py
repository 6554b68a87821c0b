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
