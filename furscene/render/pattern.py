"""Uniforms of the fur parameters: each schema entry's own, and the strand pattern's derived ones.

Only continuous values: which code runs is :func:`furscene.render.variant.pattern_switches`.
A parameter that feeds a uniform as it is names it in its schema entry
(:attr:`furscene.fur.schema.Param.uniform`) and :func:`set_param_uniforms` sets it;
what is computed from parameters (the lattice's cells, the seed's salt) is set here by hand.
"""
from __future__ import annotations

import math

import numpy as np

from ..fur.depth import depth_profile, uses_depth
from ..fur.schema import SCHEMA
from ..fur.strands import hash32, strand_cells_uv, uv_jitter

__all__ = ["set_param_uniforms", "set_pattern_uniforms", "uses_noise", "uses_coverage", "param_uniforms"]


def param_uniforms(schema=SCHEMA):
    """``(field, uniform)`` of each schema entry that feeds a uniform as it is."""
    return tuple((p.name, p.uniform) for p in schema if p.uniform)


_UNIFORMS = param_uniforms()


def set_param_uniforms(program, params, uniforms=_UNIFORMS) -> None:
    """Every parameter's own uniform, its value as it is (a no-op for the uniforms a program lacks:
    those of a pattern, light or path compiled out)."""
    set_ = program.set_uniform
    for name, uniform in uniforms:
        set_(uniform, getattr(params, name))


def uses_noise(params) -> bool:
    """Whether the program samples the Perlin noise texture (the report's pattern only)."""
    return params.noise and params.pattern == "report"


def uses_coverage(params) -> bool:
    """Whether the program samples the anti-aliasing coverage table (the report's pattern only)."""
    return params.aa and params.pattern == "report"


def set_pattern_uniforms(program, params) -> None:
    """The strand pattern's derived uniforms and every parameter's own (:func:`set_param_uniforms`)."""
    set_param_uniforms(program, params)
    set_ = program.set_uniform
    if params.pattern == "strands":
        set_("u_strand_cells", strand_cells_uv(params.strand_density))
        set_("u_strand_scale", math.sqrt(params.strand_density))
        set_("u_strand_jitter", uv_jitter(params.strand_thickness, params.strand_wave))
        salt = int(hash32(np.uint64(params.seed)))
        set_("u_strand_salt", salt - (1 << 32) if salt >= (1 << 31) else salt)   # its bits, as a GL int
        if params.undercoat_density > 0.0:
            under = params.strand_density * params.undercoat_density
            set_("u_under_cells", strand_cells_uv(under))
            set_("u_under_scale", math.sqrt(under))
    if uses_depth(params):
        for i, share in enumerate(depth_profile(params)):
            set_(f"u_depth[{i}]", float(share))
