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
// The scene's largest triangles, drawn exactly (passes/occluders.py): three world vertices
// and the plane each. Their texels' distance bits end in 1, the points' in 0 (ism_lookup.glsl).
layout(std430, binding = ISM_WORLD_TRIANGLES_BINDING) readonly buffer WorldTriangles { vec4 world_triangles[]; };
uniform int u_triangles;
uniform float u_ray_offset;  // the rays start this far along the VPL's normal (m)
// Which exact triangle made each exact texel, and which one beside it may hide what it
// sees (name_occluders; the lookups ray cast them, ism_lookup.glsl), and the previous
// build's, copied with its maps. While the triangles are cast, a texel
// holds the distance's float bits less the sign (always 0), shifted up one, with the
// triangle's index in their low u_id_bits bits, so that one atomic min keeps the nearest
// hit and says whose it is (the distance keeps 24 − u_id_bits bits of mantissa).
// Only with ISM_CAST (--ism-exact cast); otherwise a hit is its distance's bits | 1.
#if ISM_CAST
layout(rgba32ui, binding = OUT_IMAGE_3) writeonly uniform uimage2D u_ids;
layout(rgba32ui, binding = OUT_IMAGE_4) readonly uniform uimage2D u_previous_ids;
uniform int u_id_bits;
uniform float u_plane_eps;  // a hit within this (relative) of a plane lies in it
#endif
#include "ism_splat_common.glsl"

const int SIDE = ISM_BUILD_SIZE;  // the map's side (a power of two)
const uint EMPTY = 0xffffffffu;
// Level 0 as distance bits (then as float bits after the splat), levels 1... after it.
shared uint s_map[SIDE * SIDE];
shared float s_up[(SIDE * SIDE) / 3 + 1];  // levels 1..log2(SIDE): SIDE²/4 + SIDE²/16 + ...
// Near splats: (x | y << 8 | f << 16 in the map, the distance's bits); the count may pass
// ISM_NEAR_QUEUE, the splats past it were splatted at once.
// Pairs (near splats), or the chunk's exact triangles (ISM_TRI_FLOATS floats each).
shared uint s_near[2 * ISM_NEAR_QUEUE];
shared uint s_near_count;
// Exact triangles of the chunk that reach the map: ((w - 1) | (h - 1) << 7 | index << 14,
// first item | x0 << 20 | y0 << 26), items numbered in order of the slots; the count
// (high 11 bits) and the items (low 21) advance in one atomic, so the first items ascend.
shared uvec2 s_tris[ISM_TRIANGLE_CHUNK];
shared uint s_tri_count;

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

// With exact triangles, the maps' distance bits say who made them: 1 a triangle, 0 points
// or the pull-push, which fills holes between points only, from points only (an empty
// texel among triangles' is empty: nothing is there).
bool exact_texel(float v) { return u_triangles > 0 && (floatBitsToUint(v) & 1u) == 1u; }
float as_point(float v) { return u_triangles > 0 && v >= 0.0 ? uintBitsToFloat(floatBitsToUint(v) & ~1u) : v; }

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
    if (u_triangles > 0) bits &= ~1u;  // a point's texel, not a triangle's
    ivec2 c = centre - tile;
    if (f == 0) {
        if (ism_covers(centre, tile, local, cos_reach)) atomicMin(s_map[c.y * SIDE + c.x], bits);
        return;
    }
    uint slot = atomicAdd(s_near_count, 1u);
    if (slot < uint(ISM_NEAR_QUEUE))
    {
        s_near[2u * slot] = uint(c.x) | uint(c.y) << 8 | uint(f) << 16;
        s_near[2u * slot + 1u] = bits;
    }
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
#if ISM_CAST
        imageStore(u_ids, tile + p, imageLoad(u_previous_ids, from + p));
#endif
    }
    return true;
}

// The chunk's triangles as their cones from the rays' origin, in the VPL's frame (x along
// t, y along b, z along n): the three edges' planes through the origin, their unit
// normals pointing inwards, and the triangle's plane as N with N·p = 1 on it (12 floats
// each), in the near queue's memory, which is used only after them (GLSL has no unions).
void put_tri3(uint slot, int k, vec3 v) {
    for (int c = 0; c < 3; ++c) s_near[slot * uint(ISM_TRI_FLOATS) + uint(k + c)] = floatBitsToUint(v[c]);
}
vec3 get_tri3(uint slot, int k) {
    uint i = slot * uint(ISM_TRI_FLOATS) + uint(k);
    return uintBitsToFloat(uvec3(s_near[i], s_near[i + 1u], s_near[i + 2u]));
}

