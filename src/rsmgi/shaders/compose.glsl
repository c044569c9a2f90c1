// Radiance = direct + gi_intensity · albedo/π · indirect irradiance.
#include "common.glsl"
#include "fullscreen.glsl"

#if defined FRAGMENT_SHADER
uniform sampler2D u_direct;
uniform sampler2D u_indirect;  // irradiance, W/m²
uniform sampler2D u_albedo;
uniform float u_gi_intensity;
layout(location = 0) out vec4 out_combined;
layout(location = 1) out vec4 out_indirect;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec3 albedo = texelFetch(u_albedo, px, 0).rgb;
    vec3 indirect = u_gi_intensity * albedo / PI * texelFetch(u_indirect, px, 0).rgb;
    out_indirect = vec4(indirect, 1.0);
    out_combined = vec4(texelFetch(u_direct, px, 0).rgb + indirect, 1.0);
}
#endif
