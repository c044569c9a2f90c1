// The viewer's image for the window (compute): the display image (RGBA8, tone-mapped and
// sRGB-encoded already, so the bytes are copied, not converted), or two of them split at
// u_split (direct on the left, with GI on the right) with a thin divider, into the
// viewer's own RGBA8 image, which a framebuffer blit then copies to the window. A
// full-screen draw would go through the raster output, which on data-centre GPUs costs
// by the byte (8 MB a 1080p frame); compute writes and the blit do not.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rgba8, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_left;
uniform sampler2D u_right;
uniform float u_split;  // in [0, 1]: the divider's x; 0 shows u_right alone
void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_out);
    if (any(greaterThanEqual(px, size))) return;
    float divider = u_split * float(size.x);
    vec4 c;
    if (u_split > 0.0 && abs(float(px.x) + 0.5 - divider) < 1.0) c = vec4(1.0);
    else if (float(px.x) + 0.5 < divider) c = texelFetch(u_left, px, 0);
    else c = texelFetch(u_right, px, 0);
    imageStore(u_out, px, vec4(c.rgb, 1.0));
}
#endif