// The plane through the origin and edge a b, its normal's length |a||b| sin θ: computed
// from the edge's endpoints in one order whichever way the triangle runs it (a × (b − a),
// well conditioned where the edge subtends a small angle θ, where a × b loses digits),
// so the triangles on either side of an edge hold the same plane, negated, to the bit.
vec3 edge_plane(vec3 a, vec3 b) {
    bool swap = a.x != b.x ? a.x > b.x : a.y != b.y ? a.y > b.y : a.z > b.z;
    vec3 first = swap ? b : a, second = swap ? a : b;
    vec3 m = cross(first, second - first);
    return swap ? -m : m;
}

// The cone of triangle p0 p1 p2 (in the VPL's frame, relative to the rays' origin), as
// put_tri3 stores it; false if its plane passes through the origin (an edge or a vertex
// there too): no ray from the origin meets it but along the plane, at distance 0.
bool triangle_cone(vec3 p0, vec3 p1, vec3 p2, out vec3 cone[4]) {
    vec3 normal = cross(p1 - p0, p2 - p0);
    float offset = dot(normal, p0);  // = p0·(p1 × p2): its sign says which side is in
    cone[0] = edge_plane(p0, p1);
    cone[1] = edge_plane(p1, p2);
    cone[2] = edge_plane(p2, p0);
    bool through = false;
    for (int k = 0; k < 3; ++k) {
        float len = length(cone[k]);
        through = through || len == 0.0;
        cone[k] = len > 0.0 ? cone[k] * (sign(offset) / len) : vec3(0.0);
    }
    cone[3] = normal / offset;
    return !through && abs(offset) > 1e-30 * dot(normal, normal);
}

// The texels of box [u0, u1] (the paraboloid's uv), clamped to the map. The rim's texels
// whose centres lie outside the unit disc cast along the horizon at their centres'
// azimuth (texel_ray); those that a lookup reaches (they overlap the disc, centres within
// √2/SIDE of it) are reached by growing a box at the rim by a factor of 1 + 3/SIDE.
void texel_box(vec2 u0, vec2 u1, out ivec2 lo, out ivec2 hi) {
    vec2 far = max(abs(u0), abs(u1));
    if (dot(far, far) > (1.0 - 3.0 / float(SIDE)) * (1.0 - 3.0 / float(SIDE))) {
        float grow = 1.0 + 3.0 / float(SIDE);
        u0 = min(u0, grow * u0);
        u1 = max(u1, grow * u1);
    }
    lo = clamp(ivec2(floor((u0 * 0.5 + 0.5) * float(SIDE))), ivec2(0), ivec2(SIDE - 1));
    hi = clamp(ivec2(floor((u1 * 0.5 + 0.5) * float(SIDE))), ivec2(0), ivec2(SIDE - 1));
}

// The texels of the map whose centres' rays may meet the triangle p0 p1 p2 (in the VPL's
// frame, relative to the rays' origin); false if it is behind the VPL. The paraboloid is the
// stereographic projection, which maps great circles to circles through two opposite
// points of the unit circle, of radius 1 or more: above the horizon, an edge's image
// strays from its chord of length c by at most 1 − √(1 − c²/4). So the box of the
// vertices' uv, grown by that for the longest chord, holds the triangle; one that
// crosses the horizon is clipped there first (the cut runs along the horizon's image,
// the unit circle).
bool triangle_box(vec3 p0, vec3 p1, vec3 p2, out ivec2 lo, out ivec2 hi) {
    lo = ivec2(0);
    hi = ivec2(SIDE - 1);
    vec3 p[3] = vec3[3](p0, p1, p2);
    float z[3] = float[3](p0.z, p1.z, p2.z);
    if (max(max(z[0], z[1]), z[2]) <= 0.0) return false;
    vec2 u0 = vec2(1e30), u1 = vec2(-1e30);
    for (int k = 0; k < 3; ++k) {
        int j = (k + 1) % 3;
        vec3 corner[2];
        int m = 0;
        if (z[k] >= 0.0) corner[m++] = p[k];
        if ((z[k] > 0.0) != (z[j] > 0.0) && z[k] != z[j])
            corner[m++] = mix(p[k], p[j], z[k] / (z[k] - z[j]));
        for (int c = 0; c < m; ++c) {
            float len = length(corner[c]);
            if (len < 1e-12) return true;  // through the origin: all of it
            vec2 uv = corner[c].xy / (len + max(corner[c].z, 0.0));
            u0 = min(u0, uv);
            u1 = max(u1, uv);
        }
    }
    float chord = min(length(u1 - u0), 2.0);
    float bulge = 1.0 - sqrt(max(1.0 - 0.25 * chord * chord, 0.0)) + 1e-4;
    texel_box(u0 - bulge, u1 + bulge, lo, hi);
    return true;
}

