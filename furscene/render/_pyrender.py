"""Every touch of pyrender's private parts, in one module.

pyrender 0.1.45 (its last release) has no public hook for custom shaders.
The known way in (pyrender issues #39, #181) is its program cache; this
module holds that and every other reach into pyrender's internals:

* :func:`install_numpy2_fixes`: ``pyrender.Mesh.bounds`` uses ``np.infty``,
  removed in NumPy 2; we replace that one property (pyrender, not NumPy, is
  patched);
* :class:`FurProgramCache`: a :class:`pyrender.shader_program.ShaderProgramCache`
  that serves pyrender's own programs unchanged and the fur programs from
  furscene's shader folder, keyed by (GL context, files, sorted defines), at most
  ``FurProgramCache.CAPACITY`` of them (the least recently used is deleted);
* :class:`FurProgram`: a :class:`pyrender.shader_program.ShaderProgram` whose
  compile errors raise with the numbered source and the driver log, and
  whose ``set_uniform`` never swallows errors;
* :class:`SceneRenderer`: a :class:`pyrender.Renderer` whose forward pass
  draws plain nodes with pyrender's own code, and hands the furry objects,
  in an order it controls, to a callback;
* :func:`egl_context`: a pyrender EGL platform on an EGL display of
  furscene's own, which pyrender's ``delete()`` (``eglTerminate``) cannot end;
  :func:`release_offscreen` frees a pyrender renderer without ending its
  display's other contexts.

:data:`PRIVATE_ATTRIBUTES` lists every private name used;
tests/test_pyrender_seam.py checks each exists and tests the rest directly.
"""
from __future__ import annotations

import warnings
from types import SimpleNamespace
from collections import OrderedDict
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pyrender
from OpenGL import GL
import OpenGL.contextdata
from pyrender.constants import ProgramFlags, RenderFlags
from pyrender.shader_program import ShaderProgram, ShaderProgramCache

from .glsl import ShaderSource, assemble
from . import uniforms as _upload

__all__ = [
    "PYRENDER_VERSION", "PRIVATE_ATTRIBUTES", "PRIVATE_INSTANCE_ATTRIBUTES", "ShaderCompileError", "FurProgram", "FurProgramCache",
    "SceneRenderer", "install_numpy2_fixes", "mesh_bounds", "egl_context", "egl_release", "release_offscreen", "set_points",
    "world_poses", "graph_stamp", "root_nodes"]

PYRENDER_VERSION = "0.1.45"

PRIVATE_ATTRIBUTES = {
    # class attributes (methods) of pyrender this module calls or overrides
    "pyrender.shader_program.ShaderProgram": ("_bind", "_add_to_context", "_remove_from_context"),
    "pyrender.shader_program.ShaderProgramCache": (),
    "pyrender.renderer.Renderer": ("_update_context", "_get_camera_matrices", "_get_primitive_program",
                                   "_bind_lighting", "_bind_and_draw_primitive", "_reset_active_textures"),
    "pyrender.platforms.egl": ("_get_egl_func",),
}
"""Every private name of pyrender this module touches, by owner (tests/test_pyrender_seam.py checks each)."""
PRIVATE_INSTANCE_ATTRIBUTES = {
    # attributes pyrender's constructors set, which this module reads or writes
    "ShaderProgram": ("_program_id", "_vao_id"),
    "ShaderProgramCache": ("_program_cache",),
    "Renderer": ("_program_cache",),
    "Mesh": ("_bounds",),
    "OffscreenRenderer": ("_platform", "_renderer"),
    "EGLPlatform": ("_egl_device", "_egl_display", "_egl_context"),
    "Scene": ("_path_cache",),
    "Node": ("_matrix",),
}
"""Instance attributes of pyrender's objects this module relies on, by class."""
if getattr(pyrender, "__version__", PYRENDER_VERSION) != PYRENDER_VERSION:  # pragma: no cover
    warnings.warn(
        f"furscene is tested with pyrender {PYRENDER_VERSION}, found {pyrender.__version__}; "
        "its private renderer API may differ", RuntimeWarning, stacklevel=2)


