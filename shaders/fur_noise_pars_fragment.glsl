// fur_noise_pars_fragment.glsl: the precomputed Perlin noise texture
// (tileable, RGB = s jitter, t jitter, frequency variation).

uniform sampler2D u_noise;
uniform float u_noise_jitter;     // jitter amplitude, in hair periods
uniform float u_noise_freq_var;   // relative frequency variation

// Jittered coordinates and local frequency for the UV fur function, from
// the noise nz read at st (the march may interpolate it along its ray).
vec2 noise_jitter_uv_from(vec4 nz, vec2 st, float f, out float f_local)
{
    f_local = f * (1.0 + u_noise_freq_var * (nz.b - 0.5));
    // one hair period along t is 2 pi / f
    return st + (nz.rg - 0.5) * (u_noise_jitter * 2.0 * FUR_PI / f);
}

vec2 noise_jitter_uv(vec2 st, float f, out float f_local)
{
    return noise_jitter_uv_from(textureLod(u_noise, st, 0.0), st, f, f_local);
}

// Triplanar jitter of the object-space point for the solid fur function,
// in the lattice's frame (fur_domain_pars.glsl), so an axis-aligned face
// blends all three projections. All three jitter components come from the
// blended sample, which varies across the face in both directions (taking
// each from another plane made two of them constant along a face's axis:
// straight rows of hairs).
vec3 noise_jitter_solid(vec3 q, vec3 n, float f, out float f_local)
{
    vec3 qr = fur_domain_point(q);
    vec3 aw = abs(fur_domain_point(n));
    aw /= max(aw.x + aw.y + aw.z, 1e-6);
    // the noise texture tiles once per bounding radius
    vec4 nx = textureLod(u_noise, qr.yz, 0.0);
    vec4 ny = textureLod(u_noise, qr.zx, 0.0);
    vec4 nq = textureLod(u_noise, qr.xy, 0.0);
    vec4 nz = aw.x * nx + aw.y * ny + aw.z * nq;
    f_local = f * (1.0 + u_noise_freq_var * (nz.b - 0.5));
    // a blend of independent samples has a smaller spread: restore it
    vec3 j = (nz.rga - 0.5) * inversesqrt(max(dot(aw, aw), 1e-6));
    return q + fur_domain_back(j) * (u_noise_jitter * 2.0 * FUR_PI * FUR_PI / f);
}
