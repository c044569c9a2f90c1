// `--view vpls`: every VPL's light volume, shrunk, drawn as a lit sphere over the image.
// Brighter VPLs have bigger volumes, so they show bigger; the colour is the flux's hue.
#include "common.glsl"
#include "vpl.glsl"

#if defined VERTEX_SHADER
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
in vec3 in_position;
uniform mat4 u_view_proj;
uniform float u_shrink;
out vec3 v_normal;
flat out vec3 v_color;
void main() {
    Vpl v = vpls[gl_InstanceID];
    v_normal = normalize(in_position);
    vec3 f = v.flux.rgb;
    v_color = f / max(max(f.r, max(f.g, f.b)), 1e-20);
    gl_Position = u_view_proj * vec4(v.position.xyz + in_position * v.flux.a * u_shrink, 1.0);
}
#endif

#if defined FRAGMENT_SHADER
in vec3 v_normal;
flat in vec3 v_color;
uniform float u_brightness;
out vec4 out_radiance;
void main() {
    float shade = 0.35 + 0.65 * max(normalize(v_normal).y, 0.0);
    out_radiance = vec4(v_color * shade * u_brightness, 1.0);
}
#endif
