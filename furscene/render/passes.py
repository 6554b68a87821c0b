"""The fur's draw passes: skin and shells, the one-pass march, fins, the report's polygon.

Each pass draws one furry object with the :class:`~furscene.render.frame.FrameState`
and :class:`~furscene.render.frame.ObjectState` it is given; the uniforms
every fur program shares are set by :func:`set_fur_uniforms`.
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL
import OpenGL.contextdata

from ..fur import furmath
from ..fur.hairscale import hair_scale
from ..fur.strand import GRAVITY_DOWN, lean_strength, rest_flow_direction
from ..geometry.proxy import choose_level
from .frame import FrameState, ObjectState, bounding_sphere, object_state, translation
from .variant import (FIN_VERTEX_SHADER, posed_look, FRAGMENT_SHADER, MARCH_FRAGMENT_SHADER, POLYGON_FRAGMENT_SHADER,
                      POLYGON_VERTEX_SHADER, VERTEX_SHADER, asset_switches, march_switches, polygon_defines,
                      shader_defines)
from .asset import fin_vertex_ids, set_asset_uniforms
from .drawstate import DrawState
from .posing import bind_pose, pose_switches
from .pattern import set_param_uniforms, set_pattern_uniforms, uses_coverage, uses_noise
from .uniforms import entry as uniform_entry
from . import batch

__all__ = ["ShellPass", "MarchPass", "FinPass", "PolygonPass", "set_fur_uniforms", "set_model",
           "set_lighting", "polygon_phase"]


def skin_rig(frame: FrameState, node):
    """The rig whose skin the object's VAO needs this frame (None unless it is skinned now)."""
    pose = frame.poses.get(node)
    return node.rig if pose is not None and pose.matrices is not None else None


def set_model(program, obj: ObjectState) -> None:
    program.set_uniform("u_model", obj.model)
    program.set_uniform("u_normal_matrix", obj.normal_matrix)


def set_lights(program, frame: FrameState, origin) -> None:
    """The frame's lights and camera, relative to ``origin``."""
    set_ = program.set_uniform
    lights = frame.lights
    point = frame.shared("point lights", None, lambda: bool(np.any(lights.vec[:lights.count, 3] > 0.5)))
    if program.lit is frame and not point:
        set_("u_cam_pos", frame.cam_pos - origin)
        return                     # this frame's directional lights: the program has them already
    program.lit = frame
    for i in range(lights.count):
        v = lights.vec[i]
        if v[3] > 0.5:  # a point light's position
            v = v.copy()
            v[:3] -= origin
        set_(f"u_light_vec[{i}]", v)
        set_(f"u_light_radiance[{i}]", lights.radiance[i])
        set_(f"u_light_spot[{i}]", lights.spot[i])
        set_(f"u_light_spot_offset[{i}]", float(lights.offset[i]))
    set_("u_ambient_light", frame.ambient)
    set_("u_cam_pos", frame.cam_pos - origin)


def set_material(program, params) -> None:
    """The fur's colours and shading constants: every parameter's own uniform the program has."""
    set_param_uniforms(program, params)


def set_lighting(program, frame: FrameState, params, origin) -> None:
    """Lights (relative to ``origin``), camera and the fur's material."""
    set_lights(program, frame, origin)
    set_material(program, params)


def wind_uniforms(scene, node, time: float, pose=None):
    """The wind as the shader gets it (world units), or None without wind."""
    return furmath.wind_world(node.params, scene.get_pose(node) if pose is None else pose, node.mesh_data, time)


