// Statistics over the VPL buffer for the distance clamp (vpl.glsl): the mean flux
// luminance of the lit VPLs. One work group; runs right after the sampler.
#include "common.glsl"
#define VPL_STATS_ACCESS  // read and written here (vpl.glsl also reads it)
#include "vpl.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
uniform int u_count;
shared float s_sum[POINT_GROUP];
shared float s_lit[POINT_GROUP];

void main() {
    uint t = gl_LocalInvocationIndex;
    float sum = 0.0, lit = 0.0;
    for (int i = int(t); i < u_count; i += POINT_GROUP) {
        float y = luminance(max(vpls[i].flux.rgb, vec3(0.0)));
        sum += y;
        lit += y > 0.0 ? 1.0 : 0.0;
    }
    s_sum[t] = sum;
    s_lit[t] = lit;
    barrier();
    for (uint stride = uint(POINT_GROUP) / 2u; stride > 0u; stride >>= 1) {
        if (t < stride) {
            s_sum[t] += s_sum[t + stride];
            s_lit[t] += s_lit[t + stride];
        }
        barrier();
    }
    if (t == 0u) vpl_stats = vec4(s_sum[0] / max(s_lit[0], 1.0), s_lit[0], 0.0, 0.0);
}
#endif
