// fur_strands_pars.glsl: the strand pattern (FUR_STRANDS), beside the
// report's function. Mirrored statement for statement by furscene.fur.strands.
//
// One hair root per cell of a jittered lattice (the cell is the hair
// spacing, 1 / sqrt(density) bounding radii); each hair has its own random
// length and thickness from an integer hash (bit-identical in numpy) and
// tapers from its root radius to a point at its own length. A shell at
// height h cuts each hair in a disk: its alpha is the coverage of the hair
// a point is deepest inside, filtered by the pixel footprint, and the sideways part of
// the rounded strand's normal (|side| <= 1, 0 on the hair's axis) lights
// each hair as a cylinder.
//
// Clumping (u_strand_clumping > 0): the hairs of each block of
// FUR_STRAND_CLUMP_CELLS^2 (^3) cells lean towards the block's jittered centre C,
// their axis at height h at mix(root, C, w), w = clumping h^2. The search
// runs at the point mapped back to the roots' plane, P + (P - C) w / (1 - w)
// (C of P's own block, sideways only): the hairs of that block near P are
// the ones near the mapped point, and their radius there, r / (1 - w), never
// exceeds the root radius (w <= h^2 while r tapers with 1 - h). Compiled in
// only with FUR_STRAND_CLUMP (clumping > 0): llvmpipe runs both sides of a
// branch, so an off switch on the uniform still paid for the clumps' hashes.

// The hair's shape: its radius is the root radius up to the tip taper (the
// last u_strand_taper of its length, 1: a cone), then falls linearly to the
// tip; its axis waves sideways by u_strand_wave cells times h, turning
// u_strand_wave_turns times along the strand from a phase of its own.
//
// Two coats (FUR_UNDERCOAT): the guard hairs above, and an undercoat of its
// own lattice (u_under_cells / u_under_scale: denser), shorter (its height
// h / u_under_length), unclumped; a point takes both coats' coverage
// (1 - (1 - a_guard)(1 - a_under)), the normal of the one that covers more,
// its hairs FUR_UNDERCOAT_THICKNESS thick and crimped (FUR_UNDERCOAT_WAVE,
// FUR_UNDERCOAT_TURNS: each sweeps its cell, so the coat hides the skin),
// its roots jittered over their whole cell (FUR_UNDERCOAT_JITTER: no lattice peak),
// and FurStrand.under: the undercoat's share of the coverage (its colour
// factor is applied by the caller).

// Included by fur_function_pars.glsl (after u_softness, the hair edge softness).

uniform vec2 u_strand_cells;        // lattice cells per unit of (s, t): whole numbers, the pattern tiles
uniform float u_strand_scale;       // cells per bounding radius, sqrt(density) (solid)
uniform int u_strand_salt;          // the seed, hashed (its bit pattern)
uniform float u_strand_length_var;  // per-hair length drawn in [1 - var, 1]
uniform float u_strand_thickness;   // root radius, in cells (<= 0.4)
uniform float u_strand_thickness_var;
uniform float u_strand_clumping;    // [0, 1]: how far the tips gather towards their clump's centre
uniform float u_strand_taper;       // (0, 1]: share of a hair's length its tip taper takes (1: a cone)
uniform float u_strand_wave;        // sideways wave of the axis at the tip, in cells
uniform float u_strand_wave_turns;  // waves along a strand
uniform float u_strand_jitter;      // the guard hairs' root jitter on the UV lattice, in cells: as much as the
                                    // 2x2 search holds (furscene.fur.strands.uv_jitter: 0.5, a root uniform
                                    // in its cell, where the hairs reach at most 0.5 cells sideways)
#ifdef FUR_UNDERCOAT
uniform vec2 u_under_cells;         // the undercoat's lattice cells per unit of (s, t)
uniform float u_under_scale;        // its cells per bounding radius (solid)
uniform float u_under_length;       // its length, a share of the fur length
uniform float u_under_color;        // its colour factor (the callers apply it with FurStrand.under)
#endif

