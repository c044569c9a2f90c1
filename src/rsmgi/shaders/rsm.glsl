// Reflective shadow map: what the light sees, and the flux each texel reflects.
#include "common.glsl"
#include "transform.glsl"

#if defined FRAGMENT_SHADER
in vec3 v_position;
in vec3 v_normal;
uniform int u_light_kind;
uniform vec3 u_light_pos;       // spot position, or the eye of the orthographic RSM
uniform vec3 u_light_axis;      // unit direction the light travels along its axis
uniform vec3 u_light_power;     // spot: intensity (W/sr); directional: irradiance (W/m²)
uniform float u_beam;           // radians
uniform float u_cutoff;         // radians
uniform float u_tan_half_fov;   // spot RSM frustum
uniform float u_texel_area;     // directional: world area of one texel (m²)
uniform vec2 u_rsm_size;
uniform vec3 u_albedo;
uniform bool u_two_sided;

layout(location = 0) out vec4 out_position;  // xyz world, w = distance along the light
layout(location = 1) out vec4 out_normal;    // xyz, w = 1 where a surface was seen
layout(location = 2) out vec4 out_flux;      // rgb watts reflected by this texel

void main() {
    vec3 n = normalize(v_normal);
    float dist;
    vec3 incident;  // watts arriving through this texel
    if (u_light_kind == LIGHT_SPOT) {
        vec3 to_p = v_position - u_light_pos;
        dist = length(to_p);
        // Solid angle of a texel of a perspective image at unit distance: A cos³α.
        vec2 ndc = gl_FragCoord.xy / u_rsm_size * 2.0 - 1.0;
        vec2 plane = ndc * u_tan_half_fov;
        float texel = 2.0 * u_tan_half_fov / u_rsm_size.x;
        float solid_angle = texel * texel * pow(1.0 + dot(plane, plane), -1.5);
        float f = spot_falloff(dot(to_p / dist, u_light_axis), u_beam, u_cutoff);
        incident = u_light_power * f * solid_angle;
    } else {
        dist = dot(v_position - u_light_pos, u_light_axis);
        incident = u_light_power * u_texel_area;
    }
    // The light sees this face from behind: a one-sided surface reflects nothing there.
    if (!gl_FrontFacing) {
        if (u_two_sided) n = -n; else incident = vec3(0.0);
    }
    out_position = vec4(v_position, dist);
    out_normal = vec4(n, 1.0);
    out_flux = vec4(incident * u_albedo, 0.0);
}
#endif
