// fur_poles_pars_fragment.glsl: the strands on a lat-long UV layout's poles
// (FUR_UV_POLES: s the longitude, t the polar angle from pole to pole, as
// the built-in sphere's). The lattice's columns narrow as sin(theta) towards
// a pole: a star of thin hairs. Within FUR_POLE_CAP_IN of a pole (theta, the
// angle from the nearer pole) the strands run on a cap lattice instead: the
// pole's azimuthal equidistant map, min(t, 1 - t) (cos 2 pi s, sin 2 pi s)
// (units of t), at the t direction's cells (square, its azimuthal cells
// theta / sin(theta) wide: 1.11 x at 45 degrees); up to FUR_POLE_CAP_OUT a
// dither (per pixel and layer) picks one of the two lattices per sample, the
// cap with the share 1 - smoothstep(in, out, theta). One strand search a
// sample: the lattice point is chosen, not the result.

vec4 g_fur_duv = vec4(0.0);   // the uv's screen derivatives (fur_footprint_uv keeps them)
float g_fur_pole_pick = 0.5;  // the dither's share in [0, 1) (fur_pole_dither)
const float FUR_POLE_NO_WRAP = 65536.0;   // the cap lattice's "cells per tile": it does not tile

// the dither's share per pixel and height: byte 3 of the jittered layer heights' hash (the
// callers without FUR_UV_POLES call a macro that is nothing)
void fur_pole_dither(vec2 frag, float h)
{
    uvec2 p = uvec2(frag);
    g_fur_pole_pick = fur_byte(fur_hash((p.x * FUR_CELL_KEY_X) ^ (p.y * FUR_CELL_KEY_Y)
                                        ^ (uint(h * 4096.0) * FUR_CELL_KEY_Z)), 3);
}

struct FurPoleLattice {
    vec2 P;          // the guard coat's lattice point
    vec2 wrap;       // its cells per tile (the cap's: none)
    vec2 Pu;         // the undercoat's
    vec2 wrap_u;
    float footprint; // the pixel's size in guard cells
    float under;     // ... over its size in undercoat cells
    vec2 e_s;        // the lattice's axes in (T, B): the sideways part's turn back
    vec2 e_t;
};

FurPoleLattice fur_pole_lattice(vec2 st, float footprint)
{
    float tp = min(st.y, 1.0 - st.y);
    float w = smoothstep(FUR_POLE_CAP_IN, FUR_POLE_CAP_OUT, FUR_PI * tp);
    bool cap = g_fur_pole_pick >= w;
    vec2 er = vec2(fur_sin_turns(st.x + 0.25), fur_sin_turns(st.x));   // (cos, sin)(2 pi s): llvmpipe's trig is dear
    float north = st.y > 0.5 ? 1.0 : 0.0;
    vec2 c = tp * er + vec2(4.0 * north, 0.0);       // the north cap's lattice apart from the south's
    float sc = 2.0 * FUR_PI * tp;
    float fc = u_strand_cells.y * max(length(vec2(g_fur_duv.y, sc * g_fur_duv.x)),
                                     length(vec2(g_fur_duv.w, sc * g_fur_duv.z)));
    FurPoleLattice L;
    vec2 none = vec2(FUR_POLE_NO_WRAP);
    L.P = cap ? c * u_strand_cells.y : st * u_strand_cells;
    L.wrap = cap ? none : u_strand_cells;
#ifdef FUR_UNDERCOAT
    L.Pu = cap ? c * u_under_cells.y : st * u_under_cells;
    L.wrap_u = cap ? none : u_under_cells;
#endif
    L.footprint = cap ? fc : footprint;
#ifdef FUR_UNDERCOAT
    L.under = cap ? u_under_cells.y / u_strand_cells.y : u_under_cells.x / u_strand_cells.x;
#endif
    float sgn = north > 0.0 ? -1.0 : 1.0;            // t runs towards the south pole's rho, away from the north's
    L.e_s = cap ? vec2(-er.y, sgn * er.x) : vec2(1.0, 0.0);   // lattice x in (T, B)
    L.e_t = cap ? vec2(er.x, sgn * er.y) : vec2(0.0, 1.0);    // lattice y
    return L;
}

// fur_strand_uv at the lattice L (the same statements, its points and wraps)
FurStrand fur_strand_poles(FurPoleLattice L, float h)
{
    FurPick g = fur_coat_uv(L.P, L.wrap, uint(u_strand_salt), h, fur_clump_weight(h),
                            u_strand_thickness, vec2(u_strand_wave, u_strand_wave_turns), u_strand_jitter);
    FurStrand s = fur_hair(g.r, g.off, L.footprint);
#ifdef FUR_UNDERCOAT
    if (h < u_under_length) {
        FurPick u = fur_coat_uv(L.Pu, L.wrap_u, uint(u_strand_salt) ^ FUR_UNDER_SALT,
                                h / u_under_length, 0.0, FUR_UNDERCOAT_THICKNESS,
                                vec2(FUR_UNDERCOAT_WAVE, FUR_UNDERCOAT_TURNS), FUR_UNDERCOAT_JITTER);
        s = fur_coats(s, fur_hair(u.r, u.off, L.footprint * L.under));
    }
#endif
    // the sideways part in (T, B): lattice x along e_s, y along e_t
    vec2 side = s.side.x * vec2(L.e_s.x, L.e_t.x) + s.side.y * vec2(L.e_s.y, L.e_t.y);
    s.side = vec3(side, 0.0);
    return s;
}
