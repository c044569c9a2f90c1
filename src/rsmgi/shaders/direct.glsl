// Direct light, deferred: cone profile, inverse square, cosine, PCF shadow.
// Writes outgoing radiance (W/(m² sr)) of a Lambertian surface: albedo/π · E.
#include "common.glsl"
#include "fullscreen.glsl"

#if defined FRAGMENT_SHADER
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
out vec4 out_radiance;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 p = texelFetch(u_position, px, 0);
    if (p.w == 0.0) { out_radiance = vec4(0.0); return; }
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
    out_radiance = vec4(albedo / PI * irradiance, 1.0);
}
#endif
