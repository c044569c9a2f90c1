// Display transform: exposure, a filmic curve and sRGB for radiance; sRGB or a linear remap
// for the debug views. Also resamples (nearest) when the source has another size.
#include "common.glsl"
#include "fullscreen.glsl"

#if defined FRAGMENT_SHADER
in vec2 v_uv;
uniform sampler2D u_source;
uniform int u_mode;        // PRESENT_* defines
uniform float u_exposure;  // radiance multiplier before the curve, or a plain scale
out vec4 out_color;

// ACES filmic curve, Narkowicz 2015 fit (input pre-scaled by 0.6 so that mid grey stays put).
vec3 aces(vec3 x) {
    x *= 0.6;
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

void main() {
    vec3 c = texture(u_source, v_uv).rgb;
#if defined LINEAR_COPY
    out_color = vec4(c, 1.0);
    return;
#endif
    if (u_mode == PRESENT_RADIANCE) c = srgb_encode(aces(c * u_exposure));
    else if (u_mode == PRESENT_COLOR) c = srgb_encode(c * u_exposure);
    else c = clamp(c * 0.5 + 0.5, 0.0, 1.0);  // PRESENT_NORMAL
    out_color = vec4(c, 1.0);
}
#endif
