// fur_wind_pars_vertex.glsl: where a shell or fin vertex sits on its strand:
// the bend at the strand's base from the wind, gravity, the comb map and the
// spring's lag, and the length map's scale (the shape of the bend is
// fur_strand_pars.glsl; numpy: furscene.fur.strand).
//
// Each cause is a bend vector (world; radians of tip angle per unit); their
// sum's tangential part is the bend: its direction the lean, its length,
// saturated smoothly below FUR_THETA_MAX, the tip angle. Defines: FUR_BEND
// (any cause on), FUR_WIND, FUR_LEAN (the default flow), FUR_GRAVITY, FUR_COMB, FUR_MOTION, FUR_LENGTH_MAP,
// FUR_DENSITY_MAP.

#include "fur_strand_pars.glsl"

FUR_PLACED float u_length;       // fur length L, world units
#ifdef FUR_WIND
uniform vec3 u_wind_dir;         // world direction, unit length
uniform float u_wind_strength;   // tip bend (radians) at full gust, before saturation
uniform float u_wind_phase;      // 2 pi speed t, reduced mod 2 pi on the CPU (float64)
uniform float u_wind_wavenumber; // gust waves per bounding radius along the wind
FUR_PLACED vec3 u_center;        // object centre, world
FUR_PLACED float u_radius;       // bounding radius, world
#endif
#ifdef FUR_GRAVITY
uniform vec3 u_gravity;          // world down (unit)
uniform float u_gravity_strength; // G: tip angle of a strand pointing straight up, before saturation
#endif
#ifdef FUR_LEAN
FUR_PLACED vec3 u_lean_dir;      // the flow's direction, world (the object's rest frame turned by its pose), unit
uniform float u_lean_strength;   // its bend vector's length: the tip angle, before saturation
#ifdef FUR_SKINNED
vec3 fur_lean_dir = vec3(0.0, -1.0, 0.0);   // this vertex's flow direction, world (fur_lean_pose)
#endif
#endif
#ifdef FUR_COMB
layout(location = 12) in vec3 a_comb;  // the comb map's bend vector, object axes
uniform mat3 u_comb_matrix;      // comb strength times the pose's rotation
#endif
#if defined(FUR_MOTION) && !defined(FUR_SKINNED) && !defined(FUR_DEFORMED)
uniform mat4 u_lag;              // (lagging pose - pose) / L: centred object point -> lag in fur lengths
#endif
#ifdef FUR_HAIR_SPACING
layout(location = 11) in vec3 a_fur_map;  // as below, and z: the hair spacing's scale in (0, 1]
#elif defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
layout(location = 11) in vec2 a_fur_map;  // x: length fraction in [0, 1], y: density in [0, 1]
#endif

// Gravity's bend vector at unit normal n: towards down along the surface,
// G (1 - n.down) / 2: nothing for a hanging strand, G/2 for a level one, G
// for one pointing up (heavy soft hair falls over and parts at the crown).
#ifdef FUR_GRAVITY
vec3 gravity_bend(vec3 n)
{
    vec3 t = u_gravity - n * dot(n, u_gravity);
    float m = length(t);
    return m > FUR_WIND_MIN_TANGENTIAL ? (u_gravity_strength * 0.5 * (1.0 - dot(n, u_gravity)) / m) * t : vec3(0.0);
}
#endif

// The default flow's bend vector at unit normal n: towards the flow's
// direction along the surface, of full strength where the direction's
// tangential part is at least FUR_LEAN_POLE_FADE, fading smoothly (linearly
// in that part, so the field stays smooth) to none at its two poles.
#ifdef FUR_LEAN
vec3 lean_bend(vec3 n)
{
#ifdef FUR_SKINNED
    vec3 d = fur_lean_dir;
#else
    vec3 d = u_lean_dir;
#endif
    vec3 t = d - n * dot(n, d);
    return (u_lean_strength / max(length(t), FUR_LEAN_POLE_FADE)) * t;
}

#ifdef FUR_SKINNED
// A skinned vertex's flow: the rest frame's direction (u_lean_dir is it turned by the model) carried
// by the vertex's own skinning, as its tangents are (fur_pose_direction), so the hairs lean along the
// bones' frame, not the object's. model3 is mat3(u_model), normal_matrix its inverse transpose (so
// transpose(normal_matrix) takes u_lean_dir back to object axes). After fur_pose_begin. Numpy:
// furscene.geometry.rig.skin_directions.
void fur_lean_pose(mat3 model3, mat3 normal_matrix)
{
    fur_lean_dir = safe_normalize(model3 * fur_pose_direction(transpose(normal_matrix) * u_lean_dir), u_lean_dir);
}
#endif
#endif

// The bend vectors of the causes other than the wind at the vertex whose
// centred object position is q, with unit normal n (world).
vec3 strand_extra(vec3 q, vec3 n)
{
    vec3 e = vec3(0.0);
#ifdef FUR_LEAN
    e += lean_bend(n);
#endif
#ifdef FUR_GRAVITY
    e += gravity_bend(n);
#endif
#ifdef FUR_COMB
    e += u_comb_matrix * a_comb;
#endif
#if defined(FUR_MOTION) && defined(FUR_SKINNED)
    // each palette entry's spring: the lag follows this vertex's skinned motion
    e += (fur_skin_blend(3) * vec4(q, 1.0)).xyz;
#elif defined(FUR_MOTION) && defined(FUR_DEFORMED)
    e += a_pose_lag;     // replaced positions: each vertex's own spring
#elif defined(FUR_MOTION)
    e += (u_lag * vec4(q, 1.0)).xyz;
#endif
    return e;
}

// The strand's bend at base p0 with unit normal n and the other causes'
// bend vector e: tangential direction (unit, or 0) and tip angle theta
// (the march needs them per fragment).
vec4 strand_bend(vec3 p0, vec3 n, vec3 e)
{
#ifdef FUR_BEND
    vec3 v = e;
  #ifdef FUR_WIND
    float along = dot(p0 - u_center, u_wind_dir) / max(u_radius, 1e-30);
    float gust = 0.5 + 0.5 * sin(u_wind_phase - u_wind_wavenumber * along);
    v += u_wind_strength * gust * (u_wind_dir - n * dot(n, u_wind_dir));
  #endif
    vec3 vt = v - n * dot(n, v);
    float m = length(vt);
    vec3 w = m > FUR_WIND_MIN_TANGENTIAL ? vt / m : vec3(0.0);
    return vec4(w, FUR_THETA_MAX * tanh(m / FUR_THETA_MAX));
#else
    return vec4(0.0);
#endif
}

// Offset of the point at height h of the strand with normal n and bend b.
vec3 strand_offset(vec3 n, float h, vec4 b)
{
#ifdef FUR_BEND
    vec2 along = bend_offsets(b.w, h);
    return u_length * (along.x * n + along.y * b.xyz);
#else
    return u_length * h * n;
#endif
}

// The length map's fraction of the fur length at this vertex (1 without one).
float strand_length_fraction()
{
#ifdef FUR_LENGTH_MAP
    return a_fur_map.x;
#else
    return 1.0;
#endif
}
