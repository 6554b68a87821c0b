"""The fur model's constants, shared by the numpy model and the shaders.

Each one is written here once. The Python code imports it; the shaders get
it as a generated ``#define`` (:func:`furscene.render.variant.constant_defines`
emits :data:`SHADER_CONSTANTS`), so GLSL and numpy cannot drift apart.
"""
from __future__ import annotations

import math
from typing import Dict, Union

from ..io.imageio import DEFAULT_GAMMA

__all__ = ["PI", "THETA_MAX", "THETA_SERIES", "WIND_MIN_TANGENTIAL", "SMOOTHSTEP_HARD_EPS",
           "NORMALIZE_MIN_LEN2", "VOLUME_MIN_COS", "REPORT_LAYERS", "DISPLAY_GAMMA", "STRAND_JITTER", "STRAND_CLUMP_CELLS", "HAIR_HORIZON", "LEAN_POLE_FADE", "UNDERCOAT_WAVE", "UNDERCOAT_TURNS", "UNDERCOAT_THICKNESS", "UNDERCOAT_JITTER", "JITTER_MIN_COS",
           "POSE_MIN_DET",
           "AA_FILTER_SIGMA", "AA_PHASE_DAMPING", "LEAN_VAR_UV", "LEAN_VAR_SOLID", "MARCH_MIN_TRANSMITTANCE",
           "SPACING_MAX_OCTAVES", "POLE_CAP_IN", "POLE_CAP_OUT", "Uint32", "HASH_MUL_A", "HASH_MUL_B", "CELL_KEYS",
           "HASH_PHASE_MUL", "STRAND_SALT", "UNDER_SALT", "DEPTH_SAMPLES", "DEPTH_OPTICAL", "DEPTH_MIN_COS",
           "RIM_EXPONENT", "SIN_TURNS_REFINE", "LIGHT_VERTEX_MAX_LIGHTS", "SHADER_CONSTANTS"]

PI = math.pi
"""pi (GLSL has no built-in)."""

THETA_MAX = 1.4
"""Saturation of the tip bend angle (radians), below pi/2: strands never bend into the skin."""

THETA_SERIES = 1e-4
"""Below this tip angle the bend uses its series (sin(x)/x and (1 - cos x)/x have no 0/0)."""

WIND_MIN_TANGENTIAL = 1e-6
"""A wind more nearly along the normal than this has no tangential direction: no bend."""

SMOOTHSTEP_HARD_EPS = 1e-6
"""safe_smoothstep: edges closer than this (relative) are a hard step."""

NORMALIZE_MIN_LEN2 = 1e-24
"""safe_normalize: a squared length at or below this takes the fallback."""

VOLUME_MIN_COS = 0.05
"""Floor of |n.v| in an opacity-corrected shell's path (L/N) / |n.v|: grazing rays stay bounded."""

REPORT_LAYERS = 30
"""The report's layer count: its spacing L / 30 is the opacity correction's reference slab."""

DISPLAY_GAMMA = DEFAULT_GAMMA
"""pyrender's display encoding pow(c, 1 / 2.2) (the image files' codec owns the number, one layer down)."""

STRAND_JITTER = 0.35
"""The strand pattern's root jitter about its cell centre, in cells: small enough that the 2x2 (2x2x2)
nearest cells hold every hair that can reach a point (a root outside them is >= 0.65 cells away)."""

STRAND_CLUMP_CELLS = 3
"""Strand clumping: the hairs of each block of 3 x 3 (x 3) lattice cells gather into one clump."""

HAIR_HORIZON = 0.2
"""Strands: a light fades in over cos 0 to this above the skin's horizon (a hair's rounded normal must not
catch a light below the skin it stands on)."""

LEAN_POLE_FADE = 0.5
"""The default flow (``lean``) has its full strength where its direction's tangential part is at least this
(30 degrees from its poles) and fades linearly in that part to none at the poles: a smooth field, no seam."""

UNDERCOAT_THICKNESS = 0.4
"""Root radius of the undercoat's hairs, in their own spacings: fine, dense wool, thick for its spacing."""

UNDERCOAT_WAVE = 0.25
"""The undercoat's hairs are crimped: their axes wave this far (in their own spacings) at their tips, the most
the lattice search held beside a root radius of 0.4 (0.65 cells) with the guard coat's jitter; with
UNDERCOAT_JITTER's whole cell the search holds 0.5, so the widest swings are clipped a little."""

UNDERCOAT_TURNS = 3.0
"""Waves along an undercoat hair (its crimp): it sweeps its cell, so the dense short coat hides the skin."""

