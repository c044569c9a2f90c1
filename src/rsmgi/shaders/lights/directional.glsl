// Light module: directional (irradiance in W/m² perpendicular to its direction), one
// orthographic view. See spot.glsl for the interface every light module defines.
#include "common.glsl"
#include "lights/views.glsl"
uniform vec3 u_light_pos;       // the eye of the orthographic RSM
uniform vec3 u_light_axis;      // unit direction of travel
uniform vec3 u_light_power;     // irradiance (W/m²)
uniform float u_texel_area;     // world area of one RSM texel (m²)
uniform float u_texel_world;    // world size of one RSM texel (m)

float light_distance(vec3 p) { return dot(p - u_light_pos, u_light_axis); }
vec3 light_toward(vec3 p) { return -u_light_axis; }
float light_texel(vec3 p) { return u_texel_world; }
int light_view(vec3 p) { return 0; }
vec2 light_uv(vec3 p, int view) { return projected_uv(p, view); }

vec3 light_irradiance(vec3 p, vec3 n) {
    return u_light_power * max(dot(n, -u_light_axis), 0.0);
}

vec3 light_texel_power(vec3 p, vec2 ndc) { return u_light_power * u_texel_area; }
