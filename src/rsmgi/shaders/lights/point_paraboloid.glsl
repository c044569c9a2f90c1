// Light module: point light with a dual-paraboloid RSM, two views (the hemispheres above
// and below the light; view v's frame has z toward its pole). The alternative to the cube
// (lights/point.glsl), measured against it in docs/technique.md: a paraboloid bends
// straight edges, so a large triangle rasterised from its projected corners lands on the
// wrong texels. See spot.glsl for the interface every light module defines.
#include "common.glsl"
#include "lights/views.glsl"
#define LIGHT_CLIP 1
uniform vec3 u_light_pos;
uniform vec3 u_light_power;     // W/sr in every direction
uniform float u_texel_world;    // a texel's side in paraboloid coordinates (2 / RSM size)
uniform float u_near;           // distance range of the RSM's depth
uniform float u_far;
#if defined VERTEX_SHADER || defined FRAGMENT_SHADER
uniform mat4 u_view_proj;       // the RSM view being drawn: world → its hemisphere's frame
#endif

vec2 paraboloid(vec3 w) { return w.xy / (1.0 + max(w.z, -0.999)); }

#if defined VERTEX_SHADER
vec4 light_clip(vec3 world) {
    vec3 local = (u_view_proj * vec4(world, 1.0)).xyz;
    float d = length(local);
    float z = (d - u_near) / (u_far - u_near) * 2.0 - 1.0;
    return vec4(paraboloid(local / max(d, 1e-12)), z, 1.0);
}
#endif

#if defined FRAGMENT_SHADER
// A texel of the view being drawn holds p only if p lies in that view's hemisphere and
// inside the disc: triangles crossing the rim are rasterised from bent corners.
bool light_texel_valid(vec3 p, vec2 ndc) {
    return (u_view_proj * vec4(p, 1.0)).z > 0.0 && dot(ndc, ndc) <= 1.0;
}
#endif

float light_distance(vec3 p) { return length(p - u_light_pos); }
vec3 light_toward(vec3 p) { return normalize(u_light_pos - p); }
int light_view(vec3 p) { return p.y >= u_light_pos.y ? 0 : 1; }
vec2 light_uv(vec3 p, int view) {
    vec3 local = (u_light_view_proj[view] * vec4(p, 1.0)).xyz;
    return paraboloid(normalize(local)) * 0.5 + 0.5;
}
float light_texel(vec3 p) {
    vec2 ndc = light_uv(p, light_view(p)) * 2.0 - 1.0;
    return u_texel_world * light_distance(p) * 2.0 / (1.0 + dot(ndc, ndc));
}

vec3 light_irradiance(vec3 p, vec3 n) {
    vec3 to_l = u_light_pos - p;
    float d2 = dot(to_l, to_l);
    return u_light_power * (max(dot(n, to_l * inversesqrt(d2)), 0.0) / d2);
}

vec3 light_texel_power(vec3 p, vec2 ndc) {
    // dω = 4 / (1 + r²)² dA in paraboloid coordinates; the disc r ≤ 1 is the hemisphere.
    float r2 = dot(ndc, ndc);
    if (r2 > 1.0) return vec3(0.0);
    float s = 1.0 + r2;
    return u_light_power * (u_texel_world * u_texel_world * 4.0 / (s * s));
}
