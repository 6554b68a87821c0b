// fur_conserve_pars_fragment.glsl: hairs keep their thickness when a bend
// (gravity, comb, lag) spreads or gathers them. A shell carries the hairs
// of the skin under it; where the bend stretches the shell's surface the
// same hairs cover a larger area (less coverage), where it compresses it a
// smaller one (more): the shell's coverage is scaled by the ratio of the
// unbent to the bent area of this pixel's footprint (constant per triangle,
// from the screen derivatives), as opacity: 1 - (1 - a)^ratio. The report's
// wind alone keeps the report's look (no FUR_CONSERVE).

in vec3 v_straight_pos;   // the fragment's point on the unbent shell

float fur_conserve_coverage(float a, vec3 bent, vec3 straight)
{
    float area_bent = length(cross(dFdx(bent), dFdy(bent)));
    float area_straight = length(cross(dFdx(straight), dFdy(straight)));
    // a footprint with no area (an edge-on triangle) has no ratio: keep a
    float ratio = area_bent > 1e-30 ? clamp(area_straight / area_bent, 0.0, 16.0) : 1.0;
    return 1.0 - exp2(log2(max(1.0 - a, 1e-6)) * ratio);
}
