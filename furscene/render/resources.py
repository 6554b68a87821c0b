"""GPU resources: meshes, framebuffers and textures, in bounded caches.

Geometry and noise are uploaded once per mesh and per (noise layout, seed),
never per frame; every cache holds a bounded number of entries and deletes
the GL objects of what it evicts, so a long session of changing parameters
(a new softness, a new LOD layer count) does not grow GPU memory.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Callable, Generic, Hashable, Iterator, Optional, Tuple, TypeVar

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from ..fur import furmath
from ..fur.hairscale import uses_hair_scale
from ..fur.maps import map_columns, maps_key
from ..fur.noise import noise_layout, noise_texture
from ..fur.params import ParameterError
from ..geometry.fins import fin_geometry
from ..geometry.faceorder import locality_order
from ..geometry.meshdata import MeshData
from ..geometry.proxy import proxy_levels
from ..geometry.tangents import vertex_curvature
from ..geometry.uvpoles import shift_far_uvs
from .asset import asset_columns, fin_vertex_ids, upload_color_texture
from .posing import JointTexture, PoseBuffer, rig_columns

__all__ = ["LruCache", "GpuMesh", "Framebuffer", "GpuResources", "FORMATS"]

FORMATS = {
    "rgba8": (GL.GL_RGBA8, GL.GL_UNSIGNED_BYTE),
    "rgba16f": (GL.GL_RGBA16F, GL.GL_HALF_FLOAT),
    "rgba32f": (GL.GL_RGBA32F, GL.GL_FLOAT),
}

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class LruCache(Generic[K, V]):
    """A map of at most ``capacity`` entries; the least recently used is evicted and deleted."""

    def __init__(self, capacity: int, delete: Callable[[V], None]):
        if capacity < 1:
            raise ValueError(f"cache capacity must be >= 1, got {capacity}")
        self.capacity = int(capacity)
        self._delete = delete
        self._items: "OrderedDict[K, V]" = OrderedDict()
        self.evictions = 0

    def get(self, key: K) -> Optional[V]:
        value = self._items.get(key)
        if value is not None:
            self._items.move_to_end(key)
        return value

    def put(self, key: K, value: V) -> V:
        self._items[key] = value
        self._items.move_to_end(key)
        while len(self._items) > self.capacity:
            _, old = self._items.popitem(last=False)
            self._delete(old)
            self.evictions += 1
        return value

    def clear(self) -> None:
        """Delete every entry."""
        while self._items:
            _, value = self._items.popitem(last=False)
            self._delete(value)

    def values(self):
        return list(self._items.values())

    def __contains__(self, key) -> bool:
        return key in self._items

    def __iter__(self) -> Iterator[K]:
        return iter(list(self._items))

    def __len__(self) -> int:
        return len(self._items)


# ---------------------------------------------------------------- meshes
class GpuMesh:
    """VAO of interleaved float32 attributes (locations 0, 1, ...) and uint32 indices.

    The shells use position, normal, tangent (xyzw), uv and mean curvature;
    the fins use position, normal, tangent, uv, (h, edge normal) and the edge's midpoint.
    """

    def __init__(self, columns, faces: np.ndarray, n_vertices: int, locations=None):
        # locations: one attribute location per column (default 0, 1, ...), so an optional
        # attribute keeps its place whether or not the ones before it are there
        locations = list(range(len(columns))) if locations is None else list(locations)
        with np.errstate(over="ignore"):
            data = np.ascontiguousarray(np.hstack(columns).astype(np.float32))
        if not np.isfinite(data).all():
            # finite in float64 but past float32 (|x| > 3.4e38): inf on the GPU, NaN in the blend
            raise ParameterError("mesh data does not fit in float32 (a coordinate or UV beyond 3.4e38); "
                                 "scale the mesh down")
        sizes = [c.shape[1] for c in columns]
        stride = sum(sizes)
        idx = np.ascontiguousarray(np.asarray(faces).astype(np.uint32).ravel())
        self.count = int(idx.size)
        self.n_vertices = int(n_vertices)
        self.vao = GL.glGenVertexArrays(1)
        GL.glBindVertexArray(self.vao)
        self.vbo, self.ibo = GL.glGenBuffers(2)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
        offset = 0
        for loc, size in zip(locations, sizes):
            GL.glEnableVertexAttribArray(loc)
            GL.glVertexAttribPointer(loc, size, GL.GL_FLOAT, GL.GL_FALSE, 4 * stride,
                                     GL.ctypes.c_void_p(4 * offset))
            offset += size
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.ibo)
        GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, GL.GL_STATIC_DRAW)
        GL.glBindVertexArray(0)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    @staticmethod
    def shell_uvs(uvs: np.ndarray) -> np.ndarray:
        """UVs shifted by a whole number where |uv| > 1e3 (:func:`furscene.geometry.uvpoles.shift_far_uvs`:
        the pole caps' test sees the same UVs)."""
        return shift_far_uvs(uvs)

    @staticmethod
    def _with_maps(columns, locations, maps):
        return columns + list(maps.values()), locations + list(maps)

    @classmethod
    def for_shells(cls, mesh: MeshData, maps=None, rig=None, chart_scale: bool = True) -> "GpuMesh":
        # the mean curvature lets the one-pass march follow a curved surface
        curvature = vertex_curvature(mesh.positions, mesh.normals, mesh.faces)[:, None]
        # float32 keeps ~7 digits: upload positions relative to the mesh centre
        # (in float64), the model matrix puts the centre back
        columns = [mesh.positions - mesh.center, mesh.normals, mesh.tangents,
                   cls.shell_uvs(mesh.fur_uvs if chart_scale else mesh.uvs),
                   curvature]
        extra = asset_columns(mesh)  # hard-edge offsets and the asset's colour, where it has them
        extra += rig_columns(rig)     # a skinned mesh's palette entries and weights
        cols, locs = cls._with_maps(columns + [c for _, c in extra],
                                    list(range(len(columns))) + [loc for loc, _ in extra], maps or {})
        # the triangles in spatially compact runs: llvmpipe shades a vertex shared by two runs twice
        # (furscene.geometry.faceorder); every layer is drawn in this one order
        faces = mesh.faces[locality_order(mesh.positions, mesh.faces)]
        return cls(cols, faces, mesh.n_vertices, locs)

    @classmethod
    def for_fins(cls, mesh: MeshData, maps=None, rig=None, chart_scale: bool = True) -> "GpuMesh":
        fins = fin_geometry(mesh)
        # the fur's UVs at each fin vertex's mesh vertex (the charts scaled as the shells' are)
        uvs = mesh.fur_uvs[fin_vertex_ids(mesh)] if chart_scale else fins.uvs
        columns = [fins.positions - mesh.center, fins.normals, fins.tangents, cls.shell_uvs(uvs),
                   fins.fin, fins.midpoint - mesh.center]
        extra = asset_columns(mesh, fin_vertex_ids(mesh)) if mesh.hard_edges or mesh.has_own_color else []
        extra += rig_columns(rig, fin_vertex_ids(mesh)) if rig is not None else []
        maps = {k: c[fin_vertex_ids(mesh)] for k, c in (maps or {}).items()}
        cols, locs = cls._with_maps(columns + [c for _, c in extra],
                                    list(range(len(columns))) + [loc for loc, _ in extra], maps)
        return cls(cols, fins.faces, len(fins.positions), locs)

    def delete(self) -> None:
        GL.glDeleteVertexArrays(1, [self.vao])
        GL.glDeleteBuffers(2, [self.vbo, self.ibo])


class ShellProxies:
    """A mesh's proxy levels (:func:`furscene.geometry.proxy.proxy_levels`, coarsest first), each level's
    index buffer uploaded the first time it is drawn. The buffers index the mesh's own vertex buffer:
    a draw binds one into the mesh's VAO in place of the full index buffer."""

    def __init__(self, mesh: MeshData) -> None:
        self.levels = proxy_levels(mesh.positions, mesh.normals, mesh.faces)
        self._ibos: dict = {}

    def ibo(self, i: int) -> int:
        ibo = self._ibos.get(i)
        if ibo is None:
            idx = np.ascontiguousarray(self.levels[i].faces.astype(np.uint32).ravel())
            ibo = self._ibos[i] = int(GL.glGenBuffers(1))
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ibo)
            GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, GL.GL_STATIC_DRAW)
        return ibo

    def delete(self) -> None:
        if self._ibos:
            GL.glDeleteBuffers(len(self._ibos), list(self._ibos.values()))
        self._ibos = {}


