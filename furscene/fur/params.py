"""Fur parameters: one validated, immutable object.

Every field is checked when the object is made, so a bad value fails at the
call that introduced it, with a message naming the field and the value
(``layers must be >= 1, got 0``). Fields split in two kinds:

* continuous values (frequency, length, colours, wind strength, ...) reach
  the shaders as uniforms: changing them never recompiles anything;
* switches (noise, wind, tilt mode, fur space, ...) change the shader code
  and are emitted as defines by :func:`furscene.render.variant.shader_defines`.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass
from typing import Any, Tuple

__all__ = ["FurParams", "ParameterError"]


class ParameterError(ValueError):
    """A fur parameter has a bad name, type or value."""


Color = Tuple[float, float, float]
FurMapLike = Any
"""A map: None, an image path, a vertex attribute name or an array (see :mod:`furscene.fur.maps`)."""


@dataclass(frozen=True, init=False)
class FurParams:
    """Parameters of one furry object.

    Build with keywords, ``FurParams(layers=30, frequency=250.0)``; derive a
    changed copy with :meth:`replace`. Unknown names raise
    :class:`ParameterError`.
    """

    layers: int = 30
    """N, number of shells including the opaque skin (the report used 30)."""
    frequency: float = 300.0
    """f, strand density of ``|sin(2 f s) + sin(f t)|``: about f / pi hairs around the sphere."""
    length: float = 0.08
    """Fur length as a fraction of the mesh's bounding radius."""
    softness: float = 1.4
    """Hair edge softness: alpha = smoothstep(h, softness * h, x); 1 is a hard edge."""
    seed: int = 0
    """Seed of the Perlin noise texture."""
    noise: bool = True
    """Jitter the fur coordinates and vary the frequency with Perlin noise."""
    noise_jitter: float = 2.5
    """Noise jitter amplitude, in hair periods per unit of noise (the noise deviates about +-0.15)."""
    noise_frequency_variation: float = 0.0
    """Relative frequency variation from the noise (the report's second use of it); off by default: far
    from s = 0 (the teapot's atlas reaches s = 8) it warps the hairs, and the jitter varies f already."""
    wind: bool = True
    """Animate the strands with wind (compiled out when False)."""
    wind_direction: Color = (1.0, 0.0, 0.35)
    """World direction the wind blows towards (normalised; zero means no wind)."""
    wind_strength: float = 0.8
    """Tip bend angle in radians at full gust, saturating smoothly below 1.4 rad."""
    wind_speed: float = 0.5
    """Gusts per second."""
    wind_wavenumber: float = 3.0
    """Gust waves across one bounding radius along the wind direction."""
    base_color: Color = (0.32, 0.32, 0.32)
    """Albedo at the skin (linear RGB in [0, 1]); the report's grey by default."""
    tip_color: Color = (0.78, 0.78, 0.78)
    """Albedo at the hair tips (linear RGB in [0, 1])."""
    ambient: float = 0.25
    """Ambient factor."""
    diffuse: float = 1.0
    """Diffuse (Lambert) factor."""
    specular: float = 0.25
    """Blinn-Phong specular factor."""
    shininess: float = 24.0
    """Blinn-Phong exponent, >= 1."""
    shadow: float = 0.6
    """Attenuation of all light at the skin (1 - shadow), fading to none at the tips."""
    tilt: float = 0.3
    """How far the shading normal leans along the hair's gradient."""
    tilt_mode: str = "analytic"
    """'analytic' (gradient of the fur function in (s, t)) or 'derivatives' (the report's dFdx/dFdy)."""
    fur_space: str = "auto"
    """'uv' (over texture coordinates), 'solid' (3-D, no UVs needed, even hair size on any mesh) or 'auto'
    ('uv' where the mesh's own UVs size the hairs evenly, ``furscene.geometry.uvspread``, else 'solid')."""
    draw: str = "instanced"
    """'instanced' (all shells in one draw call), 'layers' (one call per layer node), or 'march' (one pass
    over the outer shell walking the view ray through all layer heights: no per-layer geometry)."""
    opacity: str = "auto"
    """'auto' ('volume' for strands, 'report' for the report's pattern: :attr:`opacity_mode`); 'report': each
    shell has the report's alpha (more shells = denser fur); 'volume': opacity corrected for the path through
    a layer, 1 - (1 - a)^(ds / ds0), ds = (L/N) / |n.v|, ds0 = L/30, so the image converges to one fur volume
    as N grows (equal to 'report' at N = 30 seen head-on)."""
    march_min_cos: float = 0.2
    """'march': the smallest |n.v| the tangent-plane march assumes (bounds its parallax)."""
    march_slabs: int = 1
    """'march': march the layers in this many slabs (one shell each, walking down to the next slab's top):
    more follow creases and bumps closer, ~10-15 % more time each (docs/NOTES.md, march slabs)."""
    silhouette: str = "none"
    """Silhouette fix: 'none', 'fins' (Lengyel et al. 2001, any mesh) or 'polygon' (the report's, for the sphere)."""
    fin_fade: float = 0.25
    """Fins fade out as |edge normal . view| grows to this value."""
    aa: bool = False
    """Analytic anti-aliasing: sub-pixel hairs converge to the averaged fur instead of aliasing; off by
    default: it pays off only where hairs shrink below a pixel (measurements: docs/NOTES.md)."""
    lod_error: float = 0.0
    """Level of detail: > 0 draws the fewest layers whose predicted error (the benchmark's curves, the
    object's size on screen) stays under this mean FLIP; 0 draws all. Best with volume opacity."""
    double_sided: bool = False
    """Draw back faces of skin and shells too (for open meshes seen from inside)."""
    local_scale: bool = True
    """Hair no longer than the asset is thick there (the largest inside ball's radius, :mod:`furscene.fur.hairscale`):
    legs, ears and small parts get shorter hair; the length map multiplies it. False: one length."""
    chart_scale: bool = True
    """'uv' fur: each UV chart scaled so its hairs are as far apart in the world as every other chart's and the
    solid fur's (designed UVs kept; :func:`furscene.geometry.uvspread.chart_scales`). False: the UVs as they are."""
    color_from: str = "mesh"
    """'mesh': the fur takes the asset's own colour (texture, vertex colours, material factor) where it has one,
    tinted root to tip by ``base_color``/``tip_color`` over the tip's brightest channel; 'params': those alone."""

    # -- the strand pattern and strand lighting ----------------------------
    pattern: str = "strands"
    """'strands' (tapered hairs of random length and thickness on a jittered lattice, lit as cylinders) or
    'report' (the report's |sin(2 f s) + sin(f t)|, exact: with it every other default gives the report's image).
    ``frequency``, ``noise``, ``tilt``, ``tilt_mode`` and ``aa`` are the report's function's knobs; the strands
    take ``strand_*`` instead and always filter their edges by the pixel footprint."""
    shading: str = "auto"
    """'blinn-phong' (the report's), 'kajiya-kay' (strand lighting along the hair direction with Scheuermann's
    two shifted highlights) or 'auto' (kajiya-kay for strands, blinn-phong for the report's pattern)."""
    strand_density: float = 2000.0
    """'strands': hairs per unit area, the area measured in squared bounding radii (a sphere of radius 1 has
    4 pi density hairs; the hair spacing is 1 / sqrt(density) bounding radii, as the fur length is scaled)."""
    strand_thickness: float = 0.25
    """'strands': root radius of the thickest hair, in hair spacings (at most 0.4)."""
    strand_thickness_variation: float = 0.3
    """'strands': each hair's root radius is drawn in [1 - variation, 1] times ``strand_thickness``."""
    strand_length_variation: float = 0.4
    """'strands': each hair's length is drawn in [1 - variation, 1] times the fur length."""
    clumping: float = 0.0
    """'strands': 0 (off) to 1: the hairs of each 3 x 3 block of hair spacings lean towards the block's
    centre, their axis at height h a share clumping h^2 of the way there (tips meet at 1)."""
    strand_taper: float = 0.3
    """'strands': share (0, 1] of a hair's length its tip taper takes (root radius up to there; 1: a cone)."""
    strand_wave: float = 0.2
    """'strands': sideways wave of a hair's axis at its tip, in hair spacings, 0 (straight) to 0.25."""
    strand_wave_turns: float = 0.7
    """'strands': waves along a hair (each hair starts at a phase of its own)."""
    undercoat_density: float = 24.0
    """'strands': a crimped undercoat under the guard hairs, this many times as dense (0: none)."""
    undercoat_length: float = 0.5
    """'strands': the undercoat's length, a share (0, 1] of the fur length."""
    undercoat_color: float = 0.75
    """'strands': the undercoat's colour factor (its hairs' colour is the coat's times this)."""
    jitter_layers: bool = True
    """'strands': each shell fragment samples a random point of its slab along the view ray: no slices."""
    lean: float = 65.0
    """'strands': hairs that lie: the default flow's tip angle from the normal, degrees (0: standing);
    gravity, the comb map, the wind and the lag add their bends to it."""
    lean_direction: Color = (0.0, -1.0, 0.0)
    """'strands': the flow's direction, object axes; the lean fades out within 30 degrees of its poles."""
    highlight_shift: float = 0.1
    """'kajiya-kay': primary highlight's shift along the strand (its half vector leans towards the tip)."""
    highlight2_shift: float = -0.1
    """'kajiya-kay': secondary highlight's shift (the other way: towards the root)."""
    specular2: float = 0.5
    """'kajiya-kay': secondary highlight's factor (tinted by the hair's albedo)."""
    shininess2: float = 8.0
    """'kajiya-kay': secondary highlight's exponent, >= 1 (the primary's is ``shininess``)."""
    # -- gravity, maps and secondary motion: each off by default, and off costs nothing
    gravity: float = 0.0
    """Bend towards world down (-y): the tip angle, before saturation below 1.4 rad, of a strand pointing up
    (half for a level one, none hanging); one bend with the wind, comb, lean and lag. 0: off (compiled out)."""
    length_map: FurMapLike = None
    """Length per point, a fraction [0, 1] of ``length``: an image (first channel at the UVs), an array or an attribute."""
    density_map: FurMapLike = None
    """Coverage of the hairs per point in [0, 1] (0: bald), given like ``length_map``. None: off."""
    comb_map: FurMapLike = None
    """Direction the strands lean towards: an image (flow map, red/green = 2 c - 1 along tangent/binormal), an
    (n, 2) tangent or (n, 3) object array, or a vertex attribute; tip angle ``comb_strength`` x its length."""
    comb_strength: float = 1.0
    """Tip bend in radians of a unit comb direction, before saturation."""
    stiffness: float = 0.0
    """Secondary motion: the spring constant (1/s^2) pulling the fur back to rest when its object moves; 0: off."""
    damping: float = 0.4
    """Damping ratio of that spring: below 1 the fur overshoots and swings back, 1 is critical."""

    _CHOICES = {
        "tilt_mode": ("analytic", "derivatives"),
        "fur_space": ("auto", "uv", "solid"),
        "color_from": ("mesh", "params"),
        "draw": ("instanced", "layers", "march"),
        "opacity": ("auto", "report", "volume"),
        "silhouette": ("none", "fins", "polygon"),
        "pattern": ("strands", "report"),
        "shading": ("auto", "blinn-phong", "kajiya-kay"),
    }
    _LIMITS = {
        # name: (low, high, low_inclusive); high is inclusive
        "layers": (1, 1024, True),
        "march_slabs": (1, 1024, True),
        "frequency": (0.0, 1e6, False),
        "length": (0.0, 100.0, True),
        "softness": (1.0, 100.0, True),
        "seed": (0, 2**32 - 1, True),
        "noise_jitter": (0.0, 100.0, True),
        "noise_frequency_variation": (0.0, 1.0, True),
        "wind_strength": (0.0, 1e4, True),
        "wind_speed": (0.0, 1e4, True),
        "wind_wavenumber": (0.0, 1e4, True),
        "ambient": (0.0, 100.0, True),
        "diffuse": (0.0, 100.0, True),
        "specular": (0.0, 100.0, True),
        "shininess": (1.0, 1e4, True),
        "shadow": (0.0, 1.0, True),
        "tilt": (0.0, 100.0, True),
        "fin_fade": (0.0, 1.0, False),
        "march_min_cos": (0.0, 1.0, False),
        "lod_error": (0.0, 1.0, True),
        "strand_density": (0.0, 1e8, False),
        "strand_thickness": (0.0, 0.4, False),   # the lattice search holds hairs up to 0.4 cells
        "strand_thickness_variation": (0.0, 1.0, True),
        "strand_length_variation": (0.0, 0.95, True),
        "clumping": (0.0, 1.0, True),
        "strand_taper": (0.0, 1.0, False), "strand_wave": (0.0, 0.25, True), "strand_wave_turns": (0.0, 100.0, True),
        "undercoat_density": (0.0, 1e3, True), "undercoat_length": (0.0, 1.0, False), "undercoat_color": (0.0, 10.0, True),
        "lean": (0.0, 80.0, True),   # below the bend's saturation, 1.4 rad
        "highlight_shift": (-1.0, 1.0, True),
        "highlight2_shift": (-1.0, 1.0, True),
        "specular2": (0.0, 100.0, True),
        "shininess2": (1.0, 1e4, True),
        "gravity": (0.0, 1e4, True),
        "comb_strength": (0.0, 1e4, True),
        "stiffness": (0.0, 1e4, True),
        "damping": (0.0, 10.0, True),
    }

    def __init__(self, **kwargs: Any) -> None:
        names = [f.name for f in dataclasses.fields(self)]
        for key in kwargs:
            if key not in names:
                near = difflib.get_close_matches(key, names, n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
                raise ParameterError(f"unknown fur parameter '{key}'{hint}")
        for f in dataclasses.fields(self):
            value = kwargs.get(f.name, f.default)
            object.__setattr__(self, f.name, self._check(f.name, f.type, value))

    # -- validation -----------------------------------------------------
    @classmethod
    def _check(cls, name: str, kind: str, value: Any) -> Any:
        if kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(f"{name} must be true or false, got {value!r}")
            return value
        if kind == "str":
            if not isinstance(value, str) or value not in cls._CHOICES[name]:
                choices = ", ".join(cls._CHOICES[name])
                raise ParameterError(f"{name} must be one of {choices}, got {value!r}")
            return value
        if kind == "Color":
            return cls._check_color(name, value)
        if kind == "FurMapLike":
            from .maps import as_fur_map
            return as_fur_map(name, value)
        if kind == "int":
            if isinstance(value, bool) or not _is_integral(value):
                raise ParameterError(f"{name} must be an integer, got {value!r}")
            value = int(value)
        else:
            if isinstance(value, bool) or not _is_real(value):
                raise ParameterError(f"{name} must be a number, got {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise ParameterError(f"{name} must be finite, got {value!r}")
        lo, hi, lo_incl = cls._LIMITS[name]
        if value < lo or (value == lo and not lo_incl):
            op = ">=" if lo_incl else ">"
            raise ParameterError(f"{name} must be {op} {lo:g}, got {value!r}")
        if value > hi:
            raise ParameterError(f"{name} must be <= {hi:g}, got {value!r}")
        return value

    @staticmethod
    def _check_color(name: str, value: Any) -> Color:
        try:
            items = tuple(value)
        except TypeError:
            raise ParameterError(f"{name} must be 3 numbers, got {value!r}") from None
        if len(items) != 3 or not all(_is_real(v) and not isinstance(v, bool) for v in items):
            raise ParameterError(f"{name} must be 3 numbers, got {value!r}")
        items = tuple(float(v) for v in items)
        if not all(math.isfinite(v) for v in items):
            raise ParameterError(f"{name} must be finite, got {value!r}")
        if name == "lean_direction" and not any(items):
            raise ParameterError(f"{name} must not be the zero vector, got {value!r}")
        if name.endswith("_color") and not all(0.0 <= v <= 1.0 for v in items):
            raise ParameterError(f"{name} must lie in [0, 1], got {value!r}")
        return items

    # -- derived --------------------------------------------------------
    def replace(self, **changes: Any) -> "FurParams":
        """A copy with some fields changed (validated like the constructor)."""
        values = self.as_dict()
        values.update(changes)
        return FurParams(**values)

    @property
    def hair_shading(self) -> str:
        """The resolved shading model: 'blinn-phong' or 'kajiya-kay' ('auto' follows the pattern)."""
        if self.shading != "auto":
            return self.shading
        return "kajiya-kay" if self.pattern == "strands" else "blinn-phong"

    @property
    def opacity_mode(self) -> str:
        """The resolved opacity: 'auto' is 'volume' for strands (one fur volume at any layer count), else 'report'."""
        return self.opacity if self.opacity != "auto" else ("volume" if self.pattern == "strands" else "report")

    def as_dict(self) -> dict:
        """All fields as a plain dict (colours as tuples)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __repr__(self) -> str:
        changed = [
            f"{f.name}={getattr(self, f.name)!r}"
            for f in dataclasses.fields(self)
            if getattr(self, f.name) != f.default
        ]
        return "FurParams(" + ", ".join(changed) + ")"


def _is_integral(value: Any) -> bool:
    try:
        import numpy as np

        if isinstance(value, np.integer):
            return True
    except ImportError:  # pragma: no cover
        pass
    return isinstance(value, int)


def _is_real(value: Any) -> bool:
    try:
        import numpy as np

        if isinstance(value, (np.integer, np.floating)):
            return True
    except ImportError:  # pragma: no cover
        pass
    return isinstance(value, (int, float))
