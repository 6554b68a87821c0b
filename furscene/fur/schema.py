"""The fur parameters' schema: one entry per parameter, in five groups.

Every entry says a parameter's name, type, default, unit, range or choices,
help, group, the pattern or draw path it acts with (its :class:`Scope`), its
command-line flag, its viewer keys and HUD label, and the GLSL uniform it
feeds, where it feeds one as it is. From :data:`SCHEMA` are generated:

* :class:`~furscene.fur.params.FurParams`' fields and their validation
  (:meth:`Param.check`: one line naming the parameter);
* the command line's options, their help (units, ranges, choices, scope) and
  ``params_from_args`` (:mod:`furscene.app.options`);
* the viewer's parameter keys and HUD (:mod:`furscene.app.keys`);
* the per-parameter uniform upload (:mod:`furscene.render.pattern`);
* the scope table (:mod:`furscene.fur.scope`).

So a new parameter is one :class:`Param` here, plus the GLSL that reads its
uniform and the numpy twin that reads the field.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Tuple

from .errors import ParameterError

__all__ = ["ParameterError", "Scope", "Key", "Param", "GROUPS", "SCHEMA", "PARAMS", "REPORT", "STRANDS",
           "MARCH", "FINS", "KAJIYA_KAY", "WIND", "choice_scope", "schema_errors"]


# ---------------------------------------------------------------- where a parameter acts
@dataclass(frozen=True)
class Scope:
    """Where a parameter acts: ``acts(params)`` is True there; ``where`` says it for the help,
    ``now(params)`` what the parameters have instead."""

    where: str
    acts: Callable[[object], bool]
    now: Callable[[object], str]


def choice_scope(field: str, *values: str, flag: str = "") -> Scope:
    """Acts where ``params.<field>`` is one of ``values``."""
    flag = flag or "--" + field.replace("_", "-")
    where = " or ".join(f"{flag} {v}" for v in values)
    return Scope(where, lambda p: getattr(p, field) in values, lambda p: f"{flag} {getattr(p, field)}")


REPORT = choice_scope("pattern", "report")
STRANDS = choice_scope("pattern", "strands")
MARCH = choice_scope("draw", "march")
FINS = choice_scope("silhouette", "fins")
KAJIYA_KAY = choice_scope("hair_shading", "kajiya-kay", flag="--shading")
WIND = Scope("wind on", lambda p: bool(p.wind), lambda p: "--no-wind")
_REPORT_OR_POLYGON = Scope("--pattern report or --silhouette polygon",
                           lambda p: p.pattern == "report" or p.silhouette == "polygon",
                           lambda p: f"--pattern {p.pattern} --silhouette {p.silhouette}")
_COMB = Scope("--comb-map", lambda p: p.comb_map is not None, lambda p: "no --comb-map")
_SPRING = Scope("--stiffness > 0", lambda p: p.stiffness > 0.0, lambda p: "--stiffness 0")


# ---------------------------------------------------------------- one entry
@dataclass(frozen=True)
class Key:
    """A viewer key on a parameter: ``op`` 'add' or 'scale' by ``amount`` (kept in [lo, hi]),
    'toggle', or 'cycle' through ``values``."""

    key: str            # pyglet key symbol name, e.g. "UP"
    label: str          # as the help shows it
    description: str
    op: str
    amount: float = 0.0
    lo: float = -math.inf
    hi: float = math.inf
    values: Tuple = ()


KINDS = ("int", "float", "bool", "choice", "color", "vector", "map")
_ANNOTATIONS = {"int": "int", "float": "float", "bool": "bool", "choice": "str", "color": "Color",
                "vector": "Color", "map": "FurMapLike"}


@dataclass(frozen=True)
class Param:
    """One fur parameter (see the module's docstring for what is made of it)."""

    name: str
    kind: str
    default: Any
    help: str
    group: str
    unit: str = ""
    low: Optional[float] = None
    high: Optional[float] = None
    low_inclusive: bool = True
    choices: Tuple[str, ...] = ()
    scope: Optional[Scope] = None
    flag: Optional[str] = ""        # '' -> --the-name; None -> no option
    metavar: Optional[str] = None
    keys: Tuple[Key, ...] = ()
    hud: str = ""                   # HUD format: 'freq {:.0f}' (a bool shows on/off)
    uniform: Optional[str] = None   # the GLSL uniform the value feeds as it is
    nonzero: bool = False           # a vector that must not be (0, 0, 0)

    @property
    def annotation(self) -> str:
        return _ANNOTATIONS[self.kind]

    @property
    def option(self) -> Optional[str]:
        """The command-line flag (None: no option)."""
        return None if self.flag is None else (self.flag or "--" + self.name.replace("_", "-"))

    def range_text(self) -> str:
        """'[0, 100]', '(0, 0.4]', 'strands or report', '' for what has neither."""
        if self.choices:
            return ", ".join(self.choices)
        if self.low is None:
            return ""
        return f"{'[' if self.low_inclusive else '('}{_num(self.low)}, {_num(self.high)}]"

    def check(self, value: Any) -> Any:
        """The value, converted (int, float, tuple); a :class:`ParameterError` naming the
        parameter for a bad one. Maps are checked by :func:`furscene.fur.maps.as_fur_map`."""
        name, kind = self.name, self.kind
        if kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(f"{name} must be true or false, got {value!r}")
            return value
        if kind == "choice":
            if not isinstance(value, str) or value not in self.choices:
                raise ParameterError(f"{name} must be one of {', '.join(self.choices)}, got {value!r}")
            return value
        if kind in ("color", "vector"):
            return self._check_triple(value)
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
        lo, hi = self.low, self.high
        if value < lo or (value == lo and not self.low_inclusive):
            raise ParameterError(f"{name} must be {'>=' if self.low_inclusive else '>'} {lo:g}, got {value!r}")
        if value > hi:
            raise ParameterError(f"{name} must be <= {hi:g}, got {value!r}")
        return value

    def _check_triple(self, value: Any) -> Tuple[float, float, float]:
        name = self.name
        try:
            items = tuple(value)
        except TypeError:
            raise ParameterError(f"{name} must be 3 numbers, got {value!r}") from None
        if len(items) != 3 or not all(_is_real(v) and not isinstance(v, bool) for v in items):
            raise ParameterError(f"{name} must be 3 numbers, got {value!r}")
        items = tuple(float(v) for v in items)
        if not all(math.isfinite(v) for v in items):
            raise ParameterError(f"{name} must be finite, got {value!r}")
        if self.nonzero and not any(items):
            raise ParameterError(f"{name} must not be the zero vector, got {value!r}")
        if self.kind == "color" and not all(0.0 <= v <= 1.0 for v in items):
            raise ParameterError(f"{name} must lie in [0, 1], got {value!r}")
        return items


def _num(x) -> str:
    return "2^32 - 1" if x == 2 ** 32 - 1 else f"{x:g}"


def _is_integral(value: Any) -> bool:
    import numpy as np
    return isinstance(value, (int, np.integer))


def _is_real(value: Any) -> bool:
    import numpy as np
    return isinstance(value, (int, float, np.integer, np.floating))


# ---------------------------------------------------------------- the schema
GROUPS: Dict[str, str] = {
    "fur": "the fur model: the pattern, its hairs' size and where they grow",
    "look": "the look's parts: wave, clumps, undercoat, lean, colour, light and maps",
    "draw": "how the fur is drawn: draw path, silhouette, faces",
    "quality": "layers, filtering and level of detail",
    "motion": "wind, gravity and secondary motion (gravity and the spring are off by default, and cost nothing then)",
}
"""Group name -> what it holds, in the order the help lists them."""

_F, _L, _D, _Q, _M = GROUPS
_STRAND_ONLY = dict(scope=STRANDS)
_KK = dict(scope=KAJIYA_KAY)
_MAP = dict(kind="map", default=None, metavar="IMAGE|ATTRIBUTE", group=_L)
_IMAGE = "an image sampled at the mesh's UVs (its first channel), an array, or the name of a vertex attribute"

SCHEMA: Tuple[Param, ...] = (
    # -- the fur model ------------------------------------------------------------------------
    Param("pattern", "choice", "strands", "tapered hairs of random length and thickness on a jittered lattice, "
          "lit as cylinders (strands), or the report's |sin(2 f s) + sin(f t)| (report)", _F,
          choices=("strands", "report"), hud="pattern {}"),
    Param("length", "float", 0.08, "fur length as a fraction of the mesh's bounding radius", _F,
          unit="bounding radii", low=0.0, high=100.0, metavar="L", hud="length {:.3f}",
          keys=(Key("BRACKETRIGHT", "]", "longer fur (x1.15)", "scale", 1.15, 0.005, 1.0),
                Key("BRACKETLEFT", "[", "shorter fur (/1.15)", "scale", 1 / 1.15, 0.005, 1.0))),
    Param("frequency", "float", 300.0, "hair density of the report's function: angular frequency f of "
          "sin(f t) per unit of texture coordinate, about f/(2 pi) hairs per UV unit (f/pi around the sphere)", _F,
          low=0.0, high=1e6, low_inclusive=False, metavar="F", scope=_REPORT_OR_POLYGON, uniform="u_frequency",
          hud="freq {:.0f}",
          keys=(Key("RIGHT", "Right", "higher frequency (x1.1)", "scale", 1.1, 5.0, 5000.0),
                Key("LEFT", "Left", "lower frequency (/1.1)", "scale", 1 / 1.1, 5.0, 5000.0))),
    Param("softness", "float", 1.4, "hair edge softness: a hair's alpha ramps from its edge h to S h, "
          "so 1 is a hard edge and larger is fuzzier", _F, low=1.0, high=100.0, metavar="S",
          uniform="u_softness"),
    Param("seed", "int", 0, "seed of the Perlin noise and the strands' lattice", _F, low=0, high=2 ** 32 - 1),
    Param("noise", "bool", True, "jitter the report's fur coordinates with Perlin noise", _F, scope=REPORT,
          hud="noise {}", keys=(Key("N", "N", "noise on/off", "toggle"),)),
    Param("noise_jitter", "float", 2.5, "noise jitter amplitude (the noise deviates about +-0.15)", _F,
          unit="hair periods per unit of noise", low=0.0, high=100.0, scope=REPORT, uniform="u_noise_jitter"),
    Param("noise_frequency_variation", "float", 0.0, "relative frequency variation from the noise (the "
          "report's second use of it; it warps the hairs far from s = 0)", _F, low=0.0, high=1.0, scope=REPORT,
          uniform="u_noise_freq_var"),
    Param("strand_density", "float", 2000.0, "hairs per unit area, the area in squared bounding radii (the "
          "hair spacing is 1/sqrt(density) bounding radii)", _F, unit="hairs per squared bounding radius",
          low=0.0, high=1e8, low_inclusive=False, **_STRAND_ONLY),
    Param("strand_thickness", "float", 0.25, "root radius of the thickest hair", _F, unit="hair spacings",
          low=0.0, high=0.4, low_inclusive=False, uniform="u_strand_thickness", **_STRAND_ONLY),
    Param("strand_thickness_variation", "float", 0.3, "each hair's root radius is drawn in [1 - variation, 1] "
          "times --strand-thickness", _F, low=0.0, high=1.0, uniform="u_strand_thickness_var", **_STRAND_ONLY),
    Param("strand_length_variation", "float", 0.4, "each hair's length is drawn in [1 - variation, 1] times "
          "the fur length", _F, low=0.0, high=0.95, uniform="u_strand_length_var", **_STRAND_ONLY),
    Param("strand_taper", "float", 0.3, "share of a hair's length its tip taper takes; 1 is a cone from the "
          "root", _F, low=0.0, high=1.0, low_inclusive=False, metavar="SHARE", uniform="u_strand_taper",
          **_STRAND_ONLY),
    Param("fur_space", "choice", "auto", "fur over texture coordinates (uv), 3-D (solid: no UVs needed, even "
          "hair size on any mesh), or auto: uv where the mesh's own UVs size the hairs evenly", _F,
          choices=("auto", "uv", "solid")),
    Param("local_scale", "bool", True, "hair no longer than the asset is thick there, and as much finer "
          "(legs, ears and small parts get shorter, finer hair; the length map multiplies the length)", _F),
    Param("chart_scale", "bool", True, "uv fur: each UV chart scaled so its hairs are as far apart in the world "
          "as every other chart's", _F),
    # -- the look's parts ---------------------------------------------------------------------
    Param("strand_wave", "float", 0.2, "sideways wave of a hair's axis at its tip", _L, unit="hair spacings",
          low=0.0, high=0.25, metavar="SPACINGS", uniform="u_strand_wave", **_STRAND_ONLY),
    Param("strand_wave_turns", "float", 0.7, "waves along a hair (each hair starts at a phase of its own)", _L,
          low=0.0, high=100.0, uniform="u_strand_wave_turns", **_STRAND_ONLY),
    Param("clumping", "float", 0.0, "how far the hairs' tips gather into clumps of 3 x 3 hairs (0: off; "
          "at 1 a clump's tips meet)", _L, low=0.0, high=1.0, metavar="C", uniform="u_strand_clumping",
          **_STRAND_ONLY),
    Param("undercoat_density", "float", 24.0, "a crimped undercoat under the guard hairs, this many times as "
          "dense (0: none)", _L, unit="times the guard hairs' density", low=0.0, high=1e3, flag="--undercoat",
          metavar="TIMES", **_STRAND_ONLY),
    Param("undercoat_length", "float", 0.5, "the undercoat's length, a share of --length", _L, low=0.0,
          high=1.0, low_inclusive=False, metavar="SHARE", uniform="u_under_length", **_STRAND_ONLY),
    Param("undercoat_color", "float", 0.75, "the undercoat's colour factor (its hairs' colour is the coat's "
          "times this)", _L, low=0.0, high=10.0, metavar="FACTOR", uniform="u_under_color", **_STRAND_ONLY),
    Param("lean", "float", 65.0, "hairs that lie: the tip angle from the skin's normal of the default flow "
          "towards --lean-direction (0: standing; gravity, the comb map, the wind and the lag add to it)", _L,
          unit="degrees", low=0.0, high=80.0, metavar="DEGREES", **_STRAND_ONLY),
    Param("lean_direction", "vector", (0.0, -1.0, 0.0), "the flow's direction in the object's own axes (turns "
          "with the object); the lean fades out within 30 degrees of it and of its opposite", _L,
          metavar="X,Y,Z", nonzero=True, **_STRAND_ONLY),
    Param("lean_body", "float", 0.6, "the flow also runs along an elongated body's long axis, from its higher "
          "end to its lower (an animal's head to its tail: no ridge of standing hairs along a back), by this "
          "share of --lean-direction; a round or level mesh has no such axis", _L, unit="times --lean-direction",
          low=0.0, high=4.0, metavar="SHARE", **_STRAND_ONLY),
    Param("color_from", "choice", "mesh", "fur colour from the mesh's own material where it has one, tinted "
          "root to tip by --base-color/--tip-color (mesh), or from those two alone (params)", _L,
          choices=("mesh", "params")),
    Param("emissive", "choice", "on", "with --color-from mesh: the asset's emissive colour (glTF emissive factor "
          "times texture) adds to the lit fur (glowing fur), or off", _L, choices=("on", "off")),
    Param("base_color", "color", (0.32, 0.32, 0.32), "albedo at the skin, linear RGB", _L, metavar="R,G,B",
          uniform="u_base_color"),
    Param("tip_color", "color", (0.78, 0.78, 0.78), "albedo at the tips, linear RGB", _L, metavar="R,G,B",
          uniform="u_tip_color"),
    Param("shading", "choice", "auto", "the report's Blinn-Phong, strand lighting (Kajiya-Kay, two shifted "
          "highlights), or auto: kajiya-kay for strands, blinn-phong for the report's pattern", _L,
          choices=("auto", "blinn-phong", "kajiya-kay")),
    Param("ambient", "float", 0.25, "ambient factor", _L, low=0.0, high=100.0, uniform="u_ambient"),
    Param("diffuse", "float", 1.0, "diffuse (Lambert) factor", _L, low=0.0, high=100.0, uniform="u_diffuse"),
    Param("specular", "float", 0.25, "specular factor (Blinn-Phong; Kajiya-Kay's primary highlight)", _L,
          low=0.0, high=100.0, uniform="u_specular"),
    Param("shininess", "float", 24.0, "specular exponent", _L, low=1.0, high=1e4, uniform="u_shininess"),
    Param("shadow", "float", 0.6, "attenuation of all light at the skin (1 - shadow) under a light along the "
          "normal; strands: the coat's deep shadow (by the hairs' coverage above, and the light's angle), the "
          "report's pattern: fading linearly to none at the tips", _L, low=0.0, high=1.0, uniform="u_shadow"),
    Param("tilt", "float", 0.3, "how far the shading normal leans along the hair's gradient", _L, low=0.0,
          high=100.0, scope=REPORT, uniform="u_tilt"),
    Param("tilt_mode", "choice", "analytic", "normal tilt from the analytic gradient of the fur function, or "
          "the report's dFdx/dFdy (derivatives)", _L, choices=("analytic", "derivatives"), scope=REPORT),
    Param("highlight_shift", "float", 0.1, "primary highlight's shift along the strand (towards the tip)", _L,
          low=-1.0, high=1.0, uniform="u_highlight_shift", **_KK),
    Param("highlight2_shift", "float", -0.1, "secondary highlight's shift (towards the root)", _L, low=-1.0,
          high=1.0, uniform="u_highlight2_shift", **_KK),
    Param("specular2", "float", 0.5, "secondary highlight's factor (tinted by the hair's albedo)", _L, low=0.0,
          high=100.0, uniform="u_specular2", **_KK),
    Param("shininess2", "float", 8.0, "secondary highlight's exponent", _L, low=1.0, high=1e4,
          uniform="u_shininess2", **_KK),
    Param("rim", "float", 0.5, "soft rim: the share, in [0, 1], of the hairs' diffuse scattered forward instead "
          "(light through the fringe: at the thin tips, seen at grazing angles, from a light behind); it only "
          "moves energy (0: off)", _L, low=0.0, high=1.0, uniform="u_rim", **_KK),
    Param("length_map", help=f"fraction of --length per point, [0, 1]: {_IMAGE}", **_MAP),
    Param("density_map", help=f"coverage of the hairs per point, [0, 1] (0: bald): {_IMAGE}", **_MAP),
    Param("comb_map", help="direction the strands lean towards: an image sampled at the mesh's UVs as a flow "
          "map (red, green = 2c - 1 along the tangent and binormal; 0.5, 0.5 is no lean), an (n, 2) tangent or "
          "(n, 3) object array, or a vertex attribute (2 values a vertex: tangent space, 3: object space)", **_MAP),
    Param("comb_strength", "float", 1.0, "tip bend of a unit comb direction, before saturation", _L,
          unit="radians", low=0.0, high=1e4, metavar="RAD", scope=_COMB),
    # -- how it is drawn ----------------------------------------------------------------------
    Param("draw", "choice", "instanced", "all shells in one instanced call, one call per layer node, or "
          "march: one pass over the outer shell walking the view ray through all layers", _D,
          choices=("instanced", "layers", "march")),
    Param("march_slabs", "int", 1, "march the layers in K slabs, one shell each (closer to the surface on "
          "bumpy or creased meshes, ~10-15 % more time a slab)", _D, low=1, high=1024, metavar="K", scope=MARCH),
    Param("march_min_cos", "float", 0.2, "the smallest |n.v| the tangent-plane march assumes (bounds its "
          "parallax)", _D, low=0.0, high=1.0, low_inclusive=False, scope=MARCH, uniform="u_march_min_cos"),
    Param("opacity", "choice", "auto", "each shell the report's plain alpha (report), or opacity corrected "
          "for the path through each layer so images converge as N grows (volume); auto: volume for strands, "
          "report for the report's pattern", _D, choices=("auto", "report", "volume")),
    Param("silhouette", "choice", "none", "silhouette fix: fins (Lengyel et al. 2001, any mesh), the report's "
          "polygon (the sphere), or none", _D, choices=("none", "fins", "polygon"), hud="silhouette {}",
          keys=(Key("F", "F", "silhouette: none / fins / polygon", "cycle", values=("none", "fins", "polygon")),)),
    Param("fin_fade", "float", 0.25, "fins fade out as |edge normal . view| grows to this", _D, low=0.0,
          high=1.0, low_inclusive=False, scope=FINS, uniform="u_fin_fade"),
    Param("double_sided", "bool", False, "draw back faces of skin and shells too (open meshes seen from "
          "inside)", _D),
    # -- quality ------------------------------------------------------------------------------
    Param("layers", "int", 30, "number of shells, the skin included (the report used 30)", _Q, low=1, high=1024,
          metavar="N", hud="layers {}",
          keys=(Key("UP", "Up", "more layers (+2)", "add", 2, 1, 256),
                Key("DOWN", "Down", "fewer layers (-2)", "add", -2, 1, 256))),
    Param("aa", "bool", False, "analytic anti-aliasing of the report's function, for hairs below a pixel (the "
          "strands always filter their edges)", _Q, scope=REPORT, hud="aa {}",
          keys=(Key("A", "A", "anti-aliasing on/off", "toggle"),)),
    Param("jitter_layers", "bool", True, "each shell fragment samples a random point of its slab along the "
          "view ray: no slices", _Q, **_STRAND_ONLY),
    Param("lod_error", "float", 0.0, "level of detail: draw the fewest layers whose predicted mean FLIP (the "
          "benchmark's curves, the object's size on screen) stays under this; 0 draws all", _Q, low=0.0,
          high=1.0, metavar="E"),
    Param("grazing_boost", "float", 2.0, "more layers for an object whose visible surface is seen at a grazing "
          "angle: --layers times 0.5 over the mean |n.v| of its pixels where that is under 0.5, at most this "
          "factor (with volume opacity, instanced or march; 1: --layers always, which an explicit --layers "
          "implies unless this is given too)", _Q, unit="x --layers", low=1.0, high=8.0, metavar="X"),
    # -- motion -------------------------------------------------------------------------------
    Param("wind", "bool", True, "animate the strands with wind (compiled out when off)", _M, hud="wind {}",
          keys=(Key("W", "W", "wind on/off", "toggle"),)),
    Param("wind_direction", "vector", (1.0, 0.0, 0.35), "world direction the wind blows towards (0,0,0: none)", _M,
          metavar="X,Y,Z", scope=WIND),
    Param("wind_strength", "float", 0.8, "tip bend at full gust, saturating smoothly below 1.4", _M,
          unit="radians", low=0.0, high=1e4, metavar="RAD", scope=WIND, hud="gust {:.2f}",
          keys=(Key("PERIOD", ".", "stronger wind (+0.1 rad)", "add", 0.1, 0.0, 3.0),
                Key("COMMA", ",", "weaker wind (-0.1 rad)", "add", -0.1, 0.0, 3.0))),
    Param("wind_speed", "float", 0.5, "gusts per second", _M, unit="1/s", low=0.0, high=1e4, scope=WIND),
    Param("wind_wavenumber", "float", 3.0, "gust waves across one bounding radius along the wind", _M,
          low=0.0, high=1e4, scope=WIND),
    Param("gravity", "float", 0.0, "bend towards world down: tip angle of a strand pointing up (half for a "
          "level one, saturating below 1.4; 0: off)", _M, unit="radians", low=0.0, high=1e4, metavar="G",
          uniform="u_gravity_strength", hud="gravity {:g}",
          keys=(Key("G", "G", "gravity: off / 1 / 2 / 3", "cycle", values=(0.0, 1.0, 2.0, 3.0)),)),
    Param("stiffness", "float", 0.0, "secondary motion: the spring pulling lagging fur back when the object "
          "moves or turns (0: off; 100..400 reads as fur)", _M, unit="1/s^2", low=0.0, high=1e4, metavar="K"),
    Param("damping", "float", 0.4, "damping ratio of that spring (below 1 the fur swings back; 1 is critical)",
          _M, low=0.0, high=10.0, metavar="ZETA", scope=_SPRING),
)
"""Every fur parameter, grouped (:data:`GROUPS`); FurParams' fields are these, in this order."""

PARAMS: Dict[str, Param] = {p.name: p for p in SCHEMA}
"""Name -> entry."""


def schema_errors(schema=SCHEMA) -> list:
    """What is wrong with a schema (an empty list for a good one): unknown kinds or groups, defaults
    that do not pass their own check, repeated names, flags or keys."""
    errors, seen, flags, keys = [], set(), set(), set()
    for p in schema:
        if p.kind not in KINDS or p.group not in GROUPS:
            errors.append(f"{p.name}: kind {p.kind!r} or group {p.group!r} unknown")
            continue
        if p.name in seen:
            errors.append(f"{p.name}: twice")
        seen.add(p.name)
        if p.kind in ("int", "float") and (p.low is None or p.high is None):
            errors.append(f"{p.name}: a number needs a range")
        elif p.kind == "choice" and not p.choices:
            errors.append(f"{p.name}: a choice needs choices")
        elif p.kind != "map":
            try:
                p.check(p.default)
            except ParameterError as exc:
                errors.append(f"{p.name}: default {exc}")
        if p.option is not None:
            if p.option in flags:
                errors.append(f"{p.name}: flag {p.option} twice")
            flags.add(p.option)
        for k in p.keys:
            if k.key in keys:
                errors.append(f"{p.name}: key {k.key} twice")
            keys.add(k.key)
            if k.op not in ("add", "scale", "toggle", "cycle"):
                errors.append(f"{p.name}: key {k.key} op {k.op!r} unknown")
    return errors
