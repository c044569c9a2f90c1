// Light module: spot (Mitsuba's `spot` profile, intensity in W/sr), one perspective view.
// Every light module defines the same functions (docs/architecture.md); a module whose
// views are not a matrix projection also defines LIGHT_CLIP and light_clip(world), the
// RSM's vertex transform for the view in u_rsm_view.
//   light_distance(p)        what its RSM stores in w, and shadows compare against
//   light_toward(p)          unit vector from p toward the light
//   light_texel(p)           world size of one RSM texel at p (shadow bias, filter)
//   light_view(p)            which of its RSM views sees p
//   light_uv(p, view)        p's [0, 1]² coordinates in that view (projected_uv, views.glsl)
//   light_irradiance(p, n)   unshadowed irradiance at p with normal n (W/m²)
//   light_texel_power(p, ndc) watts the light sends through the RSM texel at ndc of its view
#include "common.glsl"
#include "lights/views.glsl"
uniform vec3 u_light_pos;
uniform vec3 u_light_axis;      // unit direction the light travels along its axis
uniform vec3 u_light_power;     // intensity on the axis (W/sr)
uniform float u_beam;           // radians
uniform float u_cutoff;         // radians
uniform float u_tan_half_fov;   // the RSM frustum encloses the cone
uniform float u_texel_world;    // texel size at unit distance

float light_distance(vec3 p) { return length(p - u_light_pos); }
vec3 light_toward(vec3 p) { return normalize(u_light_pos - p); }
float light_texel(vec3 p) { return u_texel_world * light_distance(p); }
int light_view(vec3 p) { return 0; }
vec2 light_uv(vec3 p, int view) { return projected_uv(p, view); }

vec3 light_irradiance(vec3 p, vec3 n) {
    vec3 to_l = u_light_pos - p;
    float d2 = dot(to_l, to_l);
    vec3 wi = to_l * inversesqrt(d2);
    float f = spot_falloff(dot(-wi, u_light_axis), u_beam, u_cutoff);
    return u_light_power * (f * max(dot(n, wi), 0.0) / d2);
}

vec3 light_texel_power(vec3 p, vec2 ndc) {
    vec3 to_p = p - u_light_pos;
    float f = spot_falloff(dot(normalize(to_p), u_light_axis), u_beam, u_cutoff);
    return u_light_power * f * perspective_texel_solid_angle(ndc, u_tan_half_fov, u_texel_world);
}