# ---------------------------------------------------------------- NumPy 2
def mesh_bounds(mesh: "pyrender.Mesh") -> np.ndarray:
    """(2, 3) float axis-aligned bounds of a pyrender mesh, NumPy-2 safe."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for p in mesh.primitives:
        b = p.bounds
        lo = np.minimum(lo, b[0])
        hi = np.maximum(hi, b[1])
    return np.array([lo, hi])


def install_numpy2_fixes() -> bool:
    """Make ``pyrender.Mesh.bounds`` work on NumPy 2; returns True if patched.

    The original property builds its start value from ``np.infty``; ours is
    the same computation with ``np.inf``. Idempotent.
    """
    cls = pyrender.mesh.Mesh
    if isinstance(cls.__dict__.get("bounds"), _FixedBounds):
        return False
    if hasattr(np, "infty"):  # NumPy 1: nothing to fix
        return False

    def bounds(self):
        if getattr(self, "_bounds", None) is None:
            self._bounds = mesh_bounds(self)
        return self._bounds

    cls.bounds = _FixedBounds(bounds, doc="(2, 3) float : The axis-aligned bounds of the mesh.")
    return True


def world_poses(scene: "pyrender.Scene", nodes: Sequence["pyrender.Node"], roots: bool = False) -> np.ndarray:
    """(N, 4, 4) ``scene.get_pose`` of ``nodes``; a root node's read from its ``_matrix`` (once built).
    ``roots`` (all hang from the root, :func:`root_nodes`): stacked in one step, no call per node."""
    if roots and nodes:
        try:                         # a matrix not built yet (None) raises: then node by node
            return np.array([n._matrix for n in nodes], dtype=np.float64).reshape(len(nodes), 4, 4)
        except (TypeError, ValueError):
            pass
    out, cache = np.empty((len(nodes), 4, 4)), scene._path_cache
    for i, node in enumerate(nodes):
        path, m = cache.get(node), node._matrix
        out[i] = m if (m is not None and path is not None and len(path) == 2) else scene.get_pose(node)
    return out


def graph_stamp(scene: "pyrender.Scene") -> object:
    """The same object while the scene's graph stays: pyrender's path cache, replaced on every add and
    remove (hold it, so that its identity is not reused)."""
    return scene._path_cache


def root_nodes(scene: "pyrender.Scene", nodes: Sequence["pyrender.Node"]) -> bool:
    """Whether every node of ``nodes`` hangs from the scene's root (its world pose is its own matrix)."""
    for node in nodes:
        scene.get_pose(node)                   # fills pyrender's path cache
    cache = scene._path_cache
    return all(len(cache[n]) == 2 for n in nodes)


def set_points(mesh: "pyrender.Mesh", positions: np.ndarray) -> None:
    """Replace the positions of a one-primitive mesh and drop its cached bounds."""
    mesh.primitives[0].positions = positions
    mesh._bounds = None


class _FixedBounds(property):
    """Marks furscene's replacement of ``pyrender.Mesh.bounds``."""


# ---------------------------------------------------------------- programs
class ShaderCompileError(RuntimeError):
    """A fur shader failed to compile or link: message holds source and log."""