// Distance along unit d (in the VPL's frame) from the origin to the chunk's triangle
// `slot` (either side), or −1: d within the edges' three planes, then to the plane. Two
// triangles that share an edge share its plane to the bit (edge_plane), so no ray passes
// between them.
float triangle_hit(uint slot, vec3 d) {
    bool inside = dot(d, get_tri3(slot, 0)) >= 0.0 && dot(d, get_tri3(slot, 3)) >= 0.0
                  && dot(d, get_tri3(slot, 6)) >= 0.0;
    float along = dot(d, get_tri3(slot, 9));
    return inside && along > 0.0 ? 1.0 / along : -1.0;
}

// Texel q's centre ray in the VPL's frame, kept above its horizon: the rim's texels reach
// past it, and a lookup there is on the horizon.
vec3 texel_ray(ivec2 q) {
    vec3 w = paraboloid_decode((vec2(q) + 0.5) / float(SIDE));
    return w.z >= 0.0 ? w : normalize(vec3(w.xy, 0.0));
}

// The rows' spans (row_span) widen their roots by a quarter texel against rounding.
const float SPAN_PAD = 0.5 / float(SIDE);

// Keep, of [lo, hi], what may satisfy a u² + b u + c ≥ 0 (one interval that holds it).
void keep_quadratic(float a, float b, float c, inout float lo, inout float hi) {
    if (abs(a) < 1e-6) {  // a line: b u + c ≥ 0
        if (abs(b) < 1e-6) { if (c < -1e-6) hi = lo - 1.0; return; }
        float root = -c / b;
        if (b > 0.0) lo = max(lo, root - SPAN_PAD); else hi = min(hi, root + SPAN_PAD);
        return;
    }
    float disc = b * b - 4.0 * a * c;
    if (disc < 0.0) {  // no root: everywhere or nowhere, but a plane that grazes the row
        // (disc lost below 0 to rounding) keeps the texels at the vertex
        if (a > 0.0) return;
        if (disc > -1e-4 * (b * b + abs(4.0 * a * c))) {
            float mid = -0.5 * b / a;
            lo = max(lo, mid - SPAN_PAD);
            hi = min(hi, mid + SPAN_PAD);
        } else hi = lo - 1.0;
        return;
    }
    float q = -0.5 * (b + (b >= 0.0 ? 1.0 : -1.0) * sqrt(disc));  // the stable roots
    float r0 = q / a, r1 = q != 0.0 ? c / q : r0;
    float first = min(r0, r1), last = max(r0, r1);
    if (a < 0.0) {  // between the roots
        lo = max(lo, first - SPAN_PAD);
        hi = min(hi, last + SPAN_PAD);
        return;
    }
    // Outside the roots: the gap between them, narrowed, is cut where it reaches an end.
    float gap_lo = first + SPAN_PAD, gap_hi = last - SPAN_PAD;
    if (gap_lo <= lo) lo = max(lo, gap_hi);
    else if (gap_hi >= hi) hi = min(hi, gap_lo);
}

// Keep, of [lo, hi], where b u + c ≥ 0.
void keep_linear(float b, float c, inout float lo, inout float hi) {
    keep_quadratic(0.0, b, c, lo, hi);
}

