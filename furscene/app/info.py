"""``furscene info MESH``: what the asset holds and what the fur takes from it; and the one-line
warnings ``render`` prints for what it drops."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

__all__ = ["asset_summary", "info_lines", "dropped_warnings", "run_info"]


def asset_summary(source):
    """The glTF summary (:func:`furscene.io.gltf_summary.gltf_summary`) of a .gltf/.glb source, else None."""
    if not isinstance(source, (str, Path)) or Path(source).suffix.lower() not in (".gltf", ".glb"):
        return None
    from ..io.gltf_summary import gltf_summary
    try:
        return gltf_summary(source)
    except ImportError:
        raise
    except Exception:  # the mesh loaded: a part pygltflib cannot read is not worth failing over
        return None


def _colour_source(mesh) -> str:
    if mesh.texture is not None:
        return f"texture {mesh.texture.shape[1]}x{mesh.texture.shape[0]}" + \
            (" times per-vertex factors" if mesh.colors is not None else "")
    if mesh.colors is not None:
        return "per-vertex colours / material factors"
    return "none (the fur's own colours)"


def _glow_dropped(g, mesh, params) -> Optional[str]:
    """Why the asset's emissive colour is not drawn (None: it is, or nothing glows)."""
    if g is None or not any(m.emissive for m in g.materials):
        return None
    if params.color_from != "mesh":
        return "not drawn (color_from=params)"
    if params.emissive != "on":
        return "not drawn (--emissive off)"
    if mesh.emissive is None and not all(m.glow_dropped for m in g.materials if m.emissive):
        return "not drawn (the loader could not read it)"
    return None    # drawn, or left out material by material (GltfMaterial.glow_dropped says why)


def _glow(g, mesh, params) -> str:
    dropped = _glow_dropped(g, mesh, params)
    if dropped is not None:
        return "emissive material(s), " + dropped
    if mesh.emissive is None and g is not None and any(m.emissive for m in g.materials):
        return "none drawn (see the materials)"
    if mesh.emissive is None:
        return "none (no emissive material)"
    used = "added to the lit fur" if params.color_from == "mesh" and params.emissive == "on" else \
        "not drawn (" + ("color_from=params" if params.color_from != "mesh" else "--emissive off") + ")"
    scale = f" times {mesh.emissive_scale:.3g}" if mesh.emissive_scale != 1.0 else ""
    left = [m.name for m in g.materials if m.glow_dropped] if g is not None else []
    left = f" (not {', '.join(left)}: see its material)" if left else ""
    return f"emissive {mesh.emissive.shape[1]}x{mesh.emissive.shape[0]}{scale}, {used}{left}"


def info_lines(source, mesh, params) -> List[str]:
    """The lines ``furscene info`` prints for ``mesh`` loaded from ``source`` with fur ``params``."""
    from ..geometry.meshdata import mesh_fur_space
    from ..geometry.uvspread import uv_charts
    from ..render.scene import FurNode
    g = asset_summary(source)
    name = Path(source).name if isinstance(source, (str, Path)) else str(source)
    lines = [f"{name}: {mesh.n_faces:,} triangles, {mesh.n_vertices:,} vertices, bounding radius {mesh.radius:.4g}"]
    if g is not None:
        lines.append(f"parts: {len(g.parts)}" + "".join(
            f"\n  {node}: mesh {m}, {k} primitive{'s' if k != 1 else ''}" for node, m, k in g.parts))
    else:
        lines.append("parts: 1 (one mesh)")
    if mesh.uv_source == "mesh":
        _, charts = uv_charts(mesh.positions, mesh.uvs, mesh.faces)
        uv = f"UV charts: {charts} (hair size spread {mesh.uv_spread:.3f})"
    else:
        uv = "UV charts: none in the file (generated for the frames only)"
    space = mesh_fur_space(mesh, params.fur_space)
    lines.append(f"{uv}; fur space: {space} ({params.fur_space})")
    lines.append(f"base colour the fur takes: {_colour_source(mesh)}"
                 + ("" if params.color_from == "mesh" else " (not used: color_from=params)"))
    lines.append(f"glow the fur takes: {_glow(g, mesh, params)}")
    if g is not None:
        lines.append(f"materials: {len(g.materials)}" + "".join(
            f"\n  {m.name}: base colour {m.base_color}, emissive {m.emissive or 'none'}, alpha {m.alpha_mode}"
            + (f" ({m.glow_dropped})" if m.glow_dropped else "") for m in g.materials))
        lines.append(f"skins: {len(g.skins)}" + "".join(f"\n  {s}: {j} joints" for s, j in g.skins))
        lines.append(f"animations: {len(g.animations)}" + "".join(
            f"\n  {a}: {c} channels, {t:.3g} s" for a, c, t in g.animations))
    from ..fur.hairscale import hair_scale
    scale = hair_scale(params, mesh)
    if not params.local_scale:
        lines.append("hair scale: off (one fur length)")
    else:
        short = float((scale < 1.0).mean())
        lines.append(f"hair scale: {scale.min():.3g} .. {scale.max():.3g} of the fur length (local thickness; "
                     f"{100 * short:.0f} % of the vertices shortened)")
    lines.append(f"flow: {_flow(mesh, params)}")
    lines.append(f"silhouette: {FurNode(mesh, params).silhouette} (asked: {params.silhouette}; "
                 f"sphere-like: {'yes' if mesh.sphere_like else 'no'})")
    return lines


