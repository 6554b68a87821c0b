// fur_light_pars.glsl: the scene's lights, the fur's shading constants and
// what of the lighting varies smoothly over the surface, for any stage: the
// fragment lighting (fur_lighting_pars_fragment.glsl) and, with
// FUR_LIGHT_VERTEX, the shell vertices, which light the strands where the
// light varies (fur_hair_light: the hair direction, the view, the light and
// the depth's shadow are smooth across the surface; only the rounded strand
// normal changes hair by hair, and the fragment takes only its wrap).
// Mirrored in numpy by furscene.fur.shading and furscene.fur.depth.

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
FUR_PLACED vec3 u_cam_pos;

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

// The coat's self-shadowing at height h for light arriving at cos_l to the
// skin's normal. FUR_DEPTH (the strands): an opacity-weighted deep shadow,
// the transmittance exp(-k tau(h) / cos_l) through the coat above h, where
// tau(h) (u_depth, sampled at FUR_DEPTH_SAMPLES heights) is the share of the
// coat's optical depth above h, integrated from the mean coverage of its
// hairs at each height (furscene.fur.depth: dense undercoat, sparse tapered
// guard hairs), and k = FUR_DEPTH_OPTICAL the whole coat's effective optical
// depth; scaled so that u_shadow is the attenuation at the skin under a
// light along the normal, as before, and bounded to [1 - u_shadow, 1].
// Otherwise the report's linear attenuation by the layer index.
#ifdef FUR_DEPTH
uniform float u_depth[FUR_DEPTH_SAMPLES];

float fur_depth_share(float h)
{
    float x = clamp(h, 0.0, 1.0) * float(FUR_DEPTH_SAMPLES - 1);
    int i = min(int(x), FUR_DEPTH_SAMPLES - 2);
    return mix(u_depth[i], u_depth[i + 1], x - float(i));
}
#endif

float fur_atten(float h, float cos_l)
{
#ifdef FUR_DEPTH
    float tr = exp(-FUR_DEPTH_OPTICAL * fur_depth_share(h) / max(cos_l, FUR_DEPTH_MIN_COS));
    return 1.0 - u_shadow * min((1.0 - tr) / (1.0 - exp(-FUR_DEPTH_OPTICAL)), 1.0);
#else
    return 1.0 - u_shadow * (1.0 - h);
#endif
}

#ifdef FUR_KAJIYA_KAY
// Strand lighting's constants (fur_shade_hair)
uniform float u_highlight_shift;   // primary shift, along the normal
uniform float u_highlight2_shift;  // secondary shift
uniform float u_specular2;         // secondary factor
uniform float u_shininess2;        // secondary exponent, >= 1
uniform float u_rim;               // soft rim: share of the diffuse scattered forward, [0, 1]

// The soft rim's weight at height h seen at cos_v to the skin's normal: the
// fringe that light from behind crosses, thin towards the tips (the light's
// transmittance along the normal from the tips down to h, exp(-k tau(h)))
// and seen at grazing angles (1 - cos_v), times u_rim
float fur_rim_weight(float h, float cos_v)
{
#ifdef FUR_DEPTH
    float tau = fur_depth_share(h);
#else
    float tau = 1.0 - clamp(h, 0.0, 1.0);
#endif
    return u_rim * (1.0 - abs(cos_v)) * exp(-FUR_DEPTH_OPTICAL * tau);
}

// sin(t, hv)^s, faded out where hv points back along the strand
float fur_strand_spec(vec3 t, vec3 hv, float s)
{
    float th = dot(t, hv);
    // sin^s as (sin^2)^(s/2): no square root
    return smoothstep(-1.0, 0.0, th) * pow(max(1.0 - th * th, 0.0), 0.5 * s);
}

#if FUR_N_LIGHTS > 0
// What of light i varies smoothly over the surface, for a strand of unit
// direction t at pos and height h seen along unit v, its highlight shifted
// along ns: the radiance reaching the hair (cone, horizon, the depth's
// shadow), the light's direction l, and its two highlight lobes (primary,
// secondary: spec.xy), and the soft rim: the share of the diffuse moved into
// the forward lobe (spec.z, fur_rim_weight) and the lobe's value times it
// (spec.w; the lobe (p + 1) / 3 ((1 + dot(-l, v)) / 2)^p has the wrapped
// diffuse's mean over all directions, 1/3, so the rim only moves energy).
void fur_hair_light(int i, vec3 t, vec3 ns, vec3 pos, float h, vec3 v, out vec3 rad, out vec3 l, out vec4 spec)
{
    rad = fur_light(i, pos, ns, l);
  #ifdef FUR_DEPTH
    rad *= fur_atten(h, dot(ns, l));
  #endif
    // a shift along ns moves the highlight: dot(t1, hv) = 0 where dot(t, hv) = shift * dot(ns, hv)
    vec3 t1 = safe_normalize(t - u_highlight_shift * ns, t);
    vec3 t2 = safe_normalize(t - u_highlight2_shift * ns, t);
    vec3 hv = safe_normalize(l + v, ns);
    float rim = fur_rim_weight(h, dot(ns, v));
    float fwd = pow(clamp(0.5 - 0.5 * dot(l, v), 0.0, 1.0), FUR_RIM_EXPONENT) * ((FUR_RIM_EXPONENT + 1.0) / 3.0);
    spec = vec4(fur_strand_spec(t1, hv, u_shininess), fur_strand_spec(t2, hv, u_shininess2), rim, rim * fwd);
}
#endif

// The hair's colour from light i's smooth part (fur_hair_light) and its
// rounded normal n: Scheuermann's wrapped diffuse over the cylinder, which
// also scales the two highlights; the soft rim moves the share spec.z of the
// diffuse wrap into the forward lobe (spec.w, fur_hair_light): nothing at u_rim 0.
vec3 fur_hair_combine(vec3 rad, vec3 l, vec4 spec, vec3 n, vec3 albedo)
{
    float wrap = clamp(0.75 * dot(n, l) + 0.25, 0.0, 1.0);
    return (rad * wrap) * (albedo * (u_diffuse / FUR_PI + u_specular2 * spec.y) + u_specular * spec.x)
         + rad * (albedo * (u_diffuse / FUR_PI)) * (spec.w - spec.z * wrap);
}
#endif

// The ambient's share at height h (the self-shadowing of light from all around: the skin's normal's)
float fur_ambient_atten(float h)
{
    return fur_atten(h, 1.0);
}
