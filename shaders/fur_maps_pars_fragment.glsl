// fur_maps_pars_fragment.glsl: the length and density maps' share of a
// hair's alpha (furscene.fur.maps resolves every map to per-vertex values;
// fur_wind_pars_vertex.glsl passes them on). Defines: FUR_LENGTH_MAP,
// FUR_DENSITY_MAP; without either this chunk is not included.

in vec2 v_fur_map;   // x: length fraction in [0, 1], y: density in [0, 1]

// What is left of the alpha at height h: a strand the length map shortens to
// a fraction l of the fur length fades out over its last quarter and ends at
// l; the density map scales the coverage.
float fur_map_coverage(float h)
{
    float c = 1.0;
#ifdef FUR_LENGTH_MAP
    float l = v_fur_map.x;
    c = h < l ? 1.0 - smoothstep(0.75 * l, l, h) : 0.0;
#endif
#ifdef FUR_DENSITY_MAP
    c *= v_fur_map.y;
#endif
    return c;
}
