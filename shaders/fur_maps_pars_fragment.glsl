// fur_maps_pars_fragment.glsl: the length and density maps' share of a
// hair's alpha (furscene.fur.maps resolves every map to per-vertex values;
// fur_wind_pars_vertex.glsl passes them on). Defines: FUR_LENGTH_MAP,
// FUR_DENSITY_MAP; without either this chunk is not included. FUR_HAIR_SPACING
// (strands, with the asset's local hair scale): the strands' spacing follows
// that scale too, so thin parts get finer hair, not only shorter.

#ifdef FUR_HAIR_SPACING
in vec3 v_fur_map;   // x: length fraction in [0, 1], y: density in [0, 1], z: spacing scale in (0, 1]
#else
in vec2 v_fur_map;   // x: length fraction in [0, 1], y: density in [0, 1]
#endif

#ifdef FUR_LENGTH_MAP
// The alpha at height h of a strand the length map shortens to a fraction l
// of the fur length: the full strand's taper squeezed into [0, l], nothing
// above (the shells stay where they are; l = 1 is the plain alpha).
float fur_length_alpha(float x, float h)
{
    float l = v_fur_map.x;
    return h < l ? fur_alpha(x, h / l) : 0.0;
}
#endif

#if defined(FUR_HAIR_SPACING) && defined(FUR_STRANDS)
// The spacing scale s as two octaves of the lattice: 2^k and 2^(k+1) times its
// cells, k = floor(log2(1/s)), and the fraction t of log2(1/s) past k (x: 2^k,
// y: t); whole octaves keep the uv lattice's tiling. Each sample takes one of
// the two, the finer with probability t (a dither per pixel and layer, so the
// layers' composite mixes them as t does; the scale is smooth over the mesh,
// so is the mix: no seam where the octave changes). One strand search a
// sample: a mix of the two searches cost the teapot's frame 16 % more
// instructions (llvmpipe runs both sides of a branch). Mirrored by
// furscene.fur.hairscale.spacing_octaves and spacing_multiple.
vec2 fur_spacing_octaves()
{
    float lv = clamp(-log2(max(v_fur_map.z, 1e-6)), 0.0, float(FUR_SPACING_MAX_OCTAVES));
    float k = min(floor(lv), float(FUR_SPACING_MAX_OCTAVES) - 1.0);
    return vec2(exp2(k), lv - k);
}

// The dither that picks a sample's octave (fur_spacing_dither sets it; the
// callers without FUR_HAIR_SPACING call a macro that is nothing): a share in
// [0, 1), per pixel and height, byte 2 of the jittered layer heights' hash
float g_fur_spacing_pick = 0.5;

void fur_spacing_dither(vec2 frag, float h)
{
    uvec2 p = uvec2(frag);
    g_fur_spacing_pick = fur_byte(fur_hash((p.x * FUR_CELL_KEY_X) ^ (p.y * FUR_CELL_KEY_Y)
                                           ^ (uint(h * 4096.0) * FUR_CELL_KEY_Z)), 2);
}

// the lattice's multiple for this sample: 2^k, or 2^(k+1) with probability t
float fur_spacing_multiple()
{
    vec2 o = fur_spacing_octaves();
    return o.y > g_fur_spacing_pick ? 2.0 * o.x : o.x;
}

// the strand pattern at the local spacing: uv (fur_strand_uv's arguments)
FurStrand fur_strand_uv_spaced(vec2 st, float h, float footprint)
{
    float m = fur_spacing_multiple();
    return fur_strand_uv(st * m, h, footprint * m);
}

// ... and solid (fur_strand_solid's)
FurStrand fur_strand_solid_spaced(vec3 q, vec3 n, float h, float footprint)
{
    float m = fur_spacing_multiple();
    return fur_strand_solid(q * m, n, h, footprint * m);
}
#endif

// The density map's share of the coverage (1 without one).
float fur_map_coverage()
{
#ifdef FUR_DENSITY_MAP
    return v_fur_map.y;
#else
    return 1.0;
#endif
}
