// The compact G-buffer that the interleaved gather and its filter read (passes/compact.py):
// per pixel, its distance along the camera ray through the pixel's centre and its normal
// (pack_unit), 8 bytes against position's and normal's 24. Stored de-interleaved: the
// pixels of VPL subset (x mod K, y mod K) form one contiguous block, so a gather work
// group, which shades one subset, reads contiguous memory instead of every K-th texel.
// Included by gather.glsl, gather_filter.glsl (COMPACT 1) and the compact pass.
#include "common.glsl"
uniform mat3 u_ray_matrix;  // (ndc, 1) → the world ray's direction (CameraSetup.ray_matrix)
uniform vec3 u_eye;
uniform ivec2 u_size;      // the full image's size (the texture is padded to K multiples)
uniform ivec2 u_sub_size;  // one subset's block: ceil(size / K)

ivec2 compact_texel(ivec2 px) { return (px % COMPACT_K) * u_sub_size + px / COMPACT_K; }

// The unit camera ray through pixel px's centre.
vec3 camera_ray(ivec2 px) {
    vec2 ndc = (vec2(px) + 0.5) / vec2(u_size) * 2.0 - 1.0;
    return normalize(u_ray_matrix * vec3(ndc, 1.0));
}

#if !defined COMPACT_WRITES
uniform sampler2D u_compact;

// Pixel px's (position, 1) and normal, or w = 0 where it sees nothing.
vec4 compact_position(ivec2 px, out vec3 normal) {
    vec2 g = texelFetch(u_compact, compact_texel(px), 0).xy;
    normal = g.x > 0.0 ? unpack_unit(g.y) : vec3(0.0);
    return g.x > 0.0 ? vec4(u_eye + g.x * camera_ray(px), 1.0) : vec4(0.0);
}
#endif

#if defined COMPUTE_SHADER && defined COMPACT_WRITES
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rg32f, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_position;
uniform sampler2D u_normal;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, u_size))) return;
    vec4 p = texelFetch(u_position, px, 0);
    vec2 g = vec2(0.0);
    if (p.w != 0.0) g = vec2(max(dot(p.xyz - u_eye, camera_ray(px)), 1e-30),
                             pack_unit(texelFetch(u_normal, px, 0).xyz));
    imageStore(u_out, compact_texel(px), vec4(g, 0.0, 0.0));
}
#endif