# ---------------------------------------------------------------- textures
def _texture_params(filter_, wrap) -> None:
    for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, p, filter_)
    for p in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, p, wrap)


def upload_noise(tex: np.ndarray) -> int:
    """A repeating, linearly filtered RGBA16F texture of the noise."""
    tid = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
    size = tex.shape[0]
    # the RGB noise goes up as RGBA (alpha 1, unused): on llvmpipe a GL_RGB
    # upload of the same values renders differently (cause not found)
    rgba = np.ones((size, size, 4), np.float32)
    rgba[..., :3] = tex
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA16F, size, size, 0, GL.GL_RGBA, GL.GL_FLOAT, rgba)
    _texture_params(GL.GL_LINEAR, GL.GL_REPEAT)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tid


def upload_coverage(table: np.ndarray) -> int:
    """A (2, layers) R32F lookup of per-layer and mean alphas, nearest, clamped."""
    tid = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_R32F, table.shape[1], 2, 0, GL.GL_RED, GL.GL_FLOAT,
                    np.ascontiguousarray(table, np.float32))
    _texture_params(GL.GL_NEAREST, GL.GL_CLAMP_TO_EDGE)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tid


def _delete_texture(tid: int) -> None:
    GL.glDeleteTextures([tid])


class Framebuffer:
    """Colour + depth target, optionally multisampled, resolved to a texture."""

    def __init__(self, width: int, height: int, samples: int, color_format: str):
        self.width, self.height, self.samples = width, height, samples
        internal, _ = FORMATS[color_format]
        self.color_format = color_format
        # resolve target: what is read back and what post passes sample
        self.fbo = GL.glGenFramebuffers(1)
        self.color_tex = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.color_tex)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, width, height, 0, GL.GL_RGBA, GL.GL_FLOAT, None)
        _texture_params(GL.GL_NEAREST, GL.GL_CLAMP_TO_EDGE)
        # depth as a texture, so post passes (edge blur) can sample it
        self.depth_tex = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.depth_tex)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_DEPTH_COMPONENT24, width, height, 0,
                        GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, None)
        _texture_params(GL.GL_NEAREST, GL.GL_CLAMP_TO_EDGE)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D,
                                  self.color_tex, 0)
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_TEXTURE_2D,
                                  self.depth_tex, 0)
        self._check("resolve")
        self.fbo_ms = None
        self.rb_ms: Tuple[int, ...] = ()
        if samples > 1:
            color_rb, depth_rb = GL.glGenRenderbuffers(2)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color_rb)
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, internal, width, height)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth_rb)
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, GL.GL_DEPTH_COMPONENT24,
                                                width, height)
            self.fbo_ms = GL.glGenFramebuffers(1)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo_ms)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER,
                                         color_rb)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER,
                                         depth_rb)
            self._check("multisample")
            self.rb_ms = (color_rb, depth_rb)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)

    def _check(self, what: str) -> None:
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"{what} framebuffer {self.width}x{self.height} "
                               f"({self.color_format}, {self.samples} samples) incomplete: {status}")

    @property
    def draw_fbo(self) -> int:
        return self.fbo_ms if self.fbo_ms is not None else self.fbo

    def resolve(self) -> None:
        if self.fbo_ms is None:
            return
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self.fbo)
        w, h = self.width, self.height
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST)

    def read(self) -> np.ndarray:
        """(H, W, 4) float32, top row first."""
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, GL.GL_FLOAT)
        img = np.frombuffer(buf, dtype=np.float32).reshape(self.height, self.width, 4)
        return np.ascontiguousarray(img[::-1])

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth in [0, 1] (1 = background), top row first."""
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, self.width, self.height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT)
        img = np.frombuffer(buf, dtype=np.float32).reshape(self.height, self.width)
        return np.ascontiguousarray(img[::-1])

    def delete(self) -> None:
        GL.glDeleteFramebuffers(1, [self.fbo])
        GL.glDeleteTextures([self.color_tex, self.depth_tex])
        if self.fbo_ms is not None:
            GL.glDeleteFramebuffers(1, [self.fbo_ms])
            GL.glDeleteRenderbuffers(2, list(self.rb_ms))


class GpuResources:
    """The renderer's meshes, noise and coverage textures, each in a bounded LRU cache."""

    MESHES = 32
    NOISE = 8
    COVERAGE = 16
    COLORS = 8
    POSES = 32

    def __init__(self, stats) -> None:
        self.stats = stats
        self.meshes: LruCache[Tuple[str, str], GpuMesh] = LruCache(self.MESHES, GpuMesh.delete)
        self.noise: LruCache[Tuple[int, int, int], int] = LruCache(self.NOISE, _delete_texture)
        self.coverage: LruCache[Tuple[int, float, str], int] = LruCache(self.COVERAGE, _delete_texture)
        self.colors: LruCache[str, int] = LruCache(self.COLORS, _delete_texture)
        self.proxies: LruCache[str, ShellProxies] = LruCache(self.MESHES, ShellProxies.delete)
        # posed objects' per-frame data, by (object serial, kind)
        self.poses: LruCache[tuple, object] = LruCache(self.POSES, lambda b: b.delete())

    def mesh(self, mesh: MeshData, kind: str = "shells", params=None, rig=None) -> GpuMesh:
        """The mesh's VAO, with the attributes of the maps ``params`` turns on (none without), of the
        asset's local hair scale where it shortens any hair, and of ``rig``'s skin (a skinned
        object's; None: none); its fur UVs with each chart scaled unless ``params.chart_scale`` is off."""
        scaled = params is not None and uses_hair_scale(params, mesh)
        on = params is not None and (scaled or any(m is not None for m in (params.length_map, params.density_map,
                                                                             params.comb_map)))
        chart_scale = params is None or params.chart_scale
        key = (kind, mesh.fingerprint(), chart_scale) + (maps_key(params, mesh) if on else ()) + \
            ((params.length, params.pattern == "strands") if scaled else ()) + ((rig,) if rig is not None else ())
        gm = self.meshes.get(key)
        if gm is None:
            build = GpuMesh.for_fins if kind == "fins" else GpuMesh.for_shells
            gm = self.meshes.put(key, build(mesh, map_columns(params, mesh) if on else None, rig=rig,
                                            chart_scale=chart_scale))
            self.stats.mesh_uploads += 1
        return gm

    def shell_proxies(self, mesh: MeshData) -> ShellProxies:
        """The mesh's proxy levels for its shells, built once per mesh (none for a small mesh)."""
        key = mesh.fingerprint()
        proxies = self.proxies.get(key)
        if proxies is None:
            proxies = self.proxies.put(key, ShellProxies(mesh))
        return proxies

    def noise_texture(self, frequency: float, seed: int) -> int:
        size, cells = noise_layout(frequency)
        key = (size, cells, seed)
        tid = self.noise.get(key)
        if tid is None:
            tid = self.noise.put(key, upload_noise(noise_texture(frequency, seed)))
            self.stats.noise_uploads += 1
        return tid

    def coverage_texture(self, layers: int, softness: float, space: str) -> int:
        key = (layers, softness, space)
        tid = self.coverage.get(key)
        if tid is None:
            table = np.stack([furmath.layer_alphas(layers, softness, space),
                              furmath.mean_alphas(layers, softness, space)])
            tid = self.coverage.put(key, upload_coverage(table))
        return tid

    def color_texture(self, mesh: MeshData, which: str = "base") -> int:
        """The mesh's base colour texture, or with ``which='emissive'`` its emissive image (it must
        have the one asked for), uploaded once per mesh."""
        key = mesh.fingerprint() + ("" if which == "base" else ":" + which)
        tid = self.colors.get(key)
        if tid is None:
            tid = self.colors.put(key, upload_color_texture(mesh.texture if which == "base" else mesh.emissive))
        return tid

    def pose_buffer(self, serial: int, kind: str, n_vertices: int) -> PoseBuffer:
        """Object ``serial``'s buffer of posed vertices for its ``kind`` ('shells', 'fins') draws."""
        return self._sized_pose_object(("pose", serial, kind), "n_vertices", n_vertices, PoseBuffer)

    def joint_texture(self, serial: int, n_joints: int) -> JointTexture:
        """Object ``serial``'s palette texture."""
        return self._sized_pose_object(("joints", serial), "n_joints", n_joints, JointTexture)

    def _sized_pose_object(self, key, size_name: str, size: int, make):
        """The pose cache's object under ``key``, made anew (the old one deleted) when its size changed."""
        obj = self.poses.get(key)
        if obj is not None and getattr(obj, size_name) != size:
            obj.delete()
            obj = None
        if obj is None:
            obj = self.poses.put(key, make(size))
        return obj

    def delete(self) -> None:
        self.meshes.clear()
        self.noise.clear()
        self.coverage.clear()
        self.colors.clear()
        self.proxies.clear()
        self.poses.clear()
