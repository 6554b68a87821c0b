"""The asset's own colour, read from trimesh visuals into plain arrays.

A mesh's colour reaches the fur as two optional things (see
:class:`furscene.geometry.meshdata.MeshData`): a per-vertex linear RGB factor
(vertex colours times the part's material base colour factor) and one base
colour texture sampled at the mesh's own UVs. A file of several parts keeps
each part's material: factors go per vertex, and the parts' textures are
packed into one atlas (stacked rows) with their UVs remapped into it.

A part's emissive colour (glTF ``emissiveFactor`` times ``emissiveTexture``)
reaches the fur as a third thing: an emissive image laid out exactly like
the base colour atlas, sampled at the same UVs (so it needs no attribute of
its own); its texels are the part's emissive texture times its factor, or the
factor alone, sRGB-encoded (the GPU's sRGB sampler decodes them to linear),
divided by the brightest part's factor where that is above 1 (glTF's emissive
strength; ``MeshColors.emissive_scale`` multiplies it back). An OBJ's ``Ke``
is its factor (display-encoded, like its ``Kd``). A glTF part whose colour
reads another UV set than TEXCOORD_0 brings it as a vertex attribute
(:data:`furscene.io.gltf_uv_sets.COLOR_UV_ATTRIBUTE`), sampled instead.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import List, Optional, Sequence

import numpy as np
import trimesh

from ..io.gltf_uv_sets import COLOR_UV_ATTRIBUTE
from ..io.imageio import linear_from_display

__all__ = ["PartColor", "MeshColors", "part_color", "merge_part_colors", "MAX_TEXTURE_SIDE",
           "srgb_to_linear", "linear_to_srgb"]

#: Largest side of a base colour texture kept (a larger one is downsized).
MAX_TEXTURE_SIDE = 4096
# Rows of white added under packed textures for parts that have none.
_WHITE_ROWS = 4


@dataclass(frozen=True)
class PartColor:
    """One part's colour: linear RGB factor per vertex and an optional texture at its UVs."""

    factor: np.ndarray                      # (n, 3) linear RGB in [0, 1]
    texture: Optional[np.ndarray] = None    # (h, w, 3) uint8, display-encoded, row 0 at the top
    uvs: Optional[np.ndarray] = None        # (n, 2) where the texture is sampled (t up)
    has_color: bool = False                 # the file gave a colour (not just a white default)
    emissive: Optional[np.ndarray] = None   # (3,) linear emissive factor (may exceed 1), None: not emissive
    emissive_texture: Optional[np.ndarray] = None  # (h, w, 3) uint8 sRGB, at ``uvs``


@dataclass(frozen=True)
class MeshColors:
    """Colour arrays for a whole mesh, aligned with its vertices."""

    colors: Optional[np.ndarray]            # (n, 3) linear, or None (no vertex colour or factor)
    texture: Optional[np.ndarray]           # (h, w, 3) uint8 or None
    color_uvs: Optional[np.ndarray]         # (n, 2) or None (None when there is no texture)
    emissive: Optional[np.ndarray] = None   # (h, w, 3) uint8 sRGB, the texture's layout, or None
    emissive_scale: float = 1.0             # linear factor on the emissive image's decoded texels

    def select(self, keep: np.ndarray) -> "MeshColors":
        """The same colours for the vertices where the boolean mask `keep` is True."""
        return MeshColors(None if self.colors is None else self.colors[keep], self.texture,
                          None if self.color_uvs is None else self.color_uvs[keep], self.emissive,
                          self.emissive_scale)

    def attach(self, mesh):
        """`mesh` (a MeshData) with these colours."""
        return replace(mesh, colors=self.colors, texture=self.texture, color_uvs=self.color_uvs,
                       emissive=self.emissive, emissive_scale=self.emissive_scale)


def _rgb01(value, default=(1.0, 1.0, 1.0)) -> np.ndarray:
    """A trimesh colour (uint8 0..255 or float 0..1, RGB or RGBA) as float RGB in [0, 1]."""
    if value is None:
        return np.asarray(default, dtype=np.float64)
    arr = np.asarray(value)
    if arr.dtype.kind in "ui":
        arr = arr.astype(np.float64) / 255.0
    arr = np.asarray(arr, dtype=np.float64).reshape(-1)
    if arr.size < 3 or not np.isfinite(arr[:3]).all():
        return np.asarray(default, dtype=np.float64)
    return np.clip(arr[:3], 0.0, 1.0)