class FurProgram(ShaderProgram):
    """A fur shader program from assembled sources.

    Unlike pyrender's programs, errors are never swallowed: a compile or link failure raises
    :class:`ShaderCompileError`, and setting a uniform with a value of the wrong size raises. Setting
    a uniform the program does not use (compiled out by a define, or optimised away) is a no-op
    (:meth:`has_uniform` tells which it uses; :meth:`uniform_location` where).
    """

    def __init__(self, vertex: ShaderSource, fragment: ShaderSource, defines: Dict[str, object]):
        super().__init__(vertex_shader=None, fragment_shader=None, defines=dict(defines))
        self.vertex_source = vertex
        self.fragment_source = fragment
        self._uniforms: Dict[str, Tuple[int, int, int]] = {}
        self._sent: Dict[int, bytes] = {}      # location -> the value last given to the GL (this link's)
        self.material = self.lit = None   # the caller's: what the material uniforms, the lights were set from
        self.transform_feedback: Sequence[str] = ()
        self.key, self.cache_key = "", None   # files and defines as a sortable string; the cache's key

    def _add_to_context(self) -> None:
        if self._program_id is not None:
            raise ValueError("Shader program already in context")
        ids: List[int] = []
        prog = None
        try:
            # try/finally: a failed compile or link leaks neither the other
            # shader, nor the program, nor the VAO
            ids.append(self._compile(self.vertex_source, GL.GL_VERTEX_SHADER))
            ids.append(self._compile(self.fragment_source, GL.GL_FRAGMENT_SHADER))
            prog = GL.glCreateProgram()
            for sid in ids:
                GL.glAttachShader(prog, sid)
            if self.transform_feedback:
                import ctypes

                names = [ctypes.create_string_buffer(n.encode()) for n in self.transform_feedback]
                arr = (ctypes.POINTER(ctypes.c_char) * len(names))(
                    *[ctypes.cast(b, ctypes.POINTER(ctypes.c_char)) for b in names])
                GL.glTransformFeedbackVaryings(prog, len(names), arr, GL.GL_INTERLEAVED_ATTRIBS)
            GL.glLinkProgram(prog)
            if GL.glGetProgramiv(prog, GL.GL_LINK_STATUS) != GL.GL_TRUE:
                raise ShaderCompileError("fur program failed to link:\n" + _text(GL.glGetProgramInfoLog(prog)))
            if self._vao_id is None:
                self._vao_id = GL.glGenVertexArrays(1)
        except BaseException:
            if prog is not None:
                GL.glDeleteProgram(prog)
            raise
        finally:
            for sid in ids:
                GL.glDeleteShader(sid)
        self._program_id = prog
        self._uniforms = {}
        self._sent = {}
        self.material = self.lit = None
        count = GL.glGetProgramiv(prog, GL.GL_ACTIVE_UNIFORMS)
        for i in range(count):
            name, size, kind = GL.glGetActiveUniform(prog, i)
            name = _text(name)
            loc = GL.glGetUniformLocation(prog, name)
            self._uniforms[name] = (loc, int(kind), int(size))
            if name.endswith("[0]"):
                base = name[:-3]
                for k in range(int(size)):
                    key = f"{base}[{k}]"
                    self._uniforms[key] = (GL.glGetUniformLocation(prog, key), int(kind), 1)

    def bind(self) -> None:
        """Make this the current program (pyrender's private ``_bind``)."""
        self._bind()

    @property
    def vao(self) -> int:
        """The program's own empty VAO (pyrender's private ``_vao_id``), for attribute-less draws."""
        return self._vao_id

    @staticmethod
    def _compile(source: ShaderSource, stage: int) -> int:
        sid = GL.glCreateShader(stage)
        GL.glShaderSource(sid, source.text)
        GL.glCompileShader(sid)
        if GL.glGetShaderiv(sid, GL.GL_COMPILE_STATUS) != GL.GL_TRUE:
            log = _text(GL.glGetShaderInfoLog(sid))
            GL.glDeleteShader(sid)
            files = ", ".join(f"{i}: {f}" for i, f in enumerate(source.files))
            raise ShaderCompileError(
                f"fur shader '{source.files[0]}' failed to compile (source strings {files}):\n"
                f"{log}\n{source.numbered()}")
        return sid

    def set_block(self, block) -> None:
        """Set each ``(name, value, key)`` of ``block`` (:func:`furscene.render.uniforms.entry`): one
        the program holds with that key costs a lookup, no conversion."""
        uniforms, sent = self._uniforms, self._sent
        for name, value, key in block:
            entry = uniforms.get(name)
            if entry is not None and sent.get(entry[0]) != key:
                self.set_uniform(name, value)

    def has_uniform(self, name: str) -> bool:
        return name in self._uniforms

    def uniform_location(self, name: str) -> Optional[int]:
        return self._uniforms.get(name, (None,))[0]        # an array's at its first element, 'u_x[0]'

    def set_uniform(self, name, value, unsigned=False):
        """Set an active uniform; a no-op for one the program does not use, or for the value it
        already holds (every object and pass of a frame sets the frame's uniforms again; the GL
        call is most of a uniform's cost)."""
        entry = self._uniforms.get(name)
        if entry is None:
            return
        loc, kind, _ = entry
        array, sent = _upload.key(name, value)
        if self._sent.get(loc) == sent:
            return                                 # checked when it was first set
        _upload.upload(name, kind, loc, array, value)
        self._sent[loc] = sent


def _text(value) -> str:
    return value.decode(errors="replace") if isinstance(value, bytes) else str(value)


