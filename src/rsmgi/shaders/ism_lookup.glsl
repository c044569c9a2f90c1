// Visibility of point x (normal nx) from VPL `index` at y with normal n, from its imperfect
// shadow map: 1 if x is no farther than the map's depth in that direction (with a bias).
uniform sampler2D u_ism;
uniform int u_ism_map_size;
uniform int u_ism_tiles_x;
uniform float u_ism_bias_rel;   // relative depth bias
uniform float u_ism_bias_abs;   // absolute depth bias (m), about the point spacing
uniform bool u_ism_receiver_plane;  // compare at the texel's centre (--ism-quality fine)

// The origin of VPL `index`'s map in the atlas, as a float that the gathers stage with
// the VPL (tiles as tx + 4096·ty, exact below 2^24): the two integer divisions that find
// it then run once per staged VPL instead of once a pair.
float ism_tile_code(int index) {
    return float(index % u_ism_tiles_x + (index / u_ism_tiles_x) * ISM_TILE_CODE);
}

// What a lookup needs of one VPL's map, worked out once per staged VPL (the gathers look
// PIXELS pixels up against each): its origin in the atlas, its paraboloid's basis (t, b, n).
struct IsmMap {
    ivec2 tile;
    vec3 t, b, n;
};

// tile_code: ism_tile_code of the VPL; basis_scale: ism_basis_scale(n), which a gather
// stages with the VPL.
IsmMap ism_map(float tile_code, float basis_scale, vec3 n) {
    IsmMap m;
    uint code = uint(tile_code);
    m.tile = ivec2(code % uint(ISM_TILE_CODE), code / uint(ISM_TILE_CODE)) * u_ism_map_size;
    ism_basis_scaled(n, basis_scale, m.t, m.b);
    m.n = n;
    return m;
}

// d: from the VPL to x, of length dist. The paraboloid's uv = (d·t, d·b) / (|d| + d·n) is
// paraboloid_encode of d/|d|, with one reciprocal and no normalisation.
float ism_visible(IsmMap m, vec3 d, float dist, vec3 nx) {
    vec2 uv = vec2(dot(d, m.t), dot(d, m.b)) / (dist + max(dot(d, m.n), 0.0));
    ivec2 texel = ism_texel_in(m.tile, uv * 0.5 + 0.5, u_ism_map_size);
    float stored = texelFetch(u_ism, texel, 0).r;
    if (stored < 0.0) return 1.0;
    float depth = dist;
    if (u_ism_receiver_plane) {
        // Far points mark a texel where they cover its centre (ism_splat_common.glsl), so
        // the map holds the depth along the centre's ray, and on a slanted receiver that
        // differs from x's own by up to the texel's depth spread: what the relative bias
        // otherwise absorbs. Where x's tangent plane meets the centre's ray nearer than x,
        // compare that depth instead (adaptive depth bias, Dou et al. 2014): a surface
        // no longer shadows itself, and the biases can be small enough for thin occluders.
        // Where the plane meets it farther, x's own distance is kept, so this only lights.
        vec3 c = ism_texel_direction(texel, m.tile, u_ism_map_size);
        float along_x = dot(nx, d), along_c = dot(nx, c.x * m.t + c.y * m.b + c.z * m.n) * dist;
        if (along_x * along_c > 0.0) depth = min(dist, dist * along_x / along_c);
    }
    return depth <= stored * (1.0 + u_ism_bias_rel) + u_ism_bias_abs ? 1.0 : 0.0;
}

float ism_visibility(int index, vec3 d, float dist, vec3 n, vec3 nx) {
    return ism_visible(ism_map(ism_tile_code(index), ism_basis_scale(n), n), d, dist, nx);
}
