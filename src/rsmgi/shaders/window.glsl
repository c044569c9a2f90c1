// The viewer's window: the display image (RGBA8, tone-mapped and sRGB-encoded already, so
// the bytes are copied, not converted), or two of them split at u_split (direct on the
// left, with GI on the right) with a thin divider, drawn into the window's framebuffer
// but where the panel covers it: as triangles over at most four rectangles (uncovered()
// in viewer/app.py). On the H100 a draw of the whole window costs 0.149 ms at 1080p, a
// framebuffer blit 0.171 (the raster output's bytes either way), and each blit or draw
// call about 7 or 1 µs more: so one draw of the rectangles, not a blit each
// (bench/experiments/blit_scissor.py).
#include "common.glsl"

#if defined VERTEX_SHADER
uniform vec4 u_rects[4];  // (x, y, w, h) in window pixels from the bottom left
uniform vec2 u_window;     // the window's size in pixels
void main() {
    vec4 r = u_rects[gl_VertexID / 6];
    int c = gl_VertexID % 6;  // two triangles a rectangle: corners (0 1 2) and (2 1 3)
    vec2 corner = vec2(c == 1 || c == 4 || c == 5 ? 1.0 : 0.0, c == 2 || c == 3 || c == 5 ? 1.0 : 0.0);
    vec2 p = (r.xy + corner * r.zw) / u_window;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
#endif

#if defined FRAGMENT_SHADER
uniform sampler2D u_left;
uniform sampler2D u_right;
uniform float u_split;  // in [0, 1]: the divider's x; 0 shows u_right alone
out vec4 colour;
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    float divider = u_split * float(textureSize(u_right, 0).x);
    vec4 c;
    if (u_split > 0.0 && abs(float(px.x) + 0.5 - divider) < 1.0) c = vec4(1.0);
    else if (float(px.x) + 0.5 < divider) c = texelFetch(u_left, px, 0);
    else c = texelFetch(u_right, px, 0);
    colour = vec4(c.rgb, 1.0);
}
#endif
