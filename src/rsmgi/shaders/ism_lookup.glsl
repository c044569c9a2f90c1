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

// The origin of VPL `index`'s map in the atlas, as a float that the gathers stage with
// the VPL (tiles as tx + 4096·ty, exact below 2^24): the two integer divisions that find
// it then run once per staged VPL instead of once a pair.
float ism_tile_code(int index) {
    return float(index % u_ism_tiles_x + (index / u_ism_tiles_x) * ISM_TILE_CODE);
}

// d: from the VPL to x, of length dist. The paraboloid's uv = (d·t, d·b) / (|d| + d·n) is
// paraboloid_encode of d/|d|, with one reciprocal and no normalisation.
// basis_scale: ism_basis_scale(n), which a gather stages with the VPL.
float ism_visibility_at(float tile_code, float basis_scale, vec3 d, float dist, vec3 n,
                        vec3 nx) {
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
    if (dist <= limit) return 1.0;
    if (!(exact ? u_ism_exact_plane : u_ism_receiver_plane)) return 0.0;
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
    return product > 0.0 && product * (1.0 + r2) <= limit * along_c * along_c ? 1.0 : 0.0;
}

float ism_visibility(int index, vec3 d, float dist, vec3 n, vec3 nx) {
    return ism_visibility_at(ism_tile_code(index), ism_basis_scale(n), d, dist, n, nx);
}
