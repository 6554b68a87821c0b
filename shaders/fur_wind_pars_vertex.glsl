// fur_wind_pars_vertex.glsl: where a shell vertex sits on its strand.
//
// The strand leaves the skin along the normal n and bends towards the wind's
// tangential direction w with constant curvature: its direction at arc
// length u*L is cos(theta u) n + sin(theta u) w, so
//     offset(h) = L * [ sin(theta h) / theta * n + (1 - cos(theta h)) / theta * w ].
// Every layer keeps its arc length h*L from the skin, and equal arcs of a
// circle have equal chords, so the spacing between consecutive layers is
// the same everywhere along the strand: it bends, it does not stretch.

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
    const float THETA_MAX = 1.4;
    return THETA_MAX * tanh(u_wind_strength * gust * m / THETA_MAX);
}
#endif

// The strand's bend at base p0: tangential wind direction (unit, or 0) and
// tip angle theta (the march needs them per fragment).
vec4 strand_bend(vec3 p0, vec3 n)
{
#ifdef FUR_WIND
    vec3 wt = u_wind_dir - n * dot(n, u_wind_dir);
    float m = length(wt);
    vec3 w = m > 1e-6 ? wt / m : vec3(0.0);
    return vec4(w, wind_theta(p0, min(m, 1.0)));
#else
    return vec4(0.0);
#endif
}

vec3 strand_offset(vec3 p0, vec3 n, float h)
{
#ifdef FUR_WIND
    vec4 bend = strand_bend(p0, n);
    vec3 w = bend.xyz;
    float theta = bend.w;
    float along_n, along_w;
    if (theta < 1e-4) {
        // series of sin(th)/th and (1-cos(th))/th: no 0/0
        along_n = h;
        along_w = 0.5 * theta * h * h;
    } else {
        along_n = sin(theta * h) / theta;
        float s = sin(0.5 * theta * h);
        along_w = 2.0 * s * s / theta;   // 1 - cos without cancellation
    }
    return u_length * (along_n * n + along_w * w);
#else
    return u_length * h * n;
#endif
}