// Where on a row the texel centres' rays may meet the chunk's triangle `slot`: the
// directions inside its three edges' planes through the origin (the triangle's cone). At
// the centre (u, v) of a texel inside the unit disc the ray is (2u, 2v, 1 − r²)/(1 + r²)
// (paraboloid_decode), so an edge plane's normal N puts it inside where
// −N.z u² + 2 N.x u + 2 N.y v + (1 − v²) N.z ≥ 0: a quadratic in u along the row. Past the
// disc the ray runs along the horizon (texel_ray), inside where N.x u + N.y v ≥ 0. The
// span returned (texel columns, empty if y < x) holds every centre inside all three, the
// roots widened by a quarter texel against rounding; triangle_hit decides each texel.
// Texels wholly outside the disc, which no lookup reads, are left out.
ivec2 row_span(uint slot, int y) {
    float v = (float(y) + 0.5) * (2.0 / float(SIDE)) - 1.0;
    float half_row = sqrt(max(1.0 - v * v, 0.0));  // the row's half-length in the unit disc
    float reach = 1.0 + sqrt(2.0) / float(SIDE);  // texels overlapping the disc
    float rim = sqrt(max(reach * reach - v * v, 0.0));
    float lo = -half_row, hi = half_row, rim_lo = -rim, rim_hi = rim;
    for (int k = 0; k < 3; ++k) {
        vec3 m = get_tri3(slot, 3 * k);
        keep_quadratic(-m.z, 2.0 * m.x, 2.0 * v * m.y + (1.0 - v * v) * m.z, lo, hi);
        keep_linear(m.x, m.y * v, rim_lo, rim_hi);
    }
    // The rim's part (|u| > half_row) on either side, then one span over all three
    // (empty: first 2, last −2, past the map either way).
    float first = lo <= hi ? lo : 2.0, last = lo <= hi ? hi : -2.0;
    if (rim_lo <= min(rim_hi, -half_row)) {
        first = min(first, rim_lo);
        last = max(last, min(rim_hi, -half_row));
    }
    if (max(rim_lo, half_row) <= rim_hi) {
        first = min(first, max(rim_lo, half_row));
        last = max(last, rim_hi);
    }
    float scale = 0.5 * float(SIDE);
    return ivec2(ceil((first + 1.0) * scale - 0.5), floor((last + 1.0) * scale - 0.5));
}

// 0. the exact triangles, a chunk at a time: a thread each sets one up (its cone into
// shared memory) and queues its texel box's rows in segments of ISM_SEGMENT texels, then
// the group ray casts each segment's texels within the row's span, a segment a thread.
// Thread lid's triangle of the chunk at `base`, relative to o in the VPL's frame; false
// past the chunk or the last triangle.
bool load_triangle(int base, int lid, vec3 o, mat3 frame, out vec3 p0, out vec3 p1,
                   out vec3 p2) {
    int tri = base + lid;
    bool has = lid < ISM_TRIANGLE_CHUNK && tri < u_triangles;
    int k = has ? ISM_TRIANGLE_VEC4S * tri : 0;
    p0 = frame * (world_triangles[k].xyz - o);
    p1 = frame * (world_triangles[k + 1].xyz - o);
    p2 = frame * (world_triangles[k + 2].xyz - o);
    return has;
}

#if ISM_CAST
// A hit's distance (the middle of the bits it dropped for the triangle's index).
float hit_distance(uint h) {
    uint low = ~(~0u << u_id_bits);
    return uintBitsToFloat((h & ~low | (low + 1u) >> 1) >> 1);
}

