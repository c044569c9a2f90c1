// Indirect light by gathering, in a compute shader: `tiled` (K = 1, every pixel sums every
// VPL) and `interleaved` (pixel (x, y) sums only subset (x mod K) + K·(y mod K), i.e. N/K²
// VPLs; gather_filter.glsl then averages each K×K block back to a smooth image).
//
// A work group shades a tile of one sub-image (all its pixels share one VPL subset), so
// the VPLs are staged through shared memory and read by every thread at once. Two exact
// savings, neither changing the result:
//  * a VPL whose plane has the whole tile's bounding box behind it (cosθ_vpl ≤ 0 for every
//    pixel) or that carries no flux is dropped for the tile before the pixel loop;
//  * per pair, no square root: vpl_geometry_pi (vpl.glsl) needs one reciprocal (with ISM,
//    vpl_geometry_pi_r one inverse square root, which gives the distance too).
// Positions are taken relative to u_origin (the scene's centre).
#include "common.glsl"
#include "vpl.glsl"
#if SKIP_GLOSSY && COMPACT
#error "the compact G-buffer carries no roughness"
#endif
#if ISM
#include "ism.glsl"
#endif

#if defined COMPUTE_SHADER
layout(local_size_x = TILE_X, local_size_y = TILE_Y) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
#if COMPACT
#include "compact.glsl"
#else
uniform sampler2D u_position;
uniform sampler2D u_normal;
#endif
#include "gather_uniforms.glsl"

const int THREADS = TILE_X * TILE_Y;
// Staged VPL: (p, 1/d_min²), (n, 0), (Φ, index), with p relative to u_origin.
shared vec4 s_a[THREADS];
shared vec4 s_b[THREADS];
shared vec4 s_c[THREADS];
shared uint s_count;
#include "tile_box.glsl"

void main() {
    uvec3 group = gather_group();
    int sx = int(group.z) % u_k, sy = int(group.z) / u_k;
    ivec2 size = u_image_size;
    uint tid = gl_LocalInvocationIndex;
    if (tid == 0u) s_count = 0u;

    // This thread's PIXELS pixels: rows PIXELS apart within the tile, mapped into subset
    // (sx, sy) of the full-resolution image.
    vec3 n[PIXELS], pos[PIXELS], acc[PIXELS];
    ivec2 px[PIXELS];
    bool live[PIXELS], inside[PIXELS];
    vec3 lo = vec3(1e30), hi = vec3(-1e30);
    for (int q = 0; q < PIXELS; ++q) {
        ivec2 sub = ivec2(group.x * TILE_X + gl_LocalInvocationID.x,
                          (group.y * TILE_Y + gl_LocalInvocationID.y) * PIXELS + q);
        px[q] = sub * u_k + ivec2(sx, sy);
#if COMPACT
        vec4 p4 = compact_position(min(px[q], size - 1), n[q]);
        float roughness = -1.0;
#else
        vec4 p4 = texelFetch(u_position, min(px[q], size - 1), 0);
        vec4 n4 = texelFetch(u_normal, min(px[q], size - 1), 0);
        n[q] = n4.xyz;
        float roughness = n4.w;  // < 0: Lambertian
#endif
        inside[q] = all(lessThan(px[q], size));
        live[q] = inside[q] && p4.w != 0.0;
        // --glossy-scale 0.5: a glossy receiver's light comes from half resolution (its
        // zero normal makes every pair's w 0, so it pays no shadow-map lookup either)
        if (SKIP_GLOSSY != 0 && roughness >= 0.0) {
            live[q] = false;
            n[q] = vec3(0.0);
        }
        vec3 p = p4.xyz - u_origin;
        pos[q] = p;
        acc[q] = vec3(0.0);
        if (live[q]) {
            lo = min(lo, p);
            hi = max(hi, p);
        }
    }
    tile_box(tid, lo, hi);
    if (lo.x > hi.x) {  // background only (uniform across the group)
        for (int q = 0; q < PIXELS; ++q)
            if (inside[q]) imageStore(u_out, px[q], vec4(0.0));
        return;
    }
    vec3 centre = 0.5 * (lo + hi), half_extent = 0.5 * (hi - lo);

    int per_subset = u_count / (u_k * u_k);
    int first = int(group.z) * per_subset;
    for (int base = 0; base < per_subset; base += THREADS) {
        // Stage one batch, keeping only VPLs that can light some point of the tile.
        int idx = base + int(tid);
        if (idx < per_subset) {
            Vpl v = vpls[first + idx];
            vec3 p = v.position.xyz - u_origin;
            bool faces = vpl_faces_box(p, v.normal.xyz, centre, half_extent);
            if (faces && any(greaterThan(v.flux.rgb, vec3(0.0)))) {
                uint slot = atomicAdd(s_count, 1u);
                s_a[slot] = vec4(p, vpl_inv_clamp2(v, u_clamp2, u_clamp_cap2));
                s_b[slot] = vec4(v.normal.xyz, ISM_BASIS_OF(v.normal.xyz));  // w: its ISM basis
                s_c[slot] = vec4(v.flux.rgb, ISM_TILE_OF(first + idx));  // w: its ISM's tile
            }
        }
        barrier();
        uint count = s_count;
        for (uint j = 0u; j < count; ++j) {
            vec4 a = s_a[j], b = s_b[j];
            vec3 flux = s_c[j].rgb;
            for (int q = 0; q < PIXELS; ++q) {
                vec3 d = a.xyz - pos[q];
#if ISM
                float r;  // 1/|d|
                float w = vpl_geometry_pi_r(d, n[q], b.xyz, a.w, r);  // 1/π at the end
                if (w > 0.0) {  // only pairs that carry light pay for the lookup
                    float dist = dot(d, d) * r;
                    w *= ism_visibility_at(s_c[j].w, b.w, -d, dist, b.xyz, n[q], pos[q] + u_origin);
                }
#else
                float w = vpl_geometry_pi(d, n[q], b.xyz, a.w);  // 1/π at the end
#endif
                acc[q] += flux * w;
            }
        }
        barrier();
        if (tid == 0u) s_count = 0u;
        barrier();
    }
    // A subset of N/K² VPLs estimates the whole RSM: scale its sum by K².
    float scale = float(u_k * u_k) / PI;
    for (int q = 0; q < PIXELS; ++q)
        if (inside[q]) imageStore(u_out, px[q], vec4(live[q] ? acc[q] * scale : vec3(0.0), 0.0));
}
#endif
