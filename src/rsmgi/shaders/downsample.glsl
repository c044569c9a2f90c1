// Half-resolution G-buffer for `--indirect-scale 0.5`: each half-res pixel takes the
// top-left full-res pixel of its 2×2 block (a real surface point, never an average),
// with its depth so that the splat modes keep their depth test.
#include "common.glsl"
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
