// VPLs from the RSM atlas (every view of every light), on the GPU. Three samplers, one
// program each (SAMPLER is defined by the stage that compiles it):
//  SAMPLER_GRID       the texel at the centre of each of the sqrt(N) x sqrt(N) cells over
//                     the atlas tiles in use (u_region)
//  SAMPLER_JITTER     a uniformly random texel in each cell (stratified, per-frame seed)
//  SAMPLER_IMPORTANCE texels drawn with probability ∝ the flux's largest channel by
//                     hierarchical warping down the atlas's pyramid, so the budget is shared
//                     among lights by their reflected power; each VPL's flux is
//                     Φ_texel / (N · pdf): the sum is unbiased and every VPL carries
//                     total/N of the pyramid's measure.
// The output is ordered by interleaving subset: VPLs of subset s occupy
// [s·N/K², (s+1)·N/K²), each subset spread over the whole RSM.
#include "common.glsl"
#include "vpl.glsl"
#include "random.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = VPL_LOCAL_SIZE) in;
layout(std430, binding = VPL_BINDING) writeonly buffer VplBuffer { Vpl vpls[]; };
uniform sampler2D u_rsm_position;
uniform sampler2D u_rsm_normal;
uniform sampler2D u_rsm_flux;
#if GLOSSY
uniform sampler2D u_rsm_incident;
uniform sampler2D u_rsm_lobe;
#endif
#if defined SAMPLER_IMPORTANCE
uniform sampler2D u_lum_pyramid;  // level l: sums of 2^l x 2^l texels' largest flux channel
#else
uniform ivec2 u_region;           // the atlas texels in use (whole rows of tiles)
#endif
uniform int u_count;
uniform int u_grid;
uniform int u_k;                  // interleaving pattern size (subsets = k²)
uniform uint u_seed;
uniform float u_e_cut;
uniform float u_radius_scale;

#if defined SAMPLER_IMPORTANCE
// Importance: descend from the 1x1 top to a texel; returns it and its probability.
ivec2 warp_down(vec2 u, int top, out float pdf) {
    ivec2 node = ivec2(0);
    for (int level = top - 1; level >= 0; --level) {
        ivec2 c = node * 2;
        float a = texelFetch(u_lum_pyramid, c, level).r;
        float b = texelFetch(u_lum_pyramid, c + ivec2(1, 0), level).r;
        float d = texelFetch(u_lum_pyramid, c + ivec2(0, 1), level).r;
        float e = texelFetch(u_lum_pyramid, c + ivec2(1, 1), level).r;
        float left = a + d, right = b + e;
        float p_left = left / max(left + right, 1e-30);
        bool go_left = (u.x < p_left && left > 0.0) || right <= 0.0;
        u.x = go_left ? u.x / max(p_left, 1e-30) : (u.x - p_left) / max(1.0 - p_left, 1e-30);
        float lo = go_left ? a : b, hi = go_left ? d : e;
        float p_lo = lo / max(lo + hi, 1e-30);
        bool go_lo = (u.y < p_lo && lo > 0.0) || hi <= 0.0;
        u.y = go_lo ? u.y / max(p_lo, 1e-30) : (u.y - p_lo) / max(1.0 - p_lo, 1e-30);
        u = clamp(u, 0.0, 0.99999994);
        node = c + ivec2(go_left ? 0 : 1, go_lo ? 0 : 1);
    }
    float total = texelFetch(u_lum_pyramid, ivec2(0), top).r;
    pdf = texelFetch(u_lum_pyramid, node, 0).r / max(total, 1e-30);
    return node;
}
#endif

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    int subsets = u_k * u_k, per_subset = u_count / subsets;
    ivec2 texel;
    float weight;  // how many texels' worth of flux this VPL carries
    int slot;
#if defined SAMPLER_IMPORTANCE
    {
        int top = textureQueryLevels(u_lum_pyramid) - 1;
        float pdf;
        // Each interleaving subset is a Hammersley set of its own (rotated per subset and
        // seed), so every subset covers the whole RSM; with K = 1 it is one set of N.
        int subset = i % subsets, j = i / subsets;
        vec2 u = hammersley(uint(j), uint(per_subset), u_seed * uint(subsets) + uint(subset));
        texel = warp_down(u, top, pdf);
        weight = pdf > 0.0 ? 1.0 / (float(u_count) * pdf) : 0.0;
        slot = subset * per_subset + j;
    }
#else
    {
        ivec2 cell = ivec2(i % u_grid, i / u_grid);
        ivec2 lo = cell * u_region / u_grid, hi = (cell + 1) * u_region / u_grid;
#if defined SAMPLER_JITTER
        vec2 u = random2(uint(i), u_seed);
#else
        vec2 u = vec2(0.5);
#endif
        texel = min(lo + ivec2(u * vec2(hi - lo)), hi - 1);
        weight = float((hi.x - lo.x) * (hi.y - lo.y));
        // Cells (x mod k, y mod k) form subset s: a regular sub-grid across the RSM.
        int g = u_grid / u_k;
        slot = ((cell.x % u_k) + u_k * (cell.y % u_k)) * per_subset
             + (cell.x / u_k) + g * (cell.y / u_k);
    }
#endif
    vec4 n = texelFetch(u_rsm_normal, texel, 0);
    vec3 flux = texelFetch(u_rsm_flux, texel, 0).rgb * weight;
    if (n.w == 0.0) flux = vec3(0.0);  // the light saw nothing there
    float radius = volume_radius(flux, u_e_cut, u_radius_scale);
    // Exitance: the texel's reflected flux over the surface area it covers (rsm.glsl).
    float exitance = luminance(texelFetch(u_rsm_flux, texel, 0).rgb) / max(n.w, 1e-30);
#if GLOSSY
    vec4 incident = texelFetch(u_rsm_incident, texel, 0);
    float lobe = texelFetch(u_rsm_lobe, texel, 0).r;
    incident.rgb *= n.w == 0.0 ? 0.0 : weight;
#else
    vec4 incident = vec4(0.0);
    float lobe = LAMBERT_ROUGHNESS;
#endif
    vpls[slot] = Vpl(vec4(texelFetch(u_rsm_position, texel, 0).xyz, exitance),
                     vec4(n.xyz, lobe), vec4(flux, radius), incident);
}
#endif