def set_bend_uniforms(program, frame: FrameState, node, obj: ObjectState) -> None:
    """Gravity (world down), the comb's rotation to world and the spring's lag, where on."""
    params, set_ = node.params, program.set_uniform
    if params.gravity > 0.0:
        set_("u_gravity", GRAVITY_DOWN)     # its strength is the parameter's own uniform
    if params.pattern == "strands" and params.lean > 0.0:
        def lean():
            d = obj.model[:3, :3] @ rest_flow_direction(params, node.mesh_data)
            return d / max(float(np.linalg.norm(d)), 1e-30), lean_strength(params.lean)

        direction, strength = frame.shared("lean", node, lean)      # once a frame for all its passes
        set_("u_lean_dir", direction)
        set_("u_lean_strength", strength)
    if params.comb_map is not None:
        set_("u_comb_matrix", params.comb_strength * obj.model[:3, :3] / obj.scale)
    if params.stiffness > 0.0:
        lag = frame.lags.get(node)
        if lag is None or lag.shape == (4, 4):   # a skinned object's lags are its joints' (posing.py)
            set_("u_lag", np.zeros((4, 4)) if lag is None else lag)


def _placement_uniforms(program, frame: FrameState, scene, node, obj: ObjectState) -> None:
    """The uniforms that follow the object's placement, the camera and the time (not the lights)."""
    origin = obj.origin
    set_model(program, obj)
    set_ = program.set_uniform
    set_("u_view_proj", frame.P @ frame.V @ translation(origin))
    set_("u_length", node.length_object * obj.scale)
    wind = wind_uniforms(scene, node, frame.time, frame.pose(scene, node))
    if wind is not None:
        set_("u_wind_dir", wind["direction"])
        set_("u_wind_strength", wind["strength"])
        set_("u_wind_phase", wind["phase"])
        set_("u_wind_wavenumber", wind["wavenumber"])
        set_("u_center", wind["center"] - origin)
        set_("u_radius", wind["radius"])
    set_bend_uniforms(program, frame, node, obj)
    set_("u_radius_world", node.mesh_data.radius * obj.scale)


class _Recorder:
    """Stands in for a program: keeps what :func:`_placement_uniforms` sets, as a uniform block."""

    def __init__(self) -> None:
        self.block = []

    def set_uniform(self, name, value, unsigned=False) -> None:
        self.block.append(uniform_entry(name, value))


_BLOCKS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # FurNode -> (key, anchors, block)


def placement_block(frame: FrameState, scene, node, obj: ObjectState) -> tuple:
    """The object's placement uniforms as a block (:meth:`FurProgram.set_block`), worked out once and
    kept across frames while what they follow stays: its placement, parameters, mesh, the camera, the
    time and its spring's lag. Every pass of every frame of a still object reuses it."""
    lag = frame.lags.get(node)
    camera = frame.shared("camera bytes", None, lambda: frame.V.tobytes() + frame.P.tobytes())
    key = (id(obj), id(node.params), id(node.mesh_data), frame.time, camera,
           None if lag is None else np.asarray(lag, np.float64).tobytes())
    kept = _BLOCKS.get(node)
    if kept is not None and kept[0] == key and kept[1][0] is obj and kept[1][1] is node.params:
        return kept[2]
    recorder = _Recorder()
    _placement_uniforms(recorder, frame, scene, node, obj)
    block = tuple(recorder.block)
    _BLOCKS[node] = (key, (obj, node.params, node.mesh_data), block)
    return block


def set_fur_uniforms(program, frame: FrameState, scene, node, obj: ObjectState, n_layers: int,
                     resources) -> None:
    """Every uniform (and texture) the shell, march and fin programs share.

    What follows the object's placement, the frame's lights and time is set for every object; what
    follows only its parameters and mesh (colours, pattern, the layer count) only when the program
    last had other ones (:attr:`FurProgram.material`): objects with equal parameters share them.
    """
    params, mesh = node.params, node.mesh_data
    origin = obj.origin
    program.set_block(placement_block(frame, scene, node, obj))
    set_lights(program, frame, origin)
    set_ = program.set_uniform
    if uses_noise(params):
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D, resources.noise_texture(params.frequency, params.seed))
    if uses_coverage(params):
        GL.glActiveTexture(GL.GL_TEXTURE1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, resources.coverage_texture(n_layers, params.softness, node.fur_space))
        GL.glActiveTexture(GL.GL_TEXTURE0)
    set_asset_uniforms(program, asset_switches(params, mesh), params, mesh, resources, n_layers)
    last = program.material
    if (last is not None and last[1] is mesh and last[2] == n_layers
            and (last[0] is params or last[0] == params)):      # equal parameters of another object
        return
    set_("u_layers", n_layers)
    set_("u_obj_center", np.zeros(3))  # the uploaded positions are centred
    set_("u_obj_radius", mesh.radius)
    if uses_noise(params):
        set_("u_noise", 0)
    if uses_coverage(params):
        set_("u_coverage", 1)
    set_pattern_uniforms(program, params)     # every parameter's own uniform too
    program.material = (params, mesh, n_layers)