struct FurStrand {
    float alpha;
    vec3 side;     // uv: (tangent, binormal, 0); solid: the lattice frame
    float under;   // the undercoat's share of alpha (0 without FUR_UNDERCOAT)
};

// the best candidate of a search: its score (d - r), radius and offset from its axis
struct FurPick {
    float score;
    float r;
    vec3 off;
};

// lowbias32 (Chris Wellons); a cell's integer coordinates enter it through
// multiplications by large odd constants (one hash per cell)
uint fur_hash(uint x)
{
    x ^= x >> 16;
    x *= FUR_HASH_MUL_A;
    x ^= x >> 15;
    x *= FUR_HASH_MUL_B;
    x ^= x >> 16;
    return x;
}

float fur_byte(uint h, int k)
{
    return float((h >> uint(8 * k)) & 255u) / 256.0;
}

// the radius at height h of the hair with hash hh: its root radius, tapered
// to a point at its own length
float fur_hair_radius(uint hh, float h, float thickness)
{
    float len = 1.0 - u_strand_length_var * fur_byte(hh, 2);
    float radius = thickness * (1.0 - u_strand_thickness_var * fur_byte(hh, 3));
    return radius * clamp((1.0 - h / max(len, 1e-6)) / u_strand_taper, 0.0, 1.0);
}

// the wave's sideways offset of the axis of the hair with hash hh at height h,
// in cells, along the lattice's axes (solid: projected on the tangent plane by the caller)
// sin(2 pi u) of u turns within 0.0011: a parabola, refined once (the wave's phases need no exact sine,
// and llvmpipe's sin and cos, 16 a fragment over the two coats' candidates, cost a sixth of the frame)
float fur_sin_turns(float u)
{
    float y = 2.0 * fract(u) - 1.0;                 // sin(2 pi u) = -sin(pi y), y in [-1, 1)
    float s = 4.0 * y * (1.0 - abs(y));
    return -(s + FUR_SIN_TURNS_REFINE * s * (abs(s) - 1.0));
}

vec3 fur_hair_wave(uint hh, float h, vec2 wave)
{
    uint hw = hh * FUR_HASH_PHASE_MUL;                     // its own phase: byte 2 of the second hash
    float u = fur_byte(hw, 2) + wave.y * h;         // the phase, in turns
    return (wave.x * h) * vec3(fur_sin_turns(u + 0.25), fur_sin_turns(u), fur_sin_turns(u + 1.0 / FUR_PI));
}

// the hair of radius r whose axis is off away: its coverage, filtered by the
// pixel footprint (a hair thinner than the pixel covers part of it), and the
// sideways part of its rounded normal
FurStrand fur_hair(float r, vec3 off, float footprint)
{
    float d = length(off);
    float e = 0.5 * footprint;
    float r_in = r / u_softness;
    FurStrand s;
    s.alpha = (1.0 - safe_smoothstep(r_in - e, r + e, d)) * min(1.0, (r + r_in) / max(2.0 * e, 1e-9));
    s.side = off * (clamp(d / max(r, 1e-9), 0.0, 1.0) / max(d, 1e-15));
    s.under = 0.0;
    return s;
}

// a point's guard hair g and undercoat hair u: both coats' coverage, the
// normal of the one that covers more, the undercoat's share
FurStrand fur_coats(FurStrand g, FurStrand u)
{
    FurStrand s;
    s.alpha = 1.0 - (1.0 - g.alpha) * (1.0 - u.alpha);
    s.side = u.alpha > g.alpha ? u.side : g.side;
    s.under = u.alpha * (1.0 - g.alpha) / max(s.alpha, 1e-6);
    return s;
}

// the clump's pull at height h: the share of the way to the clump centre
float fur_clump_weight(float h)
{
    return u_strand_clumping * h * h;
}

// the centre of the clump holding cell c (whole numbers) along one axis of
// n cells per tile (n <= 0: no wrap), jittered by byte j of the clump's hash
float fur_clump_axis(float c, float n, uint hb, int j)
{
    float k = float(FUR_STRAND_CLUMP_CELLS);
    float ci = n > 0.0 ? mod(c, n) : c;
    float start = k * floor(ci / k);
    float width = n > 0.0 ? min(k, n - start) : k;
    return c - ci + start + 0.5 * width + 0.25 * (width - 1.0) * (2.0 * fur_byte(hb, j) - 1.0);
}

