// The compute rasterizer: triangles → each pixel's nearest (depth, triangle id) in a
// storage buffer (raster_buffer.glsl), for GPUs whose raster hardware is slow (on
// data-centre GPUs the render targets' output costs by the byte, bench/raster_probe.py).
// One file, one kernel per RASTER_KERNEL (passes/raster.py runs them in this order, ARGS
// only where needed):
//   CLEAR   per pixel: the target to all ones, the counts and the done counts to 0.
//   SETUP   per triangle: transform, clip to the near plane for the bounding box, edge
//           functions. A triangle of at most RASTER_SMALL_AREA pixels of bounding box is
//           rasterized by its own thread; a larger one is appended to the large list.
//   ARGS    one thread, before SETUP: the counts reset for a draw after the first since a
//           clear; or after SETUP (EXPAND's dispatch, and TILES' where no triangle is
//           large) and after EXPAND (TILES'), for a draw of more than
//           RASTER_LAST_WRITES_GROUPS SETUP groups or none. For a smaller draw (u_last_writes)
//           the last work group of SETUP and of EXPAND writes them instead: a one-group
//           dispatch and its barrier cost more than that group's done count, while on
//           thousands of groups the done counts cost more.
// A draw fills one viewport of the target per view, all of one size (the RSM atlas holds
// a view per tile): every kernel works on all of a draw's views at once.
//   EXPAND  per large triangle: one pair (triangle, tile) per RASTER_TILE² tile it
//           touches. A triangle whose pairs do not fit is rasterized by its work group.
//   TILES   per pair: one thread per pixel of the tile.
// Coverage is 2D homogeneous (Olano & Greer 1997): edge functions of the clip-space
// vertices, no clipping, with a top-left rule on exact zeros; `precise` keeps the edge
// arithmetic free of fused multiply-adds, so an edge shared by two triangles gives
// exactly opposite values in both and no pixel is drawn twice or missed.
// RASTER_MODE 0: one 64-bit atomicMin of depth << 32 | id (GL_NV_shader_atomic_int64).
// 1 and 2: the 32-bit scheme, a depth pass (atomicMin of depth) then an id pass (atomicMin
// of the id among the fragments at that depth), which re-runs SETUP, EXPAND and TILES.
#if RASTER_MODE == RASTER_MODE_64
#extension GL_ARB_gpu_shader_int64 : require
#extension GL_NV_shader_atomic_int64 : require
#endif
#define RASTER_WRITES
#include "common.glsl"
#include "raster_buffer.glsl"

#if defined COMPUTE_SHADER
#if RASTER_KERNEL == RASTER_SETUP
layout(local_size_x = RASTER_SETUP_GROUP) in;
#elif RASTER_KERNEL == RASTER_EXPAND
layout(local_size_x = RASTER_EXPAND_GROUP) in;
#elif RASTER_KERNEL == RASTER_ARGS
layout(local_size_x = RASTER_SETUP_GROUP) in;  // thread 0 alone works
#else
layout(local_size_x = RASTER_TILE, local_size_y = RASTER_TILE) in;
#endif

#if RASTER_MODE == RASTER_MODE_64
layout(std430, binding = RASTER_TARGET_BINDING) buffer RasterTarget { uint64_t target64[]; };
#else
layout(std430, binding = RASTER_TARGET_BINDING) buffer RasterTarget { uint target[]; };
#endif
// A triangle ready to rasterize: edge functions E_i = e_i.xy · ndc + e_i.z, positive inside,
// e_i.w = vertex i's clip z; w = the vertices' clip w; its id (an integer field: small
// integers as float bits are denormals, which a GPU may flush).
struct Tri { vec4 e0, e1, e2; vec3 w; uint id; };
layout(std430, binding = RASTER_TRIS_BINDING) buffer Tris { Tri tris[]; };
// Per large triangle: its pixel bounding box in its viewport (x | y << 16, min then max),
// whether its pairs overflowed (then its work group rasterized it in EXPAND), its view.
layout(std430, binding = RASTER_LARGE_BINDING) buffer Large { uvec4 large[]; };
layout(std430, binding = RASTER_PAIRS_BINDING) buffer Pairs { uvec2 pairs[]; };
// [0..2] EXPAND's dispatch, [3] large triangles, [4..6] TILES' dispatch, [7] pairs,
// [8], [9] SETUP's and EXPAND's work groups done (back to 0 by the last one). Not coherent:
// within a dispatch the counts are read only by atomics, which see every group's.
layout(std430, binding = RASTER_COUNTERS_BINDING) buffer Counters {
    uint counters[RASTER_COUNTERS];
};

