"""Small skinned glTF test assets, built with pygltflib and numpy (no files from elsewhere).

:func:`bending_cylinder` writes a cylinder along +y from y = 0 to y = 2, skinned to two
joints (the root at y = 0 and an elbow at y = 1, weights blending over y in [0.8, 1.2]),
with animations that bend the elbow about z, and optionally a morph target (a bulge of
the upper half along x) with an animation of its weight.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pygltflib as G


def _quat_z(angle):
    return [0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)]


def cylinder(rings=24, sides=16, radius=0.3, height=2.0):
    """(positions, uvs, faces) of an open cylinder along +y with both caps' rings closed by fans."""
    ys = np.linspace(0.0, height, rings + 1)
    a = np.linspace(0.0, 2 * math.pi, sides + 1)   # the seam duplicated (UVs)
    pos = np.array([[radius * math.cos(t), y, -radius * math.sin(t)] for y in ys for t in a])
    uv = np.array([[i / sides, j / rings] for j in range(rings + 1) for i in range(sides + 1)])
    faces = []
    w = sides + 1
    for j in range(rings):
        for i in range(sides):
            p = j * w + i
            faces += [[p, p + 1, p + w + 1], [p, p + w + 1, p + w]]
    # caps: a centre vertex each
    bottom, top = len(pos), len(pos) + 1
    pos = np.vstack([pos, [[0, 0, 0], [0, height, 0]]])
    uv = np.vstack([uv, [[0.5, 0.0], [0.5, 1.0]]])
    for i in range(sides):
        faces.append([bottom, i + 1, i])
        t = rings * w
        faces.append([top, t + i, t + i + 1])
    return pos.astype(np.float32), uv.astype(np.float32), np.array(faces, np.uint32)


def cylinder_weights(pos):
    """(joints (n, 4) uint16, weights (n, 4) float32): root below y = 0.8, elbow above 1.2."""
    s = np.clip((pos[:, 1] - 0.8) / 0.4, 0.0, 1.0)
    joints = np.zeros((len(pos), 4), np.uint16)
    joints[:, 1] = 1
    weights = np.zeros((len(pos), 4), np.float32)
    weights[:, 0] = 1.0 - s
    weights[:, 1] = s
    return joints, weights


