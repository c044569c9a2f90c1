// Light module: point (isotropic, intensity in W/sr), six 90° views of a cube, numbered
// +x −x +y −y +z −z (lights/point.py builds them in that order). See spot.glsl for the
// interface every light module defines.
#include "common.glsl"
#include "lights/views.glsl"
uniform vec3 u_light_pos;
uniform vec3 u_light_power;     // W/sr in every direction
uniform float u_texel_world;    // face texel size at unit distance (2 / RSM size)

float light_distance(vec3 p) { return length(p - u_light_pos); }
vec3 light_toward(vec3 p) { return normalize(u_light_pos - p); }
float light_texel(vec3 p) {
    // A face texel at distance d spans u_texel_world · (distance along the face's axis).
    vec3 a = abs(p - u_light_pos);
    return u_texel_world * max(a.x, max(a.y, a.z));
}
int light_view(vec3 p) {
    vec3 d = p - u_light_pos, a = abs(d);
    if (a.x >= a.y && a.x >= a.z) return d.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return d.y >= 0.0 ? 2 : 3;
    return d.z >= 0.0 ? 4 : 5;
}
vec2 light_uv(vec3 p, int view) { return projected_uv(p, view); }

vec3 light_irradiance(vec3 p, vec3 n) {
    vec3 to_l = u_light_pos - p;
    float d2 = dot(to_l, to_l);
    return u_light_power * (max(dot(n, to_l * inversesqrt(d2)), 0.0) / d2);
}

vec3 light_texel_power(vec3 p, vec2 ndc) {
    return u_light_power * perspective_texel_solid_angle(ndc, 1.0, u_texel_world);
}
