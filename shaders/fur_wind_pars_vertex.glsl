// fur_wind_pars_vertex.glsl: where a shell or fin vertex sits on its strand:
// the wind's bend at the strand's base (the shape of the bend is
// fur_strand_pars.glsl; numpy: furscene.fur.strand).

#include "fur_strand_pars.glsl"

uniform float u_length;          // fur length L, world units
#ifdef FUR_WIND
uniform vec3 u_wind_dir;         // world direction, unit length
uniform float u_wind_strength;   // tip bend (radians) at full gust, before saturation
uniform float u_wind_phase;      // 2 pi speed t, reduced mod 2 pi on the CPU (float64)
uniform float u_wind_wavenumber; // gust waves per bounding radius along the wind
uniform vec3 u_center;           // object centre, world
uniform float u_radius;          // bounding radius, world
#endif

// Tip bend angle theta >= 0 at base point p0 (world) for tangential wind
// magnitude m in [0, 1]. Saturates smoothly below pi/2 so that no strand
// ever bends back into the skin, whatever the strength.
#ifdef FUR_WIND
float wind_theta(vec3 p0, float m)
{
    float along = dot(p0 - u_center, u_wind_dir) / max(u_radius, 1e-30);
    float gust = 0.5 + 0.5 * sin(u_wind_phase - u_wind_wavenumber * along);
    return FUR_THETA_MAX * tanh(u_wind_strength * gust * m / FUR_THETA_MAX);
}
#endif

// The strand's bend at base p0: tangential wind direction (unit, or 0) and
// tip angle theta (the march needs them per fragment).
vec4 strand_bend(vec3 p0, vec3 n)
{
#ifdef FUR_WIND
    vec3 wt = u_wind_dir - n * dot(n, u_wind_dir);
    float m = length(wt);
    vec3 w = m > FUR_WIND_MIN_TANGENTIAL ? wt / m : vec3(0.0);
    return vec4(w, wind_theta(p0, min(m, 1.0)));
#else
    return vec4(0.0);
#endif
}

vec3 strand_offset(vec3 p0, vec3 n, float h)
{
#ifdef FUR_WIND
    vec4 bend = strand_bend(p0, n);
    vec2 along = bend_offsets(bend.w, h);
    return u_length * (along.x * n + along.y * bend.xyz);
#else
    return u_length * h * n;
#endif
}