// After the exact triangles: each hit texel names in u_ids its own triangle and the
// nearest three quads (passes/occluders.py) of its 8 neighbours' hits that lie off its
// own triangle's plane (other surfaces beside it, which may hide what it sees; ~0u:
// none; bit 31 set where it lies in front of that plane), and the hits become distance
// bits ending in 1 (ism_lookup.glsl), with bit 1 set where it named one and bit 2 where
// it named every one. The flags pass through the near queue's memory, free until the
// points.
void name_occluders(vec3 o, mat3 frame, ivec2 tile, int lid) {
    uint low = ~(~0u << u_id_bits);
    for (int t = lid; t < (SIDE * SIDE) / 16; t += ISM_BUILD_GROUP) s_near[t] = 0u;
    barrier();
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP) {
        uint h = s_map[t];
        if (h == EMPTY) continue;
        ivec2 p = ivec2(t % SIDE, t / SIDE);
        uint mine = h & low;
        vec4 plane = world_triangles[ISM_TRIANGLE_VEC4S * int(mine) + 3];
        float w0 = world_triangles[ISM_TRIANGLE_VEC4S * int(mine)].w;
        uint partner0 = w0 >= 0.0 ? uint(w0) : ~0u;  // its own quad's other half
        vec3 normal = frame * plane.xyz;  // the VPL's frame, relative to o
        float offset = plane.w - dot(plane.xyz, o);
        uvec3 best = uvec3(EMPTY);  // the nearest three, of different quads
        uvec3 ids = uvec3(~0u);  // theirs, and their partners' ~0u = none
        uvec3 partners = uvec3(~0u);
        bool complete = true;  // every quad beside it named
        for (int m = 0; m < 9; ++m) {
            ivec2 q = p + ivec2(m % 3 - 1, m / 3 - 1);
            if (m == 4 || any(lessThan(q, ivec2(0))) || any(greaterThan(q, ivec2(SIDE - 1)))) continue;
            uint hq = s_map[q.y * SIDE + q.x], id = hq & low;
            if (hq == EMPTY || id == mine || id == partner0) continue;
            float along = dot(normal, texel_ray(q));  // its own plane along q's ray:
            if (along * offset > 0.0 && abs(hit_distance(hq) * along - offset) <= u_plane_eps * abs(offset)) {
                complete = false;  // another quad in its plane (a seam): not cast, not trusted
                continue;
            }
            // in front of its plane (or where q's ray does not meet it): it may hide that
            // plane's receivers, flagged in bit 31 of the name
            bool front = along * offset <= 0.0 || hit_distance(hq) < offset / along;
            bool named = false;  // a quad already named: it may be in front here
            for (int k = 0; k < 3; ++k)
                if ((ids[k] & 0x7fffffffu) == id || partners[k] == id) {
                    ids[k] |= front ? 0x80000000u : 0u;
                    named = true;
                }
            if (named) continue;
            if (best.z != EMPTY) {  // a fourth quad
                complete = false;
                if (hq >= best.z) continue;
            }
            float w = world_triangles[ISM_TRIANGLE_VEC4S * int(id)].w;
            uint partner = w >= 0.0 ? uint(w) : ~0u;
            int at = hq < best.x ? 0 : hq < best.y ? 1 : 2;
            for (int k = 2; k > at; --k) {
                best[k] = best[k - 1];
                ids[k] = ids[k - 1];
                partners[k] = partners[k - 1];
            }
            best[at] = hq;
            ids[at] = id | (front ? 0x80000000u : 0u);
            partners[at] = partner;
        }
        imageStore(u_ids, tile + p, uvec4(h & low, ids));
        uint flags = (best.x != EMPTY ? 1u : 0u) | (complete ? 2u : 0u);
        atomicOr(s_near[t >> 4], flags << 2 * (t & 15));
    }
    barrier();
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP) {
        uint h = s_map[t];
        if (h == EMPTY) continue;
        uint flags = (s_near[t >> 4] >> 2 * (t & 15)) & 3u;
        s_map[t] = floatBitsToUint(hit_distance(h)) & ~7u | flags << 1 | 1u;
    }
    barrier();
}

#endif

// A hit at `dist` of triangle `index`, as a texel holds it while the triangles are cast.
uint hit_bits(float dist, uint index) {
#if ISM_CAST
    return (floatBitsToUint(dist) << 1 & ~0u << u_id_bits) | index;
#else
    return floatBitsToUint(dist) | 1u;
#endif
}

void draw_triangles(IsmVpl v, ivec2 tile, int lid) {
    vec3 o = v.position + u_ray_offset * v.n;
    mat3 frame = transpose(mat3(v.t, v.b, v.n));  // world -> the VPL's frame
    for (int base = 0; base < u_triangles; base += ISM_TRIANGLE_CHUNK) {
        if (lid == 0) s_tri_count = 0u;
        barrier();
        vec3 p0, p1, p2;
        if (load_triangle(base, lid, o, frame, p0, p1, p2)) {
            ivec2 lo, hi;
            vec3 cone[4];
            if (triangle_box(p0, p1, p2, lo, hi) && triangle_cone(p0, p1, p2, cone)) {
                ivec2 size = hi - lo + 1;
                int segments = (size.x + ISM_SEGMENT - 1) / ISM_SEGMENT;
                uint old = atomicAdd(s_tri_count, (1u << 21) | uint(segments * size.y));
                uint slot = old >> 21;
                s_tris[slot] = uvec2(uint(size.x - 1) | uint(size.y - 1) << 7 | uint(base + lid) << 14,
                                     (old & 0x1fffffu) | uint(lo.x) << 20 | uint(lo.y) << 26);
                for (int k = 0; k < 4; ++k) put_tri3(slot, 3 * k, cone[k]);
            }
        }
        barrier();
        uint count = s_tri_count >> 21, items = s_tri_count & 0x1fffffu;
        for (uint w = uint(lid); w < items; w += uint(ISM_BUILD_GROUP)) {
            uint a = 0u, z = count - 1u;  // the last slot whose first item is ≤ w
            while (a < z) {
                uint m = (a + z + 1u) >> 1;
                if ((s_tris[m].y & 0xfffffu) <= w) a = m; else z = m - 1u;
            }
            uvec2 e = s_tris[a];
            uint k = w - (e.y & 0xfffffu), bw = (e.x & 0x7fu) + 1u;
            uint segments = (bw + uint(ISM_SEGMENT) - 1u) / uint(ISM_SEGMENT);
            ivec2 corner = ivec2((e.y >> 20) & 0x3fu, e.y >> 26);
            int y = corner.y + int(k / segments);
            int x0 = corner.x + int(k % segments) * ISM_SEGMENT;
            int x1 = min(x0 + ISM_SEGMENT, corner.x + int(bw)) - 1;
            ivec2 span = row_span(a, y);
            uint index = e.x >> 14;
            for (int x = max(x0, span.x); x <= min(x1, span.y); ++x) {
                ivec2 q = ivec2(x, y);
                float dist = triangle_hit(a, texel_ray(q));
                if (dist > 0.0) atomicMin(s_map[q.y * SIDE + q.x], hit_bits(dist, index));
            }
        }
        barrier();
    }
#if ISM_CAST
    name_occluders(o, frame, tile, lid);
#endif
}

