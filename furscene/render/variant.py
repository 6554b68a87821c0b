"""The fur's shader variant: which code a furry object compiles.

A define exists only where code changes (a feature on or off, a mode), plus
the model's fixed constants (:mod:`furscene.fur.constants`, emitted here so
GLSL and numpy share one number); all continuous values are uniforms
(the render passes set them). This module builds every
program's defines (fur, polygon, post), so the program cache key, the
compiled code and the tests agree on what a switch removes.
"""
from __future__ import annotations

from typing import Dict

from ..fur.constants import LIGHT_VERTEX_MAX_LIGHTS, SHADER_CONSTANTS
from ..fur.lights import MAX_LIGHTS  # most scene lights the fur shades with (the first by name)
from ..fur.hairscale import spacing_follows_scale, uses_hair_scale
from ..fur.params import FurParams

__all__ = ["shader_defines", "constant_defines", "polygon_defines", "post_defines", "VERTEX_SHADER",
           "FIN_VERTEX_SHADER", "FRAGMENT_SHADER", "MAX_LIGHTS", "POLYGON_VERTEX_SHADER",
           "POLYGON_FRAGMENT_SHADER", "MARCH_FRAGMENT_SHADER", "march_switches", "MARCH_NOISE_ENDS_MAX_SPAN"]


VERTEX_SHADER = "fur_shell.vert"
FIN_VERTEX_SHADER = "fur_fin.vert"
MARCH_FRAGMENT_SHADER = "fur_march.frag"
POLYGON_VERTEX_SHADER = "fur_polygon.vert"
POLYGON_FRAGMENT_SHADER = "fur_polygon.frag"
FRAGMENT_SHADER = "fur_shell.frag"


def constant_defines() -> Dict[str, object]:
    """The model's constants as defines (``FUR_PI``, ``FUR_THETA_MAX``, ...), in every fur program."""
    return dict(SHADER_CONSTANTS)


def _light_count(n_lights: int) -> int:
    return max(0, min(int(n_lights), MAX_LIGHTS))


def polygon_defines(n_lights: int = 1) -> Dict[str, object]:
    """Defines of the report's silhouette polygon (lit like the shells)."""
    return {**constant_defines(), "FUR_N_LIGHTS": _light_count(n_lights)}


def post_defines(stage: int, edges: bool, linear: bool, max_taps: int, taps: int) -> Dict[str, object]:
    """Defines of one blur pass: ``stage`` 1 or 2, mode 'edges' or 'full', linear light, array size,
    and the kernel's half-width ``taps``, which the loops are unrolled for (a program per width)."""
    if stage not in (1, 2):
        raise ValueError(f"post stage must be 1 or 2, got {stage!r}")
    if isinstance(taps, bool) or not isinstance(taps, int) or not 0 <= taps <= int(max_taps):
        raise ValueError(f"post taps must be an integer in [0, {max_taps}], got {taps!r}")
    return {"POST_MAX_TAPS": int(max_taps), "POST_PASS": stage, "POST_EDGES": int(edges),
            "POST_LINEAR": int(linear), "POST_TAPS": taps}


def pattern_switches(params: FurParams) -> Dict[str, object]:
    """The defines of the fur pattern and its lighting. The report's function takes its noise,
    normal tilt and analytic anti-aliasing; the strand pattern (FUR_STRANDS) has its own jitter,
    normals from the strand's shape and a footprint filter, so those are compiled out with it.
    FUR_STRAND_CLUMP compiles in clumping (its amount is a uniform), FUR_KAJIYA_KAY selects the strand
    lighting (:attr:`FurParams.hair_shading`)."""
    defines: Dict[str, object] = {}
    if params.pattern == "strands":
        defines["FUR_STRANDS"] = 1
        if params.clumping > 0.0:
            defines["FUR_STRAND_CLUMP"] = 1
        if params.undercoat_density > 0.0:
            defines["FUR_UNDERCOAT"] = 1
        if params.jitter_layers:
            defines["FUR_JITTER"] = 1
        defines["FUR_DEPTH"] = 1          # the coat's opacity-weighted self-shadowing (furscene.fur.depth)
    else:
        if params.noise:
            defines["FUR_NOISE"] = 1
        if params.tilt > 0.0:
            defines["FUR_TILT_ANALYTIC" if params.tilt_mode == "analytic" else "FUR_TILT_DERIVATIVES"] = 1
        if params.aa:
            defines["FUR_AA"] = 1
    if params.hair_shading == "kajiya-kay":
        defines["FUR_KAJIYA_KAY"] = 1
    return defines


def asset_switches(params: FurParams, mesh) -> Dict[str, object]:
    """The defines a mesh's own look turns on (none for a plain mesh, or ``mesh=None``):
    FUR_HARD_EDGES where vertices at one location have different normals, FUR_COLOR_VERTEX /
    FUR_COLOR_TEXTURE where it has its own colour and ``params.color_from == 'mesh'``, FUR_EMISSIVE
    where it glows too and ``params.emissive`` is on."""
    defines: Dict[str, object] = {}
    if mesh is None:
        return defines
    if mesh.hard_edges:
        defines["FUR_HARD_EDGES"] = 1
    if params.color_from == "mesh":
        if mesh.colors is not None:
            defines["FUR_COLOR_VERTEX"] = 1
        if mesh.texture is not None:
            defines["FUR_COLOR_TEXTURE"] = 1
        if params.emissive == "on" and mesh.emissive is not None:
            defines["FUR_EMISSIVE"] = 1
    return defines