UNDERCOAT_JITTER = 0.5
"""The undercoat's root jitter about its cell centre, in cells: the whole cell (a root uniform in its cell),
so the dense coat's lattice leaves no peak in the image's spectrum (a jitter's Fourier transform, sinc(2 a f),
vanishes at the lattice frequencies f only for a = 1/2; 0.35 kept 0.135 of each peak). Its hairs reach
0.4 + 0.25 h cells from their roots, the 2x2 search (the cells around the nearest corner) every root within
0.5 cells of the point along each axis: the crimp's widest swing is clipped a little."""

JITTER_MIN_COS = 0.1
"""Jittered layer heights: the floor of |n.v| in a slab's ray drift (L/N) tan: grazing rays stay bounded."""

POSE_MIN_DET = 1e-3
"""A posed fragment's interpolated tangent frame (unit columns) is inverted to take world directions to the
rest frame while its determinant is above this (a frame so far from orthonormal takes the transpose)."""

AA_FILTER_SIGMA = 0.6
"""Analytic anti-aliasing: the pixel filter is a Gaussian of this standard deviation, in pixels."""

AA_PHASE_DAMPING = AA_FILTER_SIGMA ** 2 / 2.0
"""A sinusoid of w radians per pixel keeps exp(-(sigma w)^2 / 2) = exp(-AA_PHASE_DAMPING w^2) of its amplitude
through that filter: the weight of the averaged fur is 1 minus that."""

LEAN_VAR_UV = 5.0 / 8.0
"""E|grad|^2 of the report's UV function's normalised gradient (cos a, cos(b) / 2) over its period: 1/2 + 1/8.
With analytic AA, sub-pixel hairs' spread of normals widens the highlight by tilt^2 times this."""

LEAN_VAR_SOLID = 1.0 / 6.0
"""The same for the solid function's gradient cos(p) / 3 (three independent terms): 3 * (1/2) / 9."""

MARCH_MIN_TRANSMITTANCE = 1.0 / 512.0
"""The march stops walking a ray once less than this shows through (under half an 8-bit step of what lies below)."""
SPACING_MAX_OCTAVES = 4
POLE_CAP_IN = math.radians(40.0)
POLE_CAP_OUT = math.radians(58.0)
"""A lat-long UV layout's pole cap (strands): within POLE_CAP_IN of a pole (the polar angle from it) the cap's
lattice, from POLE_CAP_OUT on the uv lattice, dithered between: where the uv lattice's columns are sin(theta)
narrow and the cap's azimuthal cells theta / sin(theta) wide, both about 1.2 x off at 55 degrees."""
"""The hair spacing follows the local hair scale down to 2^-4 of the body's (16 x finer, strands only):
finer hairs than that are far below a pixel wherever the body's are resolved."""



class Uint32(int):
    """A 32-bit unsigned constant: the shaders get it as a ``uint`` literal (``0x...u``)."""

    def __new__(cls, value: int) -> "Uint32":
        value = int(value)
        if not 0 <= value < 1 << 32:
            raise ValueError(f"a uint32 constant must be in [0, 2^32), got {value}")
        return super().__new__(cls, value)

    def glsl(self) -> str:
        return f"{int(self):#010x}u"


HASH_MUL_A = Uint32(0x7FEB352D)
"""lowbias32's first multiplier (Chris Wellons' published constants; numpy ``strands.hash32``)."""
HASH_MUL_B = Uint32(0x846CA68B)
"""lowbias32's second multiplier."""
CELL_KEYS = (Uint32(0x8DA6B343), Uint32(0xD8163841), Uint32(0xCB1AB31F))
"""Large odd multipliers that fold a cell's (or pixel's) x, y, z into one hash key."""
HASH_PHASE_MUL = Uint32(0x9E3779B9)
"""2^32 / golden ratio: a second, independent hash word from one hash (a strand's wave phase)."""
STRAND_SALT = Uint32(0x5BD1E995)
"""Xor'ed into the solid lattice's cell key so its strands differ from the uv lattice's."""
UNDER_SALT = Uint32(0x68E31DA4)
"""Xor'ed into the undercoat's salt so its hairs are placed independently of the guard hairs."""

DEPTH_SAMPLES = 17
"""The strands' self-shadowing: its profile (the share of the coat's optical depth above a height) is sampled at
this many heights, 0 to 1, and interpolated linearly (``u_depth``)."""

