// Visibility of point x (normal nx) from VPL `index` at y with normal n, from its imperfect
// shadow map: 1 if x is no farther than the map's depth in that direction (with a bias).
uniform sampler2D u_ism;
uniform int u_ism_map_size;
uniform int u_ism_tiles_x;
uniform float u_ism_bias_rel;   // relative depth bias
uniform float u_ism_bias_abs;   // absolute depth bias (m), about the point spacing
uniform bool u_ism_receiver_plane;  // compare at the texel's centre (--ism-quality fine)
// The maps hold exact triangles' texels too (distance bits ending in 1, ism_build.glsl):
// their depth is the centre ray's own, so they are compared at the centre with these.
uniform bool u_ism_exact;
uniform float u_ism_exact_rel;
uniform float u_ism_exact_abs;
uniform bool u_ism_exact_plane;  // they take the receiver-plane test
// Or they are ray cast (--ism-exact cast, ISM_CAST): the map names each exact texel's
// triangle and the quads beside it (ism_build.glsl, name_occluders), and the lookup
// casts the receiver's own ray against those that may hide it. Compiled in only then:
// the code alone, unused, cost a gather 0.3 ms on the H200.
#if ISM_CAST
uniform float u_ism_cast_margin;  // the cast ends this far (m) short of either end
uniform float u_ism_plane_eps;  // a hit within this (relative) of a plane lies in it
uniform usampler2D u_ism_ids;
layout(std430, binding = ISM_LOOKUP_TRIANGLES_BINDING) readonly buffer IsmTriangles {
    vec4 ism_triangles[];  // ISM_TRIANGLE_VEC4S each (passes/defines.py)
};
#endif

// The origin of VPL `index`'s map in the atlas, as a float that the gathers stage with
// the VPL (tiles as tx + 4096·ty, exact below 2^24): the two integer divisions that find
// it then run once per staged VPL instead of once a pair.
float ism_tile_code(int index) {
    return float(index % u_ism_tiles_x + (index / u_ism_tiles_x) * ISM_TILE_CODE);
}

#if ISM_CAST
// Whether segment x + s·e, s in (lo, hi), meets exact triangle `index` or its quad
// partner (passes/occluders.py: the texel that names one half is often beside a
// receiver's ray through the other): their plane first, where most are left.
bool ism_quad_meets(uint index, vec3 x, vec3 e, float lo, float hi) {
    int k = ISM_TRIANGLE_VEC4S * int(index);
    vec4 plane = ism_triangles[k + 3];
    float across = dot(plane.xyz, e);
    float s = (plane.w - dot(plane.xyz, x)) / across;  // ±inf or NaN if parallel: left
    if (!(s > lo && s < hi)) return false;
    vec3 h = x + s * e;
    vec4 p0 = ism_triangles[k];
    vec3 p1 = ism_triangles[k + 1].xyz, p2 = ism_triangles[k + 2].xyz;
    if (dot(cross(p1 - p0.xyz, h - p0.xyz), plane.xyz) >= 0.0 &&
        dot(cross(p2 - p1, h - p1), plane.xyz) >= 0.0 &&
        dot(cross(p0.xyz - p2, h - p2), plane.xyz) >= 0.0) return true;
    if (p0.w < 0.0) return false;
    int m = ISM_TRIANGLE_VEC4S * int(p0.w);  // the partner: the same plane, facing alike
    vec3 q0 = ism_triangles[m].xyz, q1 = ism_triangles[m + 1].xyz, q2 = ism_triangles[m + 2].xyz;
    return dot(cross(q1 - q0, h - q0), plane.xyz) >= 0.0 &&
           dot(cross(q2 - q1, h - q1), plane.xyz) >= 0.0 &&
           dot(cross(q0 - q2, h - q2), plane.xyz) >= 0.0;
}

// Exact texel `texel`, its distance bits `bits`, for the receiver x at d from the VPL:
// 0 if a triangle that it names lies on the segment between them, 1 if none does and
// the map may be trusted, −1 if the depth tests must decide (a point's texel beside it).
// `own`: the texel's centre ray met x's own plane (or nothing nearer than it), so its
// triangle is x's surface, not cast; the triangle beside it is cast if it named one
// (bit 1). The cast leaves out the segment's ends by a margin, where x's own triangle
// and the VPL's lie: no exact surface shadows itself, and no depth bias is needed.
float ism_exact_cast(ivec2 texel, uint bits, bool own, vec3 x, vec3 d, float dist) {
    bool beside = (bits & 2u) != 0u;
    if (own && !beside) return 1.0;
    uvec4 named = texelFetch(u_ism_ids, texel, 0);
    float lo = u_ism_cast_margin / dist, hi = 1.0 - lo;
    // x on the texel's own plane: only what lies in front of it (bit 31) can hide it
    uint need = own ? 0x80000000u : 0u;
    for (int k = 1; beside && k < 4 && named[k] != ~0u; ++k)
        if ((named[k] & need) == need && ism_quad_meets(named[k] & 0x7fffffffu, x, -d, lo, hi))
            return 0.0;
    if (own) return 1.0;
    if (ism_quad_meets(named.x, x, -d, lo, hi)) return 0.0;
    return (bits & 4u) != 0u ? 1.0 : -1.0;
}

