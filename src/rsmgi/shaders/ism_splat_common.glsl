// Where splat j of VPL i lands in the ISM atlas, shared by the compute (atomics) and the
// raster (GL points) splat. Needs the VPL buffer and the world points bound.
uniform int u_pool;        // points in the pool
uniform int u_map_size;
uniform int u_tiles_x;
uniform float u_point_radius;
const int MAX_FOOTPRINT = 3;

uint ism_hash(uint v) {
    v ^= v >> 16; v *= 0x7feb352du; v ^= v >> 15; v *= 0x846ca68bu; v ^= v >> 16;
    return v;
}

// What every splat of one VPL needs, read once per thread rather than once per point.
struct IsmVpl {
    vec3 position, n, t, b;  // the VPL and its frame (z along its normal)
    uint first;              // its subset of the pool: points first, first + 1, ... (wrapped)
    ivec2 tile;              // its map's first texel in the atlas (no division a point)
    bool lit;                // an empty VPL lights nothing and splats nothing
};

// A VPL's subset is a contiguous run of the pool, which passes/points.py stores in the
// order of a coprime stride: the same random-looking spread over the scene's surfaces as
// points first·s, first·s + s, ... of the meshes' order, read as coalesced loads.
IsmVpl ism_vpl(int i) {
    Vpl v = vpls[i];
    IsmVpl s;
    s.position = v.position.xyz;
    s.n = v.normal.xyz;
    ism_basis(s.n, s.t, s.b);
    s.first = ism_hash(uint(i)) % uint(u_pool);
    s.tile = ism_tile(i, u_map_size, u_tiles_x);
    s.lit = v.flux.r + v.flux.g + v.flux.b > 0.0;
    return s;
}

// A point of the pool (ism_points.glsl), world space.
struct IsmPoint {
    vec3 position, normal;
};

// Splat j of VPL v's subset: the pool point it reads.
IsmPoint ism_point(IsmVpl v, int j) {
    uint k = v.first + uint(j);  // j < u_pool, so one wrap at most
    if (k >= uint(u_pool)) k -= uint(u_pool);
    return IsmPoint(world_points[2 * k].xyz, world_points[2 * k + 1].xyz);
}

// False if the point lies behind the VPL. Else the centre texel, the footprint's half-size
// f in texels, the distance, the point's direction in the VPL's frame and the cosine that
// ism_covers tests (−1: every texel of the footprint). A point stands for a disc of radius
// u_point_radius; its angular radius α = r/dist maps to α·size/(2(1 + cosθ)) texels of
// the paraboloid, shrunk by |cos| of the disc's tilt (a floor seen from the floor is a
// sliver).
bool ism_splat_point(IsmVpl v, IsmPoint point, out ivec2 centre, out int f, out float dist,
                     out vec3 local, out float cos_reach) {
    centre = ivec2(0);
    f = 0;
    dist = 0.0;
    local = vec3(0.0, 0.0, 1.0);
    cos_reach = -1.0;
    vec3 d = point.position - v.position;
    vec3 point_normal = point.normal;
    dist = length(d);
    float z = dot(d, v.n);
    if (z <= 0.0 || dist <= 0.0) return false;  // behind the VPL's hemisphere
    local = vec3(dot(d, v.t), dot(d, v.b), z) / dist;
    float facing = abs(dot(point_normal, d)) / dist;
    float texels = facing * u_point_radius / dist * float(u_map_size) * 0.5 / (1.0 + local.z);
    f = min(int(texels + 0.5), MAX_FOOTPRINT);
    centre = ism_texel_in(v.tile, paraboloid_encode(local), u_map_size);
    // A point whose disc is smaller than a texel (a far one) marks its texel only if the
    // disc, widened to ISM_COVER_RADIUS spacings, reaches the texel's centre, as a rasterizer
    // samples pixel centres: marking the whole texel dilated every far silhouette by half
    // a texel on average (6° at 32²), the main over-occlusion (cornell 0.958 -> 0.980,
    // corridor 0.969 -> 0.989 against exact visibility, bench/ism_quality.py). At 1.2
    // spacings the discs leave about 1% of a surface's texel centres uncovered, and near
    // points (f ≥ 1) keep their square footprints: narrower discs let the farther surface
    // show through (an opaque card then passed up to 14% of a VPL's light).
    if (f == 0) cos_reach = cos(ISM_COVER_RADIUS / ISM_POINT_RADIUS * sqrt(facing) * u_point_radius / dist);
    return true;
}

// ism_splat_target for splat j of VPL v's subset (false also if the VPL is empty); the
// build reads several points before splatting any (ism_build.glsl), so it calls the two
// halves itself.
bool ism_splat_target(IsmVpl v, int j, out ivec2 centre, out int f, out float dist,
                      out vec3 local, out float cos_reach) {
    if (!v.lit) {
        centre = ivec2(0);
        f = 0;
        dist = 0.0;
        local = vec3(0.0, 0.0, 1.0);
        cos_reach = -1.0;
        return false;
    }
    return ism_splat_point(v, ism_point(v, j), centre, f, dist, local, cos_reach);
}

// Whether splat (local, cos_reach) marks texel q of the map whose tile starts at `tile`:
// always for near points (cos_reach = −1), else where its widened disc covers q's centre.
bool ism_covers(ivec2 q, ivec2 tile, vec3 local, float cos_reach) {
    if (cos_reach < -0.5) return true;
    vec3 dir = ism_texel_direction(q, tile, u_map_size);
    return dot(dir, local) >= cos_reach;
}
