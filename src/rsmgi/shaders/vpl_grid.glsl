// VPLs from the RSM on a sqrt(N) x sqrt(N) grid: each VPL stands for S²/N texels.
#include "common.glsl"
#include "vpl.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = VPL_LOCAL_SIZE) in;
layout(std430, binding = VPL_BINDING) writeonly buffer VplBuffer { Vpl vpls[]; };
uniform sampler2D u_rsm_position;
uniform sampler2D u_rsm_normal;
uniform sampler2D u_rsm_flux;
uniform int u_grid;
uniform float u_e_cut;
uniform float u_radius_scale;

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_grid * u_grid) return;
    ivec2 size = textureSize(u_rsm_flux, 0);
    ivec2 cell = ivec2(i % u_grid, i / u_grid);
    ivec2 texel = ivec2((vec2(cell) + 0.5) * vec2(size) / float(u_grid));
    vec4 n = texelFetch(u_rsm_normal, texel, 0);
    vec3 flux = texelFetch(u_rsm_flux, texel, 0).rgb * (float(size.x * size.y) / float(u_grid * u_grid));
    if (n.w == 0.0) flux = vec3(0.0);  // the light saw nothing there
    float radius = volume_radius(flux, u_e_cut, u_radius_scale);
    vpls[i] = Vpl(vec4(texelFetch(u_rsm_position, texel, 0).xyz, 1.0), vec4(n.xyz, 0.0),
                  vec4(flux, radius));
}
#endif