uint fur_clump_hash(vec3 c, vec3 n)
{
    float k = float(FUR_STRAND_CLUMP_CELLS);
    ivec3 b = ivec3(floor(vec3(n.x > 0.0 ? mod(c.x, n.x) : c.x, n.y > 0.0 ? mod(c.y, n.y) : c.y, c.z) / k));
    return fur_hash((uint(b.x) * FUR_CELL_KEY_X) ^ (uint(b.y) * FUR_CELL_KEY_Y) ^ (uint(b.z) * FUR_CELL_KEY_Z)
                    ^ uint(u_strand_salt) ^ FUR_STRAND_SALT);
}

vec2 fur_clump_uv(vec2 c)
{
    uint hb = fur_clump_hash(vec3(c, 0.0), vec3(u_strand_cells, 0.0));
    return vec2(fur_clump_axis(c.x, u_strand_cells.x, hb, 0), fur_clump_axis(c.y, u_strand_cells.y, hb, 1));
}

vec3 fur_clump_solid(vec3 c)
{
    uint hb = fur_clump_hash(c, vec3(0.0));
    return vec3(fur_clump_axis(c.x, 0.0, hb, 0), fur_clump_axis(c.y, 0.0, hb, 1), fur_clump_axis(c.z, 0.0, hb, 2));
}

// Of the candidate hairs, the one whose edge a point is deepest inside
// (smallest d - r) is shaded: where hairs overlap it is the one that covers
// most, and only it is filtered and shaded (one evaluation per point).

// one coat's search over lattice point P of `cells` cells per tile, salted
// by salt, at the coat's height h, its clumps' pull w (0: none), its hairs'
// root radius, wave (amplitude, turns) and root jitter (cells about the centre)
FurPick fur_coat_uv(vec2 P, vec2 cells, uint salt, float h, float w, float thick, vec2 wave, float jitter)
{
    vec2 Pm = P;                            // the point mapped back to the roots' plane
#ifdef FUR_STRAND_CLUMP
    Pm += (P - fur_clump_uv(floor(P))) * (w / max(1.0 - w, 1e-6));
#endif
    vec2 base = floor(Pm - 0.5);
    FurPick b = FurPick(1e30, 0.0, vec3(1.0, 0.0, 0.0));
    for (int k = 0; k < 4; ++k) {
        vec2 c = base + vec2(float(k & 1), float(k >> 1));
        ivec2 ci = ivec2(mod(c, cells));
        uint hh = fur_hash((uint(ci.x) * FUR_CELL_KEY_X) ^ (uint(ci.y) * FUR_CELL_KEY_Y) ^ salt);
        vec2 root = c + 0.5 + jitter * (2.0 * vec2(fur_byte(hh, 0), fur_byte(hh, 1)) - 1.0);
        vec2 axis = root + fur_hair_wave(hh, h, wave).xy;
#ifdef FUR_STRAND_CLUMP
        axis += w * (fur_clump_uv(c) - root);
#endif
        vec2 off = P - axis;
        float r = fur_hair_radius(hh, h, thick);
        float score = length(off) - r;
        if (score < b.score) { b = FurPick(score, r, vec3(off, 0.0)); }
    }
    return b;
}

// the pattern over texture coordinates; footprint: the pixel's size in cells
FurStrand fur_strand_uv(vec2 st, float h, float footprint)
{
    FurPick g = fur_coat_uv(st * u_strand_cells, u_strand_cells, uint(u_strand_salt), h, fur_clump_weight(h),
                            u_strand_thickness, vec2(u_strand_wave, u_strand_wave_turns), u_strand_jitter);
    FurStrand s = fur_hair(g.r, g.off, footprint);
#ifdef FUR_UNDERCOAT
    if (h < u_under_length) {
        FurPick u = fur_coat_uv(st * u_under_cells, u_under_cells, uint(u_strand_salt) ^ FUR_UNDER_SALT,
                                h / u_under_length, 0.0, FUR_UNDERCOAT_THICKNESS,
                                vec2(FUR_UNDERCOAT_WAVE, FUR_UNDERCOAT_TURNS), FUR_UNDERCOAT_JITTER);
        s = fur_coats(s, fur_hair(u.r, u.off, footprint * u_under_cells.x / u_strand_cells.x));
    }
#endif
    return s;
}