PREMULTIPLIED = (GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
"""Blend factors of a premultiplied colour over the frame (the march)."""


class _Pass:
    def __init__(self, program_cache, resources, stats, gl: DrawState = None) -> None:
        self.program_cache = program_cache
        self.resources = resources
        self.stats = stats
        self.gl = DrawState() if gl is None else gl      # the renderer's passes share one
        self._memo: dict = {}

    MEMO_SIZE = 4096
    """Objects whose programs a pass remembers (then it forgets them all: a long run of short-lived objects)."""

    vertex_light = False
    """Whether this pass's shells may light the strands at their vertices (FUR_LIGHT_VERTEX) in a frame
    without spot lights: the shells' pass (its fragments shade their own layer's height)."""

    def _program(self, vertex, fragment, frame: FrameState, node, skin=False, fin=False, extra=None, drop=()):
        """The object's program for this pass: its defines assembled once per (object, parameters, mesh,
        pose switches), remembered while the cache still holds it (not evicted, not cleared); ``drop``:
        defines left out (code a range of layers does not reach)."""
        switches = pose_switches(frame.poses.get(node))
        rigged = getattr(node, "rig", None) is not None
        vertex_light = self.vertex_light and not fin and not has_spot_lights(frame.lights)

        def build():
            defines = shader_defines(node.params, node.fur_space, skin=skin, n_lights=frame.lights.count,
                                     fin=fin, mesh=node.mesh_data, vertex_light=vertex_light)
            defines = posed_look(defines, switches, rigged)
            if extra:
                defines.update(extra)
            for name in drop:
                defines.pop(name, None)
            return self.program_cache.get_fur_program(vertex, fragment, defines)

        key = (OpenGL.contextdata.getContext(), vertex, fragment, id(node), skin, fin, frame.lights.count,
               tuple(sorted(extra.items())) if extra else (), tuple(sorted(switches.items())), rigged, vertex_light, tuple(drop))
        anchors = (node, node.params, node.mesh_data)
        hit = self._memo.get(key)
        if hit is not None and all(a is b for a, b in zip(hit[0], anchors)) and self.program_cache.touch(hit[1]):
            return hit[1]
        if len(self._memo) >= self.MEMO_SIZE:
            self._memo = {}
        program = build()
        self._memo[key] = (anchors, program)
        return program

    def _begin(self, fragment, frame: FrameState, scene, node, n_layers: int, skin: bool = False, extra=None,
               drop=()):
        """Bind the shell vertex stage with ``fragment`` (and the ``extra`` defines, without ``drop``), the
        object's uniforms and mesh; fill, cull. Returns the program, the GPU mesh and the object's state."""
        gm = self.resources.mesh(node.mesh_data, params=node.params, rig=skin_rig(frame, node))
        program = self._program(VERTEX_SHADER, fragment, frame, node, skin=skin, extra=extra, drop=drop)
        program.bind()
        obj = frame.object(scene, node)
        set_fur_uniforms(program, frame, scene, node, obj, n_layers, self.resources)
        GL.glBindVertexArray(gm.vao)
        bind_pose(program, self.resources, frame.poses.get(node), "shells", gm.n_vertices, None, obj.scale,
                  self.gl, gm.vao)
        self.gl.fill()
        self.gl.cull(node.params.double_sided)
        return program, gm, obj


MAX_BATCH_TRIANGLES = 1 << 20
"""Shell triangles per instanced call on a software renderer. llvmpipe bins a whole call's triangles
before it rasterises them and queues flushed scenes, so a dense mesh's N shells held ~33 bytes per
triangle per layer (icosphere 7, 30 layers: +300 MB); waiting after each batch bounds that."""


def layer_batches(first: int, count: int, n_triangles: int, limit=None):
    """(first layer, layers) of each call drawing ``count`` shells of ``n_triangles``, at most ``limit``
    (default :data:`MAX_BATCH_TRIANGLES`) triangles a call (one layer at least)."""
    limit = MAX_BATCH_TRIANGLES if limit is None else limit
    step = max(1, int(limit) // max(int(n_triangles), 1))
    return [(a, min(step, first + count - a)) for a in range(first, first + count, step)]


UNDERCOAT_SPLIT_MIN_LAYERS = 8
"""The shells above the undercoat's reach draw with a program without it where at least this many layers
lie above it (fewer: the extra program's switch and uniforms are not worth it)."""


def undercoat_layers(params, n_layers: int) -> int:
    """The first layer the strands' undercoat cannot reach (``n_layers``: it reaches them all, or there is none
    worth splitting off). A shell fragment of layer k samples the pattern at least at height (k - 1) / N (its
    jittered height; k / N without jitter), and the undercoat stands below u_under_length there
    (fur_strands_pars.glsl): from layer floor(L N) + 2 on, a program without FUR_UNDERCOAT draws the same image.
    The asset's hair scale (a fraction in (0, 1]) only raises the pattern's height h / l; a user's length map
    is not split (its values are not bounded by 1)."""
    n = int(n_layers)
    if params.pattern != "strands" or params.undercoat_density <= 0.0 or params.length_map is not None:
        return n
    k = int(math.floor(params.undercoat_length * n)) + 2
    return k if n - k >= UNDERCOAT_SPLIT_MIN_LAYERS else n


def has_spot_lights(lights) -> bool:
    """Whether a spot light is among the frame's lights: its cone can be narrower than a triangle, so the
    strands are then lit per fragment, not at the vertices (FUR_LIGHT_VERTEX)."""
    return bool(np.any(np.asarray(lights.spot)[:lights.count, 3] != 0.0))


def _software_gl() -> bool:
    name = GL.glGetString(GL.GL_RENDERER) or b""
    return b"llvmpipe" in name or b"softpipe" in name


def pixels_per_unit(frame: FrameState, node, obj: ObjectState) -> float:
    """Pixels an object unit spans on screen at the object's nearest point (its fur-padded bounding
    sphere's; inf when the camera is inside it)."""
    P = frame.P
    px = abs(float(P[1, 1])) * 0.5 * frame.height * obj.scale
    if abs(float(P[3, 3])) > 0.5:          # orthographic: the same at every depth
        return px
    center = frame.V[:3, :3] @ obj.origin + frame.V[:3, 3]
    _, radius = bounding_sphere(frame, node)
    near = -float(center[2]) - (radius + node.length_object) * obj.scale
    return px / near if near > 1e-12 else math.inf


class ShellPass(_Pass):
    """The opaque skin (layer 0) and the blended shells, instanced or one call per layer node.

    A dense mesh's skin and shells are drawn from a coarser index buffer over its own vertices where its
    triangles are small on screen (:mod:`furscene.geometry.proxy`: its outline and depth within a quarter
    pixel); :attr:`proxy` False draws them from the full mesh."""

    _software = None
    proxy = True
    vertex_light = True

    def shell_indices(self, frame: FrameState, node, obj: ObjectState, gm, n_layers: int):
        """(index buffer, index count) the skin and shells of ``node`` are drawn from this frame: a proxy
        level's, or None and the mesh's own count. Posed objects (skinned, deformed) keep the full mesh."""
        if not self.proxy or node.params.draw == "layers" or frame.poses.get(node) is not None:
            return None, gm.count
        # once a frame for the object's skin and shells (the undercoat's split draws the shells in two parts)
        return frame.shared(("shell indices", n_layers), node,
                            lambda: self._proxy_indices(frame, node, obj, gm, n_layers))

    def _proxy_indices(self, frame: FrameState, node, obj: ObjectState, gm, n_layers: int):
        mesh = node.mesh_data
        if mesh.n_faces < 2:
            return None, gm.count
        proxies = self.resources.shell_proxies(mesh)
        if not proxies.levels:
            return None, gm.count
        i = choose_level(proxies.levels, pixels_per_unit(frame, node, obj),
                         node.length_object / max(n_layers, 1))
        if i is None:
            return None, gm.count
        return proxies.ibo(i), 3 * len(proxies.levels[i].faces)

    def state_key(self, frame: FrameState, node) -> tuple:
        """A sortable key of the skin's GL state (program, mesh): equal keys draw one after another."""
        program = self._program(VERTEX_SHADER, FRAGMENT_SHADER, frame, node, skin=True)
        return (program.key, node.mesh_data.fingerprint())

    def draw(self, frame: FrameState, scene, node, n_layers: int, first: int, count: int, opaque: bool) -> None:
        top = count if opaque or node.params.draw == "layers" else undercoat_layers(node.params, n_layers) - first
        if 0 < top < count:   # the layers above the undercoat's reach: a program without it, the same image
            self._draw(frame, scene, node, n_layers, first, top, opaque)
            self._draw(frame, scene, node, n_layers, first + top, count - top, opaque, drop=("FUR_UNDERCOAT",))
        else:
            self._draw(frame, scene, node, n_layers, first, count, opaque, drop=("FUR_UNDERCOAT",) if top <= 0 else ())

    def _draw(self, frame: FrameState, scene, node, n_layers: int, first: int, count: int, opaque: bool,
              drop=()) -> None:
        params = node.params
        program, gm, obj = self._begin(FRAGMENT_SHADER, frame, scene, node, n_layers, skin=opaque, drop=drop)
        if opaque:
            self.gl.opaque()
        else:
            self.gl.over()
        if opaque or params.draw != "layers":
            if self._software is None:
                self._software = _software_gl()
            ibo, indices = self.shell_indices(frame, node, obj, gm, n_layers)
            if ibo is not None:
                GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ibo)   # into the mesh's VAO, restored below
            try:
                batches = layer_batches(first, count, indices // 3) if self._software else [(first, count)]
                for k, (a, n) in enumerate(batches):
                    if k:
                        GL.glFinish()  # the previous batch rasterised: its binned triangles freed
                    program.set_uniform("u_layer_first", a)
                    GL.glDrawElementsInstanced(GL.GL_TRIANGLES, indices, GL.GL_UNSIGNED_INT, None, n)
                    self.stats.draw_calls += 1
                    self.stats.triangles += n * (indices // 3)
            finally:
                if ibo is not None:
                    GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, gm.ibo)
            return
        # one call per layer node, from the inside out, each at its pose
        for layer_node in node.layer_nodes[first:first + count]:
            program.set_uniform("u_layer_first", layer_node.layer)
            set_model(program, object_state(scene.get_pose(layer_node), node.mesh_data.center, obj.origin))
            GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, 1)
            self.stats.draw_calls += 1
            self.stats.triangles += gm.count // 3

    def run_drop(self, frame: FrameState, node, n_layers: int, first: int, count: int, opaque: bool):
        """The defines left out of the object's shells (or skin) drawn in one program, or None where
        they need two (the layers above the undercoat's reach) or layer nodes, or the frame has lights set
        relative to each object (point, spot): not one call for a run (:mod:`furscene.render.batch`)."""
        params, lights = node.params, frame.lights
        if frame.shared("placed lights", None, lambda: bool(np.any(lights.vec[:lights.count, 3] > 0.5))
                        or has_spot_lights(lights)):
            return None
        if opaque:
            return ()
        if params.draw != "instanced":
            return None
        top = undercoat_layers(params, n_layers) - first
        if 0 < top < count:
            return None
        mesh = node.mesh_data
        if mesh.n_faces >= 2 and self.proxy and self.resources.shell_proxies(mesh).levels:
            return None            # its proxy level is chosen by its size on screen
        return ("FUR_UNDERCOAT",) if top <= 0 else ()

    def draw_run(self, frame: FrameState, scene, nodes, n_layers: int, first: int, count: int, opaque: bool,
                 drop, size: int) -> None:
        """The skins (``opaque``) or shells of ``nodes`` (one mesh and parameters, in this order), ``size``
        objects a call (:mod:`furscene.render.batch`), as :meth:`draw` draws each of them."""
        node = nodes[0]
        extra = {"FUR_BATCH": size, "FUR_BATCH_TEXELS": batch.BATCH_TEXELS}
        program, gm, _ = self._begin(FRAGMENT_SHADER, frame, scene, node, n_layers, skin=opaque, extra=extra,
                                     drop=drop)
        if opaque:
            self.gl.opaque()
        else:
            self.gl.over()
        if self._software is None:
            self._software = _software_gl()
        triangles = gm.count // 3
        per_call = size
        if self._software:
            per_call = max(1, min(size, MAX_BATCH_TRIANGLES // max(count * triangles, 1)))
        program.set_uniform("u_layer_first", first)
        program.set_uniform("u_batch_layers", count)
        location = program.uniform_location("u_batch[0]")

        def block_of(n, obj):
            return placement_block(frame, scene, n, obj)

        for k in range(0, len(nodes), per_call):
            part = nodes[k:k + per_call]
            if k and self._software:
                GL.glFinish()  # the previous call rasterised: its binned triangles freed
            data = batch.placements(frame, scene, part, block_of)
            batch.upload_vec4(location, data)
            GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, len(part) * count)
            self.stats.draw_calls += 1
            self.stats.triangles += len(part) * count * triangles


def march_slabs(n_layers: int, slabs: int):
    """(first top layer, stride, slab shells, layers per slab) of a march over layers 1 .. N-1 in
    ``slabs`` slabs: evenly sized, at most one a layer, the top slab's shell the outermost (N-1).
    The stride between the slabs' shells is the layers a slab walks: one uniform serves both."""
    above = int(n_layers) - 1
    if above < 1:
        return max(above, 0), 1, 1, 1
    per = -(-above // max(1, min(int(slabs), above)))      # ceil: the top slabs are full
    count = -(-above // per)
    return above - (count - 1) * per, per, count, per


class MarchPass(_Pass):
    """The outermost shell (or one shell per slab, inside out) whose fragments composite the layers'
    hairs below it."""

    def draw(self, frame: FrameState, scene, node, n_layers: int) -> None:
        params = node.params
        first, stride, count, per = march_slabs(n_layers, params.march_slabs)
        program, gm, obj = self._begin(MARCH_FRAGMENT_SHADER, frame, scene, node, n_layers,
                                       extra=march_switches(params, n_layers, per))
        program.set_uniform("u_layer_first", first)
        program.set_uniform("u_layer_stride", stride)   # also the layers each slab's fragments walk
        program.set_uniform("u_model_inv", np.linalg.inv(obj.model))
        self.gl.blend(PREMULTIPLIED)                     # premultiplied, over the skin
        self.gl.depth_mask(False)
        GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, count)
        self.stats.draw_calls += 1


class FinPass(_Pass):
    """The fins of one object: blended, depth-tested, not written, both sides."""

    def draw(self, frame: FrameState, scene, node, n_layers: int) -> None:
        gm = self.resources.mesh(node.mesh_data, "fins", params=node.params, rig=skin_rig(frame, node))
        program = self._program(FIN_VERTEX_SHADER, FRAGMENT_SHADER, frame, node, fin=True)
        program.bind()
        obj = frame.object(scene, node)
        set_fur_uniforms(program, frame, scene, node, obj, n_layers, self.resources)
        GL.glBindVertexArray(gm.vao)
        pose = frame.poses.get(node)
        bind_pose(program, self.resources, pose, "fins", gm.n_vertices,
                  fin_vertex_ids(node.mesh_data) if pose is not None and pose.positions is not None else None,
                  obj.scale, self.gl, gm.vao)
        self.gl.cull(True)
        self.gl.over()
        GL.glDrawElements(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None)
        self.stats.draw_calls += 1


class PolygonPass(_Pass):
    """The report's background polygon: one camera-facing square through the centre."""

    def draw(self, frame: FrameState, scene, node) -> None:
        params = node.params
        V, P = frame.V, frame.P
        program = self.program_cache.get_fur_program(
            POLYGON_VERTEX_SHADER, POLYGON_FRAGMENT_SHADER, polygon_defines(frame.lights.count))
        program.bind()
        M = frame.pose(scene, node)
        scale = furmath.uniform_scale(M)
        cam = np.linalg.inv(V)
        obj_center, obj_radius = bounding_sphere(frame, node)     # a posed object's where it is now
        radius = obj_radius * scale
        # the ring reaches as far as the longest hair: the asset's hair scale may shorten every hair
        # (fur longer than a sphere's radius), and a ring at the unscaled reach shows through the shells
        length = node.length_object * scale * float(np.max(hair_scale(params, node.mesh_data), initial=1e-6))
        center = (M @ np.append(obj_center, 1.0))[:3]
        # a sphere's outline seen from distance D lies, projected onto the
        # plane through its centre, at R D / sqrt(D^2 - R^2): put the ring there
        D = float(np.linalg.norm(cam[:3, 3] - center))
        if D <= radius:
            return      # the camera inside the object's sphere: it has no outline to put a ring on

        def outline(r):
            return r * D / math.sqrt(max(D * D - r * r, 1e-12 * D * D))

        r_in, r_out = outline(radius), outline(radius + length)
        radius, length = r_in, max(r_out - r_in, 1e-12 * r_in)
        set_ = program.set_uniform
        set_("u_view_proj", P @ V @ translation(center))
        set_("u_center", np.zeros(3))
        set_("u_right", cam[:3, 0])
        set_("u_up", cam[:3, 1])
        set_("u_extent", (radius + length) * 1.05)
        set_("u_radius", radius)
        set_("u_length", length)
        hairs = max(1.0, round(params.frequency / math.pi))
        set_("u_hairs", hairs)
        set_("u_phase", math.fmod(hairs * polygon_phase(M[:3, :3] / scale, V[:3, :3]), 2.0 * math.pi))
        set_("u_softness", params.softness)
        set_lighting(program, frame, params, center)
        GL.glBindVertexArray(program.vao)
        self.gl.cull(True)
        self.gl.over()
        GL.glDrawArrays(GL.GL_TRIANGLE_STRIP, 0, 4)
        self.stats.draw_calls += 1


def polygon_phase(rotation: np.ndarray, view_rotation: np.ndarray) -> float:
    """Rotation angle (radians) the report's polygon's hair phase follows.

    The object's rotation seen from the camera, as roll (about the view
    axis) plus yaw and pitch: the rim's hairs turn with a spinning sphere.
    """
    R = view_rotation @ rotation          # object axes in camera space
    roll = math.atan2(R[1, 0], R[0, 0])
    yaw = math.atan2(R[0, 2], R[2, 2])
    pitch = math.atan2(-R[1, 2], R[2, 2])
    return roll + yaw + pitch