def bending_cylinder(path, morph=False, interpolations=("LINEAR",), bend=math.pi / 2, duration=1.0,
                     node_translation=(0.0, 0.0, 0.0), eight=False):
    """Write the test cylinder to ``path`` (.glb); one animation 'Bend<INTERP>' per interpolation
    bends the elbow from 0 to ``bend`` over ``duration`` seconds; with ``morph`` a target 'bulge' and
    an animation 'Bulge' of its weight from 0 to 1; with ``eight`` each weight is split over JOINTS_0
    and JOINTS_1 (8 influences a vertex, the same skinning). Returns the path."""
    pos, uv, faces = cylinder()
    joints, weights = cylinder_weights(pos)
    blobs, views, accessors = [], [], []

    def add(arr, kind, comp, target=None, minmax=False):
        arr = np.ascontiguousarray(arr)
        offset = sum(len(b) for b in blobs)
        data = arr.tobytes()
        data += b"\0" * (-len(data) % 4)
        blobs.append(data)
        views.append(G.BufferView(buffer=0, byteOffset=offset, byteLength=arr.nbytes, target=target))
        acc = G.Accessor(bufferView=len(views) - 1, componentType=comp, count=len(arr), type=kind)
        if minmax:
            acc.min = np.atleast_1d(arr.min(axis=0)).tolist()
            acc.max = np.atleast_1d(arr.max(axis=0)).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    a_pos = add(pos, "VEC3", G.FLOAT, G.ARRAY_BUFFER, minmax=True)
    a_uv = add(uv, "VEC2", G.FLOAT, G.ARRAY_BUFFER)
    if eight:   # root (1 - s) / 2 + (1 - s) / 2, elbow s / 4 + 3 s / 4, in slots 0, 1, 4 and 5
        w = cylinder_weights(pos)[1]
        weights = np.stack([w[:, 0] / 2, w[:, 1] / 4, 0 * w[:, 0], 0 * w[:, 0]], 1).astype(np.float32)
        hi_w = np.stack([3 * w[:, 1] / 4, w[:, 0] / 2, 0 * w[:, 0], 0 * w[:, 0]], 1).astype(np.float32)
    a_j = add(joints, "VEC4", G.UNSIGNED_SHORT, G.ARRAY_BUFFER)
    a_w = add(weights, "VEC4", G.FLOAT, G.ARRAY_BUFFER)
    a_idx = add(faces.ravel(), "SCALAR", G.UNSIGNED_INT, G.ELEMENT_ARRAY_BUFFER)
    ibm = np.stack([np.eye(4), np.linalg.inv(_translate(0, 1, 0))]).astype(np.float32)
    a_ibm = add(ibm.transpose(0, 2, 1).reshape(2, 16), "MAT4", G.FLOAT)   # column-major
    targets = []
    if morph:
        delta = np.zeros_like(pos)
        delta[:, 0] = np.where(pos[:, 1] > 1.0, 0.25 * np.sign(pos[:, 0]) * (pos[:, 1] - 1.0), 0.0)
        targets = [G.Attributes(POSITION=add(delta.astype(np.float32), "VEC3", G.FLOAT, G.ARRAY_BUFFER,
                                             minmax=True))]
    attrs = G.Attributes(POSITION=a_pos, TEXCOORD_0=a_uv, JOINTS_0=a_j, WEIGHTS_0=a_w)
    if eight:
        hi_j = np.tile(np.array([1, 0, 0, 0], np.uint16), (len(pos), 1))
        attrs.JOINTS_1 = add(hi_j, "VEC4", G.UNSIGNED_SHORT, G.ARRAY_BUFFER)
        attrs.WEIGHTS_1 = add(hi_w, "VEC4", G.FLOAT, G.ARRAY_BUFFER)
    prim = G.Primitive(attributes=attrs, indices=a_idx, targets=targets)
    mesh = G.Mesh(primitives=[prim], weights=[0.0] if morph else None)
    nodes = [G.Node(name="cylinder", mesh=0, skin=0, translation=list(node_translation)),
             G.Node(name="root", children=[2]),
             G.Node(name="elbow", translation=[0.0, 1.0, 0.0])]
    animations = []
    times = np.array([0.0, duration], np.float32)
    for interp in interpolations:
        a_t = add(times, "SCALAR", G.FLOAT, minmax=True)
        keys = np.array([_quat_z(0.0), _quat_z(bend)], np.float32)
        if interp == "CUBICSPLINE":   # in-tangent, value, out-tangent per key: zero tangents
            z = np.zeros(4, np.float32)
            keys = np.array([z, keys[0], z, z, keys[1], z], np.float32)
        a_v = add(keys, "VEC4", G.FLOAT)
        animations.append(G.Animation(name=f"Bend{interp.title()}", samplers=[
            G.AnimationSampler(input=a_t, output=a_v, interpolation=interp)],
            channels=[G.AnimationChannel(sampler=0, target=G.AnimationChannelTarget(node=2, path="rotation"))]))
    if morph:
        a_t = add(times, "SCALAR", G.FLOAT, minmax=True)
        a_v = add(np.array([0.0, 1.0], np.float32), "SCALAR", G.FLOAT)
        animations.append(G.Animation(name="Bulge", samplers=[G.AnimationSampler(input=a_t, output=a_v)],
                                      channels=[G.AnimationChannel(sampler=0, target=G.AnimationChannelTarget(
                                          node=0, path="weights"))]))
    blob = b"".join(blobs)
    gltf = G.GLTF2(scene=0, scenes=[G.Scene(nodes=[0, 1])], nodes=nodes, meshes=[mesh],
                   skins=[G.Skin(joints=[1, 2], inverseBindMatrices=a_ibm)], animations=animations,
                   accessors=accessors, bufferViews=views, buffers=[G.Buffer(byteLength=len(blob))])
    gltf.set_binary_blob(blob)
    path = Path(path)
    gltf.save_binary(str(path))
    return path


def _translate(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T
