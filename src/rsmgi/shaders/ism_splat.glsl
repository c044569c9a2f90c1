// Imperfect shadow maps, step 2: every VPL splats its own random subset of the scene's
// points into its paraboloid map, keeping the nearest distance per texel (atomic min on
// the distance's bits: positive floats order like their bit patterns). A point stands for
// a disc of radius u_point_radius: near the VPL it covers several texels, so it is drawn
// as a square of texels of the disc's angular size (up to MAX_FOOTPRINT texels each way),
// else close surfaces stay full of holes through which farther points show.
#include "common.glsl"
#include "vpl.glsl"
#include "ism.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(std430, binding = ISM_WORLD_POINTS_BINDING) readonly buffer WorldPoints { vec4 world_points[]; };
layout(r32ui, binding = OUT_IMAGE) uniform uimage2D u_atlas;
uniform int u_per_vpl;     // points each VPL splats
uniform int u_first_vpl;   // this dispatch's first VPL
#include "ism_splat_common.glsl"

void main() {
    int j = int(gl_GlobalInvocationID.x);
    int i = u_first_vpl + int(gl_GlobalInvocationID.y);
    if (j >= u_per_vpl) return;
    ivec2 centre;
    int f;
    float dist, cos_reach;
    vec3 local;
    if (!ism_splat_target(ism_vpl(i), j, centre, f, dist, local, cos_reach)) return;
    ivec2 tile = ism_tile(i, u_map_size, u_tiles_x);
    uint bits = floatBitsToUint(dist);
    for (int dy = -f; dy <= f; ++dy)
        for (int dx = -f; dx <= f; ++dx) {
            ivec2 q = clamp(centre + ivec2(dx, dy), tile, tile + u_map_size - 1);
            if (ism_covers(q, tile, local, cos_reach)) imageAtomicMin(u_atlas, q, bits);
        }
}
#endif
