// The pyramid for importance sampling: level 0 holds each RSM texel's largest flux
// channel, every level above the sum of the 2x2 texels below it (sums, not means, so the
// top texel is the total). One dispatch writes PYRAMID_LEVELS levels, b = u_src_level + 1
// and up: each thread makes its 2x2 texels of level b from u_src, the levels above them
// come from shared memory. A 512² atlas takes 2 dispatches, not 10: each dispatch is a
// wait on the one before. Every sum adds its 2x2 in the same order (x first, then y), so
// the pyramid is the same to the bit as one level a dispatch.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = PYRAMID_GROUP, local_size_y = PYRAMID_GROUP) in;
layout(r32f, binding = OUT_IMAGE) writeonly uniform image2D u_dst[PYRAMID_LEVELS];  // b, b+1, ...
uniform sampler2D u_src;       // the RSM flux (b = 0) or the pyramid itself
uniform sampler2D u_src_normal;
uniform int u_src_level;       // -1: build level 0 from the flux
uniform int u_size;            // level b's side
uniform int u_levels;          // levels of the chain from b up, at most PYRAMID_LEVELS
shared float s_sum[PYRAMID_GROUP][PYRAMID_GROUP];

float level_b(ivec2 p) {
    if (u_src_level < 0) {
        bool seen = texelFetch(u_src_normal, p, 0).w != 0.0;
        // The largest channel, not the luminance: a saturated blue surface then gets as many
        // VPLs as its blue flux needs (by luminance, spheres' blue indirect read +16% at 256).
        vec3 flux = max(texelFetch(u_src, p, 0).rgb, vec3(0.0));
        return seen ? max(flux.r, max(flux.g, flux.b)) : 0.0;
    }
    ivec2 c = p * 2;
    return texelFetch(u_src, c, u_src_level).r + texelFetch(u_src, c + ivec2(1, 0), u_src_level).r
         + texelFetch(u_src, c + ivec2(0, 1), u_src_level).r
         + texelFetch(u_src, c + ivec2(1, 1), u_src_level).r;
}

void main() {
    ivec2 l = ivec2(gl_LocalInvocationID.xy);
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);  // this thread's texel of level b + 1
    float v = 0.0;  // 0 + a is a: the sum is the one-level-a-dispatch sum, bit for bit
    for (int i = 0; i < 4; ++i) {
        ivec2 p = 2 * q + ivec2(i & 1, i >> 1);
        bool inside = all(lessThan(p, ivec2(u_size)));
        float t = inside ? level_b(p) : 0.0;
        if (inside) imageStore(u_dst[0], p, vec4(t));
        v += t;
    }
    for (int k = 1; k < PYRAMID_LEVELS; ++k) {
        int side = PYRAMID_GROUP >> (k - 1);  // the group's texels of level b + k, a side
        bool mine = all(lessThan(l, ivec2(side)));
        if (k > 1) {
            barrier();  // s_sum holds level b + k - 1
            ivec2 c = 2 * l;
            if (mine) v = s_sum[c.y][c.x] + s_sum[c.y][c.x + 1] + s_sum[c.y + 1][c.x]
                        + s_sum[c.y + 1][c.x + 1];
            barrier();
        }
        ivec2 p = ivec2(gl_WorkGroupID.xy) * side + l;
        if (mine && k < u_levels && all(lessThan(p, ivec2(u_size >> k))))
            imageStore(u_dst[k], p, vec4(v));
        if (mine) s_sum[l.y][l.x] = v;
    }
}
#endif
