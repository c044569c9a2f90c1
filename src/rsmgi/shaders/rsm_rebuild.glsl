// The RSM from the compute rasterizer (`--raster compute`): each texel of one light
// view's tile rebuilt from the triangle that raster.glsl found there, with what rsm.glsl
// writes: position and the light's distance, normal and texel area, flux and the packed
// facet normal. Compiled after the light's module (lights/*.glsl); not for modules with
// their own projection (LIGHT_CLIP), which keep the raster RSM.
//
// The texel's point is the triangle's point at the texel centre's perspective-correct
// barycentrics, from the edge functions of its clip-space vertices (raster.glsl), so no
// ray is needed: the same for perspective and orthographic views.
#include "common.glsl"
#include "rsm_texel.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_position;
layout(rgba32f, binding = OUT_IMAGE_2) writeonly uniform image2D u_normal;
layout(rgba32f, binding = OUT_IMAGE_3) writeonly uniform image2D u_flux;
#if GLOSSY
#include "brdf.glsl"
layout(rgba32f, binding = OUT_IMAGE_4) writeonly uniform image2D u_incident;  // as rsm.glsl
layout(r32f, binding = OUT_IMAGE_5) writeonly uniform image2D u_lobe;
#endif
#include "mesh_table.glsl"
#include "raster_buffer.glsl"
uniform sampler2DArray u_texture_array;  // linear, layer 0 white (geometry.py texture_array)
// The dispatch's views, one per z of the work groups: a light's views (and idle tiles).
uniform mat4 u_view_projs[RASTER_MAX_VIEWS];
uniform vec2 u_tiles[RASTER_MAX_VIEWS];  // their tile origins in the atlas (texels)
uniform float u_tile_size;  // RSM size of one view

// Perspective-correct barycentrics of the point of clip-space triangle c at `ndc`.
vec3 clip_barycentrics(vec4 c[3], vec2 ndc) {
    vec3 p = vec3(ndc, 1.0);
    vec3 e = vec3(dot(cross(c[1].xyw, c[2].xyw), p), dot(cross(c[2].xyw, c[0].xyw), p),
                  dot(cross(c[0].xyw, c[1].xyw), p));
    return e / (e.x + e.y + e.z);
}

void main() {
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
    int s = int(u_tile_size);
    if (any(greaterThanEqual(texel, ivec2(s)))) return;
    uint view = gl_WorkGroupID.z;
    ivec2 at = ivec2(u_tiles[view]) + texel;
    uvec2 hit = raster_hit(at, imageSize(u_position));
    if (hit.y == RASTER_EMPTY || hit.x == RASTER_EMPTY) {  // as the raster RSM's clear: empty tiles reflect nothing
        imageStore(u_position, at, vec4(0.0));
        imageStore(u_normal, at, vec4(0.0));
        imageStore(u_flux, at, vec4(0.0));
#if GLOSSY
        imageStore(u_incident, at, vec4(0.0));
        imageStore(u_lobe, at, vec4(0.0));
#endif
        return;
    }
    bool back = (hit.x & BACK_FACE_BIT) != 0u;
    uint tri = (hit.x & ~BACK_FACE_BIT) - 1u;
    MeshRecord m = meshes[mesh_of(tri)];
    uvec3 vi = triangle_vertices(m, tri);
    vec3 w[3];
    vec4 c[3];
    for (int k = 0; k < 3; ++k) {
        w[k] = (m.model * vec4(vertex_vec3(vi[k], 0), 1.0)).xyz;
        c[k] = u_view_projs[view] * vec4(w[k], 1.0);
    }
    vec2 ndc = (vec2(texel) + 0.5) / u_tile_size * 2.0 - 1.0;
    vec3 b = clip_barycentrics(c, ndc);
    vec3 p = b.x * w[0] + b.y * w[1] + b.z * w[2];
    vec3 n = normalize(mat3(m.normal_matrix) * (b.x * vertex_vec3(vi.x, 3)
                       + b.y * vertex_vec3(vi.y, 3) + b.z * vertex_vec3(vi.z, 3)));
    vec3 facet = normalize(cross(w[1] - w[0], w[2] - w[0]));
    if (dot(facet, n) < 0.0) facet = -facet;  // as facet_normal(): on the normal's side
    // The texture at the texel, with the uv derivatives across one texel.
    vec2 t0 = vertex_uv(vi.x), t1 = vertex_uv(vi.y), t2 = vertex_uv(vi.z);
    vec2 uv = b.x * t0 + b.y * t1 + b.z * t2;
    float step = 2.0 / u_tile_size;
    vec3 bx = clip_barycentrics(c, ndc + vec2(step, 0.0)) - b;
    vec3 by = clip_barycentrics(c, ndc + vec2(0.0, step)) - b;
    vec2 uv_dx = bx.x * t0 + bx.y * t1 + bx.z * t2, uv_dy = by.x * t0 + by.y * t1 + by.z * t2;
    vec3 albedo = m.albedo.rgb * textureGrad(u_texture_array, vec3(uv, m.albedo.w), uv_dx,
                                             uv_dy).rgb;
    vec3 incident = rsm_incident(p, ndc);  // watts arriving, power-scaled
    // The light sees this face from behind: a one-sided surface reflects nothing there.
    if (back) {
        if ((m.bases.w & MESH_TWO_SIDED) != 0u) n = -n; else incident = vec3(0.0);
    }
    imageStore(u_position, at, vec4(p, light_distance(p)));
    imageStore(u_normal, at, vec4(n, texel_area(p, n, ndc)));
    imageStore(u_flux, at, vec4(incident * albedo, pack_unit(facet)));
#if GLOSSY
    imageStore(u_incident, at, vec4(incident, pack_unit(light_toward(p))));
    vec2 lobe = m.lobe.xy;  // × the metallic-roughness texture's G, B, as material.glsl
    if (m.lobe.z > 0.0) lobe *= textureGrad(u_texture_array, vec3(uv, m.lobe.z), uv_dx, uv_dy).gb;
    imageStore(u_lobe, at, vec4(pack_lobe(lobe.x, lobe.y)));
#endif
}
#endif