def _image_rgb(image) -> Optional[np.ndarray]:
    """A PIL image (or array) as (h, w, 3) uint8, downsized to MAX_TEXTURE_SIDE; None if unusable."""
    if image is None:
        return None
    try:
        from PIL import Image
        if not isinstance(image, Image.Image):
            image = Image.fromarray(np.asarray(image))
        if image.width < 1 or image.height < 1:
            return None
        side = max(image.width, image.height)
        if side > MAX_TEXTURE_SIDE:
            k = MAX_TEXTURE_SIDE / side
            image = image.resize((max(1, round(image.width * k)), max(1, round(image.height * k))))
        return np.ascontiguousarray(np.asarray(image.convert("RGB"), dtype=np.uint8))
    except Exception:  # a texture trimesh kept but PIL cannot decode: the fur falls back to white
        return None


def _made_up(mat) -> bool:
    """True for the material trimesh makes up for UVs without one (an OBJ without an MTL file):
    its default diffuse and a 2 x 2 one-colour image."""
    stand_in = trimesh.visual.material.empty_material()
    try:
        return (np.array_equal(np.asarray(mat.diffuse), np.asarray(stand_in.diffuse))
                and mat.image is not None and mat.image.size == stand_in.image.size
                and np.array_equal(np.asarray(mat.image), np.asarray(stand_in.image)))
    except Exception:  # an odd material: take it as the file's
        return False


def part_color(geom, uvs: Optional[np.ndarray], linear_vertex_colors: bool = False) -> PartColor:
    """The colour of one trimesh part; `uvs` are its usable texture coordinates (or None).

    Base colour factors (glTF) are linear; vertex colours are taken as
    display-encoded (what a viewer shows of a PLY's) and decoded with the
    project's gamma, except with ``linear_vertex_colors`` (a glTF's COLOR_0,
    linear by the format's definition, as pyrender shows them).
    """
    n = len(geom.vertices)
    visual = getattr(geom, "visual", None)
    ones = np.ones((n, 3))
    if isinstance(visual, trimesh.visual.texture.TextureVisuals):
        uvs = _color_uvs(geom, uvs)
        mat = visual.material
        if isinstance(mat, trimesh.visual.material.PBRMaterial):
            factor = mat.baseColorFactor
            image = mat.baseColorTexture
            has = factor is not None or image is not None
            factor = _rgb01(factor)
            emissive, emissive_tex = _emissive(mat, uvs)
        elif isinstance(mat, trimesh.visual.material.SimpleMaterial):
            if _made_up(mat):
                return PartColor(ones)  # trimesh's stand-in for a mesh with UVs and no material
            image = mat.image
            diffuse = getattr(mat, "diffuse", None)
            # an OBJ's Kd is display-encoded like its texture
            factor = linear_from_display(_rgb01(diffuse))
            has = image is not None or (diffuse is not None and not np.allclose(factor, 1.0))
            emissive, emissive_tex = _obj_emissive(mat), None
        else:
            return PartColor(ones)
        tex = _image_rgb(image) if uvs is not None else None
        return PartColor(ones * factor, tex, uvs if tex is not None or emissive_tex is not None else None,
                         has or emissive is not None, emissive, emissive_tex)
    if isinstance(visual, trimesh.visual.color.ColorVisuals) and visual.kind in ("vertex", "face"):
        vc = np.asarray(visual.vertex_colors)  # face colours: trimesh averages them to vertices
        if vc.shape[0] == n:
            rgb = _rgb01_rows(vc)
            return PartColor(rgb if linear_vertex_colors else linear_from_display(rgb), None, None, True)
    return PartColor(ones)