class FurProgramCache(ShaderProgramCache):
    """pyrender's program cache, extended with the fur programs.

    pyrender asks for its own programs by file name ('mesh.vert', ...) and
    gets exactly what pyrender would build. A request for a furscene stage
    (a name starting with ``fur_``) is assembled from furscene's shader
    folder with real defines. Programs are keyed by (GL context, shader
    files, sorted defines), as pyrender keys its own.
    """

    CAPACITY = 64
    """Fur programs kept per cache; the least recently used beyond it is deleted (its GL program and
    VAO). A variant is a few MB of driver memory: 300 variants held 500 MB more on llvmpipe."""

    def __init__(self, capacity: Optional[int] = None) -> None:
        super().__init__()
        self._capacity = 0
        self._fur_keys: "OrderedDict[tuple, None]" = OrderedDict()   # least recently used first
        self.evictions = 0
        """Number of fur programs deleted to stay within :attr:`capacity`."""
        self.capacity = self.CAPACITY if capacity is None else capacity
        self.compiles = 0
        """Number of fur programs built (tests use it to prove reuse)."""

    def touch(self, program: FurProgram) -> bool:
        """Whether ``program`` is still held (not evicted, not cleared); if so, it counts as just used."""
        held = self._program_cache.get(program.cache_key) is program     # not one built again since
        if held:
            self._fur_keys.move_to_end(program.cache_key)
        return held

    @property
    def capacity(self) -> int:
        """Fur programs kept; lowering it deletes the least recently used beyond it now."""
        return self._capacity

    @capacity.setter
    def capacity(self, value: int) -> None:
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ValueError(f"program cache capacity must be an integer >= 1, got {value!r}")
        self._capacity = int(value)
        self._trim()

    def _trim(self) -> None:
        while len(self._fur_keys) > self._capacity:
            old, _ = self._fur_keys.popitem(last=False)
            evicted = self._program_cache.pop(old, None)
            if evicted is not None:
                evicted.delete()            # glDeleteProgram and its VAO, in this (its) context
                self.evictions += 1

    @staticmethod
    def is_fur_stage(name: str | None) -> bool:
        return bool(name) and name.startswith("fur_")

    def get_program(self, vertex_shader, fragment_shader, geometry_shader=None, defines=None):
        if not self.is_fur_stage(vertex_shader):
            return super().get_program(vertex_shader, fragment_shader, geometry_shader, defines)
        return self.get_fur_program(vertex_shader, fragment_shader, defines or {})

    def get_fur_program(self, vertex_shader: str, fragment_shader: str,
                        defines: Dict[str, object], transform_feedback: Sequence[str] = ()) -> FurProgram:
        cid = OpenGL.contextdata.getContext()
        key = (cid, "furscene", vertex_shader, fragment_shader, tuple(transform_feedback),
               tuple(sorted(defines.items())))
        program = self._program_cache.get(key)
        if program is None:
            program = FurProgram(assemble(vertex_shader, defines), assemble(fragment_shader, defines),
                                 defines)
            program.transform_feedback = tuple(transform_feedback)
            program.key = repr(key[2:])      # sortable, the same in every run (state-sorted draws)
            program.cache_key = key
            program._add_to_context()
            self.compiles += 1
            self._program_cache[key] = program
            self._fur_keys[key] = None
            self._trim()
        else:
            self._fur_keys.move_to_end(key)
        return program

    def fur_program_count(self) -> int:
        """Fur programs held now (at most :attr:`capacity`)."""
        return len(self._fur_keys)

    def clear(self) -> None:
        self._fur_keys.clear()
        super().clear()


# ---------------------------------------------------------------- contexts
# pyrender's EGL contexts live on the display eglGetPlatformDisplayEXT gives
# for the first EGL device; its delete() (also run by __del__) calls
# eglTerminate on that display, which ends every context on it. furscene's
# contexts live on a display of their own (Mesa's surfaceless platform: a
# distinct EGLDisplay on the same driver), which only furscene terminates, when its last context is gone.
_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_own_display = None
_own_contexts = 0


def _own_egl_display():
    """furscene's own EGL display (made once), or None where Mesa's surfaceless platform is missing."""
    global _own_display
    if _own_display is None:
        import ctypes

        from OpenGL import EGL
        from pyrender.platforms import egl as pyrender_egl

        get = pyrender_egl._get_egl_func("eglGetPlatformDisplayEXT", EGL.EGLDisplay, ctypes.c_int,
                                         ctypes.c_void_p, ctypes.c_void_p)
        display = get(_EGL_PLATFORM_SURFACELESS_MESA, None, None) if get is not None else None
        if display:
            _own_display = display
    return _own_display


