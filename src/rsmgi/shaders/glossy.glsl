// The glossy part of the indirect light (passes/glossy.py): what the glTF BRDF of glossy
// receivers and the lobes of glossy VPLs add to the diffuse estimate that the other
// indirect stages make. Those treat every receiver as base/π (compose.glsl) and every VPL
// as a diffuse emitter of its flux; this pass sums, per pixel and VPL,
//     G · (f_x(l, v) ⊙ e_v(−l) − base_x/π ⊙ Φ_v/π),
// G the clamped geometry term (vpl_geometry_pi), f_x the receiver's BRDF toward the
// camera, e_v the VPL's emission per unit G: Φ_v/π for a diffuse VPL, Φ_in ⊙ f_v(ω_in, −l)
// for a glossy one (Φ_in the power its surface received from ω_in). The result is
// radiance (W/(m² sr)), signed (Fresnel takes light from the diffuse term); the sum over
// every pair with the diffuse estimate is the one-bounce glTF estimate. Pairs of a
// Lambertian receiver and a diffuse VPL add exactly 0 and are skipped, a tile without
// glossy pixels stages only glossy VPLs, and a VPL facing away from the tile's box is
// dropped as in gather.glsl. Interleaved like gather.glsl (subset per sub-image, scaled
// by K²), filtered by the same filter; positions relative to u_origin.
//
// With DIFFUSE (passes/glossy.py GlossyDiffuseGather) the same pass also makes the diffuse
// irradiance of gather.glsl (into u_out_diffuse): every VPL is staged then, and each
// pair's geometry term and shadow-map lookup serve both sums, where the two passes apart
// computed them twice. Both outputs are then demodulated by the receiver's base colour,
// since the interleave filter and the half-resolution upsample mix neighbouring pixels,
// and compose multiplies the irradiance by each pixel's own base (textures included):
// with f_x = k.x + base·k.y − base²·k.z (brdf.glsl gltf_split), the irradiance output
// takes π²·G·(k.y − base·k.z)·e_v for pairs with a glossy end (G·Φ for the rest, as
// gather.glsl) and the radiance output G·k.x·e_v, so that compose's base/π ⊙ irradiance +
// radiance is Σ G f_x ⊙ e_v again. Both are non-negative: subtracting the Lambertian
// estimate in the radiance, as the pass alone does, left the base colour inside a signal
// that the filter smoothed, and a textured metal's indirect light went negative at its
// texture's edges (28% mean error against the unfiltered gather on a checker).
//
// With DELTA as well (passes/glossy.py GlossyDeltaGather, `--glossy-scale 0.5`: the glossy
// part at half the resolution of the diffuse gather that makes the rest), pairs of a
// Lambertian receiver and a diffuse VPL are skipped again. A glossy receiver's outputs are
// DIFFUSE's (the diffuse gather leaves it 0); a Lambertian one's irradiance takes only
// what its glossy VPLs change in the diffuse gather's: π²·G·(k.y − base·k.z)·e_v − G·Φ.
//
// On the H200 the pair loop is not bound by arithmetic: evaluating each surface's half of
// the BRDF once (F0, α², Smith's root) and staging it, which cut the square roots and
// reciprocals of a pair from 17 to 7, made this pass slower (0.652 → 0.810 ms at 1080p,
// 2026-12-22), most likely for the two vec4s more that each pair then read from shared
// memory. So a VPL stays four vec4s, its lobe unpacked per pair.
#include "common.glsl"
#include "vpl.glsl"
#include "brdf.glsl"
#if ISM
#include "ism.glsl"
#endif

