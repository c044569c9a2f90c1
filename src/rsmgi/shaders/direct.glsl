// Direct light of one light, deferred: the light module's irradiance, PCF shadow from its
// RSM views, Lambertian BRDF. Writes outgoing radiance (W/(m² sr)); each light after the
// first adds to what the ones before it wrote. Compiled after the light's module.
// A compute shader: full-screen fragment passes run far slower on compute GPUs (H100).
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(rgba32f, binding = OUT_IMAGE) uniform image2D u_out;
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform sampler2D u_albedo;
uniform bool u_accumulate;  // false for the first light
#include "shadow.glsl"

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_position, 0)))) return;
    vec4 p = texelFetch(u_position, px, 0);
    vec3 radiance = vec3(0.0);
    if (p.w != 0.0) {
        vec3 n = texelFetch(u_normal, px, 0).xyz;
        vec3 irradiance = light_irradiance(p.xyz, n);
        if (any(greaterThan(irradiance, vec3(0.0))))  // p.w = 1 + its facet's normal
            irradiance *= shadow_visibility(p.xyz, unpack_unit(p.w - 1.0));
        radiance = diffuse_brdf(texelFetch(u_albedo, px, 0).rgb) * irradiance;
    }
    if (u_accumulate) radiance += imageLoad(u_out, px).rgb;
    imageStore(u_out, px, vec4(radiance, 1.0));
}
#endif
