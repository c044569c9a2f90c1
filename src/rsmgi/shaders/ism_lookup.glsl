// Visibility of point x from VPL `index` at y with normal n, from its imperfect shadow
// map: 1 if x is no farther than the map's depth in that direction (with a bias).
uniform sampler2D u_ism;
uniform int u_ism_map_size;
uniform int u_ism_tiles_x;
uniform float u_ism_bias_rel;   // relative depth bias
uniform float u_ism_bias_abs;   // absolute depth bias (m), about the point spacing

float ism_visibility(int index, vec3 d, float dist, vec3 n) {
    vec3 t, b;
    ism_basis(n, t, b);
    vec3 local = vec3(dot(d, t), dot(d, b), dot(d, n)) / dist;
    float stored = texelFetch(u_ism, ism_texel(index, local, u_ism_map_size, u_ism_tiles_x), 0).r;
    return stored < 0.0 || dist <= stored * (1.0 + u_ism_bias_rel) + u_ism_bias_abs ? 1.0 : 0.0;
}
