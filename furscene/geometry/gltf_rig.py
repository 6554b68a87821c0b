"""Read a glTF file's skins, animations and morph targets into a :class:`~furscene.geometry.rig.Rig`.

The mesh itself is loaded by :func:`furscene.geometry.loading.load_mesh` (trimesh); this
module reads, with pygltflib, what trimesh leaves out, and lines it up with the loaded
mesh's vertices: each part trimesh concatenated is matched to the glTF primitive with the
same local positions and rest transform. A file is untrusted here as in the loader: the
size limits of :mod:`furscene.geometry.safety` hold for every per-vertex accessor and
every animation's keys, every accessor is bounds-checked against its buffer, external
buffers are read only from the file's own folder, and every failure is one line.
"""
from __future__ import annotations

import base64
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from . import safety
from .loading import MeshLoadError, load_mesh_tracked
from .meshdata import MeshData
from .rig import MAX_INFLUENCES, MAX_JOINTS, Animation, Channel, MorphTargets, Rig, Sampler

__all__ = ["AnimatedMesh", "load_animated", "RigError", "RigWarning"]

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
               5126: np.float32}
_NORMALISE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_TARGET_PATHS = {"translation": 3, "rotation": 4, "scale": 3}


class RigError(ValueError):
    """The file's skin or animation data is malformed or over a limit (one line)."""


class RigWarning(UserWarning):
    """The file's animation data could not be lined up with the mesh: it renders in its rest pose."""


class _Unmatched(RigError):
    """A mesh part trimesh read matches no glTF primitive (furscene's limitation, not the file's)."""


@dataclass(frozen=True)
class AnimatedMesh:
    """A mesh and its rig (None when the file has neither skins, animations nor morph targets)."""

    mesh: MeshData
    rig: Optional[Rig]

    @property
    def animations(self) -> List[str]:
        return [] if self.rig is None else [a.name for a in self.rig.animations]


