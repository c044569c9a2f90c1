// A further bounce (`--bounces` 2–4, passes/bounce.py): the next generation of VPLs from
// the light the previous generation sends to the scene's surfaces.
//   CANDIDATES  per candidate point (uniform by area over the scene, as the ISM points):
//               its irradiance from every VPL of the previous generation (clamped as in
//               the gather; with its imperfect shadow map where ISM is 1), and the flux
//               its patch reflects, Φ_c = ρ_c E_c a_c (a_c: its mesh's area over its
//               mesh's candidates).
//   SCAN        one work group: the running sum of the candidates' weights (the largest
//               channel of Φ_c, as the RSM sampler's).
//   EMIT        per slot of the new VPL buffer: the previous buffer's VPLs copied, then
//               the new generation importance-sampled from the candidates.
// Both buffers are laid out by interleaving subset: subset s is [s·M, (s+1)·M) and ends
// with its share of each generation, so a gather's subset keeps a stratified sample of
// every generation (each subset's samples of the new one are a rotated stratified set).
#include "common.glsl"
#include "vpl.glsl"
#if ISM
#include "ism.glsl"
#endif

#if defined COMPUTE_SHADER
#if BOUNCE_KERNEL == BOUNCE_SCAN
layout(local_size_x = BOUNCE_SCAN_GROUP) in;
#elif BOUNCE_KERNEL == BOUNCE_CANDIDATES
layout(local_size_x = BOUNCE_GATHER_GROUP) in;
#else
layout(local_size_x = VPL_LOCAL_SIZE) in;
#endif
layout(std430, binding = VPL_BINDING) readonly buffer Previous { Vpl previous[]; };
layout(std430, binding = BOUNCE_NEXT_BINDING) buffer Next { Vpl next[]; };
// Per candidate: world position (w = its mesh's index, as a float) and normal
// (passes/points.py), then (Φ_c rgb, weight) in `candidates` (CANDIDATES); the running
// sum of weights after SCAN.
layout(std430, binding = ISM_WORLD_POINTS_BINDING) readonly buffer Points { vec4 points[]; };
layout(std430, binding = BOUNCE_CANDIDATES_BINDING) buffer Candidates { vec4 candidates[]; };
// Per mesh: linear albedo, w = the area each of its candidates stands for (m²).
layout(std430, binding = BOUNCE_ALBEDO_BINDING) readonly buffer Albedo { vec4 albedo[]; };
uniform int u_candidates;
uniform int u_k;              // interleaving: K² subsets
uniform int u_prev_per;       // VPLs per subset in the previous buffer
uniform int u_gen_per;        // of them, the previous generation's (the last ones)
uniform int u_new_per;        // the new generation's per subset
uniform float u_clamp2;
uniform float u_clamp_cap2;
uniform float u_e_cut;
uniform float u_radius_scale;
uniform uint u_seed;
#if ISM
#include "ism_lookup.glsl"
#endif

#if BOUNCE_KERNEL == BOUNCE_CANDIDATES
// A work group per candidate (in turns, when there are more candidates than groups): its
// threads split the previous generation's VPLs and sum in shared memory. A thread per
// candidate left 4096 threads to loop over 1024 VPLs each, too few to hide the loads'
// latency on a GPU of 132 SMs.
shared vec3 s_e[BOUNCE_GATHER_GROUP];
void main() {
    int t = int(gl_LocalInvocationIndex);
    int subsets = u_k * u_k, first = u_prev_per - u_gen_per, count = subsets * u_gen_per;
    for (int c = int(gl_WorkGroupID.x); c < u_candidates; c += int(gl_NumWorkGroups.x)) {
        vec3 x = points[2 * c].xyz, n = points[2 * c + 1].xyz;
        vec3 e = vec3(0.0);
        for (int q = t; q < count; q += BOUNCE_GATHER_GROUP) {
            int i = (q / u_gen_per) * u_prev_per + first + q % u_gen_per;
            Vpl v = previous[i];
            vec3 d = v.position.xyz - x;
            float w = vpl_geometry_pi(d, n, v.normal.xyz, vpl_inv_clamp2(v, u_clamp2, u_clamp_cap2));
#if ISM
            if (w > 0.0) w *= ism_visibility(i, -d, length(d), v.normal.xyz, n, x);
#endif
            e += v.flux.rgb * w;
        }
        s_e[t] = e;
        barrier();
        for (int stride = BOUNCE_GATHER_GROUP / 2; stride > 0; stride >>= 1) {
            if (t < stride) s_e[t] += s_e[t + stride];
            barrier();
        }
        if (t == 0) {
            vec4 mesh = albedo[int(points[2 * c].w)];
            vec3 flux = mesh.rgb * (s_e[0] / PI) * mesh.w;
            candidates[c] = vec4(flux, max(flux.r, max(flux.g, flux.b)));
        }
        barrier();  // s_e is reused by the next candidate
    }
}

