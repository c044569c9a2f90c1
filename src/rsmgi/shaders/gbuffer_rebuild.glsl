// Visibility buffer (compute): the G-buffer of gbuffer.glsl rebuilt from each pixel's
// triangle id. The pixel's camera ray meets the triangle's world-space plane at the
// point the rasterizer interpolated to; its barycentrics interpolate the vertex normals;
// the facet normal is the triangle's own. The same textures and conventions as the full
// G-buffer: position.w = 1 + packed facet normal (0 = nothing), normals facing the
// camera's side on two-sided surfaces, albedo = factor × the material texture's colour,
// normal.w = roughness and albedo.a = metallic (gbuffer.glsl).
//
// COMPUTE_RASTER 0: ids, depth and base colour texels come from the hardware rasterizer
// (visibility.glsl). 1: ids and depth from the compute rasterizer's buffer (raster.glsl),
// and the base colour texture is sampled here, from the scene's texture array, with the
// derivatives of the triangle's uvs across one pixel (what the rasterizer's quads take).
// Metallic-roughness textures are sampled here on both paths, from the same array.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_position;
layout(rgba16f, binding = OUT_IMAGE_2) writeonly uniform image2D u_normal;
layout(rgba16f, binding = OUT_IMAGE_3) writeonly uniform image2D u_albedo_out;
#include "mesh_table.glsl"
uniform sampler2DArray u_texture_array;  // linear, layer 0 white (geometry.py texture_array)
#if COMPUTE_RASTER
#include "raster_buffer.glsl"
#else
uniform usampler2D u_ids;
uniform sampler2D u_depth;  // the raster's depth: 1 where nothing was drawn (ids stale)
uniform sampler2D u_texel;  // the raster pass's sRGB8 texture colour (decoded on fetch)
#endif
uniform mat3 u_ray_matrix;  // (ndc, 1) → the world ray's direction (CameraSetup.ray_matrix)
uniform vec3 u_eye;

// The camera ray through `pixel` (a position in pixels) meets the plane of p0 p1 p2 at
// eye + t·dir = p0 + u e1 + v e2: (u, v, t), by Cramer's rule.
vec3 ray_barycentrics(vec2 pixel, vec2 size, vec3 p0, vec3 p1, vec3 p2, out vec3 dir) {
    dir = u_ray_matrix * vec3(pixel / size * 2.0 - 1.0, 1.0);
    vec3 e1 = p1 - p0, e2 = p2 - p0, s = u_eye - p0;
    vec3 q = cross(dir, e2);
    float inv = 1.0 / dot(q, e1);
    vec3 r = cross(s, e1);
    return vec3(dot(s, q), dot(dir, r), dot(e2, r)) * inv;
}

// The triangle's uv at `px` and its derivatives across one pixel (uv_grad.xy: along x).
vec2 pixel_uv(ivec2 px, vec2 size, vec3 p0, vec3 p1, vec3 p2, uvec3 vi, vec2 bary,
              out vec4 uv_grad) {
    vec2 t0 = vertex_uv(vi.x), t1 = vertex_uv(vi.y), t2 = vertex_uv(vi.z);
    vec3 dir;
    vec3 dx = ray_barycentrics(vec2(px) + vec2(1.5, 0.5), size, p0, p1, p2, dir);
    vec3 dy = ray_barycentrics(vec2(px) + vec2(0.5, 1.5), size, p0, p1, p2, dir);
    uv_grad.xy = (dx.x - bary.x) * (t1 - t0) + (dx.y - bary.y) * (t2 - t0);
    uv_grad.zw = (dy.x - bary.x) * (t1 - t0) + (dy.y - bary.y) * (t2 - t0);
    return t0 + bary.x * (t1 - t0) + bary.y * (t2 - t0);
}

void store_empty(ivec2 px) {
    imageStore(u_position, px, vec4(0.0));
    imageStore(u_normal, px, vec4(0.0));
    imageStore(u_albedo_out, px, vec4(0.0));
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_position);
    if (any(greaterThanEqual(px, size))) return;
#if COMPUTE_RASTER
    uvec2 hit = raster_hit(px, size);
    if (hit.y == RASTER_EMPTY || hit.x == RASTER_EMPTY) { store_empty(px); return; }
    uint id = hit.x;
#else
    uint id = texelFetch(u_ids, px, 0).r;
    if (texelFetch(u_depth, px, 0).r >= 1.0 || id == 0u) { store_empty(px); return; }
#endif
    bool back = (id & BACK_FACE_BIT) != 0u;
    uint tri = (id & ~BACK_FACE_BIT) - 1u;
    MeshRecord m = meshes[mesh_of(tri)];
    uvec3 vi = triangle_vertices(m, tri);
    vec3 p0 = (m.model * vec4(vertex_vec3(vi.x, 0), 1.0)).xyz;
    vec3 p1 = (m.model * vec4(vertex_vec3(vi.y, 0), 1.0)).xyz;
    vec3 p2 = (m.model * vec4(vertex_vec3(vi.z, 0), 1.0)).xyz;
    vec3 dir;
    vec3 uvt = ray_barycentrics(vec2(px) + 0.5, vec2(size), p0, p1, p2, dir);
    float u = uvt.x, v = uvt.y;
    vec3 position = u_eye + uvt.z * dir;
    mat3 nm = mat3(m.normal_matrix);
    vec3 n = normalize(nm * ((1.0 - u - v) * vertex_vec3(vi.x, 3) + u * vertex_vec3(vi.y, 3)
                             + v * vertex_vec3(vi.z, 3)));
    vec3 e1 = p1 - p0, e2 = p2 - p0;
    vec3 facet = normalize(cross(e1, e2));
    if (dot(facet, n) < 0.0) facet = -facet;  // as facet_normal(): on the normal's side
    vec4 uv_grad = vec4(0.0);
    vec2 uv = vec2(0.0);
    if (COMPUTE_RASTER != 0 || m.lobe.z > 0.0)
        uv = pixel_uv(px, vec2(size), p0, p1, p2, vi, vec2(u, v), uv_grad);
#if COMPUTE_RASTER
    vec3 texel = textureGrad(u_texture_array, vec3(uv, m.albedo.w), uv_grad.xy, uv_grad.zw).rgb;
#else
    vec3 texel = texelFetch(u_texel, px, 0).rgb;
#endif
    vec2 lobe = m.lobe.xy;  // × the metallic-roughness texture's G, B, as material.glsl
    if (m.lobe.z > 0.0)
        lobe *= textureGrad(u_texture_array, vec3(uv, m.lobe.z), uv_grad.xy, uv_grad.zw).gb;
    vec3 albedo = m.albedo.rgb * texel;
    if (back) {  // as gbuffer.glsl: two-sided surfaces turn round, one-sided ones are black
        if ((m.bases.w & MESH_TWO_SIDED) != 0u) n = -n; else albedo = vec3(0.0);
        facet = -facet;
    }
    imageStore(u_position, px, vec4(position, 1.0 + pack_unit(facet)));
    imageStore(u_normal, px, vec4(n, lobe.x));
    imageStore(u_albedo_out, px, vec4(albedo, lobe.y));
}
#endif
