// Compose: radiance = direct + gi_intensity · (albedo/π · indirect irradiance [+ the glossy
// part, glossy.glsl]), and the frame's display image: exposure, ACES filmic, sRGB.
// Included by direct.glsl, whose COMPOSE variant lights a pixel with the frame's last
// light and composes it in the same pass (compose_store): the frame never writes the
// direct radiance alone (16 bytes a pixel written and read back), nor the combined
// radiance. Compiled alone with INDIRECT_VIEW, it makes the indirect radiance for the
// `indirect` view, which the frame does not write.
#include "common.glsl"
#include "tonemap.glsl"

#if defined COMPUTE_SHADER
uniform sampler2D u_indirect;  // irradiance, W/m² (power-scaled)
uniform float u_gi_intensity;  // over the power scale
#if GLOSSY_PART
uniform sampler2D u_glossy;    // radiance that glossy receivers and VPLs add
#endif

vec3 indirect_radiance(ivec2 px, vec3 albedo) {
    vec3 indirect = diffuse_brdf(albedo) * texelFetch(u_indirect, px, 0).rgb;
#if GLOSSY_PART
    indirect += texelFetch(u_glossy, px, 0).rgb;
#endif
    return indirect * u_gi_intensity;
}

#if INDIRECT_VIEW
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_indirect_radiance;
uniform sampler2D u_albedo;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_albedo, 0)))) return;
    vec3 albedo = texelFetch(u_albedo, px, 0).rgb;
    imageStore(u_indirect_radiance, px, vec4(indirect_radiance(px, albedo), 1.0));
}
#else
// The frame writes only the display image (4 bytes a pixel); the `combined` view makes the
// radiance itself (16) when read (WRITE_COMBINED, passes/compose.py CombinedView).
#if WRITE_COMBINED
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_combined;
#else
layout(rgba8, binding = OUT_IMAGE_2) writeonly uniform image2D u_display;
uniform float u_exposure;
#endif

void compose_store(ivec2 px, vec3 direct, vec3 albedo) {
    vec3 combined = direct + indirect_radiance(px, albedo);
#if WRITE_COMBINED
    imageStore(u_combined, px, vec4(combined, 1.0));
#else
    imageStore(u_display, px, vec4(srgb_encode(aces(combined * u_exposure)), 1.0));
#endif
}
#endif
#endif
