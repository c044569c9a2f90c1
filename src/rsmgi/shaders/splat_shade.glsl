// Fragment stage of every light-volume splat: the G-buffer point under this pixel gets the
// VPL's irradiance if it lies inside the volume. The exact `d < radius` test here, not the
// rasterised shape, decides what is lit, so splat and splat-gs give the same image and
// equal a per-pixel sum over all VPLs with the same cut.
#if defined FRAGMENT_SHADER
#if ISM
#include "ism.glsl"
#include "ism_lookup.glsl"
#endif
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform float u_clamp2;      // global d_min², or 0: each VPL's disc (vpl.glsl)
uniform float u_clamp_cap2;  // the largest disc radius²
flat in int v_vpl;
out vec4 out_irradiance;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 p = texelFetch(u_position, px, 0);
    Vpl v = vpls[v_vpl];
    vec3 d = p.xyz - v.position.xyz;
    if (p.w == 0.0 || dot(d, d) >= v.flux.a * v.flux.a) discard;
    vec3 n = texelFetch(u_normal, px, 0).xyz;
    vec3 e = vpl_irradiance(v, p.xyz, n, u_clamp2, u_clamp_cap2);
#if ISM
    if (any(greaterThan(e, vec3(0.0))))
        e *= ism_visibility(v_vpl, d, sqrt(dot(d, d)), v.normal.xyz, n, p.xyz);
#endif
    out_irradiance = vec4(e, 0.0);
}
#endif
