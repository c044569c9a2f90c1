// Half-resolution G-buffer for `--indirect-scale 0.5`: each half-res pixel takes the
// full-res pixel 2j of its 2×2 block j (a real surface point, never an average),
// drawn with its depth so that the splat modes keep their depth test, or (the gathers,
// which need no depth) by a compute pass: the same texels. With PREFER_GLOSSY (compute;
// --glossy-scale 0.5, where glossy receivers take all their VPL light from half
// resolution) a block's first lit glossy pixel instead, where it has one: the upsample
// reads each pixel's own block, so no glossy pixel is left without a glossy sample (one
// pixel wide, it otherwise went black every other column).
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
uniform sampler2D u_position;
uniform sampler2D u_normal;
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_out_position;
layout(rgba16f, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_normal;
#if ALBEDO
uniform sampler2D u_albedo;
layout(rgba16f, binding = OUT_IMAGE_3) writeonly uniform image2D u_out_albedo;
#endif
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(u_out_position)))) return;
    ivec2 src = p * 2;
#if PREFER_GLOSSY
    ivec2 size = textureSize(u_position, 0);
    for (int i = 0; i < 4; ++i) {  // the first in reading order; the normal's w first
        ivec2 q = min(p * 2 + ivec2(i & 1, i >> 1), size - 1);
        if (texelFetch(u_normal, q, 0).w >= 0.0 && texelFetch(u_position, q, 0).w != 0.0) {
            src = q;
            break;
        }
    }
#endif
    imageStore(u_out_position, p, texelFetch(u_position, src, 0));
    imageStore(u_out_normal, p, texelFetch(u_normal, src, 0));
#if ALBEDO
    imageStore(u_out_albedo, p, texelFetch(u_albedo, src, 0));
#endif
}
#endif

#include "fullscreen.glsl"

#if defined FRAGMENT_SHADER
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform sampler2D u_depth;
layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
#if ALBEDO  // for the glossy part at half resolution (glossy.glsl)
uniform sampler2D u_albedo;
layout(location = 2) out vec4 out_albedo;
#endif
void main() {
    ivec2 src = ivec2(gl_FragCoord.xy) * 2;
    out_position = texelFetch(u_position, src, 0);
    out_normal = texelFetch(u_normal, src, 0);
#if ALBEDO
    out_albedo = texelFetch(u_albedo, src, 0);
#endif
    gl_FragDepth = texelFetch(u_depth, src, 0).r;
}
#endif