def _flow(mesh, params) -> str:
    """The default flow's direction in the mesh's axes, and where it comes from."""
    from ..fur.strand import rest_flow_direction
    if params.pattern != "strands" or params.lean <= 0.0:
        return "none (the hairs stand on the skin)"
    d = ", ".join(f"{v:.3g}" for v in rest_flow_direction(params, mesh))
    axis = mesh.body_axis(params.lean_direction)
    if params.lean_body > 0.0 and axis.any():
        return (f"({d}): --lean-direction plus {params.lean_body:g} x the body's long axis "
                f"({', '.join(f'{v:.3g}' for v in axis)}), from its higher end to its lower")
    return f"({d}): --lean-direction" + ("" if params.lean_body <= 0.0 else " (no long body axis: round or level)")


def mesh_inert_notes(mesh, params, given) -> List[str]:
    """One line per option given that the mesh leaves without effect (empty: none)."""
    out = []
    if "lean_body" in given and params.lean_body > 0.0 and not mesh.body_axis(params.lean_direction).any():
        out.append(f"{given['lean_body']} does nothing on {mesh.name}: it has no long body axis (it is round, "
                   "or its two ends stand level)")
    return out


def dropped_warnings(source, mesh, params) -> List[str]:
    """One line per thing of the asset that the render leaves out or changes (empty: nothing)."""
    out = []
    g = asset_summary(source)
    name = Path(source).name if isinstance(source, (str, Path)) else "mesh"
    if g is not None:
        masked = [m.name for m in g.materials if m.alpha_mode == "MASK"]
        if masked:
            out.append(f"{name}: alpha-masked material{'s' if len(masked) > 1 else ''} "
                       f"{', '.join(masked)}: the cut-outs are not cut, the fur covers them")
        blended = [m.name for m in g.materials if m.alpha_mode == "BLEND"]
        if blended:
            out.append(f"{name}: alpha-blended material{'s' if len(blended) > 1 else ''} "
                       f"{', '.join(blended)}: drawn opaque")
        emissive = [m.name for m in g.materials if m.emissive]
        dropped = _glow_dropped(g, mesh, params)
        if dropped is not None:
            out.append(f"{name}: emissive material{'s' if len(emissive) > 1 else ''} {', '.join(emissive)}: "
                       f"the glow is {dropped}")
        else:
            out.extend(f"{name}: emissive material {m.name}: {m.glow_dropped}" for m in g.materials
                       if m.emissive and m.glow_dropped)
    if params.silhouette == "polygon" and not mesh.sphere_like:
        out.append(f"{name}: the report's silhouette polygon fits only a sphere-like mesh: fins instead")
    return out


def warn_dropped(source, mesh, params, stream=None, given=None) -> None:
    """Print :func:`dropped_warnings` on stderr, each as ``furscene: warning: ...``, and the
    :func:`mesh_inert_notes` of the options ``given``, each as ``furscene: note: ...``."""
    for line in dropped_warnings(source, mesh, params):
        print(f"furscene: warning: {line}", file=stream or sys.stderr)
    for line in mesh_inert_notes(mesh, params, given or {}):
        print(f"furscene: note: {line}", file=stream or sys.stderr)


def run_info(args) -> int:
    """The ``info`` command: print :func:`info_lines` for ``args.mesh`` with the default fur."""
    from ..fur.params import FurParams
    from ..geometry.loading import load_mesh
    mesh = load_mesh(args.mesh)
    print("\n".join(info_lines(args.mesh, mesh, FurParams())))
    return 0
