// Direct light, deferred: cone profile, inverse square, cosine, PCF shadow.
// Writes outgoing radiance (W/(m² sr)) of a Lambertian surface: albedo/π · E.
// A compute shader: full-screen fragment passes run far slower on compute GPUs (H100).
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) writeonly uniform image2D u_out;
uniform int u_light_kind;
uniform vec3 u_light_pos;
uniform vec3 u_light_axis;
uniform vec3 u_light_power;
uniform float u_beam;
uniform float u_cutoff;
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform sampler2D u_albedo;
#include "shadow.glsl"

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_position, 0)))) return;
    vec4 p = texelFetch(u_position, px, 0);
    if (p.w == 0.0) { imageStore(u_out, px, vec4(0.0)); return; }
    vec3 n = texelFetch(u_normal, px, 0).xyz;
    vec3 albedo = texelFetch(u_albedo, px, 0).rgb;
    vec3 irradiance;
    if (u_light_kind == LIGHT_SPOT) {
        vec3 to_l = u_light_pos - p.xyz;
        float d2 = dot(to_l, to_l);
        vec3 wi = to_l * inversesqrt(d2);
        float f = spot_falloff(dot(-wi, u_light_axis), u_beam, u_cutoff);
        irradiance = u_light_power * (f * max(dot(n, wi), 0.0) / d2);
    } else {
        irradiance = u_light_power * max(dot(n, -u_light_axis), 0.0);
    }
    if (any(greaterThan(irradiance, vec3(0.0)))) irradiance *= shadow_visibility(p.xyz, n);
    imageStore(u_out, px, vec4(albedo / PI * irradiance, 1.0));
}
#endif
