// Imperfect shadow maps, steps 2 and 3 in one dispatch: one work group per VPL splats the
// VPL's subset of points into its map held in shared memory (atomic min on the distance's
// bits, as ism_splat.glsl), closes the holes by pull-push there (as ism_pullpush.glsl,
// the same arithmetic, so the same maps), and writes the map into the atlas once. Shared
// atomics and no passes between the steps: the multi-pass build spent most of its time
// on global image atomics and on the 2·log2(size) dispatches of the pull-push with
// barriers between them. Used for maps whose pyramid fits GL's minimum of 32 KiB of
// shared memory (ISM_BUILD_MAX_SIZE); larger ones take the multi-pass build.
// Near splats cover up to 7² texels, far ones one: 1–2% of the points are near, but one
// in a warp held its 31 neighbours through its square (2.8 texel steps per point instead
// of 1.1 on `cornell`), so near splats are queued and splatted together afterwards, a
// texel per thread.
#include "common.glsl"
#include "vpl.glsl"
#include "ism.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = ISM_BUILD_GROUP) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(std430, binding = ISM_WORLD_POINTS_BINDING) readonly buffer WorldPoints { vec4 world_points[]; };
layout(r32f, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform int u_per_vpl;     // points each VPL splats
uniform int u_first_vpl;   // this dispatch's first VPL
// With further bounces: in each interleaving subset of u_subset_per VPLs, the first
// u_reuse_per have maps in the previous build's atlas (its VPL s·u_reuse_per + j; 0: none).
uniform int u_subset_per;
uniform int u_reuse_per;
uniform int u_reuse_tiles_x;
layout(r32f, binding = OUT_IMAGE_2) readonly uniform image2D u_previous;
#include "ism_splat_common.glsl"

const int SIDE = ISM_BUILD_SIZE;  // the map's side (a power of two)
const uint EMPTY = 0xffffffffu;
// Level 0 as distance bits (then as float bits after the splat), levels 1... after it.
shared uint s_map[SIDE * SIDE];
shared float s_up[(SIDE * SIDE) / 3 + 1];  // levels 1..log2(SIDE): SIDE²/4 + SIDE²/16 + ...
// Near splats: (x | y << 8 | f << 16 in the map, the distance's bits); the count may pass
// ISM_NEAR_QUEUE, the splats past it were splatted at once.
shared uvec2 s_near[ISM_NEAR_QUEUE];
shared uint s_near_count;

// Offset of level l ≥ 1 in s_up, and read/write of texel p of level l ≥ 0.
int level_offset(int l) {
    int o = 0;
    for (int k = 1; k < l; ++k) o += (SIDE >> k) * (SIDE >> k);
    return o;
}
float get(int l, int offset, ivec2 p) {
    int side = SIDE >> l;
    return l == 0 ? uintBitsToFloat(s_map[p.y * SIDE + p.x]) : s_up[offset + p.y * side + p.x];
}
void put(int l, int offset, ivec2 p, float v) {
    int side = SIDE >> l;
    if (l == 0) s_map[p.y * SIDE + p.x] = floatBitsToUint(v);
    else s_up[offset + p.y * side + p.x] = v;
}

// The (2f + 1)² square of a near splat, centred on texel c of the map, or the part of it
// that thread s of `step` threads splats.
void splat_square(ivec2 c, int f, uint bits, int s, int step) {
    int w = 2 * f + 1;
    for (int m = s; m < w * w; m += step) {
        ivec2 q = clamp(c + ivec2(m % w, m / w) - f, ivec2(0), ivec2(SIDE - 1));
        atomicMin(s_map[q.y * SIDE + q.x], bits);
    }
}

// One point of the VPL's subset: a far one marked at once, a near one queued.
void splat_far_or_queue(IsmVpl v, IsmPoint point, ivec2 tile) {
    ivec2 centre;
    int f;
    float dist, cos_reach;
    vec3 local;
    if (!ism_splat_point(v, point, centre, f, dist, local, cos_reach)) return;
    uint bits = floatBitsToUint(dist);
    ivec2 c = centre - tile;
    if (f == 0) {
        if (ism_covers(centre, tile, local, cos_reach)) atomicMin(s_map[c.y * SIDE + c.x], bits);
        return;
    }
    uint slot = atomicAdd(s_near_count, 1u);
    if (slot < uint(ISM_NEAR_QUEUE))
        s_near[slot] = uvec2(uint(c.x) | uint(c.y) << 8 | uint(f) << 16, bits);
    else
        splat_square(c, f, bits, 0, 1);  // the queue is full
}

// Whether VPL i's map is the previous build's: then it is copied (the whole group alike).
bool copy_previous(int i, ivec2 tile, int lid) {
    int j = i % u_subset_per;
    if (j >= u_reuse_per) return false;
    int old = (i / u_subset_per) * u_reuse_per + j;
    ivec2 from = ism_tile(old, SIDE, u_reuse_tiles_x);
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP) {
        ivec2 p = ivec2(t % SIDE, t / SIDE);
        imageStore(u_out, tile + p, imageLoad(u_previous, from + p));
    }
    return true;
}

