// The compute rasterizer's depth as a depth texture, for the passes that need a depth
// attachment (light-volume splats, the VPL overlay, the half-resolution G-buffer), drawn
// only when one of them asks: raster output costs by the byte on data-centre GPUs.
#include "common.glsl"

#if defined VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#if defined FRAGMENT_SHADER
#include "raster_buffer.glsl"
uniform ivec2 u_size;

void main() {
    uvec2 hit = raster_hit(ivec2(gl_FragCoord.xy), u_size);
    gl_FragDepth = hit.y == RASTER_EMPTY ? 1.0 : uintBitsToFloat(hit.y);
}
#endif
