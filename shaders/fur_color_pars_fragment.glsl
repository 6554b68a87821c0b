// fur_color_pars_fragment.glsl: the fur's albedo at normalised height h.
//
// Without the asset's colour: the report's mix of u_base_color (skin) and
// u_tip_color (tips). With it (FUR_COLOR_VERTEX: the mesh's per-vertex linear
// factor, its vertex colours times its material's base colour factor;
// FUR_COLOR_TEXTURE: its base colour texture at its own UVs, decoded to
// linear by the sRGB sampler): the asset's colour times a root-to-tip tint,
// u_tint_root / u_tint_tip (the params' colours over the tip colour's
// brightest channel, so the tips show the asset's colour as it is).
// FUR_EMISSIVE (with FUR_COLOR_TEXTURE): the asset's emissive colour, an
// image in the base colour texture's layout (sampled at the same UVs, the
// same level) times u_emissive_scale (its brightest glow above 1, which the
// 8-bit image cannot hold), which the caller adds to the lit colour:
// glowing fur.
// Needs u_base_color and u_tip_color declared before it.

#if defined(FUR_COLOR_VERTEX) || defined(FUR_COLOR_TEXTURE)
uniform vec3 u_tint_root;
uniform vec3 u_tint_tip;
#endif
#ifdef FUR_COLOR_VERTEX
in vec3 v_color;
#endif
#ifdef FUR_COLOR_TEXTURE
uniform sampler2D u_color_texture;
in vec2 v_color_uv;
vec3 g_fur_texel = vec3(1.0);
#endif
#ifdef FUR_EMISSIVE
uniform sampler2D u_emissive_texture;
uniform float u_emissive_scale;   // the linear factor on its texels (glTF's emissive strength)
vec3 g_fur_glow = vec3(0.0);
#endif

// Main's first statement: the texture is sampled here, in uniform control
// flow, where its derivatives are defined; the march shades inside a branch.
// The mip level follows the footprint's minor axis, not the major one: a
// shell seen edge-on (a rim, a small part's side) stretches the footprint
// along the view, and its major axis would pick a level where the part's
// chart has blended with its atlas neighbours (another part's colour as
// specks); along the rim the colour only changes as fast as the minor axis.
void fur_color_prefetch()
{
#ifdef FUR_COLOR_TEXTURE
    vec2 size = vec2(textureSize(u_color_texture, 0));
    float minor = min(length(dFdx(v_color_uv) * size), length(dFdy(v_color_uv) * size));
    float lod = max(log2(max(minor, 1e-8)), 0.0);
    g_fur_texel = textureLod(u_color_texture, v_color_uv, lod).rgb;
  #ifdef FUR_EMISSIVE
    g_fur_glow = textureLod(u_emissive_texture, v_color_uv, lod).rgb;
  #endif
#endif
}

// the linear colour the asset emits here (added after lighting; none without FUR_EMISSIVE)
vec3 fur_emission()
{
#ifdef FUR_EMISSIVE
    return g_fur_glow * u_emissive_scale;
#else
    return vec3(0.0);
#endif
}

vec3 fur_albedo(float h)
{
#if defined(FUR_COLOR_VERTEX) || defined(FUR_COLOR_TEXTURE)
    vec3 asset = vec3(1.0);
  #ifdef FUR_COLOR_VERTEX
    asset *= clamp(v_color, 0.0, 1.0);
  #endif
  #ifdef FUR_COLOR_TEXTURE
    asset *= g_fur_texel;
  #endif
    return asset * mix(u_tint_root, u_tint_tip, h);
#else
    return mix(u_base_color, u_tip_color, h);
#endif
}
