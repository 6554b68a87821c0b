// fur_post_pars_fragment.glsl: texel reads shared by the post passes.
// Every read is a texelFetch (no derivatives, no filtering: cheap on
// llvmpipe) at a coordinate clamped to the image, which is clamp-to-edge
// border handling (scipy.ndimage's mode='nearest').

// True only for finite values. Written with isnan/isinf: llvmpipe folds
// the shorter "abs(v) <= FLT_MAX" to true for a NaN in some uses.
bool post_finite(vec4 v)
{
    return !any(isnan(v)) && !any(isinf(v));
}

vec4 post_fetch(sampler2D tex, ivec2 p, ivec2 size)
{
    return texelFetch(tex, clamp(p, ivec2(0), size - 1), 0);
}

// A non-finite colour (a NaN from upstream) is never passed on: it reads as
// transparent black, so it cannot spread through the blur.
vec4 post_sanitize(vec4 c)
{
    return post_finite(c) ? c : vec4(0.0);
}

// Display encoding <-> linear light, as furscene.io.imageio: max(c, 0)^gamma
// on RGB, alpha passed through (max() first keeps pow() defined).
vec4 post_linear(vec4 c, float gamma)
{
    return vec4(pow(max(c.rgb, vec3(0.0)), vec3(gamma)), c.a);
}

vec4 post_display(vec4 c, float gamma)
{
    return vec4(pow(max(c.rgb, vec3(0.0)), vec3(1.0 / gamma)), c.a);
}