DEPTH_OPTICAL = 4.0
"""The whole coat's effective optical depth along the normal (``exp(-4)``: 2 % of a light along the normal reaches
the skin unscattered). Below the coat's single-scattering depth (its hairs' summed coverage is optically thicker):
light hairs scatter light down between them, which this model folds into an effective extinction."""

DEPTH_MIN_COS = 0.2
"""Floor of the light's cos to the skin's normal in the self-shadow's path tau / cos: grazing light stays bounded
(the light fades below the skin's horizon anyway, ``HAIR_HORIZON``)."""

RIM_EXPONENT = 4.0
"""The soft rim's forward lobe ``(p + 1) / 3 ((1 + dot(-l, v)) / 2)^p`` (GLSL ``fur_hair_light``): its exponent p.
Scaled so its mean over all directions, 1/3, is the wrapped diffuse's, so moving a share of the diffuse into it
keeps the scattered energy."""

SIN_TURNS_REFINE = 0.225
"""The strands' wave phase: sin(2 pi u) as a parabola p refined once, p + 0.225 p (|p| - 1) (max error 0.0011 of
the amplitude; GLSL ``fur_sin_turns``, numpy ``strands.sin_turns``)."""

LIGHT_VERTEX_MAX_LIGHTS = 2
"""Shell vertices light the strands (FUR_LIGHT_VERTEX) for up to this many scene lights (8 varyings a light); more
lights are lit per fragment."""

SHADER_CONSTANTS: Dict[str, Union[int, float]] = {
    "FUR_PI": PI,
    "FUR_THETA_MAX": THETA_MAX,
    "FUR_THETA_SERIES": THETA_SERIES,
    "FUR_WIND_MIN_TANGENTIAL": WIND_MIN_TANGENTIAL,
    "FUR_SMOOTHSTEP_HARD_EPS": SMOOTHSTEP_HARD_EPS,
    "FUR_NORMALIZE_MIN_LEN2": NORMALIZE_MIN_LEN2,
    "FUR_REPORT_LAYERS": REPORT_LAYERS,
    "FUR_VOLUME_MIN_COS": VOLUME_MIN_COS,
    "FUR_DISPLAY_GAMMA": DISPLAY_GAMMA,
    "FUR_STRAND_JITTER": STRAND_JITTER,
    "FUR_HAIR_HORIZON": HAIR_HORIZON,
    "FUR_STRAND_CLUMP_CELLS": STRAND_CLUMP_CELLS,
    "FUR_LEAN_POLE_FADE": LEAN_POLE_FADE,
    "FUR_UNDERCOAT_WAVE": UNDERCOAT_WAVE,
    "FUR_UNDERCOAT_TURNS": UNDERCOAT_TURNS,
    "FUR_UNDERCOAT_THICKNESS": UNDERCOAT_THICKNESS,
    "FUR_UNDERCOAT_JITTER": UNDERCOAT_JITTER,
    "FUR_JITTER_MIN_COS": JITTER_MIN_COS,
    "FUR_POSE_MIN_DET": POSE_MIN_DET,
    "FUR_AA_PHASE_DAMPING": AA_PHASE_DAMPING,
    "FUR_LEAN_VAR_UV": LEAN_VAR_UV,
    "FUR_LEAN_VAR_SOLID": LEAN_VAR_SOLID,
    "FUR_MARCH_MIN_TRANSMITTANCE": MARCH_MIN_TRANSMITTANCE,
    "FUR_SPACING_MAX_OCTAVES": SPACING_MAX_OCTAVES,
    "FUR_POLE_CAP_IN": POLE_CAP_IN,
    "FUR_POLE_CAP_OUT": POLE_CAP_OUT,
    "FUR_HASH_MUL_A": HASH_MUL_A,
    "FUR_HASH_MUL_B": HASH_MUL_B,
    "FUR_CELL_KEY_X": CELL_KEYS[0],
    "FUR_CELL_KEY_Y": CELL_KEYS[1],
    "FUR_CELL_KEY_Z": CELL_KEYS[2],
    "FUR_HASH_PHASE_MUL": HASH_PHASE_MUL,
    "FUR_STRAND_SALT": STRAND_SALT,
    "FUR_UNDER_SALT": UNDER_SALT,
    "FUR_DEPTH_SAMPLES": DEPTH_SAMPLES,
    "FUR_DEPTH_OPTICAL": DEPTH_OPTICAL,
    "FUR_DEPTH_MIN_COS": DEPTH_MIN_COS,
    "FUR_RIM_EXPONENT": RIM_EXPONENT,
    "FUR_SIN_TURNS_REFINE": SIN_TURNS_REFINE,
}
"""GLSL name -> value of every constant the shaders take from here."""