def _color_uvs(geom, uvs: Optional[np.ndarray]) -> Optional[np.ndarray]:
    """Where the part's colour is sampled: the glTF UV set its textures read when the loader
    passed one other than TEXCOORD_0 (:data:`COLOR_UV_ATTRIBUTE`: glTF's orientation, v down,
    normalised integers allowed), else ``uvs``; None when that set is unusable."""
    attr = getattr(geom, "vertex_attributes", {}).get(COLOR_UV_ATTRIBUTE)
    if attr is None:
        return uvs
    a = np.asarray(attr)
    if a.dtype.kind == "u":      # a normalised unsigned byte or short (glTF allows them for UVs)
        a = a / float(np.iinfo(a.dtype).max)
    a = np.asarray(a, np.float64)
    if a.ndim != 2 or a.shape[0] != len(geom.vertices) or a.shape[1] < 2 or not np.isfinite(a).all() \
            or np.abs(a).max(initial=0.0) > 1e6:
        return None
    return np.stack([a[:, 0], 1.0 - a[:, 1]], axis=1)


def _glow_factor(value) -> Optional[np.ndarray]:
    """An emissive factor as linear RGB >= 0 (it may exceed 1: a strength), None when it is
    absent, black or unreadable."""
    if value is None:
        return None
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        return None
    arr = arr.astype(np.float64).reshape(-1)
    if arr.size < 3 or not np.isfinite(arr[:3]).all() or not np.any(arr[:3] > 0.0):
        return None
    return np.maximum(arr[:3], 0.0)


def _emissive(mat, uvs):
    """A PBR material's (linear emissive factor or None, its emissive texture or None): None
    when it does not glow (no factor above 0); the texture only where the part has UVs."""
    # glTF's default factor is black: a texture alone does not glow
    factor = _glow_factor(getattr(mat, "emissiveFactor", None))
    if factor is None:
        return None, None
    image = _image_rgb(getattr(mat, "emissiveTexture", None)) if uvs is not None else None
    return factor, image


def _obj_emissive(mat) -> Optional[np.ndarray]:
    """An OBJ material's ``Ke`` as a linear factor (display-encoded like its ``Kd``), None
    without one. (trimesh keeps the MTL keys it does not map, as strings, in ``kwargs``.)"""
    kw = getattr(mat, "kwargs", None) or {}
    ke = kw.get("ke")
    if ke is not None and "map_ke" in kw:
        # Ke times an image trimesh does not load: Ke alone would light the whole part
        import warnings
        warnings.warn(f"OBJ material {getattr(mat, 'name', None) or '?'}: its emissive map (map_Ke) is not "
                      "read, so its glow (Ke) is left out", UserWarning, stacklevel=2)
        return None
    try:
        rgb = [float(c) for c in (ke if isinstance(ke, (list, tuple)) else [ke])]
    except (TypeError, ValueError):
        return None
    if len(rgb) == 1:
        rgb = rgb * 3
    if len(rgb) < 3 or not all(np.isfinite(rgb[:3])) or not any(c > 0.0 for c in rgb[:3]):
        return None
    return linear_from_display(np.clip(np.asarray(rgb[:3], np.float64), 0.0, 1.0))


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function's inverse (what the GPU's sRGB sampler does), for [0, 1] values."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function, for [0, 1] values."""
    c = np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


def _emissive_image(part: PartColor, shape, scale: float = 1.0) -> np.ndarray:
    """The part's emissive texels (texture times factor; the factor alone without a texture;
    black when it does not glow) over ``scale``, as an sRGB uint8 image of ``shape`` (h, w)."""
    h, w = shape
    if part.emissive is None:
        return np.zeros((h, w, 3), np.uint8)
    if part.emissive_texture is None:
        lin = np.broadcast_to(part.emissive / scale, (h, w, 3))
    else:
        tex = part.emissive_texture
        if tex.shape[:2] != (h, w):
            from PIL import Image
            tex = np.asarray(Image.fromarray(tex).resize((w, h)), dtype=np.uint8)
        lin = srgb_to_linear(tex / 255.0) * (part.emissive / scale)
    return np.round(linear_to_srgb(lin) * 255.0).astype(np.uint8)


