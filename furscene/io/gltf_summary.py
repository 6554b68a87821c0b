"""What a glTF file holds beyond its triangles: materials, skins, animations (read with pygltflib).

A small reader for ``furscene info`` and the renderer's warnings: names,
counts and durations only, no buffer is decoded (an animation's duration
comes from its input accessors' ``max``, which glTF requires).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Tuple

from .gltf_uv_sets import uv_sets

__all__ = ["GltfMaterial", "GltfSummary", "gltf_summary"]


@dataclass(frozen=True)
class GltfMaterial:
    name: str
    base_color: str                 # 'texture', 'vertex colours', 'factor' or 'default' (+ its UV set past 0)
    emissive: Optional[str]         # None, 'factor (r, g, b)' or 'texture times factor (r, g, b)'
                                    # (+ the texture's UV set past 0, the strength)
    alpha_mode: str                 # 'OPAQUE', 'MASK' or 'BLEND'
    glow_dropped: Optional[str] = None   # why its glow cannot be drawn (furscene.io.gltf_uv_sets)


@dataclass(frozen=True)
class GltfSummary:
    parts: List[Tuple[str, str, int]] = field(default_factory=list)      # (node, mesh, primitives)
    materials: List[GltfMaterial] = field(default_factory=list)
    skins: List[Tuple[str, int]] = field(default_factory=list)           # (name, joints)
    animations: List[Tuple[str, int, float]] = field(default_factory=list)  # (name, channels, seconds)


def _name(obj, kind: str, i: int) -> str:
    return obj.name if getattr(obj, "name", None) else f"{kind} {i}"


def gltf_summary(path) -> GltfSummary:
    """The summary of the .gltf or .glb file at ``path``; ImportError names the missing pygltflib."""
    try:
        from pygltflib import GLTF2
    except ImportError:  # pragma: no cover - an install_requires dependency
        raise ImportError("reading a glTF's materials, skins and animations needs pygltflib "
                          "(python3 -m pip install pygltflib)") from None
    g = GLTF2().load(str(path))
    coloured = set()          # materials used by a primitive with vertex colours
    sets = {}                 # material -> the UV sets its primitives have
    for mesh in g.meshes or []:
        for prim in mesh.primitives or []:
            if getattr(prim.attributes, "COLOR_0", None) is not None and prim.material is not None:
                coloured.add(prim.material)
            if prim.material is not None:
                sets.setdefault(prim.material, []).append(
                    {k for k in range(8) if getattr(prim.attributes, f"TEXCOORD_{k}", None) is not None} |
                    {int(k[9:]) for k, v in (getattr(prim.attributes, "__dict__", {}) or {}).items()
                     if k.startswith("TEXCOORD_") and k[9:].isdigit() and v is not None})
    materials = []
    for i, m in enumerate(g.materials or []):
        pbr = m.pbrMetallicRoughness
        plan = uv_sets(m.to_dict() if hasattr(m, "to_dict") else {})
        if pbr is not None and pbr.baseColorTexture is not None:
            base = "texture" + (f" (TEXCOORD_{plan.base})" if plan.base else "")
        elif i in coloured:
            base = "vertex colours"
        elif pbr is not None and pbr.baseColorFactor is not None and list(pbr.baseColorFactor) != [1, 1, 1, 1]:
            base = "factor (" + ", ".join(f"{c:.3g}" for c in pbr.baseColorFactor[:3]) + ")"
        else:
            base = "default"
        emissive = dropped = None   # the glow is the factor times the texture: a zero factor (glTF's default) glows not
        if m.emissiveFactor and any(c > 0 for c in m.emissiveFactor) and plan.strength > 0:
            emissive = (f"texture{f' (TEXCOORD_{plan.emissive})' if plan.emissive else ''} times "
                        if m.emissiveTexture is not None else "") + \
                "factor (" + ", ".join(f"{c:.3g}" for c in m.emissiveFactor) + ")" + \
                (f" times strength {plan.strength:.3g}" if plan.strength != 1.0 else "")
            dropped = plan.glow_dropped
            missing = [s for s in sets.get(i, []) if plan.uv_set not in s]
            if dropped is None and plan.uv_set and missing:
                dropped = (f"a primitive using it has no TEXCOORD_{plan.uv_set}, which its textures read: "
                           "its glow is not drawn there")
        materials.append(GltfMaterial(_name(m, "material", i), base, emissive, m.alphaMode or "OPAQUE", dropped))
    parts = [(_name(n, "node", i), _name(g.meshes[n.mesh], "mesh", n.mesh), len(g.meshes[n.mesh].primitives or []))
             for i, n in enumerate(g.nodes or []) if n.mesh is not None and n.mesh < len(g.meshes or [])]
    skins = [(_name(s, "skin", i), len(s.joints or [])) for i, s in enumerate(g.skins or [])]
    animations = []
    for i, a in enumerate(g.animations or []):
        end = 0.0
        for s in a.samplers or []:
            acc = g.accessors[s.input] if s.input is not None and s.input < len(g.accessors or []) else None
            if acc is not None and acc.max:
                end = max(end, float(acc.max[0]))
        animations.append((_name(a, "animation", i), len(a.channels or []), end))
    return GltfSummary(parts, materials, skins, animations)