// one coat's search over lattice point P (cells) with unit normal n, salted
// by salt, at the coat's height h, its clumps' pull w (0: none); a root
// counts when it lies in the slab |n . (root - P)| < 1/2 cell (one hair per cell area)
FurPick fur_coat_solid(vec3 P, vec3 n, uint salt, float h, float w, float thick, vec2 wave, float jitter)
{
    vec3 Pm = P;                            // the point mapped back to the roots' plane (sideways)
#ifdef FUR_STRAND_CLUMP
    vec3 to_c = P - fur_clump_solid(floor(P));
    Pm += (to_c - n * dot(to_c, n)) * (w / max(1.0 - w, 1e-6));
#endif
    vec3 base = floor(Pm - 0.5);
    FurPick b = FurPick(1e30, 0.0, vec3(1.0, 0.0, 0.0));
    for (int k = 0; k < 8; ++k) {
        vec3 c = base + vec3(float(k & 1), float((k >> 1) & 1), float(k >> 2));
        ivec3 ci = ivec3(c);
        uint hh = fur_hash((uint(ci.x) * FUR_CELL_KEY_X) ^ (uint(ci.y) * FUR_CELL_KEY_Y) ^ (uint(ci.z) * FUR_CELL_KEY_Z)
                           ^ salt);
        uint hz = hh * FUR_HASH_PHASE_MUL;                 // a fifth random byte: its top byte (fur_byte 3)
        vec3 root = c + 0.5 + jitter * (2.0 * vec3(fur_byte(hh, 0), fur_byte(hh, 1), fur_byte(hz, 3)) - 1.0);
        vec3 off = P - root;
        float along = dot(off, n);                  // the root's slab: where the hair stands
        off -= fur_hair_wave(hh, h, wave);
#ifdef FUR_STRAND_CLUMP
        off -= w * (fur_clump_solid(c) - root);     // from its axis, leaning to the clump
#endif
        off -= n * dot(off, n);
        float r = fur_hair_radius(hh, h, thick);
        float score = abs(along) < 0.5 ? length(off) - r : 1e30;
        if (score < b.score) { b = FurPick(score, r, off); }
    }
    return b;
}

// the pattern over an object-space point q (bounding radii, the lattice's
// frame, fur_domain_point) with unit normal n there
FurStrand fur_strand_solid(vec3 q, vec3 n, float h, float footprint)
{
    FurPick g = fur_coat_solid(q * u_strand_scale, n, uint(u_strand_salt), h, fur_clump_weight(h),
                               u_strand_thickness, vec2(u_strand_wave, u_strand_wave_turns), FUR_STRAND_JITTER);
    FurStrand s = fur_hair(g.r, g.off, footprint);
#ifdef FUR_UNDERCOAT
    if (h < u_under_length) {
        FurPick u = fur_coat_solid(q * u_under_scale, n, uint(u_strand_salt) ^ FUR_UNDER_SALT, h / u_under_length, 0.0,
                                   FUR_UNDERCOAT_THICKNESS, vec2(FUR_UNDERCOAT_WAVE, FUR_UNDERCOAT_TURNS), FUR_UNDERCOAT_JITTER);
        s = fur_coats(s, fur_hair(u.r, u.off, footprint * u_under_scale / u_strand_scale));
    }
#endif
    return s;
}

// the rounded strand's normal for unit n and its sideways part (world)
vec3 fur_strand_normal(vec3 n, vec3 side)
{
    return n * sqrt(clamp(1.0 - dot(side, side), 0.0, 1.0)) + side;
}
