// Radiance = direct + gi_intensity · (albedo/π · indirect irradiance [+ the glossy part,
// glossy.glsl]) (compute), and the frame's display image: exposure, ACES filmic, sRGB.
// With INDIRECT_VIEW, only the indirect radiance, for the `indirect` view: the frame does
// not write it (16 bytes a pixel that nothing in the frame reads).
#include "common.glsl"
#include "tonemap.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
#if INDIRECT_VIEW
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_indirect_radiance;
#else
layout(rgba32f, binding = OUT_IMAGE) writeonly uniform image2D u_combined;
layout(rgba8, binding = OUT_IMAGE_2) writeonly uniform image2D u_display;
uniform float u_exposure;
uniform sampler2D u_direct;
#endif
uniform sampler2D u_indirect;  // irradiance, W/m²
uniform sampler2D u_albedo;
uniform float u_gi_intensity;
#if GLOSSY
uniform sampler2D u_glossy;    // radiance that glossy receivers and VPLs add
#endif

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_albedo, 0)))) return;
    vec3 albedo = texelFetch(u_albedo, px, 0).rgb;
    vec3 indirect = diffuse_brdf(albedo) * texelFetch(u_indirect, px, 0).rgb;
#if GLOSSY
    indirect += texelFetch(u_glossy, px, 0).rgb;
#endif
    indirect *= u_gi_intensity;
#if INDIRECT_VIEW
    imageStore(u_indirect_radiance, px, vec4(indirect, 1.0));
#else
    vec3 combined = texelFetch(u_direct, px, 0).rgb + indirect;
    imageStore(u_combined, px, vec4(combined, 1.0));
    imageStore(u_display, px, vec4(srgb_encode(aces(combined * u_exposure)), 1.0));
#endif
}
#endif