#endif

// d: from the VPL to x (the receiver, world space), of length dist. The paraboloid's
// uv = (d·t, d·b) / (|d| + d·n) is paraboloid_encode of d/|d|, with one reciprocal and
// no normalisation. basis_scale: ism_basis_scale(n), which a gather stages with the VPL.
float ism_visibility_at(float tile_code, float basis_scale, vec3 d, float dist, vec3 n,
                        vec3 nx, vec3 x) {
    uint code = uint(tile_code);
    ivec2 tile = ivec2(code % uint(ISM_TILE_CODE), code / uint(ISM_TILE_CODE)) * u_ism_map_size;
    vec3 t, b;
    ism_basis_scaled(n, basis_scale, t, b);
    vec2 uv = vec2(dot(d, t), dot(d, b)) / (dist + max(dot(d, n), 0.0));
    ivec2 texel = ism_texel_in(tile, uv * 0.5 + 0.5, u_ism_map_size);
    float stored = texelFetch(u_ism, texel, 0).r;
    if (stored < 0.0) return 1.0;
    bool exact = u_ism_exact && (floatBitsToUint(stored) & 1u) == 1u;
    float limit = stored * (1.0 + (exact ? u_ism_exact_rel : u_ism_bias_rel)) +
                  (exact ? u_ism_exact_abs : u_ism_bias_abs);
#if ISM_CAST
    // exact texels are cast; one that names nothing beside it, its hit no nearer than x,
    // is x's own surface
    uint bits = floatBitsToUint(stored);
    if (!exact && dist <= limit) return 1.0;
    if (exact && (bits & 2u) == 0u && stored >= (1.0 - u_ism_plane_eps) * dist) return 1.0;
    if (!exact && !u_ism_receiver_plane) return 0.0;
#else
    if (dist <= limit) return 1.0;
    if (!(exact ? u_ism_exact_plane : u_ism_receiver_plane)) return 0.0;
#endif
    // Far points mark a texel where they cover its centre (ism_splat_common.glsl), and
    // exact triangles are cast along it (ism_build.glsl), so the map holds the depth along
    // the centre's ray, and on a slanted receiver that differs from x's own by up to the
    // texel's depth spread: what the relative bias otherwise absorbs. Where x's tangent
    // plane meets the centre's ray nearer than x, compare that depth instead (adaptive
    // depth bias, Dou et al. 2014): a surface no longer shadows itself, and the biases can
    // be small enough for thin occluders. It can only light, so it runs only for the pairs
    // that the plain test shadows. The centre's direction (paraboloid_decode of its uv,
    // (2u, 2v, 1 − r²) / (1 + r²) in the VPL's frame) meets nx in three dot products, and
    // the decode's division folds into the comparison (0.007–0.009 ms less gather on the
    // H100 than the world-space form: docs/benchmarks.md, twenty-first session).
    vec2 uc = (vec2(texel - tile) + 0.5) * (2.0 / float(u_ism_map_size)) - 1.0;
    float r2 = dot(uc, uc);
    float along_x = dot(nx, d);
    float along_c = 2.0 * (uc.x * dot(nx, t) + uc.y * dot(nx, b)) + (1.0 - r2) * dot(nx, n);
    // depth' = along_x · (1 + r²) / along_c ≤ limit, times along_c² > 0
    float product = along_x * along_c;
#if ISM_CAST
    if (exact) {
        // the centre's ray met x's own plane (or, where it does not meet it in front,
        // nothing nearer than x), within u_ism_plane_eps of its depth
        float plane = product > 0.0 ? along_x * (1.0 + r2) / along_c : dist;
        bool own = stored >= (1.0 - u_ism_plane_eps) * plane;
        float verdict = ism_exact_cast(texel, bits, own, x, d, dist);
        if (verdict >= 0.0) return verdict;
        if (dist <= limit) return 1.0;  // a point's texel beside it: the depth tests
        if (!u_ism_exact_plane) return 0.0;
    }
#endif
    return product > 0.0 && product * (1.0 + r2) <= limit * along_c * along_c ? 1.0 : 0.0;
}

float ism_visibility(int index, vec3 d, float dist, vec3 n, vec3 nx, vec3 x) {
    return ism_visibility_at(ism_tile_code(index), ism_basis_scale(n), d, dist, n, nx, x);
}
