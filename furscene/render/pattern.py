"""Uniforms of the strand pattern and of the strand (Kajiya-Kay) lighting.

Only continuous values: which code runs is :func:`furscene.render.variant.pattern_switches`.
"""
from __future__ import annotations

import math

import numpy as np

from ..fur.strands import hash32, strand_cells_uv

__all__ = ["set_pattern_uniforms", "uses_noise", "uses_coverage"]


def uses_noise(params) -> bool:
    """Whether the program samples the Perlin noise texture (the report's pattern only)."""
    return params.noise and params.pattern == "report"


def uses_coverage(params) -> bool:
    """Whether the program samples the anti-aliasing coverage table (the report's pattern only)."""
    return params.aa and params.pattern == "report"


def set_pattern_uniforms(program, params) -> None:
    """The strand pattern's and the strand lighting's uniforms (a no-op for uniforms a program lacks)."""
    set_ = program.set_uniform
    if params.pattern == "strands":
        set_("u_strand_cells", strand_cells_uv(params.strand_density))
        set_("u_strand_scale", math.sqrt(params.strand_density))
        salt = int(hash32(np.uint64(params.seed)))
        set_("u_strand_salt", salt - (1 << 32) if salt >= (1 << 31) else salt)   # its bits, as a GL int
        set_("u_strand_length_var", params.strand_length_variation)
        set_("u_strand_thickness", params.strand_thickness)
        set_("u_strand_thickness_var", params.strand_thickness_variation)
        set_("u_strand_clumping", params.clumping)
        set_("u_strand_taper", params.strand_taper)
        set_("u_strand_wave", params.strand_wave)
        set_("u_strand_wave_turns", params.strand_wave_turns)
        if params.undercoat_density > 0.0:
            under = params.strand_density * params.undercoat_density
            set_("u_under_cells", strand_cells_uv(under))
            set_("u_under_scale", math.sqrt(under))
            set_("u_under_length", params.undercoat_length)
            set_("u_under_color", params.undercoat_color)
    if params.hair_shading == "kajiya-kay":
        set_("u_highlight_shift", params.highlight_shift)
        set_("u_highlight2_shift", params.highlight2_shift)
        set_("u_specular2", params.specular2)
        set_("u_shininess2", params.shininess2)