uniform ivec2 u_size;           // the viewports' size in pixels (CLEAR: the target's)
uniform vec2 u_offsets[RASTER_MAX_VIEWS];  // each view's viewport origin in the target
uniform int u_stride;           // the target's width in pixels
uniform uint u_pair_capacity;   // pairs that the pair buffer holds
uniform uint u_large_capacity;  // large triangles that the large list holds
uniform bool u_last_writes;     // SETUP's and EXPAND's last groups write the dispatches

// The top-left rule on an exact zero: of two triangles sharing the edge, whose normalised
// coefficients are exactly opposite, one takes the pixel.
bool inside(float e, vec2 ab) {
    return e > 0.0 || (e == 0.0 && (ab.x > 0.0 || (ab.x == 0.0 && ab.y > 0.0)));
}

void raster_pixel(Tri t, ivec2 px, uint view) {
    precise vec2 p = (vec2(px) + 0.5) * (2.0 / vec2(u_size)) - 1.0;
    precise float e0 = t.e0.x * p.x + t.e0.y * p.y + t.e0.z;
    precise float e1 = t.e1.x * p.x + t.e1.y * p.y + t.e1.z;
    precise float e2 = t.e2.x * p.x + t.e2.y * p.y + t.e2.z;
    if (!inside(e0, t.e0.xy) || !inside(e1, t.e1.xy) || !inside(e2, t.e2.xy)) return;
    // Perspective-correct barycentrics are E_i / ΣE; clip z / clip w at the pixel:
    // precise: the id pass must find the depth pass's bits again.
    precise float z = (e0 * t.e0.w + e1 * t.e1.w + e2 * t.e2.w)
                      / (e0 * t.w.x + e1 * t.w.y + e2 * t.w.z);
    if (!(z >= -1.0 && z <= 1.0)) return;  // the near and far planes (and NaN)
    precise float d = z * 0.5 + 0.5;
    uint depth = floatBitsToUint(d);
    uint id = t.id;
    ivec2 at = px + ivec2(u_offsets[view]);
    int i = at.y * u_stride + at.x;
#if RASTER_MODE == RASTER_MODE_64
    atomicMin(target64[i], (uint64_t(depth) << 32) | uint64_t(id));
#elif RASTER_MODE == RASTER_MODE_DEPTH
    atomicMin(target[2 * i + 1], depth);
#else
    if (target[2 * i + 1] == depth) atomicMin(target[2 * i], id);
#endif
}

ivec4 unpack_box(uvec4 entry) {
    return ivec4(entry.x & 0xffffu, entry.x >> 16, entry.y & 0xffffu, entry.y >> 16);
}

// Work groups numbered across a two-dimensional dispatch (write_args sizes them).
uint group_index() { return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; }

// An indirect dispatch of n work groups at counters[at..at + 2].
void write_dispatch(int at, uint n) {
    uint x = min(n, MAX_GROUPS_X), y = n == 0u ? 1u : (n + x - 1u) / x;
    counters[at] = x;
    counters[at + 1] = y;
    counters[at + 2] = 1u;
}

// The indirect dispatch of EXPAND (which = 0, from the large count) or TILES (1, the
// pairs). Counts are read by atomics: what every group added.
void write_args(int which) {
    if (which == 0) {
        uint n = min(atomicAdd(counters[3], 0u), u_large_capacity);
        write_dispatch(0, n);
        if (n == 0u) write_dispatch(4, 0u);  // EXPAND runs no group to write TILES' dispatch
    } else {
        write_dispatch(4, min(atomicAdd(counters[7], 0u), u_pair_capacity));
    }
}

#if RASTER_KERNEL == RASTER_SETUP || RASTER_KERNEL == RASTER_EXPAND
// Called by every thread of every group, in uniform control flow, after its own atomics
// on the counts: the last group to get here writes the next kernel's dispatch. Each group
// counts itself done after its counts (the threads that added to one called
// memoryBarrierBuffer after it), so the last one reads them complete. Thread 0 alone
// waits for the done count: no barrier after it.
void last_group_writes_args(int which) {
    barrier();
    if (gl_LocalInvocationIndex != 0u) return;
    uint groups = gl_NumWorkGroups.x * gl_NumWorkGroups.y * gl_NumWorkGroups.z;
    if (atomicAdd(counters[8 + which], 1u) == groups - 1u) {
        counters[8 + which] = 0u;
        write_args(which);
    }
}
#endif

#if RASTER_KERNEL == RASTER_CLEAR
void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px == ivec2(0)) {
        counters[3] = 0u;
        counters[7] = 0u;
        counters[8] = 0u;  // 0 already (each last group resets its own); cheap insurance
        counters[9] = 0u;
    }
    if (any(greaterThanEqual(px, u_size))) return;
    int i = px.y * u_size.x + px.x;
