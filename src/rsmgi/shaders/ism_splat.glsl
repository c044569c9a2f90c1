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
layout(local_size_x = 256) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(std430, binding = 2) readonly buffer WorldPoints { vec4 world_points[]; };
layout(r32ui, binding = 0) uniform uimage2D u_atlas;
uniform int u_pool;        // points in the pool
uniform int u_per_vpl;     // points each VPL splats
uniform int u_stride;      // coprime with u_pool: a VPL's subset is offset + j·stride
uniform int u_map_size;
uniform int u_tiles_x;
uniform float u_point_radius;
const int MAX_FOOTPRINT = 3;

uint hash(uint v) {
    v ^= v >> 16; v *= 0x7feb352du; v ^= v >> 15; v *= 0x846ca68bu; v ^= v >> 16;
    return v;
}

void main() {
    int j = int(gl_GlobalInvocationID.x);
    int i = int(gl_GlobalInvocationID.y);
    if (j >= u_per_vpl) return;
    Vpl v = vpls[i];
    if (v.flux.r + v.flux.g + v.flux.b <= 0.0) return;  // an empty VPL lights nothing
    int k = int((hash(uint(i)) + uint(j) * uint(u_stride)) % uint(u_pool));
    vec3 d = world_points[2 * k].xyz - v.position.xyz;
    vec3 point_normal = world_points[2 * k + 1].xyz;
    float dist = length(d);
    vec3 n = v.normal.xyz, t, b;
    float z = dot(d, n);
    if (z <= 0.0 || dist <= 0.0) return;  // behind the VPL's hemisphere
    ism_basis(n, t, b);
    vec3 local = vec3(dot(d, t), dot(d, b), z) / dist;
    // Angular radius α = r/dist maps to α·size/(2(1 + cosθ)) texels of the paraboloid; a
    // disc seen at an angle shrinks with |cos| (a floor seen from the floor is a sliver).
    float facing = abs(dot(point_normal, d)) / dist;
    float texels = facing * u_point_radius / dist * float(u_map_size) * 0.5 / (1.0 + local.z);
    int f = min(int(texels + 0.5), MAX_FOOTPRINT);
    ivec2 centre = ism_texel(i, local, u_map_size, u_tiles_x);
    ivec2 tile = ivec2(i % u_tiles_x, i / u_tiles_x) * u_map_size;
    uint bits = floatBitsToUint(dist);
    for (int dy = -f; dy <= f; ++dy)
        for (int dx = -f; dx <= f; ++dx) {
            ivec2 q = clamp(centre + ivec2(dx, dy), tile, tile + u_map_size - 1);
            imageAtomicMin(u_atlas, q, bits);
        }
}
#endif