def _fur_egl_platform_class():
    from pyrender.platforms.egl import EGLDevice, EGLPlatform, get_default_device

    class FurEGLPlatform(EGLPlatform):
        """pyrender's EGL platform on furscene's display; deleting it ends only its own context."""

        def __init__(self, width: int, height: int) -> None:
            display = _own_egl_display()
            # without the surfaceless platform: pyrender's display, shared
            # (then a pyrender renderer's delete() still ends ours)
            self._shared_display = display is None
            super().__init__(width, height, device=get_default_device() if display is None
                             else EGLDevice(None))
            if display is not None:
                self._egl_device.get_display = lambda: display

        def init_context(self) -> None:
            global _own_contexts
            super().init_context()
            if not self._shared_display:
                _own_contexts += 1

        def delete_context(self) -> None:
            global _own_contexts, _own_display
            from OpenGL.EGL import (EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglGetCurrentContext,
                                    eglMakeCurrent, eglTerminate)

            if self._egl_display is None or self._egl_context is None:
                self._egl_display = None
                return
            if eglGetCurrentContext() == self._egl_context:
                eglMakeCurrent(self._egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            eglDestroyContext(self._egl_display, self._egl_context)
            self._egl_context = None
            if not self._shared_display:
                _own_contexts -= 1
                if _own_contexts == 0:
                    eglTerminate(self._egl_display)
                    _own_display = None
            self._egl_display = None

    return FurEGLPlatform


_PLATFORM_CLASS = None


def egl_context(width: int, height: int):
    """A current headless EGL context on furscene's own display (see above)."""
    global _PLATFORM_CLASS
    from .ownership import claim_gl

    claim_gl()                 # in a child forked after its parent rendered, EGL would hang
    if _PLATFORM_CLASS is None:
        _PLATFORM_CLASS = _fur_egl_platform_class()
    platform = _PLATFORM_CLASS(width, height)
    platform.init_context()
    platform.make_current()
    return platform


def egl_release(platform) -> None:
    """Destroy a context from :func:`egl_context` (the display ends with its last context)."""
    platform.delete_context()


def _pyrender_egl_release(platform) -> None:
    """Destroy a pyrender EGL context, leaving pyrender's display up for its other contexts."""
    from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglMakeCurrent

    if platform._egl_context is not None:
        eglMakeCurrent(platform._egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
        eglDestroyContext(platform._egl_display, platform._egl_context)
        platform._egl_context = None
    # the platform's __del__ would call eglTerminate on the shared display
    platform._egl_display = None


def release_offscreen(renderer: "pyrender.OffscreenRenderer") -> None:
    """Free a pyrender OffscreenRenderer without ending the other pyrender contexts of its display.

    Its own ``delete()`` (also run by ``__del__``) calls ``eglTerminate`` on
    the display all of pyrender's EGL contexts share (furscene's are on their own).
    """
    if getattr(renderer, "_platform", None) is None:
        return
    renderer._platform.make_current()
    renderer._renderer.delete()
    if hasattr(renderer._platform, "_egl_display"):
        _pyrender_egl_release(renderer._platform)
    else:  # pragma: no cover - another platform owns its context alone
        renderer._platform.delete_context()
    renderer._renderer = None
    renderer._platform = None


# ---------------------------------------------------------------- renderer
#: draw_fur(scene, fur_node, V, P, opaque) draws one furry object; the
#: renderer calls it once with opaque=True (skins) then once with
#: opaque=False (shells) for every furry object, in its own order.
FurCallback = Callable[["pyrender.Scene", "pyrender.Node", np.ndarray, np.ndarray, bool], None]


class SceneRenderer(pyrender.Renderer):
    """pyrender's renderer with a forward pass whose order we control.

    Plain mesh nodes are drawn by pyrender's own code (program, lighting,
    material and state), so they render exactly as pyrender renders them.
    Nodes for which ``is_fur(node)`` is true are not drawn by pyrender:
    each furry object is handed to ``draw_fur`` once for its opaque skin
    (after the opaque plain meshes) and once for its shells, which are
    interleaved with pyrender's transparent nodes from far to near.
    """

    def __init__(self, width: int, height: int) -> None:
        super().__init__(width, height)
        self._program_cache = FurProgramCache()

    @property
    def program_cache(self) -> FurProgramCache:
        return self._program_cache

    def resize(self, width: int, height: int) -> None:
        self.viewport_width = width
        self.viewport_height = height

    def camera_matrices(self, scene) -> Tuple[np.ndarray, np.ndarray]:
        """(V, P): world-to-camera and projection of the scene's main camera."""
        return self._get_camera_matrices(scene)

    def upload(self, scene, flags=RenderFlags.NONE, skip=()) -> None:
        """Bring the scene's meshes and textures into the context, but the meshes of the nodes in ``skip``."""
        meshes = {n.mesh for n in scene.mesh_nodes.difference(skip)}      # all _update_context reads
        self._update_context(SimpleNamespace(meshes=meshes, lights=scene.lights), flags)

    def forward(self, scene, fur_roots: Sequence["pyrender.Node"], draw_fur: FurCallback,
                flags=RenderFlags.NONE, drawn=None, before_plain: Optional[Callable[[], None]] = None,
                after_plain: Optional[Callable[[], None]] = None) -> None:
        """Draw the scene into the bound framebuffer (already cleared). ``drawn``: the furry roots to draw,
        ``(root, distance, state)`` (default: all ``fur_roots``, one state); skins grouped by ``state``
        (sortable: program, mesh), near to far in a group; shells far to near among transparent nodes.
        ``before_plain()`` and ``after_plain()`` are called around each of pyrender's own draws among the
        furry ones (it sets GL state of its own)."""
        if flags & (RenderFlags.SHADOWS_ALL | RenderFlags.DEPTH_ONLY | RenderFlags.SEG):
            raise ValueError("furscene renders colour only; pyrender's shadow, depth-only and "
                             "segmentation flags are not supported")
        self.upload(scene, flags, fur_roots)     # bounds proxies: never drawn, never uploaded
        V, P = self._get_camera_matrices(scene)
        cam_pos = scene.get_pose(scene.main_camera_node)[:3, 3]

        solid, trans = [], []
        for node in scene.mesh_nodes.difference(fur_roots):
            if not node.mesh.is_visible:
                continue
            (trans if node.mesh.is_transparent else solid).append(node)

        def distance(node):
            return float(np.linalg.norm(scene.get_pose(node)[:3, 3] - cam_pos))

        # far to near, ties broken by name and id so the order never depends
        # on set iteration
        def order(node):
            return (-distance(node), node.name or "", id(node))

        if drawn is None:
            drawn = [(root, distance(root), "") for root in fur_roots]
        for node in sorted(solid, key=order):
            self._draw_plain(scene, node, V, P, cam_pos, flags)
        if solid and after_plain:
            after_plain()
        for root, _, _ in sorted(drawn, key=lambda it: (it[2], it[1], it[0].name or "", id(it[0]))):
            draw_fur(scene, root, V, P, True)
        items = [(order(n), 0, n) for n in trans] + [((-d, r.name or "", id(r)), 1, r) for r, d, _ in drawn]
        for _, is_fur, node in sorted(items, key=lambda it: it[0]):
            if is_fur:
                draw_fur(scene, node, V, P, False)
            else:
                before_plain and before_plain()
                self._draw_plain(scene, node, V, P, cam_pos, flags)
                after_plain and after_plain()
        GL.glUseProgram(0)

    def _draw_plain(self, scene, node, V, P, cam_pos, flags) -> None:
        # the body of pyrender's Renderer._forward_pass for one node
        for primitive in node.mesh.primitives:
            program = self._get_primitive_program(primitive, flags, ProgramFlags.USE_MATERIAL)
            program._bind()
            program.set_uniform("V", V)
            program.set_uniform("P", P)
            program.set_uniform("cam_pos", cam_pos)
            if not (flags & RenderFlags.FLAT):
                self._bind_lighting(scene, program, node, flags)
            self._bind_and_draw_primitive(primitive=primitive, pose=scene.get_pose(node),
                                          program=program, flags=flags)
            self._reset_active_textures()

    def delete(self) -> None:
        self._program_cache.clear()
        super().delete()


install_numpy2_fixes()
