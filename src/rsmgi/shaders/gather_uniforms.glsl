// The uniforms of a per-pixel sum over the VPLs (gather.glsl, glossy.glsl), set by
// passes/gather.py bind_vpl_sum. Positions are taken relative to u_origin.
uniform ivec2 u_image_size;
uniform vec3 u_origin;
uniform int u_k;
uniform int u_count;           // all VPLs; subset s is [s·M, (s+1)·M), M = count / k²
uniform float u_clamp2;        // global d_min², or 0: each VPL's disc (vpl.glsl)
uniform float u_clamp_cap2;    // the largest disc radius²
#if ISM
#include "ism_lookup.glsl"
#endif
