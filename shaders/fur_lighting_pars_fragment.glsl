// fur_lighting_pars_fragment.glsl: ambient + Lambert diffuse + Blinn-Phong
// specular from the scene's pyrender lights, attenuated on lower layers
// (fur_shade), or, with FUR_KAJIYA_KAY, strand lighting (fur_shade_hair).
// Radiance = colour * intensity as in pyrender's own shader, and the
// diffuse term carries the same 1/pi, so a furry and a plain object under
// the same light are equally bright. Mirrored in numpy, statement for
// statement, by furscene.fur.shading.fur_shade (the CPU ground truth's).

#include "fur_light_pars.glsl"

uniform vec3 u_base_color;     // albedo at the skin
uniform vec3 u_tip_color;      // albedo at the tips
#include "fur_color_pars_fragment.glsl"

// lean_var: variance of the normal's lean over the pixel (anti-aliasing):
// averaged sub-pixel hairs widen the highlight (Toksvig 2005), so the
// exponent drops to s / (1 + s var) with the lobe's energy kept.
vec3 fur_shade(vec3 n, vec3 pos, float h, float lean_var)
{
    float shininess = u_shininess / (1.0 + u_shininess * lean_var);
    float spec_norm = (1.0 + shininess) / (1.0 + u_shininess);
    vec3 albedo = fur_albedo(h);   // the asset's colour or the params' (fur_color_pars_fragment.glsl)
    vec3 v = safe_normalize(u_cam_pos - pos, n);
#ifdef FUR_DEPTH
    vec3 c = albedo * (u_ambient + u_ambient_light) * fur_ambient_atten(h);
#else
    float atten = fur_atten(h, 1.0);
    vec3 c = albedo * (u_ambient + u_ambient_light);
#endif
#if FUR_N_LIGHTS > 0
    for (int i = 0; i < FUR_N_LIGHTS; ++i) {
        vec3 l;
        vec3 radiance = fur_light(i, pos, n, l);
  #ifdef FUR_DEPTH
        radiance *= fur_atten(h, dot(fur_skin_normal, l));   // the coat's shadow on this light
  #endif
        float ndl = max(dot(n, l), 0.0);
        vec3 hv = safe_normalize(l + v, n);
        float spec = ndl > 0.0 ? spec_norm * pow(max(dot(n, hv), 0.0), shininess) : 0.0;
        c += radiance * (albedo * (u_diffuse / FUR_PI) * ndl + u_specular * spec);
    }
#endif
#ifdef FUR_DEPTH
    return c;
#else
    return c * atten;
#endif
}

#ifdef FUR_KAJIYA_KAY
// Strand lighting: Kajiya-Kay's highlight around the hair direction, with
// Scheuermann's (2004) two shifted lobes: the primary (white) with its half
// vector leaning towards the tip, the secondary tinted by the albedo and
// leaning the other way, both shifted along the skin's normal (the strand
// pattern; the shading normal otherwise); Scheuermann's wrapped diffuse over
// the strand's cylinder normal n; the coat's self-shadowing (fur_atten).
// t: unit strand direction (root to tip, bent by the wind). The smooth part
// is fur_hair_light's, so the shells can take it from their vertices
// (fur_shade_hair_lit) and equal this.
vec3 fur_shade_hair(vec3 n, vec3 t, vec3 pos, float h)
{
    vec3 albedo = fur_albedo(h);
    vec3 v = safe_normalize(u_cam_pos - pos, n);
#ifdef FUR_STRANDS
    vec3 ns = fur_skin_normal;
#else
    vec3 ns = n;
#endif
    vec3 c = albedo * (u_ambient + u_ambient_light) * fur_ambient_atten(h);
#if FUR_N_LIGHTS > 0
    for (int i = 0; i < FUR_N_LIGHTS; ++i) {
        vec3 rad, l;
        vec4 spec;
        fur_hair_light(i, t, ns, pos, h, v, rad, l, spec);
  #ifndef FUR_DEPTH
        rad *= fur_atten(h, 1.0);
  #endif
        c += fur_hair_combine(rad, l, spec, n, albedo);
    }
#endif
    return c;
}

#ifdef FUR_LIGHT_VERTEX
// The same from the vertices' smooth part (fur_shell.vert): only the wrap
// over the rounded normal n per fragment.
in vec3 v_light_ambient;                 // (u_ambient + u_ambient_light) times its shadow
#if FUR_N_LIGHTS > 0
in vec3 v_light_rad[FUR_N_LIGHTS];
in vec3 v_light_dir[FUR_N_LIGHTS];
in vec4 v_light_spec[FUR_N_LIGHTS];
#endif

vec3 fur_shade_hair_lit(vec3 n, float h)
{
    vec3 albedo = fur_albedo(h);
    vec3 c = albedo * v_light_ambient;
#if FUR_N_LIGHTS > 0
    for (int i = 0; i < FUR_N_LIGHTS; ++i) {
        c += fur_hair_combine(v_light_rad[i], v_light_dir[i], v_light_spec[i], n, albedo);
    }
#endif
    return c;
}
#endif
#endif
