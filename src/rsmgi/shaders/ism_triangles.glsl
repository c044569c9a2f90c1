// Move the meshes' exact ISM triangles (the scene's largest, chosen once in object space,
// passes/occluders.py) to world space with their meshes' current transforms, every mesh's
// in one dispatch (passes/mesh_buffers.py).
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
// Each triangle: three vertices, w = its mesh's index (exact as a float), in world order.
layout(std430, binding = ISM_OBJECT_POINTS_BINDING) readonly buffer ObjectTriangles { vec4 object_triangles[]; };
layout(std430, binding = ISM_WORLD_TRIANGLES_BINDING) writeonly buffer WorldTriangles { vec4 world_triangles[]; };
struct Pose { mat4 model; mat4 normal_matrix; };  // mesh_buffers.py POSE
layout(std430, binding = ISM_POSES_BINDING) readonly buffer Poses { Pose poses[]; };
uniform int u_count;
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    for (int k = 0; k < 3; ++k) {
        vec4 v = object_triangles[3 * i + k];
        world_triangles[3 * i + k] = vec4((poses[int(v.w)].model * vec4(v.xyz, 1.0)).xyz, 0.0);
    }
}
#endif
