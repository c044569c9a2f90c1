// The uniforms of a per-pixel sum over the VPLs (gather.glsl, glossy.glsl), set by
// passes/gather.py bind_vpl_sum. Positions are taken relative to u_origin.
uniform ivec2 u_image_size;
uniform vec3 u_origin;
uniform int u_k;
uniform int u_count;           // all VPLs; subset s is [s·M, (s+1)·M), M = count / k²
uniform float u_clamp2;        // global d_min², or 0: each VPL's disc (vpl.glsl)
uniform float u_clamp_cap2;    // the largest disc radius²

// A work group's tile of its sub-image (xy) and its VPL subset (z). The K² subsets of a
// tile are consecutive groups (x = tile·K² + subset, passes/gather.py gather_groups), so
// the groups that read one region of the G-buffer run together and share its cache lines.
uvec3 gather_group() {
    uint kk = uint(u_k * u_k);
    return uvec3(gl_WorkGroupID.x / kk, gl_WorkGroupID.y, gl_WorkGroupID.x % kk);
}
// What the gathers stage with each VPL for its ISM lookups (ism_lookup.glsl), or 0 without.
#if ISM
#include "ism_lookup.glsl"
#define ISM_TILE_OF(i) ism_tile_code(i)
#define ISM_BASIS_OF(n) ism_basis_scale(n)
#else
#define ISM_TILE_OF(i) 0.0
#define ISM_BASIS_OF(n) 0.0
#endif