void main() {
    int i = u_first_vpl + int(gl_WorkGroupID.x);
    int lid = int(gl_LocalInvocationID.x);
    ivec2 tile = ism_tile(i, SIDE, u_tiles_x);
    if (copy_previous(i, tile, lid)) return;
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP) s_map[t] = EMPTY;
    if (lid == 0) s_near_count = 0u;
    barrier();
    // 1. splat: far points at once (a texel each), near ones into the queue
    IsmVpl v = ism_vpl(i);
    // ISM_BUILD_UNROLL points a thread are read before any is splatted, so that the reads'
    // latency overlaps instead of stalling each splat in turn.
    const int STRIDE = ISM_BUILD_GROUP * ISM_BUILD_UNROLL;
    for (int j0 = lid; v.lit && j0 < u_per_vpl; j0 += STRIDE) {
        IsmPoint points[ISM_BUILD_UNROLL];
        for (int u = 0; u < ISM_BUILD_UNROLL; ++u)
            points[u] = ism_point(v, min(j0 + u * ISM_BUILD_GROUP, u_per_vpl - 1));
        for (int u = 0; u < ISM_BUILD_UNROLL; ++u)
            if (j0 + u * ISM_BUILD_GROUP < u_per_vpl) splat_far_or_queue(v, points[u], tile);
    }
    barrier();
    // 1b. the near splats, 9 threads each: a texel each for f = 1, the rest in turns
    uint near = min(s_near_count, uint(ISM_NEAR_QUEUE));
    for (uint t = uint(lid); t < near * 9u; t += uint(ISM_BUILD_GROUP)) {
        uvec2 e = s_near[t / 9u];
        ivec2 c = ivec2(e.x & 0xffu, (e.x >> 8) & 0xffu);
        splat_square(c, int(e.x >> 16), e.y, int(t % 9u), 9);
    }
    barrier();
    // 2. level 0: empty -> -1 (distances are positive, so their bits are floats already)
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP)
        if (s_map[t] == EMPTY) s_map[t] = floatBitsToUint(-1.0);
    barrier();
    // 3. pull: each level's texel averages the valid texels of its 2×2 children
    int levels = findMSB(SIDE) + 1;
    for (int l = 1; l < levels; ++l) {
        int side = SIDE >> l, o = level_offset(l), oc = level_offset(l - 1);
        for (int t = lid; t < side * side; t += ISM_BUILD_GROUP) {
            ivec2 p = ivec2(t % side, t / side);
            float sum = 0.0, count = 0.0;
            for (int k = 0; k < 4; ++k) {
                float v = get(l - 1, oc, p * 2 + ivec2(k & 1, k >> 1));
                if (v >= 0.0) { sum += v; count += 1.0; }
            }
            put(l, o, p, count > 0.0 ? sum / count : -1.0);
        }
        barrier();
    }
    // 4. push: every empty texel takes its (already filled) parent's value
    for (int l = levels - 2; l >= 0; --l) {
        int side = SIDE >> l, o = level_offset(l), op = level_offset(l + 1);
        for (int t = lid; t < side * side; t += ISM_BUILD_GROUP) {
            ivec2 p = ivec2(t % side, t / side);
            if (get(l, o, p) < 0.0) put(l, o, p, get(l + 1, op, p / 2));
        }
        barrier();
    }
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP)
        imageStore(u_out, tile + ivec2(t % SIDE, t / SIDE), vec4(uintBitsToFloat(s_map[t])));
}
#endif
