"""Which UV set a glTF material's colour textures read, and its emissive strength (JSON only).

glTF lets each texture name its UV set (``texCoord``: TEXCOORD_0, _1, ...)
and ``KHR_materials_emissive_strength`` multiply the emissive factor past 1.
trimesh reads neither: it samples every texture at TEXCOORD_0 and keeps the
factor alone. The fur samples a part's base colour and its emissive texture
at one set of UVs (the emissive image shares the colour atlas's layout), so
per material :func:`uv_sets` says which set that is, and what cannot be
drawn: an emissive texture on another set than the base colour texture's,
or a set that a primitive does not have. :func:`prepare_tree` rewrites the
JSON that trimesh parses accordingly (the emissive factor times the
strength; the colour's set as the custom attribute :data:`COLOR_UV_ATTRIBUTE`,
which trimesh keeps as a vertex attribute; a glow that cannot be drawn left
out), and ``furscene info`` / ``render`` say the same from
:func:`uv_sets` (``furscene.io.gltf_summary``).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Optional

__all__ = ["EMISSIVE_STRENGTH", "COLOR_UV_ATTRIBUTE", "UvSets", "uv_sets", "prepare_tree"]

EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"
#: The custom primitive attribute (glTF's "_" prefix: trimesh keeps it as a vertex attribute) that
#: carries the UV set a part's colour is sampled at when it is not TEXCOORD_0.
COLOR_UV_ATTRIBUTE = "_FURSCENE_COLOR_UV"


@dataclass(frozen=True)
class UvSets:
    """A material's colour textures' UV sets (None: no such texture) and its emissive strength."""

    base: Optional[int]
    emissive: Optional[int]
    strength: float = 1.0

    @property
    def uv_set(self) -> int:
        """The UV set the part's colour is sampled at: the base colour texture's, else the emissive's."""
        for s in (self.base, self.emissive):
            if s is not None:
                return s
        return 0

    @property
    def glow_dropped(self) -> Optional[str]:
        """Why the emissive texture cannot be drawn with the base colour (None: it can)."""
        if self.base is not None and self.emissive is not None and self.base != self.emissive:
            return (f"its emissive texture reads TEXCOORD_{self.emissive} and its base colour texture "
                    f"TEXCOORD_{self.base}: the fur samples both at one UV set, the glow is not drawn")
        return None


def _tex_coord(info) -> Optional[int]:
    """The texCoord of a textureInfo dict (0 by glTF's default); None without a texture."""
    if not isinstance(info, dict) or "index" not in info:
        return None
    t = info.get("texCoord", 0)
    return t if isinstance(t, int) and not isinstance(t, bool) and t >= 0 else 0


def _strength(mat: dict) -> float:
    ext = (mat.get("extensions") or {}).get(EMISSIVE_STRENGTH)
    s = ext.get("emissiveStrength", 1.0) if isinstance(ext, dict) else 1.0
    try:
        s = float(s)
    except (TypeError, ValueError):
        return 1.0
    return s if s >= 0.0 and s == s and s != float("inf") else 1.0


def uv_sets(mat) -> UvSets:
    """:class:`UvSets` of one glTF material (its JSON dict)."""
    if not isinstance(mat, dict):
        return UvSets(None, None)
    pbr = mat.get("pbrMetallicRoughness")
    base = _tex_coord(pbr.get("baseColorTexture")) if isinstance(pbr, dict) else None
    return UvSets(base, _tex_coord(mat.get("emissiveTexture")), _strength(mat))


def prepare_tree(tree: dict) -> dict:
    """The glTF JSON ``tree`` for trimesh to parse with the colour's UV sets and strengths in it
    (a copy; ``tree`` is not changed, and a tree needing nothing is returned as it is):

    - each material's ``emissiveFactor`` times its emissive strength;
    - a primitive whose colour reads TEXCOORD_n (n > 0) gets that accessor as
      :data:`COLOR_UV_ATTRIBUTE` too;
    - a glow that cannot be drawn (:attr:`UvSets.glow_dropped`, or a primitive without the
      set its colour reads) is left out of the material that primitive uses (a copy of it).
    """
    materials = tree.get("materials")
    if not isinstance(materials, list) or not materials:
        return tree
    plans = [uv_sets(m) for m in materials]
    out = None

    def own():
        nonlocal out
        if out is None:
            out = dict(tree)
            out["materials"] = copy.deepcopy(materials)
            out["meshes"] = copy.deepcopy(tree.get("meshes") or [])
        return out

    for i, (m, p) in enumerate(zip(materials, plans)):
        if isinstance(m, dict) and p.strength != 1.0 and isinstance(m.get("emissiveFactor"), list):
            own()["materials"][i]["emissiveFactor"] = [float(c) * p.strength for c in m["emissiveFactor"]]
        if isinstance(m, dict) and p.glow_dropped is not None:
            mat = own()["materials"][i]
            mat.pop("emissiveTexture", None)
            mat.pop("emissiveFactor", None)
    unglowing = {}     # material -> its copy without the glow (for primitives without its UV set)
    for mesh in (tree.get("meshes") or []):
        for prim in (mesh.get("primitives") or []) if isinstance(mesh, dict) else []:
            k = prim.get("material") if isinstance(prim, dict) else None
            if not isinstance(k, int) or not 0 <= k < len(plans) or plans[k].uv_set == 0:
                continue
            attrs = prim.get("attributes") or {}
            name = f"TEXCOORD_{plans[k].uv_set}"
            if name in attrs:
                own()
            elif k not in unglowing:
                own()
                glowless = copy.deepcopy(out["materials"][k])
                glowless.pop("emissiveTexture", None)
                glowless.pop("emissiveFactor", None)
                out["materials"].append(glowless)
                unglowing[k] = len(out["materials"]) - 1
    if out is None:
        return tree
    for mi, mesh in enumerate(out["meshes"]):
        for prim in (mesh.get("primitives") or []) if isinstance(mesh, dict) else []:
            k = prim.get("material") if isinstance(prim, dict) else None
            if not isinstance(k, int) or not 0 <= k < len(plans) or plans[k].uv_set == 0:
                continue
            attrs = prim.setdefault("attributes", {})
            name = f"TEXCOORD_{plans[k].uv_set}"
            if name in attrs:
                attrs[COLOR_UV_ATTRIBUTE] = attrs[name]
            else:
                prim["material"] = unglowing[k]
    return out
