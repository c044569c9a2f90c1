// Move one mesh's surface points (sampled once, uniformly by area, in object space) to
// world space with the mesh's current transform (passes/points.py): for the imperfect
// shadow maps and the candidates of further bounces.
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
// Each point: position, its index in world_points (passes/points.py), its surface's normal.
struct ObjectPoint { vec3 position; uint dest; vec4 normal; };
layout(std430, binding = ISM_OBJECT_POINTS_BINDING) readonly buffer ObjectPoints { ObjectPoint object_points[]; };
layout(std430, binding = ISM_WORLD_POINTS_BINDING) writeonly buffer WorldPoints { vec4 world_points[]; };
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform int u_count;
uniform int u_mesh;  // the mesh's index, kept in position.w (exact as a float)
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    ObjectPoint p = object_points[i];
    int o = 2 * int(p.dest);
    world_points[o] = vec4((u_model * vec4(p.position, 1.0)).xyz, float(u_mesh));
    world_points[o + 1] = vec4(normalize(u_normal_matrix * p.normal.xyz), 0.0);
}
#endif