#elif BOUNCE_KERNEL == BOUNCE_SCAN
// An inclusive running sum of candidates[c].w, in place, by one work group: each thread
// sums its run, the runs' totals are scanned in shared memory, then each run is rewritten.
shared float s_total[BOUNCE_SCAN_GROUP];
void main() {
    int t = int(gl_LocalInvocationIndex);
    int run = (u_candidates + BOUNCE_SCAN_GROUP - 1) / BOUNCE_SCAN_GROUP;
    int lo = t * run, hi = min(lo + run, u_candidates);
    float sum = 0.0;
    for (int c = lo; c < hi; ++c) sum += candidates[c].w;
    s_total[t] = sum;
    barrier();
    for (int stride = 1; stride < BOUNCE_SCAN_GROUP; stride <<= 1) {
        float add = t >= stride ? s_total[t - stride] : 0.0;
        barrier();
        s_total[t] += add;
        barrier();
    }
    float running = s_total[t] - sum;  // the exclusive prefix of this run
    for (int c = lo; c < hi; ++c) {
        running += candidates[c].w;
        candidates[c].w = running;
    }
}

#elif BOUNCE_KERNEL == BOUNCE_EMIT
// The candidate whose running-sum interval holds `target`.
int find(float target) {
    int lo = 0, hi = u_candidates - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (candidates[mid].w < target) lo = mid + 1; else hi = mid;
    }
    return lo;
}

void main() {
    int subsets = u_k * u_k, per = u_prev_per + u_new_per;
    int slot = int(gl_GlobalInvocationID.x);
    if (slot >= subsets * per) return;
    int s = slot / per, j = slot % per;
    if (j < u_prev_per) {  // the generations so far, in the same subset
        next[slot] = previous[s * u_prev_per + j];
        return;
    }
    j -= u_prev_per;
    float total = candidates[u_candidates - 1].w;
    int count = subsets * u_new_per;
    if (total <= 0.0) {
        next[slot] = Vpl(vec4(0.0), vec4(0.0, 0.0, 1.0, LAMBERT_ROUGHNESS), vec4(0.0), vec4(0.0));
        return;
    }
    // Subset s: a stratified set of u_new_per over the whole sum, rotated by s and seed.
    float rotation = fract((float(s) + 0.5) / float(subsets) + 0.618034 * float(u_seed));
    float u = (float(j) + rotation) / float(u_new_per);
    int c = find(u * total);
    vec4 cand = candidates[c];
    float weight = cand.w - (c > 0 ? candidates[c - 1].w : 0.0);
    vec3 flux = cand.rgb * (total / (float(count) * max(weight, 1e-30)));
    vec3 x = points[2 * c].xyz, n = points[2 * c + 1].xyz;
    // The clamp takes each VPL's disc from Φ̄ / exitance (vpl.glsl): give it the
    // exitance for which that is the area this VPL stands for, luminance(flux) / M_c
    // with M_c = luminance(Φ_c) / (A/C).
    float m_c = luminance(cand.rgb) / albedo[int(points[2 * c].w)].w;
    float area = luminance(flux) / max(m_c, 1e-30);
    float exitance = vpl_stats.x / max(area, 1e-30);
    // Further generations emit diffusely (docs/technique.md).
    next[slot] = Vpl(vec4(x, exitance), vec4(n, LAMBERT_ROUGHNESS),
                     vec4(flux, volume_radius(flux, u_e_cut, u_radius_scale)), vec4(0.0));
}
#endif
#endif
