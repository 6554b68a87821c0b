// fur_pose_pars_vertex.glsl: where the pose puts a vertex. The mesh's own
// attributes (a_position, a_normal, a_tangent) stay the REST pose, which
// everything that places hairs reads; the pose moves only the surface.
//
// FUR_DEFORMED: the posed position and normal come as attributes (replaced
// positions, or morph targets), centred object coordinates; the tangent
// turns with the normal (the least rotation from the rest normal).
// FUR_SKINNED: linear blend skinning by up to 4 (FUR_SKIN8: 8) palette
// entries whose 3x4 matrices (centred object coordinates) are texels 0-2 of
// their row of u_joints, their spring lag (secondary motion) texels 3-5.
// Numpy: furscene.geometry.rig.skin_points.

#if defined(FUR_SKINNED) || defined(FUR_DEFORMED)
#define FUR_POSED 1
#endif

#ifdef FUR_DEFORMED
layout(location = 14) in vec3 a_pose_position;
layout(location = 15) in vec3 a_pose_normal;
#if defined(FUR_MOTION) && !defined(FUR_SKINNED)
layout(location = 13) in vec3 a_pose_lag;    // the vertex's spring lag, world, in fur lengths
#endif
#endif
#ifdef FUR_SKINNED
layout(location = 6) in vec4 a_joints;     // two palette entries a component: a + 4096 b (exact in float32)
layout(location = 7) in vec4 a_weights;    // the weights of entries 0-3 (FUR_SKIN8: 4-7 in a_weights_hi)
#ifdef FUR_SKIN8
layout(location = 13) in vec4 a_weights_hi;
#endif
uniform sampler2D u_joints;
#endif

#ifdef FUR_POSED
out vec3 v_rest_normal;     // the rest frame, object axes: the fragments place hairs by it
out vec3 v_rest_tangent;
out vec3 v_rest_binormal;

mat3 fur_pose_linear;       // the pose's local linear map (skinning), object axes
mat3 fur_pose_cofactor;     // its cofactor: how normals move
vec3 fur_pose_n0;           // rest and deformed normal (FUR_DEFORMED: what turns the frame)
vec3 fur_pose_n1;

// v turned by the least rotation taking unit a to unit b
vec3 fur_rotate_between(vec3 a, vec3 b, vec3 v)
{
    float c = dot(a, b);
    vec3 k = cross(a, b);
    if (c < -0.9999) return v - 2.0 * a * dot(a, v);   // opposite: a reflection will do
    return v * c + cross(k, v) + k * (dot(k, v) / (1.0 + c));
}

mat3 fur_cofactor(mat3 m)
{
    return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
}

#ifdef FUR_SKINNED
mat4 fur_joint_rows(int j, int first)
{
    vec4 r0 = texelFetch(u_joints, ivec2(first, j), 0);
    vec4 r1 = texelFetch(u_joints, ivec2(first + 1, j), 0);
    vec4 r2 = texelFetch(u_joints, ivec2(first + 2, j), 0);
    return transpose(mat4(r0, r1, r2, vec4(0.0, 0.0, 0.0, 1.0)));
}

// entry a and b of the packed pair v (a + 4096 b)
ivec2 fur_joint_pair(float v)
{
    int k = int(v + 0.5);
    return ivec2(k - (k / 4096) * 4096, k / 4096);
}

void fur_skin_add(inout mat4 s, float w, int j, int first)
{
    if (w != 0.0) s += w * fur_joint_rows(j, first);
}

// sum_k w_k M_k over this vertex's entries, of the matrices at texels first..first+2
mat4 fur_skin_blend(int first)
{
    mat4 s = mat4(0.0);
    ivec2 j01 = fur_joint_pair(a_joints.x), j23 = fur_joint_pair(a_joints.y);
    fur_skin_add(s, a_weights.x, j01.x, first);
    fur_skin_add(s, a_weights.y, j01.y, first);
    fur_skin_add(s, a_weights.z, j23.x, first);
    fur_skin_add(s, a_weights.w, j23.y, first);
#ifdef FUR_SKIN8
    ivec2 j45 = fur_joint_pair(a_joints.z), j67 = fur_joint_pair(a_joints.w);
    fur_skin_add(s, a_weights_hi.x, j45.x, first);
    fur_skin_add(s, a_weights_hi.y, j45.y, first);
    fur_skin_add(s, a_weights_hi.z, j67.x, first);
    fur_skin_add(s, a_weights_hi.w, j67.y, first);
#endif
    return s;
}
#endif

// the posed centred object position of rest position p with rest normal n;
// sets the maps fur_pose_normal / fur_pose_direction use
vec3 fur_pose_begin(vec3 p, vec3 n)
{
    fur_pose_n0 = n;
    fur_pose_n1 = n;
#ifdef FUR_DEFORMED
    p = a_pose_position;
    fur_pose_n1 = safe_normalize(a_pose_normal, n);
#endif
    fur_pose_linear = mat3(1.0);
#ifdef FUR_SKINNED
    mat4 s = fur_skin_blend(0);
    p = (s * vec4(p, 1.0)).xyz;
    fur_pose_linear = mat3(s);
#endif
    fur_pose_cofactor = fur_cofactor(fur_pose_linear);
    return p;
}

// a rest normal-like direction (normal, hard-edge offset, edge normal), posed
vec3 fur_pose_normal(vec3 v)
{
#ifdef FUR_DEFORMED
    v = fur_rotate_between(fur_pose_n0, fur_pose_n1, v);
#endif
    return fur_pose_cofactor * v;
}

// a rest tangent-like direction (tangent, an offset along the surface), posed
vec3 fur_pose_direction(vec3 v)
{
#ifdef FUR_DEFORMED
    v = fur_rotate_between(fur_pose_n0, fur_pose_n1, v);
#endif
    return fur_pose_linear * v;
}

// the rest frame for the fragments
void fur_pose_rest_frame(vec3 n, vec4 t)
{
    // orthonormal, as the posed frame is made: at each vertex the two then differ by the pose alone
    vec3 rt = safe_normalize(t.xyz - n * dot(n, t.xyz), abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0));
    v_rest_normal = n;
    v_rest_tangent = rt;
    v_rest_binormal = (t.w < 0.0 ? -1.0 : 1.0) * cross(n, rt);
}
#endif