def _merge_emissive(parts: List[PartColor], colors) -> MeshColors:
    """The colours of parts of which some glow: every part gets its own tile in both the base
    colour atlas and the emissive image (the same layout, so one set of UVs samples both); a part
    without a base colour texture gets a white tile (its factor keeps its colour)."""
    # the brightest factor above 1 (a glTF emissive strength) scales the image back (8 bits hold [0, 1])
    scale = max([1.0] + [float(p.emissive.max()) for p in parts if p.emissive is not None])
    base, glow = [], []
    for p in parts:
        tex = p.texture
        if tex is None:
            side = p.emissive_texture.shape[:2] if p.emissive_texture is not None else (_WHITE_ROWS, _WHITE_ROWS)
            tex = np.full(side + (3,), 255, np.uint8)
        base.append(tex)
        glow.append(_emissive_image(p, tex.shape[:2], scale))
    if len(parts) == 1:
        p = parts[0]
        uv = p.uvs if p.uvs is not None else np.full((len(p.factor), 2), 0.5)
        return MeshColors(colors, base[0], np.asarray(uv, np.float64), glow[0], scale)
    atlas, spans, _ = _pack(base)
    emissive, _, _ = _pack(glow)
    emissive[atlas.shape[0] - _WHITE_ROWS:] = 0
    return MeshColors(colors, atlas, _atlas_uvs(parts, spans, atlas.shape, None), emissive, scale)


def _atlas_uvs(parts, spans, shape, white) -> np.ndarray:
    """Each part's UVs remapped into its tile of the packed atlas of ``shape`` (a part without a
    tile, or without UVs, samples a constant texel: the white rows' middle or its tile's centre)."""
    total, width = shape[0], shape[1]
    uv_blocks = []
    for p, span in zip(parts, spans):
        n = len(p.factor)
        if span is None:  # the middle of the white rows
            uv = np.tile([0.5, 1.0 - (white + 0.5 * _WHITE_ROWS) / total], (n, 1))
        else:
            # packed textures cannot repeat: UVs are clamped to the part's own tile,
            # between its outer texel centres so linear filtering never reads a neighbour
            r0, rows = span
            textured = p.texture is not None or p.emissive_texture is not None
            puv = p.uvs if p.uvs is not None and textured else np.full((n, 2), 0.5)
            u = np.clip(puv[:, 0], 0.0, 1.0)
            v = np.clip(puv[:, 1], 0.0, 1.0)
            uv = np.stack([(0.5 + u * (width - 1)) / width,
                           1.0 - (r0 + 0.5 + (1.0 - v) * (rows - 1)) / total], axis=1)
        uv_blocks.append(uv)
    return np.concatenate(uv_blocks)


def _rgb01_rows(vc: np.ndarray) -> np.ndarray:
    arr = vc.astype(np.float64)
    if vc.dtype.kind in "ui":
        arr = arr / 255.0
    arr = np.where(np.isfinite(arr), arr, 1.0)
    return np.clip(arr[:, :3], 0.0, 1.0)


def _pack(textures: Sequence[Optional[np.ndarray]]):
    """One atlas from several textures stacked top to bottom (plus white rows for the
    untextured); returns it and, per part, (row0, rows, height) in atlas rows."""
    from PIL import Image
    width = max(t.shape[1] for t in textures if t is not None)
    blocks, spans, row = [], [], 0
    for t in textures:
        if t is None:
            spans.append(None)
            continue
        if t.shape[1] != width:
            h = max(1, round(t.shape[0] * width / t.shape[1]))
            t = np.asarray(Image.fromarray(t).resize((width, h)), dtype=np.uint8)
        blocks.append(t)
        spans.append((row, t.shape[0]))
        row += t.shape[0]
    white = row
    blocks.append(np.full((_WHITE_ROWS, width, 3), 255, np.uint8))
    return np.concatenate(blocks, axis=0), spans, white


def merge_part_colors(parts: List[PartColor]) -> Optional[MeshColors]:
    """Concatenate the parts' colours; None when no part has any colour of its own."""
    if not any(p.has_color for p in parts):
        return None
    factors = np.concatenate([p.factor for p in parts])
    colors = None if np.all(factors == 1.0) else factors
    if any(p.emissive is not None for p in parts):
        return _merge_emissive(parts, colors)
    textured = [p.texture for p in parts]
    if not any(t is not None for t in textured):
        return MeshColors(colors, None, None)
    if sum(t is not None for t in textured) == 1 and all(t is not None for t in textured):
        return MeshColors(colors, textured[0], np.asarray(parts[0].uvs, dtype=np.float64))
    atlas, spans, white = _pack(textured)
    return MeshColors(colors, atlas, _atlas_uvs(parts, spans, atlas.shape, white))
