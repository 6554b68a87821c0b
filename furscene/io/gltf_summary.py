"""What a glTF file holds beyond its triangles: materials, skins, animations (read with pygltflib).

A small reader for ``furscene info`` and the renderer's warnings: names,
counts and durations only, no buffer is decoded (an animation's duration
comes from its input accessors' ``max``, which glTF requires).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Tuple

__all__ = ["GltfMaterial", "GltfSummary", "gltf_summary"]


@dataclass(frozen=True)
class GltfMaterial:
    name: str
    base_color: str                 # 'texture', 'vertex colours', 'factor' or 'default'
    emissive: Optional[str]         # None, 'factor (r, g, b)' or 'texture times factor (r, g, b)'
    alpha_mode: str                 # 'OPAQUE', 'MASK' or 'BLEND'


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
    for mesh in g.meshes or []:
        for prim in mesh.primitives or []:
            if getattr(prim.attributes, "COLOR_0", None) is not None and prim.material is not None:
                coloured.add(prim.material)
    materials = []
    for i, m in enumerate(g.materials or []):
        pbr = m.pbrMetallicRoughness
        if pbr is not None and pbr.baseColorTexture is not None:
            base = "texture"
        elif i in coloured:
            base = "vertex colours"
        elif pbr is not None and pbr.baseColorFactor is not None and list(pbr.baseColorFactor) != [1, 1, 1, 1]:
            base = "factor (" + ", ".join(f"{c:.3g}" for c in pbr.baseColorFactor[:3]) + ")"
        else:
            base = "default"
        emissive = None   # the glow is the factor times the texture: a zero factor (glTF's default) glows not
        if m.emissiveFactor and any(c > 0 for c in m.emissiveFactor):
            emissive = ("texture times " if m.emissiveTexture is not None else "") + \
                "factor (" + ", ".join(f"{c:.3g}" for c in m.emissiveFactor) + ")"
        materials.append(GltfMaterial(_name(m, "material", i), base, emissive, m.alphaMode or "OPAQUE"))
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