def motion_switches(params: FurParams) -> Dict[str, object]:
    """The defines of the strand's bend and the maps: FUR_WIND, FUR_LEAN (the strands' default flow),
    FUR_GRAVITY, FUR_COMB (a comb map),
    FUR_MOTION (a spring), FUR_BEND (any of those), FUR_CONSERVE (any but the wind), FUR_LENGTH_MAP, FUR_DENSITY_MAP; none when off."""
    on = {"FUR_WIND": params.wind, "FUR_GRAVITY": params.gravity > 0.0,
          "FUR_COMB": params.comb_map is not None, "FUR_MOTION": params.stiffness > 0.0,
          "FUR_LEAN": params.pattern == "strands" and params.lean > 0.0}
    defines: Dict[str, object] = {k: 1 for k, v in on.items() if v}
    if defines:
        defines["FUR_BEND"] = 1
    if on["FUR_GRAVITY"] or on["FUR_COMB"] or on["FUR_MOTION"]:
        defines["FUR_CONSERVE"] = 1   # hairs bent by these keep their thickness (not the report's wind)
    if params.length_map is not None:
        defines["FUR_LENGTH_MAP"] = 1
    if params.density_map is not None:
        defines["FUR_DENSITY_MAP"] = 1
    return defines


MARCH_NOISE_ENDS_MAX_SPAN = 0.3
"""A march slab spanning at most this share of the layers reads the report pattern's noise at its
two ends and interpolates it by layer (FUR_MARCH_NOISE_ENDS), keeping the image's FLIP; the share
and its measurements are in docs/NOTES.md (march slabs)."""


def march_switches(params: FurParams, n_layers: int, per_slab: int) -> Dict[str, object]:
    """Defines of the march's program whose slabs march ``per_slab`` of ``n_layers`` layers."""
    if (params.noise and params.pattern == "report" and per_slab < n_layers - 1
            and per_slab <= MARCH_NOISE_ENDS_MAX_SPAN * n_layers):
        return {"FUR_MARCH_NOISE_ENDS": 1}
    return {}


def posed_look(defines: Dict[str, object], pose: Dict[str, object], rigged: bool = False) -> Dict[str, object]:
    """``defines`` with a pose's switches. A posed object keeps the strands' default look: a skinned
    vertex's flow direction is the rest frame's carried by its own skinning (``fur_lean_pose``), so the
    hairs lean along the bones' frame; a deformed object's flow leans along the deformed surface towards
    the object's direction; the jittered heights sample each fragment's slab of the rest-frame strands.
    ``rigged`` (a rig, posed or at rest) changes nothing: at rest the skinning is the identity, so the
    look does not switch when the object starts to move."""
    return {**defines, **pose}


def shader_defines(params: FurParams, fur_space: str, skin: bool, n_lights: int = 1,
                   fin: bool = False, mesh=None, vertex_light: bool = False) -> Dict[str, object]:
    """Defines for one furry object's skin (``skin=True``) or shells.

    Parameters
    ----------
    params : FurParams
    fur_space : {'uv', 'solid'}
        Resolved fur space of the object (see :attr:`FurNode.fur_space`).
    skin : bool
        The opaque layer 0 (alpha 1, no fur function test).
    n_lights : int
        Number of scene lights (0 to 8): the lighting loop is unrolled for it.
    fin : bool
        The fins' fragments (height varies along the fin; faded by the edge's facing).
    mesh : MeshData, optional
        The object's mesh, for its own look (:func:`asset_switches`).
    vertex_light : bool
        Whether the shells may light the strands at their vertices (FUR_LIGHT_VERTEX: Kajiya-Kay, at most
        LIGHT_VERTEX_MAX_LIGHTS lights, not the fins). The shell pass asks for it where the frame has no spot
        light (a cone can be narrower than a triangle); the march shades its composite's mean height, which
        no vertex knows, and the fins light per fragment.
    """
    if fur_space not in ("uv", "solid"):
        raise ValueError(f"fur_space must be 'uv' or 'solid', got {fur_space!r}")
    defines: Dict[str, object] = {**constant_defines(), "FUR_N_LIGHTS": _light_count(n_lights)}
    defines.update(motion_switches(params))
    if fur_space == "solid":
        defines["FUR_SOLID"] = 1
    defines.update(pattern_switches(params))
    if params.opacity_mode == "volume":
        defines["FUR_VOLUME"] = 1
    if skin and fin:
        raise ValueError("a fin is never the skin")
    if skin:
        defines["FUR_SKIN"] = 1
    if fin:
        defines["FUR_FIN"] = 1
    elif (vertex_light and "FUR_STRANDS" in defines and "FUR_KAJIYA_KAY" in defines
          and defines["FUR_N_LIGHTS"] <= LIGHT_VERTEX_MAX_LIGHTS):
        # the shells light the strands at their vertices where the light varies, the rounded normal's wrap
        # per fragment
        defines["FUR_LIGHT_VERTEX"] = 1
    defines.update(asset_switches(params, mesh))
    if uses_hair_scale(params, mesh):
        defines["FUR_LENGTH_MAP"] = 1     # the asset's local hair scale rides on the length attribute
        if spacing_follows_scale(params, mesh):
            defines["FUR_HAIR_SPACING"] = 1   # and sets the strands' spacing (a third component)
    if fur_space == "uv" and params.pattern == "strands" and "FUR_HAIR_SPACING" not in defines and \
            mesh is not None and mesh.latlong_uvs:
        defines["FUR_UV_POLES"] = 1   # a lat-long layout's poles: a cap lattice each
    return defines