#if ISM_CAST
#define OUT_BITS(t) out_bits(t)
#else
#define OUT_BITS(t) s_map[t]
#endif
// Texel t as the atlas holds it: an exact texel keeps bit 2 (its lookups may trust a ray
// cast: ism_lookup.glsl) only if no point's texel is among its 8 neighbours either.
uint out_bits(int t) {
    uint v = s_map[t];
    if (!exact_texel(uintBitsToFloat(v)) || (v & 4u) == 0u) return v;
    ivec2 p = ivec2(t % SIDE, t / SIDE);
    for (int m = 0; m < 9; ++m) {
        ivec2 q = clamp(p + ivec2(m % 3 - 1, m / 3 - 1), ivec2(0), ivec2(SIDE - 1));
        float w = uintBitsToFloat(s_map[q.y * SIDE + q.x]);
        if (w >= 0.0 && !exact_texel(w)) return v & ~4u;
    }
    return v;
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
    if (v.lit && u_triangles > 0) draw_triangles(v, tile, lid);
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
        uvec2 e = uvec2(s_near[2u * (t / 9u)], s_near[2u * (t / 9u) + 1u]);
        ivec2 c = ivec2(e.x & 0xffu, (e.x >> 8) & 0xffu);
        splat_square(c, int(e.x >> 16), e.y, int(t % 9u), 9);
    }
    barrier();
    // 2. level 0: empty -> -1 (distances are positive, so their bits are floats already)
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP)
        if (s_map[t] == EMPTY) s_map[t] = floatBitsToUint(-1.0);
    barrier();
    // 3. pull: each level's texel averages the valid texels of its 2×2 children
    // No points: no holes to fill. Beside exact triangles the pyramid stops at blocks of
    // ISM_HYBRID_BLOCK² texels: holes between points are smaller, and an empty texel that
    // no point is near sees nothing, often at an exact triangle's edge, where a depth
    // pushed down from the whole map would shadow the triangle's own receivers.
    int levels = u_per_vpl == 0 ? 1 : u_triangles == 0 ? findMSB(SIDE) + 1
                                    : min(findMSB(SIDE), findMSB(ISM_HYBRID_BLOCK)) + 1;
    for (int l = 1; l < levels; ++l) {
        int side = SIDE >> l, o = level_offset(l), oc = level_offset(l - 1);
        for (int t = lid; t < side * side; t += ISM_BUILD_GROUP) {
            ivec2 p = ivec2(t % side, t / side);
            float sum = 0.0, count = 0.0;
            for (int k = 0; k < 4; ++k) {
                float v = get(l - 1, oc, p * 2 + ivec2(k & 1, k >> 1));
                if (v >= 0.0 && (l > 1 || !exact_texel(v))) { sum += v; count += 1.0; }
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
            if (get(l, o, p) < 0.0) put(l, o, p, as_point(get(l + 1, op, p / 2)));
        }
        barrier();
    }
    for (int t = lid; t < SIDE * SIDE; t += ISM_BUILD_GROUP)
        imageStore(u_out, tile + ivec2(t % SIDE, t / SIDE), vec4(uintBitsToFloat(OUT_BITS(t))));
}
#endif
