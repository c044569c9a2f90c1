// Move one mesh's exact ISM triangles (the scene's largest, chosen once in object space,
// passes/occluders.py) to world space with the mesh's current transform.
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
// Each triangle: three vertices (w unused); the mesh's go to world_triangles from u_first on.
layout(std430, binding = ISM_OBJECT_POINTS_BINDING) readonly buffer ObjectTriangles { vec4 object_triangles[]; };
layout(std430, binding = ISM_WORLD_TRIANGLES_BINDING) writeonly buffer WorldTriangles { vec4 world_triangles[]; };
uniform mat4 u_model;
uniform int u_count;
uniform int u_first;
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    int o = 3 * (u_first + i);
    for (int k = 0; k < 3; ++k)
        world_triangles[o + k] = vec4((u_model * vec4(object_triangles[3 * i + k].xyz, 1.0)).xyz, 0.0);
}
#endif
