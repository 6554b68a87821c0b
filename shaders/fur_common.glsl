// fur_common.glsl: numerically safe helpers shared by every fur stage.
// Each one is defined for every input, so a degenerate mesh or an extreme
// parameter cannot put a NaN on screen (numpy: furscene.fur.furmath).
//
// The FUR_ constants (FUR_PI, FUR_THETA_MAX, ...) are generated defines from
// furscene/fur/constants.py, added by furscene.render.variant.

#ifndef FUR_PI
#error "fur constants missing: build the defines with furscene.render.variant"
#endif

// What follows an object's placement (its model and normal matrices, the view-projection and camera
// relative to it, its fur length and radius in world units) is a uniform; with FUR_BATCH (objects of
// one mesh and parameters in one instanced call, furscene.render.batch) the vertex stage reads each
// instance's from u_batch and hands the fragments the very same values, flat.
#ifndef FUR_BATCH
#define FUR_PLACED uniform
#elif defined(FUR_STAGE_VERTEX)
#define FUR_PLACED flat out
#else
#define FUR_PLACED flat in
#endif

// normalize() of a zero vector is NaN on llvmpipe: fall back instead.
vec3 safe_normalize(vec3 v, vec3 fallback)
{
    float len2 = dot(v, v);
    return len2 > FUR_NORMALIZE_MIN_LEN2 ? v * inversesqrt(len2) : fallback;
}

// GLSL leaves smoothstep(e, e, x) undefined (llvmpipe returns an inverted
// step). Equal or crossed edges mean a hard edge: step(e0, x).
float safe_smoothstep(float e0, float e1, float x)
{
    if (e1 - e0 <= FUR_SMOOTHSTEP_HARD_EPS * max(abs(e0), FUR_SMOOTHSTEP_HARD_EPS)) {
        return x >= e0 ? 1.0 : 0.0;
    }
    float t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}
