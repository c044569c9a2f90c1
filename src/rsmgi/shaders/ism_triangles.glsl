// Move the meshes' exact ISM triangles (the scene's largest, chosen once in object space,
// passes/occluders.py) to world space with their meshes' current transforms, every mesh's
// in one dispatch (passes/mesh_buffers.py), with their planes.
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
// Each triangle: three vertices, the first's w its mesh's index, the second's its quad
// partner's index (passes/occluders.py; exact as floats, −1: none), in world order.
layout(std430, binding = ISM_OBJECT_POINTS_BINDING) readonly buffer ObjectTriangles { vec4 object_triangles[]; };
layout(std430, binding = ISM_WORLD_TRIANGLES_BINDING) writeonly buffer WorldTriangles { vec4 world_triangles[]; };
struct Pose { mat4 model; mat4 normal_matrix; };  // mesh_buffers.py POSE
layout(std430, binding = ISM_POSES_BINDING) readonly buffer Poses { Pose poses[]; };
uniform int u_count;
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    mat4 model = poses[int(object_triangles[3 * i].w)].model;
    vec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = (model * vec4(object_triangles[3 * i + k].xyz, 1.0)).xyz;
    int o = ISM_TRIANGLE_VEC4S * i;
    world_triangles[o] = vec4(p[0], object_triangles[3 * i + 1].w);
    world_triangles[o + 1] = vec4(p[1], 0.0);
    world_triangles[o + 2] = vec4(p[2], 0.0);
    vec3 normal = cross(p[1] - p[0], p[2] - p[0]);
    world_triangles[o + 3] = vec4(normal, dot(normal, p[0]));
}
#endif