#if defined COMPUTE_SHADER
// Every pair visited (DIFFUSE alone), or only those with a glossy end.
#define ALL_PAIRS (DIFFUSE != 0 && DELTA == 0)
layout(local_size_x = TILE_X, local_size_y = TILE_Y) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
#if DIFFUSE
layout(OUT_FORMAT, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_diffuse;
#endif
uniform sampler2D u_position;
uniform sampler2D u_normal;    // w: roughness (< 0: Lambertian)
uniform sampler2D u_albedo;    // a: metallic
uniform vec3 u_eye;
#include "gather_uniforms.glsl"

const int THREADS = TILE_X * TILE_Y;
// Staged VPL: (p, 1/d_min²), (n, lobe), (Φ, index), (Φ_in, toward the light).
shared vec4 s_a[THREADS];
shared vec4 s_b[THREADS];
shared vec4 s_c[THREADS];
shared vec4 s_d[THREADS];
shared uint s_count;
shared uint s_glossy;  // pixels of this tile with a glossy surface
#include "tile_box.glsl"

// What a glossy VPL sends toward direction w per unit G: Φ_in ⊙ f_v(ω_in, w)
// (brdf.glsl's gltf_reflected, without the base colour's three reciprocals a pair).
vec3 vpl_emission(vec4 b, vec4 c, vec4 d, vec3 w) {
    if (b.w < 0.0) return c.rgb / PI;
    vec2 lobe = unpack_lobe(b.w);  // (roughness, metallic)
    return gltf_reflected(d.rgb, c.rgb, lobe.y, lobe.x, VPL_ROUGHNESS_MIN, b.xyz,
                          unpack_unit(d.a), w);
}

void main() {
    uvec3 group = gather_group();
    int sx = int(group.z) % u_k, sy = int(group.z) / u_k;
    uint tid = gl_LocalInvocationIndex;
    if (tid == 0u) {
        s_count = 0u;
        s_glossy = 0u;
    }
    barrier();
    // This thread's PIXELS pixels: rows PIXELS apart within the tile, as in gather.glsl, so
    // that each staged VPL read from shared memory (what binds this loop) serves several.
    vec3 x[PIXELS], n[PIXELS], v[PIXELS], base[PIXELS], acc[PIXELS], acc_d[PIXELS];
    vec2 lobe[PIXELS];  // (roughness, metallic)
    ivec2 px[PIXELS];
    bool inside[PIXELS], live[PIXELS], glossy[PIXELS];
    bool any_glossy = false, any_live = false;
    vec3 lo = vec3(1e30), hi = vec3(-1e30);
    for (int q = 0; q < PIXELS; ++q) {
        ivec2 sub = ivec2(group.x * TILE_X + gl_LocalInvocationID.x,
                          (group.y * TILE_Y + gl_LocalInvocationID.y) * PIXELS + q);
        px[q] = sub * u_k + ivec2(sx, sy);
        inside[q] = all(lessThan(px[q], u_image_size));
        ivec2 at = min(px[q], u_image_size - 1);
        vec4 p4 = texelFetch(u_position, at, 0);
        vec4 n4 = texelFetch(u_normal, at, 0);
        vec4 a4 = texelFetch(u_albedo, at, 0);
        live[q] = inside[q] && p4.w != 0.0;
        glossy[q] = live[q] && n4.w >= 0.0;
        any_glossy = any_glossy || glossy[q];
        any_live = any_live || live[q];
        x[q] = p4.xyz - u_origin;
        n[q] = n4.xyz;
        base[q] = a4.rgb;
        lobe[q] = vec2(n4.w, a4.a);
        v[q] = normalize(u_eye - p4.xyz);
        acc[q] = acc_d[q] = vec3(0.0);
        if (live[q]) {
            lo = min(lo, x[q]);
            hi = max(hi, x[q]);
        }
    }
    if (any_glossy) atomicAdd(s_glossy, 1u);
    tile_box(tid, lo, hi);  // its barriers also publish s_glossy
    bool tile_glossy = s_glossy != 0u;
    if (lo.x > hi.x) {  // background only (uniform across the group)
        for (int q = 0; q < PIXELS; ++q) {
            if (!inside[q]) continue;
            imageStore(u_out, px[q], vec4(0.0));
#if DIFFUSE
            imageStore(u_out_diffuse, px[q], vec4(0.0));
#endif
        }
        return;
    }
    vec3 centre = 0.5 * (lo + hi), half_extent = 0.5 * (hi - lo);

    int per_subset = u_count / (u_k * u_k);
    int first = int(group.z) * per_subset;
    for (int start = 0; start < per_subset; start += THREADS) {
        int idx = start + int(tid);
        if (idx < per_subset) {
            Vpl w = vpls[first + idx];
            vec3 p = w.position.xyz - u_origin;
            bool lit = any(greaterThan(w.flux.rgb + w.incident.rgb, vec3(0.0)));
            bool wanted = ALL_PAIRS || tile_glossy || w.normal.w >= 0.0;
            if (lit && wanted && vpl_faces_box(p, w.normal.xyz, centre, half_extent)) {
                uint slot = atomicAdd(s_count, 1u);
                s_a[slot] = vec4(p, vpl_inv_clamp2(w, u_clamp2, u_clamp_cap2));
                s_b[slot] = w.normal;
                s_c[slot] = vec4(w.flux.rgb, ISM_TILE_OF(first + idx));  // w: its ISM's tile
                s_d[slot] = w.incident;
            }
        }
        barrier();
        uint count = s_count;
        for (uint j = 0u; any_live && j < count; ++j) {
            // The flux and the lobe's incident light are read only for pairs that carry
            // light: the loop's cost is its shared-memory reads and the instructions it
            // issues (docs/benchmarks.md, eleventh and fourteenth sessions).
            vec4 a = s_a[j], b = s_b[j];
            for (int q = 0; q < PIXELS; ++q) {
                bool ours = glossy[q] || b.w >= 0.0;  // both diffuse: the glossy part is 0
                if (!live[q] || (!ALL_PAIRS && !ours)) continue;
                vec3 d = a.xyz - x[q];
                float r;  // 1/|d|
                float g = vpl_geometry_pi_r(d, n[q], b.xyz, a.w, r);
                if (g <= 0.0) continue;
                float dist = dot(d, d) * r;
#if ISM
                g *= ism_visibility_at(s_c[j].w, ism_basis_scale(b.xyz), -d, dist, b.xyz, n[q],
                                       x[q] + u_origin);
                if (g <= 0.0) continue;
#endif
                vec4 c = s_c[j];
#if DIFFUSE
                if (!ours) {  // as gather.glsl
                    acc_d[q] += c.rgb * g;
                    continue;
                }
#endif
                vec3 l = d * r;
                vec3 e = vpl_emission(b, c, s_d[j], -l);
#if DIFFUSE
                // Demodulated by the base colour (see the top): f = k.x + base·k.y − base²·k.z
                vec3 k = glossy[q] ? gltf_split(lobe[q].y, lobe[q].x, VPL_ROUGHNESS_MIN, n[q], l,
                                                v[q]) : vec3(0.0, 1.0 / PI, 0.0);
                acc_d[q] += (g * PI * PI) * (k.y - base[q] * k.z) * e;
#if DELTA  // a Lambertian receiver: less the diffuse gather's term for this pair
                if (!glossy[q]) acc_d[q] -= g * c.rgb;
#endif
                acc[q] += (g * k.x) * e;
#else
                vec3 lambert = diffuse_brdf(base[q]);
                vec3 f = glossy[q] ? gltf_brdf(base[q], lobe[q].y, lobe[q].x, VPL_ROUGHNESS_MIN,
                                               n[q], l, v[q]) : lambert;
                acc[q] += g * (f * e - lambert * (c.rgb / PI));
#endif
            }
        }
        barrier();
        if (tid == 0u) s_count = 0u;
        barrier();
    }
    for (int q = 0; q < PIXELS; ++q) {
        if (!inside[q]) continue;
        // Clamped to what the output format holds (OUT_MAX): the demodulated irradiance
        // of a glossy pixel is π times its specular radiance, nearer half floats' limit.
        imageStore(u_out, px[q], vec4(min(acc[q] * float(u_k * u_k), OUT_MAX), 0.0));
#if DIFFUSE  // as gather.glsl: the subset's sum scaled by K², and its 1/π
        vec3 diffuse = acc_d[q] * (float(u_k * u_k) / PI);
        imageStore(u_out_diffuse, px[q], vec4(min(diffuse, OUT_MAX), 0.0));
#endif
    }
}
#endif
