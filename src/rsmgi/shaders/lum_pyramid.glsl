// The pyramid for importance sampling: level 0 holds each RSM texel's largest flux
// channel, every level above the sum of the 2x2 texels below it (sums, not means, so the
// top texel is the total).
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = PYRAMID_GROUP, local_size_y = PYRAMID_GROUP) in;
layout(r32f, binding = OUT_IMAGE) writeonly uniform image2D u_dst;
uniform sampler2D u_src;       // the RSM flux (level 0) or the pyramid itself
uniform sampler2D u_src_normal;
uniform int u_src_level;       // -1: build level 0 from the flux
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(u_dst)))) return;
    float v;
    if (u_src_level < 0) {
        bool seen = texelFetch(u_src_normal, p, 0).w != 0.0;
        // The largest channel, not the luminance: a saturated blue surface then gets as many
        // VPLs as its blue flux needs (by luminance, spheres' blue indirect read +16% at 256).
        vec3 flux = max(texelFetch(u_src, p, 0).rgb, vec3(0.0));
        v = seen ? max(flux.r, max(flux.g, flux.b)) : 0.0;
    } else {
        ivec2 c = p * 2;
        v = texelFetch(u_src, c, u_src_level).r + texelFetch(u_src, c + ivec2(1, 0), u_src_level).r
          + texelFetch(u_src, c + ivec2(0, 1), u_src_level).r
          + texelFetch(u_src, c + ivec2(1, 1), u_src_level).r;
    }
    imageStore(u_dst, p, vec4(v));
}
#endif
