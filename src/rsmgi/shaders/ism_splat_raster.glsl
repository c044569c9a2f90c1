// Imperfect shadow maps, step 2 with the rasterizer instead of compute atomics
// (`--ism-splat raster`): one GL point per (VPL, point) pair, sized to the same footprint
// as ism_splat.glsl, into an R32F atlas with MIN blending (the nearest distance wins).
// Fragments outside the VPL's own tile are discarded, so maps never mix.
#include "common.glsl"
#include "vpl.glsl"
#include "ism.glsl"

#if defined VERTEX_SHADER
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(std430, binding = ISM_WORLD_POINTS_BINDING) readonly buffer WorldPoints { vec4 world_points[]; };
uniform vec2 u_atlas_size;
#include "ism_splat_common.glsl"
out float v_dist;
flat out ivec4 v_tile;  // x0, y0, x1, y1 in pixels
flat out vec4 v_disc;   // the point's direction in the VPL's frame, ism_covers' cosine

void main() {
    int i = gl_InstanceID;
    ivec2 tile = ism_tile(i, u_map_size, u_tiles_x);
    v_tile = ivec4(tile, tile + u_map_size);
    ivec2 centre;
    int f;
    vec3 local;
    float cos_reach;
    bool hit = ism_splat_target(ism_vpl(i), gl_VertexID, centre, f, v_dist, local, cos_reach);
    v_disc = vec4(local, cos_reach);
    if (!hit) {
        gl_PointSize = 1.0;
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: nothing drawn
        return;
    }
    gl_Position = vec4((vec2(centre) + 0.5) / u_atlas_size * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = float(2 * f + 1);
}
#endif

#if defined FRAGMENT_SHADER
in float v_dist;
flat in ivec4 v_tile;
flat in vec4 v_disc;
uniform int u_map_size;
out float out_dist;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (any(lessThan(p, v_tile.xy)) || any(greaterThanEqual(p, v_tile.zw))) discard;
    if (v_disc.w >= -0.5) {  // as ism_covers (ism_splat_common.glsl)
        vec3 dir = ism_texel_direction(p, v_tile.xy, u_map_size);
        if (dot(dir, v_disc.xyz) < v_disc.w) discard;
    }
    out_dist = v_dist;
}
#endif
