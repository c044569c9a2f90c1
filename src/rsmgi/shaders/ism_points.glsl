// Move the meshes' surface points (sampled once, uniformly by area, in object space) to
// world space with their meshes' current transforms, every mesh's in one dispatch
// (passes/points.py, passes/mesh_buffers.py): for the imperfect shadow maps and the
// candidates of further bounces.
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
// Each point: position, its index in world_points (passes/points.py), its surface's normal
// and its mesh's index (exact as a float).
struct ObjectPoint { vec3 position; uint dest; vec4 normal; };
layout(std430, binding = ISM_OBJECT_POINTS_BINDING) readonly buffer ObjectPoints { ObjectPoint object_points[]; };
layout(std430, binding = ISM_WORLD_POINTS_BINDING) writeonly buffer WorldPoints { vec4 world_points[]; };
struct Pose { mat4 model; mat4 normal_matrix; };  // mesh_buffers.py POSE
layout(std430, binding = ISM_POSES_BINDING) readonly buffer Poses { Pose poses[]; };
uniform int u_count;
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    ObjectPoint p = object_points[i];
    Pose pose = poses[int(p.normal.w)];
    int o = 2 * int(p.dest);
    world_points[o] = vec4((pose.model * vec4(p.position, 1.0)).xyz, p.normal.w);
    world_points[o + 1] = vec4(normalize(mat3(pose.normal_matrix) * p.normal.xyz), 0.0);
}
#endif
