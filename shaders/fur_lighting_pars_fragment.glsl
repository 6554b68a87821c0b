// fur_lighting_pars_fragment.glsl: ambient + Lambert diffuse + Blinn-Phong
// specular from the scene's pyrender lights, attenuated on lower layers
// (fur_shade), or, with FUR_KAJIYA_KAY, strand lighting (fur_shade_hair).
// Radiance = colour * intensity as in pyrender's own shader, and the
// diffuse term carries the same 1/pi, so a furry and a plain object under
// the same light are equally bright. Mirrored in numpy, statement for
// statement, by furscene.fur.shading.fur_shade (the CPU ground truth's).

// FUR_N_LIGHTS (a define: the loop is unrolled for the scene's light count)
#ifndef FUR_N_LIGHTS
#define FUR_N_LIGHTS 1
#endif

#if FUR_N_LIGHTS > 0
uniform vec4 u_light_vec[FUR_N_LIGHTS];      // xyz: direction to light (w=0) or position (w=1)
uniform vec3 u_light_radiance[FUR_N_LIGHTS];
// a spot's cone as pyrender's: clamp(cos * scale + offset, 0, 1)^2 with
// cos between its axis (xyz, where it shines) and the direction to the
// point; scale (w) 0 and offset 1 for other lights
uniform vec4 u_light_spot[FUR_N_LIGHTS];
uniform float u_light_spot_offset[FUR_N_LIGHTS];
#endif
uniform vec3 u_ambient_light;                  // the scene's ambient light
uniform vec3 u_cam_pos;

uniform vec3 u_base_color;     // albedo at the skin
uniform vec3 u_tip_color;      // albedo at the tips
#include "fur_color_pars_fragment.glsl"
uniform float u_ambient;       // ambient factor
uniform float u_diffuse;       // diffuse factor
uniform float u_specular;      // specular factor
uniform float u_shininess;     // Blinn-Phong exponent, >= 1
uniform float u_shadow;        // attenuation at the skin, in [0, 1]

#ifdef FUR_STRANDS
// the skin's normal under the strand (main sets it before shading): a
// strand's rounded normal leans up to the tangent plane, but a light below
// the skin's horizon cannot reach the hairs standing on it
vec3 fur_skin_normal = vec3(0.0, 0.0, 1.0);
#endif

#if FUR_N_LIGHTS > 0
// light i at pos: its radiance there and the unit direction l to it
vec3 fur_light(int i, vec3 pos, vec3 n, out vec3 l)
{
    l = u_light_vec[i].w > 0.5 ? u_light_vec[i].xyz - pos : u_light_vec[i].xyz;
    float d2 = max(dot(l, l), 1e-30);
    l = safe_normalize(l, n);
    // point lights fall off with 1/d^2, as pyrender's do
    vec3 radiance = u_light_radiance[i] / (u_light_vec[i].w > 0.5 ? d2 : 1.0);
    float cone = clamp(clamp(dot(u_light_spot[i].xyz, -l), 0.0, 1.0) * u_light_spot[i].w
                       + u_light_spot_offset[i], 0.0, 1.0);
#ifdef FUR_STRANDS
    radiance *= smoothstep(0.0, FUR_HAIR_HORIZON, dot(fur_skin_normal, l));
#endif
    return radiance * (cone * cone);
}
#endif

// lean_var: variance of the normal's lean over the pixel (anti-aliasing):
// averaged sub-pixel hairs widen the highlight (Toksvig 2005), so the
// exponent drops to s / (1 + s var) with the lobe's energy kept.
vec3 fur_shade(vec3 n, vec3 pos, float h, float lean_var)
{
    float shininess = u_shininess / (1.0 + u_shininess * lean_var);
    float spec_norm = (1.0 + shininess) / (1.0 + u_shininess);
    vec3 albedo = fur_albedo(h);   // the asset's colour or the params' (fur_color_pars_fragment.glsl)
    float atten = 1.0 - u_shadow * (1.0 - h);
    vec3 v = safe_normalize(u_cam_pos - pos, n);
    vec3 c = albedo * (u_ambient + u_ambient_light);
#if FUR_N_LIGHTS > 0
    for (int i = 0; i < FUR_N_LIGHTS; ++i) {
        vec3 l;
        vec3 radiance = fur_light(i, pos, n, l);
        float ndl = max(dot(n, l), 0.0);
        vec3 hv = safe_normalize(l + v, n);
        float spec = ndl > 0.0 ? spec_norm * pow(max(dot(n, hv), 0.0), shininess) : 0.0;
        c += radiance * (albedo * (u_diffuse / FUR_PI) * ndl + u_specular * spec);
    }
#endif
    return c * atten;
}

#ifdef FUR_KAJIYA_KAY
// Strand lighting: Kajiya-Kay's highlight around the hair direction, with
// Scheuermann's (2004) two shifted lobes: the primary (white) with its half
// vector leaning towards the tip, the secondary tinted by the albedo and
// leaning the other way; Scheuermann's wrapped diffuse over the strand's
// cylinder normal n; the report's attenuation towards the skin as the
// self-shadowing. t: unit strand direction (root to tip, bent by the wind).
uniform float u_highlight_shift;   // primary shift, along the normal
uniform float u_highlight2_shift;  // secondary shift
uniform float u_specular2;         // secondary factor
uniform float u_shininess2;        // secondary exponent, >= 1

// sin(t, hv)^s, faded out where hv points back along the strand
float fur_strand_spec(vec3 t, vec3 hv, float s)
{
    float th = dot(t, hv);
    // sin^s as (sin^2)^(s/2): no square root
    return smoothstep(-1.0, 0.0, th) * pow(max(1.0 - th * th, 0.0), 0.5 * s);
}

vec3 fur_shade_hair(vec3 n, vec3 t, vec3 pos, float h)
{
    vec3 albedo = fur_albedo(h);
    float atten = 1.0 - u_shadow * (1.0 - h);
    vec3 v = safe_normalize(u_cam_pos - pos, n);
    // a shift along n moves the highlight: dot(t1, hv) = 0 where dot(t, hv) = shift * dot(n, hv)
    vec3 t1 = safe_normalize(t - u_highlight_shift * n, t);
    vec3 t2 = safe_normalize(t - u_highlight2_shift * n, t);
    vec3 c = albedo * (u_ambient + u_ambient_light);
#if FUR_N_LIGHTS > 0
    for (int i = 0; i < FUR_N_LIGHTS; ++i) {
        vec3 l;
        vec3 radiance = fur_light(i, pos, n, l);
        float wrap = clamp(0.75 * dot(n, l) + 0.25, 0.0, 1.0);
        vec3 hv = safe_normalize(l + v, n);
        vec3 spec = u_specular * vec3(fur_strand_spec(t1, hv, u_shininess))
                  + (u_specular2 * fur_strand_spec(t2, hv, u_shininess2)) * albedo;
        c += radiance * wrap * (albedo * (u_diffuse / FUR_PI) + spec);
    }
#endif
    return c * atten;
}
#endif