#if RASTER_MODE == RASTER_MODE_64
    target64[i] = ~uint64_t(0);
#else
    target[2 * i] = RASTER_EMPTY;
    target[2 * i + 1] = RASTER_EMPTY;
#endif
}

#elif RASTER_KERNEL == RASTER_SETUP
#include "mesh_table.glsl"
uniform mat4 u_view_projs[RASTER_MAX_VIEWS];
uniform uint u_triangles;       // per view
uniform uint u_views;

// The pixel bounding box of the triangle's part in front of the near plane (z ≥ -w):
// the vertices there and the edges' crossings of it. Empty (x > z) when none is.
ivec4 pixel_box(vec4 c[3]) {
    precise vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 3; ++k) {
        vec4 a = c[k], b = c[(k + 1) % 3];
        precise float da = a.z + a.w, db = b.z + b.w;
        if (da >= 0.0) { lo = min(lo, a.xy / a.w); hi = max(hi, a.xy / a.w); }
        if ((da < 0.0) != (db < 0.0)) {
            precise vec4 x = mix(a, b, da / (da - db));
            lo = min(lo, x.xy / x.w);
            hi = max(hi, x.xy / x.w);
        }
    }
    if (lo.x > hi.x) return ivec4(1, 1, 0, 0);
    // Pixel centres (px + 0.5) in [lo, hi], widened by one pixel against rounding.
    vec2 s = vec2(u_size);
    precise vec2 a = clamp(floor((lo * 0.5 + 0.5) * s - 0.5), vec2(0.0), s - 1.0);
    precise vec2 b = clamp(ceil((hi * 0.5 + 0.5) * s - 0.5), vec2(-1.0), s - 1.0);
    return ivec4(a, b);
}

// a × b without fused multiply-adds: b × a is then exactly its negative.
vec3 exact_cross(vec3 a, vec3 b) {
    precise vec3 r = vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
    return r;
}

// Sets the triangle up, appends a large one to the large list: whether this thread then
// rasterizes it itself (t, box, view).
bool setup(uint job, out Tri t, out ivec4 box, out uint view) {
    view = job / u_triangles;
    uint tri = job - view * u_triangles;  // a view's in a row
    MeshRecord m = meshes[mesh_of(tri)];
    uvec3 vi = triangle_vertices(m, tri);
    // precise: the id pass must classify and set up every triangle exactly as the depth
    // pass did (two programs, compiled apart).
    precise vec4 c[3];
    for (int k = 0; k < 3; ++k)
        c[k] = u_view_projs[view] * (m.model * vec4(vertex_vec3(vi[k], 0), 1.0));
    if (c[0].z > c[0].w && c[1].z > c[1].w && c[2].z > c[2].w) return false;  // beyond far
    box = pixel_box(c);
    if (box.x > box.z || box.y > box.w) return false;
    vec3 a0 = exact_cross(c[1].xyw, c[2].xyw);
    vec3 a1 = exact_cross(c[2].xyw, c[0].xyw);
    vec3 a2 = exact_cross(c[0].xyw, c[1].xyw);
    float det = dot(a0, c[0].xyw);
    if (det == 0.0) return false;  // no area (seen edge-on)
    // Counter-clockwise on screen is front, as GL's default; a mirroring transform flips it.
    bool front = (det > 0.0) != ((m.bases.w & MESH_MIRRORED) != 0u);
    float s = det > 0.0 ? 1.0 : -1.0;
    uint id = (tri + 1u) | (front ? 0u : BACK_FACE_BIT);
    t = Tri(vec4(s * a0, c[0].z), vec4(s * a1, c[1].z), vec4(s * a2, c[2].z),
            vec3(c[0].w, c[1].w, c[2].w), id);
    ivec2 extent = box.zw - box.xy + 1;
    bool small = extent.x * extent.y <= RASTER_SMALL_AREA;
#if RASTER_MODE != RASTER_MODE_ID
    // The id pass reuses the depth pass's large list and pairs.
    uint slot = small ? 0u : atomicAdd(counters[3], 1u);
    if (!small) memoryBarrierBuffer();  // the count before the group's done count
    if (!small && slot < u_large_capacity) {
        tris[slot] = t;
        large[slot] = uvec4(uint(box.x) | (uint(box.y) << 16),
                            uint(box.z) | (uint(box.w) << 16), 0u, view);
        return false;
    }
#else
    // The depth pass's list overflowed: some large triangles are in no list, so this
    // pass draws every large one here (those in the list twice: the same ids, no harm).
    if (!small && counters[3] <= u_large_capacity) return false;
#endif
    return true;  // a small triangle, or one the full large list has no room for
}