class _Accessors:
    def __init__(self, gltf, folder: Path, limit: int):
        self.gltf, self.folder, self.limit = gltf, folder, limit
        self._buffers: Dict[int, bytes] = {}

    def _buffer(self, i: int) -> bytes:
        if i not in self._buffers:
            b = self.gltf.buffers[i]
            if b.uri is None:
                data = self.gltf.binary_blob() or b""
            elif b.uri.startswith("data:"):
                try:
                    data = base64.b64decode(b.uri.split(",", 1)[1])
                except (IndexError, ValueError):
                    raise RigError(f"buffer {i}: malformed data URI") from None
            else:
                data = safety.check_reference(self.folder, urllib.parse.unquote(b.uri)).read_bytes()
            self._buffers[i] = data
        return self._buffers[i]

    def read(self, index, what: str, per_vertex: bool = True) -> np.ndarray:
        """(count, width) float64 (normalised integers scaled), bounds-checked and sized first."""
        try:
            acc = self.gltf.accessors[int(index)]
            count, width = int(acc.count), _WIDTHS[acc.type]
            dtype = np.dtype(_COMPONENTS[acc.componentType]).newbyteorder("<")
        except (IndexError, KeyError, TypeError, ValueError):
            raise RigError(f"{what}: accessor {index!r} is missing or malformed") from None
        if count < 0:
            raise RigError(f"{what}: accessor {index} has a negative count")
        # every accessor is priced before it is read: a vertex attribute by the vertex limit,
        # anything else (keys, matrices) by the same number of elements
        try:
            safety.check_counts(None, count if per_vertex else count * width // 4, self.limit)
        except safety.MeshLimitError as exc:
            raise RigError(f"{what}: {exc}") from None
        item = dtype.itemsize * width
        if acc.bufferView is None:
            out = np.zeros((count, width), np.float64)
        else:
            try:
                view = self.gltf.bufferViews[acc.bufferView]
                data = self._buffer(view.buffer)
            except (IndexError, TypeError):
                raise RigError(f"{what}: buffer view {acc.bufferView!r} is missing") from None
            stride = view.byteStride or item
            start = (view.byteOffset or 0) + (acc.byteOffset or 0)
            end = start + (stride * (count - 1) + item if count else 0)
            view_end = (view.byteOffset or 0) + view.byteLength
            if stride < item or end > view_end or view_end > len(data):
                raise RigError(f"{what}: accessor {index} reaches past its buffer ({end} > "
                               f"{min(view_end, len(data))} bytes)")
            raw = np.frombuffer(data, np.uint8, count=end - start, offset=start)
            rows = np.lib.stride_tricks.as_strided(raw, shape=(count, item), strides=(stride, 1))
            out = np.ascontiguousarray(rows).view(dtype).reshape(count, width).astype(np.float64)
            if acc.normalized and acc.componentType in _NORMALISE:
                out = np.maximum(out / _NORMALISE[acc.componentType], -1.0)
        if acc.sparse is not None:
            out = self._sparse(acc, out, what, dtype, width)
        if not np.isfinite(out).all():
            raise RigError(f"{what}: accessor {index} holds values that are not finite")
        return out

    def _sparse(self, acc, out, what, dtype, width):
        sp = acc.sparse
        n = int(sp.count)
        if not 0 <= n <= len(out):
            raise RigError(f"{what}: sparse count {n} out of range")

        def view(bv_index, offset, comp, w):
            bv = self.gltf.bufferViews[bv_index]
            data = self._buffer(bv.buffer)
            d = np.dtype(_COMPONENTS[comp]).newbyteorder("<")
            start = (bv.byteOffset or 0) + (offset or 0)
            if start + n * d.itemsize * w > min((bv.byteOffset or 0) + bv.byteLength, len(data)):
                raise RigError(f"{what}: sparse data reaches past its buffer")
            return np.frombuffer(data, d, count=n * w, offset=start).reshape(n, w).astype(np.float64)

        idx = view(sp.indices.bufferView, sp.indices.byteOffset, sp.indices.componentType, 1)[:, 0]
        vals = view(sp.values.bufferView, sp.values.byteOffset, acc.componentType, width)
        if n and (idx.min() < 0 or idx.max() >= len(out)):
            raise RigError(f"{what}: sparse index out of range")
        out = out.copy()
        out[idx.astype(np.int64)] = vals
        return out


def _attr(obj, name):
    """An attribute's accessor index in pygltflib's Attributes (or a plain dict), else None."""
    if isinstance(obj, dict):
        return obj.get(name)
    value = getattr(obj, name, None)
    if value is None:
        extra = getattr(obj, "__dict__", {})
        value = extra.get(name)
    return value


def _node_trs(node) -> np.ndarray:
    t = node.translation or [0.0, 0.0, 0.0]
    r = node.rotation or [0.0, 0.0, 0.0, 1.0]
    s = node.scale or [1.0, 1.0, 1.0]
    out = np.array(list(t) + list(r) + list(s), float)
    if out.shape != (10,) or not np.isfinite(out).all():
        raise RigError(f"node {node.name!r}: malformed translation, rotation or scale")
    return out


def _hierarchy(gltf):
    n = len(gltf.nodes)
    parents = np.full(n, -1, np.int64)
    for i, node in enumerate(gltf.nodes):
        for c in node.children or []:
            if not (0 <= c < n) or parents[c] >= 0 or c == i:
                raise RigError(f"node {i}: child {c} is out of range or has two parents")
            parents[c] = i
    order, state = [], np.zeros(n, np.int8)
    for root in np.flatnonzero(parents < 0):
        stack = [int(root)]
        while stack:
            i = stack.pop()
            state[i] = 1
            order.append(i)
            stack.extend(int(c) for c in (gltf.nodes[i].children or []))
    if len(order) != n:
        raise RigError("node hierarchy has a cycle")
    return parents, np.array(order, np.int64)


def _animations(gltf, acc: _Accessors) -> List[Animation]:
    out = []
    n_nodes = len(gltf.nodes)
    for a_i, anim in enumerate(gltf.animations or []):
        name = anim.name or f"animation{a_i}"
        channels = []
        for ch in anim.channels or []:
            node, path = ch.target.node, ch.target.path
            if node is None or path not in ("translation", "rotation", "scale", "weights"):
                continue      # pointers and the like: not ours to play
            if not 0 <= node < n_nodes:
                raise RigError(f"animation {name!r}: channel targets node {node}, out of range")
            try:
                samp = anim.samplers[ch.sampler]
            except (IndexError, TypeError):
                raise RigError(f"animation {name!r}: channel's sampler {ch.sampler!r} is missing") from None
            interp = samp.interpolation or "LINEAR"
            if interp not in ("LINEAR", "STEP", "CUBICSPLINE"):
                raise RigError(f"animation {name!r}: unknown interpolation {interp!r}")
            times = acc.read(samp.input, f"animation {name!r} key times", per_vertex=False)[:, 0]
            values = acc.read(samp.output, f"animation {name!r} key values", per_vertex=False)
            k = len(times)
            if k == 0 or np.any(np.diff(times) < 0):
                raise RigError(f"animation {name!r}: key times are empty or not increasing")
            per = 3 if interp == "CUBICSPLINE" else 1
            if path == "weights":
                if values.size % (k * per):
                    raise RigError(f"animation {name!r}: {values.size} weights do not divide into {k} keys")
                w = values.size // (k * per)
            else:
                w = _TARGET_PATHS[path]
            if values.size != k * per * w:
                raise RigError(f"animation {name!r}: {path} has {values.size} values for {k} keys")
            values = values.reshape((k, 3, w) if per == 3 else (k, w))
            channels.append(Channel(int(node), path, Sampler(times, values, interp)))
        out.append(Animation(name, tuple(channels)))
    return out


def _world_rest(gltf, parents, order, rest, rest_matrix):
    world = np.empty((len(rest), 4, 4))
    from .rig import trs_matrix
    for i in order:
        local = rest_matrix[i] if rest_matrix[i] is not None else trs_matrix(rest[i, :3], rest[i, 3:7], rest[i, 7:])
        world[i] = local if parents[i] < 0 else world[parents[i]] @ local
    return world


def _match_part(gltf, acc, candidates, used, transform, local):
    """The (node, primitive) whose POSITION equals a trimesh part's local vertices and whose rest
    world matrix is its transform."""
    for key, (node, prim, world) in candidates.items():
        if key in used:
            continue
        a = gltf.accessors[prim.attributes.POSITION]
        if int(a.count) != len(local) or not np.allclose(world, transform, rtol=1e-6, atol=1e-9):
            continue
        pos = acc.read(prim.attributes.POSITION, "POSITION")
        if np.allclose(pos, local, rtol=1e-6, atol=1e-9):
            used.add(key)
            return key
    return None


def build_rig(gltf, folder, mesh: MeshData, parts, kept, limit) -> Optional[Rig]:
    """The rig of ``mesh`` loaded from ``gltf`` (None when nothing moves it)."""
    acc = _Accessors(gltf, folder, limit)
    parents, order = _hierarchy(gltf)
    rest = np.stack([_node_trs(n) for n in gltf.nodes]) if gltf.nodes else np.zeros((0, 10))
    rest_matrix = tuple(None if not n.matrix or np.allclose(n.matrix, np.eye(4).ravel()) else
                        np.array(n.matrix, float).reshape(4, 4).T for n in gltf.nodes)
    animations = _animations(gltf, acc)
    has_targets = any(p.targets for m in (gltf.meshes or []) for p in m.primitives)
    if not gltf.skins and not animations and not has_targets:
        return None
    world = _world_rest(gltf, parents, order, rest, rest_matrix)
    candidates = {}
    for i, node in enumerate(gltf.nodes):
        if node.mesh is not None and 0 <= node.mesh < len(gltf.meshes):
            for p_i, prim in enumerate(gltf.meshes[node.mesh].primitives):
                if prim.attributes.POSITION is not None and (prim.mode in (None, 4)):
                    candidates[(i, p_i)] = (i, prim, world[i])
    palette_nodes, palette_bind, skin_base = [], [], {}
    for s_i, skin in enumerate(gltf.skins or []):
        joints = list(skin.joints or [])
        if any(not 0 <= j < len(gltf.nodes) for j in joints):
            raise RigError(f"skin {s_i}: a joint is out of range")
        if skin.inverseBindMatrices is not None:
            ibm = acc.read(skin.inverseBindMatrices, f"skin {s_i} inverse bind matrices", per_vertex=False)
            if ibm.shape != (len(joints), 16):
                raise RigError(f"skin {s_i}: {len(ibm)} inverse bind matrices for {len(joints)} joints")
            ibm = ibm.reshape(-1, 4, 4).transpose(0, 2, 1)   # column-major in the file
        else:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        skin_base[s_i] = (len(palette_nodes), ibm)
        palette_nodes += joints
        palette_bind += list(ibm)
        if len(palette_nodes) > MAX_JOINTS:
            raise RigError(f"skins have more than {MAX_JOINTS} joints")
    n_total = sum(len(v) for _, v in parts) if parts else mesh.n_vertices
    joints = np.zeros((n_total, MAX_INFLUENCES), np.int64)
    weights = np.zeros((n_total, MAX_INFLUENCES))
    morphs, used, start, k_used = [], set(), 0, 4
    node_entry = {}
    for transform, local in (parts or []):
        key = _match_part(gltf, acc, candidates, used, transform, local)
        rows = slice(start, start + len(local))
        start += len(local)
        if key is None:
            raise _Unmatched("a mesh part matches no glTF primitive, so the skin cannot be lined up with it")
        node_i, prim, T = candidates[key]
        node = gltf.nodes[node_i]
        attrs = prim.attributes
        if node.skin is not None and _attr(attrs, 'JOINTS_0') is not None and _attr(attrs, 'WEIGHTS_0') is not None:
            if node.skin not in skin_base:
                raise RigError(f"node {node_i}: skin {node.skin} is missing")
            base, ibm = skin_base[node.skin]
            jw = []
            for j_attr, w_attr in ((_attr(attrs, 'JOINTS_0'), _attr(attrs, 'WEIGHTS_0')),
                                 (_attr(attrs, 'JOINTS_1'), _attr(attrs, 'WEIGHTS_1'))):
                if j_attr is not None and w_attr is not None:
                    jw.append((acc.read(j_attr, "JOINTS"), acc.read(w_attr, "WEIGHTS")))
            j = np.concatenate([a for a, _ in jw], axis=1)
            w = np.concatenate([b for _, b in jw], axis=1)
            if j.shape != (len(local), 4 * len(jw)) or w.shape != j.shape:
                raise RigError(f"node {node_i}: JOINTS/WEIGHTS are not 4 per vertex")
            if j.min() < 0 or j.max() >= len(ibm) or np.any(j != np.round(j)):
                raise RigError(f"node {node_i}: a joint index is out of range of its skin")
            k_used = max(k_used, j.shape[1])
            joints[rows, :j.shape[1]] = j.astype(np.int64) + base
            weights[rows, :w.shape[1]] = np.maximum(w, 0.0)
            # the skin's matrices map the primitive's own coordinates; the mesh has them at rest
            # under the node's world matrix
            inv_T = np.linalg.inv(T)
            for e in range(base, base + len(ibm)):
                if not isinstance(palette_bind[e], tuple):
                    palette_bind[e] = (palette_bind[e] @ inv_T, T.tobytes())
                elif palette_bind[e][1] != T.tobytes():
                    raise RigError("one skin is used by mesh nodes with different rest transforms")
        else:
            if node_i not in node_entry:
                node_entry[node_i] = len(palette_nodes)
                palette_nodes.append(node_i)
                palette_bind.append((np.linalg.inv(T), None))
            joints[rows, 0] = node_entry[node_i]
            weights[rows, 0] = 1.0
        if prim.targets:
            default = np.zeros(len(prim.targets))
            src = getattr(node, "weights", None) or gltf.meshes[node.mesh].weights or []
            default[:min(len(src), len(default))] = src[:len(default)]
            pos_d = np.stack([acc.read(_attr(t, "POSITION"), "morph POSITION") if _attr(t, "POSITION") is not None
                              else np.zeros((len(local), 3)) for t in prim.targets])
            nrm_d = (np.stack([acc.read(_attr(t, "NORMAL"), "morph NORMAL") for t in prim.targets])
                     if all(_attr(t, "NORMAL") is not None for t in prim.targets) else None)
            if pos_d.shape[1] != len(local):
                raise RigError(f"node {node_i}: morph targets do not have one offset per vertex")
            R = T[:3, :3]
            morphs.append((node_i, np.arange(rows.start, rows.stop), pos_d @ R.T,
                           None if nrm_d is None else nrm_d @ R.T, default))
    if len(palette_nodes) > MAX_JOINTS:
        raise RigError(f"rig has {len(palette_nodes)} joints and animated nodes, over {MAX_JOINTS}")
    bind = np.stack([b[0] if isinstance(b, tuple) else b for b in palette_bind]) if palette_bind else np.zeros((0, 4, 4))
    # rows of the mesh's vertices
    kept = np.asarray(kept)
    joints, weights = joints[kept, :k_used], weights[kept, :k_used]
    total = weights.sum(axis=1, keepdims=True)
    bad = total[:, 0] <= 0
    if bad.any():
        raise RigError(f"{int(bad.sum())} vertices have no skin weight")
    weights = weights / total
    remap = np.full(n_total, -1)
    remap[kept] = np.arange(len(kept))
    morph_objs = []
    for node_i, verts, pos_d, nrm_d, default in morphs:
        new = remap[verts]
        keep = new >= 0
        morph_objs.append(MorphTargets(node_i, new[keep], pos_d[:, keep], None if nrm_d is None else nrm_d[:, keep],
                                       default))
    return Rig(parents=parents, order=order, rest=rest, rest_matrix=rest_matrix,
               palette_nodes=np.array(palette_nodes, np.int64), palette_bind=bind,
               joints=joints.astype(np.int32), weights=weights, animations=tuple(animations),
               morphs=tuple(morph_objs), skins=len(gltf.skins or []),
               names=tuple(n.name or f"node{i}" for i, n in enumerate(gltf.nodes)))


def load_animated(source, *, max_faces=None) -> AnimatedMesh:
    """A mesh (as :func:`furscene.load_mesh` loads it) and, for a glTF/GLB file, its rig.

    Raises
    ------
    MeshLoadError
        One line naming the file and the problem, for the mesh or its skin and animations.
    """
    mesh, parts, kept = load_mesh_tracked(source, max_faces=max_faces)
    if not isinstance(source, (str, Path)) or Path(source).suffix.lower() not in (".glb", ".gltf") \
            or parts is None:
        return AnimatedMesh(mesh, None)
    path = Path(source)
    try:
        from pygltflib import GLTF2
    except ImportError:  # pragma: no cover - a requirement
        raise MeshLoadError("reading skins and animations needs pygltflib (pip install pygltflib)") from None
    try:
        gltf = GLTF2().load(str(path))
        if gltf is None:
            raise RigError("pygltflib could not parse it")
        rig = build_rig(gltf, path.parent, mesh, parts, kept, safety.max_faces(max_faces))
    except _Unmatched as exc:
        import warnings
        warnings.warn(f"{path.name}: {exc}; it renders in its rest pose", RigWarning, stacklevel=2)
        return AnimatedMesh(mesh, None)
    except MeshLoadError:
        raise
    except (RigError, safety.MeshLimitError, OSError) as exc:
        raise MeshLoadError(f"cannot read the skin and animations of '{path}': "
                            f"{' '.join(str(exc).split())}") from None
    except Exception as exc:  # malformed JSON fields pygltflib passed through
        raise MeshLoadError(f"cannot read the skin and animations of '{path}': "
                            f"{type(exc).__name__}: {' '.join(str(exc).split())[:200]}") from None
    return AnimatedMesh(mesh, rig)
