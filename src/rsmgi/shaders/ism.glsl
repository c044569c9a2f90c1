// Imperfect shadow maps (Ritschel et al. 2008): one small paraboloid depth map per VPL,
// packed into an atlas, made by splatting scene points and closed by pull-push.
// The paraboloid of a VPL with normal n maps a unit direction w of its hemisphere to
// uv = (w·t, w·b) / (1 + w·n) in the unit disc; the map stores the distance to the
// nearest point in that direction.

// Orthonormal basis from a unit normal (Duff et al. 2017), the same in every pass.
// ism_basis_scale(n) is its one reciprocal, which the gathers stage with each VPL.
float ism_basis_scale(vec3 n) { return -1.0 / ((n.z >= 0.0 ? 1.0 : -1.0) + n.z); }

void ism_basis_scaled(vec3 n, float a, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}

void ism_basis(vec3 n, out vec3 t, out vec3 b) { ism_basis_scaled(n, ism_basis_scale(n), t, b); }

// Unit direction (in the VPL's frame, z along its normal, z ≥ 0) -> [0, 1]² map coordinates.
vec2 paraboloid_encode(vec3 local) {
    return local.xy / (1.0 + max(local.z, 0.0)) * 0.5 + 0.5;
}

// [0, 1]² map coordinates -> unit direction in the VPL's frame.
vec3 paraboloid_decode(vec2 st) {
    vec2 uv = st * 2.0 - 1.0;
    float r2 = dot(uv, uv);
    return vec3(2.0 * uv, 1.0 - r2) / (1.0 + r2);
}

// The first texel of VPL `index`'s map in the atlas (maps of map_size², tiles_x a row).
ivec2 ism_tile(int index, int map_size, int tiles_x) {
    return ivec2(index % tiles_x, index / tiles_x) * map_size;
}

// The direction (in the VPL's frame) through the centre of texel q of the map at `tile`.
vec3 ism_texel_direction(ivec2 q, ivec2 tile, int map_size) {
    return paraboloid_decode((vec2(q - tile) + 0.5) / float(map_size));
}

// The texel at map coordinates st ([0, 1]²) of the map whose first texel is `tile`.
ivec2 ism_texel_in(ivec2 tile, vec2 st, int map_size) {
    ivec2 t = ivec2(st * float(map_size));
    return tile + clamp(t, ivec2(0), ivec2(map_size - 1));
}

// The texel of VPL `index`'s map at map coordinates st ([0, 1]², paraboloid_encode's).
ivec2 ism_texel_at(int index, vec2 st, int map_size, int tiles_x) {
    return ism_texel_in(ism_tile(index, map_size, tiles_x), st, map_size);
}

// The texel of VPL `index`'s map that direction `local` falls into.
ivec2 ism_texel(int index, vec3 local, int map_size, int tiles_x) {
    return ism_texel_at(index, paraboloid_encode(local), map_size, tiles_x);
}