void main() {
    uint job = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * RASTER_SETUP_GROUP)
               + gl_GlobalInvocationID.x;
    Tri t;
    ivec4 box;
    uint view;
    bool draw = job < u_triangles * u_views && setup(job, t, box, view);
#if RASTER_MODE != RASTER_MODE_ID
    // Before the pixels: the dispatch needs only the large count, and the memory barrier
    // there then waits on none of the pixels' atomics.
    if (u_last_writes) last_group_writes_args(0);  // EXPAND's (the id pass reuses it)
#endif
    if (draw)
        for (int y = box.y; y <= box.w; ++y)
            for (int x = box.x; x <= box.z; ++x) raster_pixel(t, ivec2(x, y), view);
}

#elif RASTER_KERNEL == RASTER_ARGS
// 0: EXPAND's (and, without a large triangle, TILES') dispatch from the large count; 1:
// TILES' from the pairs; 2: both counts to 0, before a draw after the first since a clear.
uniform int u_which;

void main() {
    if (gl_LocalInvocationIndex != 0u) return;
    if (u_which == 2) {
        counters[3] = 0u;
        counters[7] = 0u;
    } else {
        write_args(u_which);
    }
}

#elif RASTER_KERNEL == RASTER_EXPAND
shared uint s_first;

// The group's large triangle into its pairs, or (overflow, or the id pass of such a
// triangle) rasterized by the group itself.
void expand(uint slot, uint lane) {
    ivec4 box = unpack_box(large[slot]);
    ivec2 t0 = box.xy / RASTER_TILE, t1 = box.zw / RASTER_TILE;
    uint tiles_x = uint(t1.x - t0.x + 1), n = tiles_x * uint(t1.y - t0.y + 1);
#if RASTER_MODE != RASTER_MODE_ID
    uint first = s_first;
    if (first + n <= u_pair_capacity) {
        uint row = uint((u_size.x + RASTER_TILE - 1) / RASTER_TILE);
        for (uint k = lane; k < n; k += RASTER_EXPAND_GROUP) {
            uvec2 tile = uvec2(t0) + uvec2(k % tiles_x, k / tiles_x);
            pairs[first + k] = uvec2(slot, tile.y * row + tile.x);
        }
        return;
    }
    // Overflow: mark the claimed pairs that exist as empty, and rasterize here.
    for (uint k = first + lane; k < u_pair_capacity; k += RASTER_EXPAND_GROUP)
        pairs[k] = uvec2(RASTER_EMPTY);
#else
    if (large[slot].z == 0u) return;
#endif
    Tri t = tris[slot];
    ivec2 extent = box.zw - box.xy + 1;
    uint pixels = uint(extent.x * extent.y);
    for (uint k = lane; k < pixels; k += RASTER_EXPAND_GROUP)
        raster_pixel(t, box.xy + ivec2(k % uint(extent.x), k / uint(extent.x)), large[slot].w);
}

void main() {
    uint slot = group_index();
    bool live = slot < min(counters[3], u_large_capacity);  // the same for the whole group
    uint lane = gl_LocalInvocationID.x;
#if RASTER_MODE != RASTER_MODE_ID
    if (live && lane == 0u) {
        ivec4 box = unpack_box(large[slot]);
        ivec2 t0 = box.xy / RASTER_TILE, t1 = box.zw / RASTER_TILE;
        uint n = uint(t1.x - t0.x + 1) * uint(t1.y - t0.y + 1);
        s_first = atomicAdd(counters[7], n);
        memoryBarrierBuffer();  // the count before the group's done count
        large[slot].z = s_first + n > u_pair_capacity ? 1u : 0u;
    }
    barrier();  // in uniform control flow: no return before it (GLSL 4.30)
    // Before the pairs, as SETUP's: the dispatch needs only the pair count.
    if (u_last_writes) last_group_writes_args(1);  // TILES' dispatch
#endif
    if (live) expand(slot, lane);
}

#elif RASTER_KERNEL == RASTER_TILES
void main() {
    uint index = group_index();
    if (index >= min(counters[7], u_pair_capacity)) return;
    uvec2 pair = pairs[index];
    if (pair.x == RASTER_EMPTY) return;
    uint row = uint((u_size.x + RASTER_TILE - 1) / RASTER_TILE);
    ivec2 px = ivec2(pair.y % row, pair.y / row) * RASTER_TILE + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(px, u_size))) return;
    raster_pixel(tris[pair.x], px, large[pair.x].w);
}
#endif
#endif
