// Imperfect shadow maps, step 2 with the rasterizer instead of compute atomics
// (`--ism-splat raster`): one GL point per (VPL, point) pair, sized to the same footprint
// as ism_splat.glsl, into an R32F atlas with MIN blending (the nearest distance wins).
// Fragments outside the VPL's own tile are discarded, so maps never mix.
#include "common.glsl"
#include "vpl.glsl"
#include "ism.glsl"

#if defined VERTEX_SHADER
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(std430, binding = 2) readonly buffer WorldPoints { vec4 world_points[]; };
uniform int u_pool;
uniform int u_stride;
uniform int u_map_size;
uniform int u_tiles_x;
uniform vec2 u_atlas_size;
uniform float u_point_radius;
const int MAX_FOOTPRINT = 3;
out float v_dist;
flat out ivec4 v_tile;  // x0, y0, x1, y1 in pixels

uint hash(uint v) {
    v ^= v >> 16; v *= 0x7feb352du; v ^= v >> 15; v *= 0x846ca68bu; v ^= v >> 16;
    return v;
}

void main() {
    int j = gl_VertexID, i = gl_InstanceID;
    Vpl v = vpls[i];
    gl_PointSize = 1.0;
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: nothing drawn
    v_dist = 0.0;
    ivec2 tile = ivec2(i % u_tiles_x, i / u_tiles_x) * u_map_size;
    v_tile = ivec4(tile, tile + u_map_size);
    if (v.flux.r + v.flux.g + v.flux.b <= 0.0) return;
    int k = int((hash(uint(i)) + uint(j) * uint(u_stride)) % uint(u_pool));
    vec3 d = world_points[2 * k].xyz - v.position.xyz;
    vec3 point_normal = world_points[2 * k + 1].xyz;
    float dist = length(d);
    vec3 n = v.normal.xyz, t, b;
    float z = dot(d, n);
    if (z <= 0.0 || dist <= 0.0) return;
    ism_basis(n, t, b);
    vec3 local = vec3(dot(d, t), dot(d, b), z) / dist;
    float facing = abs(dot(point_normal, d)) / dist;
    float texels = facing * u_point_radius / dist * float(u_map_size) * 0.5 / (1.0 + local.z);
    int f = min(int(texels + 0.5), MAX_FOOTPRINT);
    vec2 centre = vec2(ism_texel(i, local, u_map_size, u_tiles_x)) + 0.5;
    gl_Position = vec4(centre / u_atlas_size * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = float(2 * f + 1);
    v_dist = dist;
}
#endif

#if defined FRAGMENT_SHADER
in float v_dist;
flat in ivec4 v_tile;
out float out_dist;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (any(lessThan(p, v_tile.xy)) || any(greaterThanEqual(p, v_tile.zw))) discard;
    out_dist = v_dist;
}
#endif
