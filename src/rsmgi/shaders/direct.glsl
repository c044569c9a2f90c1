// Direct light of one light, deferred: the light module's irradiance, PCF shadow from its
// RSM views, and the surface's BRDF: Lambertian, or with GLOSSY the glTF BRDF of glossy
// surfaces (brdf.glsl) toward the camera. Writes outgoing radiance (W/(m² sr)); each light
// after the first adds to what the ones before it wrote. Compiled after the light's module.
// With COMPOSE (compose's program, passes/compose.py), u_compose composes the sum with the
// indirect light in the same pass (compose.glsl) instead of storing it: the frame's last
// light; u_light false adds no light of its own, for a frame whose direct stage summed
// every light into u_direct already (the screen-space near field reads that sum).
// A compute shader: full-screen fragment passes run far slower on compute GPUs (H100).
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
#if COMPOSE
layout(rgba32f, binding = OUT_IMAGE_3) uniform image2D u_direct;  // the lights' sum so far
uniform bool u_compose;
uniform bool u_light;
#define LIGHT_THIS u_light
#include "compose.glsl"
#else
layout(rgba32f, binding = OUT_IMAGE) uniform image2D u_direct;
#define LIGHT_THIS true
#endif
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform sampler2D u_albedo;
uniform bool u_accumulate;  // false for the first light
#include "shadow.glsl"
#if GLOSSY
#include "brdf.glsl"
uniform vec3 u_eye;
#endif

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_position, 0)))) return;
    vec4 p = texelFetch(u_position, px, 0);
    vec4 albedo = texelFetch(u_albedo, px, 0);  // a: metallic
    vec3 radiance = vec3(0.0);
    if (LIGHT_THIS && p.w != 0.0) {
        vec4 n = texelFetch(u_normal, px, 0);  // w: roughness
        vec3 irradiance = light_irradiance(p.xyz, n.xyz);
        if (any(greaterThan(irradiance, vec3(0.0))))  // p.w = 1 + its facet's normal
            irradiance *= shadow_visibility(p.xyz, unpack_unit(p.w - 1.0));
#if GLOSSY
        radiance = surface_brdf(albedo.rgb, albedo.a, n.w, ROUGHNESS_MIN, n.xyz,
                                light_toward(p.xyz), normalize(u_eye - p.xyz)) * irradiance;
#else
        radiance = diffuse_brdf(albedo.rgb) * irradiance;
#endif
    }
    if (u_accumulate) radiance += imageLoad(u_direct, px).rgb;
#if COMPOSE
    if (u_compose) {
        compose_store(px, radiance, albedo.rgb);
        return;
    }
#endif
    imageStore(u_direct, px, vec4(radiance, 1.0));
}
#endif
