// Display transform: exposure, a filmic curve and sRGB for radiance; sRGB or a linear remap
// for the debug views. Also resamples (nearest) when the source has another size.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
#if defined LINEAR_COPY
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_out;
#else
layout(rgba8, binding = OUT_IMAGE) writeonly uniform image2D u_out;
#endif
uniform sampler2D u_source;
uniform int u_mode;        // PRESENT_* defines
uniform float u_exposure;  // radiance multiplier before the curve, or a plain scale

#include "tonemap.glsl"

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_out);
    if (any(greaterThanEqual(px, size))) return;
    vec3 c = texture(u_source, (vec2(px) + 0.5) / vec2(size)).rgb;
#if defined LINEAR_COPY
    imageStore(u_out, px, vec4(c, 1.0));
    return;
#endif
    if (u_mode == PRESENT_RADIANCE) c = srgb_encode(aces(c * u_exposure));
    else if (u_mode == PRESENT_COLOR) c = srgb_encode(c * u_exposure);
    else if (u_mode == PRESENT_GRAY) c = c.r < 0.0 ? vec3(0.0, 0.0, 0.25) : vec3(clamp(c.r * u_exposure, 0.0, 1.0));
    else c = clamp(c * u_exposure * 0.5 + 0.5, 0.0, 1.0);  // PRESENT_NORMAL: signed, scaled
    imageStore(u_out, px, vec4(c, 1.0));
}
#endif
