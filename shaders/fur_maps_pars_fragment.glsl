// fur_maps_pars_fragment.glsl: the length and density maps' share of a
// hair's alpha (furscene.fur.maps resolves every map to per-vertex values;
// fur_wind_pars_vertex.glsl passes them on). Defines: FUR_LENGTH_MAP,
// FUR_DENSITY_MAP; without either this chunk is not included.

in vec2 v_fur_map;   // x: length fraction in [0, 1], y: density in [0, 1]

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

// The density map's share of the coverage (1 without one).
float fur_map_coverage()
{
#ifdef FUR_DENSITY_MAP
    return v_fur_map.y;
#else
    return 1.0;
#endif
}
