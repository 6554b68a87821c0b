// fur_pose_pars_fragment.glsl: object-space directions <-> world for the fur
// function. Unposed, the model matrix maps them; posed (FUR_SKINNED or
// FUR_DEFORMED, fur_pose_pars_vertex.glsl), the rotation taking the rest
// tangent frame to the posed one does, so the fur function sees the rest
// pose everywhere (the same hairs wherever the surface moves).

#if defined(FUR_SKINNED) || defined(FUR_DEFORMED)
#define FUR_POSED 1
in vec3 v_rest_normal;
in vec3 v_rest_tangent;
in vec3 v_rest_binormal;
uniform float u_pose_scale;      // the model's uniform scale
#endif

#ifdef FUR_POSED
// an object-space direction in world space (T, B, n: the posed world frame)
vec3 fur_obj_to_world(vec3 v, vec3 T, vec3 B, vec3 n)
{
    vec3 rn = safe_normalize(v_rest_normal, n), rt = safe_normalize(v_rest_tangent, T);
    vec3 rb = safe_normalize(v_rest_binormal, B);
    return u_pose_scale * (dot(v, rt) * T + dot(v, rb) * B + dot(v, rn) * n);
}

// a world direction in object space: the rest frame times the posed frame's inverse (the interpolated
// frames are not quite orthonormal inside a triangle, so the transpose would not undo the pose: at rest
// the jittered heights' root shift then moved the hairs' edges); the transpose where it is singular
vec3 fur_world_to_obj(vec3 v, vec3 T, vec3 B, vec3 n)
{
    vec3 rn = safe_normalize(v_rest_normal, n), rt = safe_normalize(v_rest_tangent, T);
    vec3 rb = safe_normalize(v_rest_binormal, B);
    mat3 posed = mat3(T, B, n);
    vec3 c = abs(determinant(posed)) > FUR_POSE_MIN_DET ? inverse(posed) * v : v * posed;
    return mat3(rt, rb, rn) * c / max(u_pose_scale, 1e-30);
}

// an object-space gradient in world space (the caller restores its size)
#define fur_grad_to_world(g, T, B, n) fur_obj_to_world(g, T, B, n)
// the unit object-space normal
#define fur_obj_normal(n) safe_normalize(v_rest_normal, n)
// the world normal the unposed surface has here (the solid noise's blend weights)
#define fur_rest_normal(n) safe_normalize(u_normal_matrix * v_rest_normal, n)
#else
// unposed: the model matrix, exactly the expressions these replace
#define fur_obj_to_world(v, T, B, n) (mat3(u_model) * (v))
#define fur_world_to_obj(v, T, B, n) (mat3(u_model_inv) * (v))
#define fur_grad_to_world(g, T, B, n) (u_normal_matrix * (g))
#define fur_obj_normal(n) safe_normalize((n) * mat3(u_model), (n))
#define fur_rest_normal(n) (n)
#endif
