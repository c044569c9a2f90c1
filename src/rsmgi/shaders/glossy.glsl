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
// The BRDF is brdf.glsl's gltf_brdf, evaluated here in two halves: what depends on one
// surface alone (F0, α², the diffuse weight, Smith's root for the fixed direction) once per
// pixel or per staged VPL, and per pair only what needs both: the half vector, D·V with
// one reciprocal and the two Smith roots. The pair loop is bound by the card's special-
// function units (square roots, reciprocals), 17 a pair before this split and 7 after;
// tests/test_glossy.py holds the result to the brute-force sum of gltf_brdf.
#include "common.glsl"
#include "vpl.glsl"
#include "brdf.glsl"
#if ISM
#include "ism.glsl"
#endif

#if defined COMPUTE_SHADER
layout(local_size_x = TILE_X, local_size_y = TILE_Y) in;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_position;
uniform sampler2D u_normal;    // w: roughness (< 0: Lambertian)
uniform sampler2D u_albedo;    // a: metallic
uniform vec3 u_eye;
#include "gather_uniforms.glsl"

const int THREADS = TILE_X * TILE_Y;
// Staged VPL: (p, 1/d_min²), (n, α² or < 0: diffuse), (Φ, index), and for a glossy one
// (ω_in toward its light, n·ω_in), (F0, Smith's root at ω_in), (Φ_in, (1 − metallic)/π).
shared vec4 s_a[THREADS];
shared vec4 s_b[THREADS];
shared vec4 s_c[THREADS];
shared vec4 s_d[THREADS];
shared vec4 s_e[THREADS];
shared vec4 s_f[THREADS];
shared uint s_count;
shared uint s_glossy;  // pixels of this tile with a glossy surface
#include "tile_box.glsl"

// One surface's half of the glTF BRDF (gltf_brdf) for a fixed direction u (the viewer for
// a receiver, the light for a VPL), at cosine c_u = clamp(n·u): F0, α², the root of
// Smith's term at u, and the diffuse weight (1 − metallic)/π.
struct Lobe {
    vec3 f0;
    float a2, root_u, c_u, kd;
};

Lobe make_lobe(vec3 base, float metallic, float roughness, float c_u) {
    float r = max(roughness, VPL_ROUGHNESS_MIN);
    Lobe s;
    s.a2 = r * r * r * r;
    s.f0 = mix(vec3(DIELECTRIC_F0), base, metallic);
    s.c_u = c_u;
    s.root_u = sqrt(c_u * c_u * (1.0 - s.a2) + s.a2);
    s.kd = (1.0 - metallic) / PI;
    return s;
}

// The pair's half: Fresnel F and D·V for the other direction w (unit, n·w = c_w > 0),
// u the fixed one. f = (1 − F)·base·kd + F·D·V.
float lobe_dv(Lobe s, vec3 n, vec3 u, vec3 w, float c_w, out vec3 fresnel) {
    vec3 h = normalize(u + w);
    float n_h = clamp(dot(n, h), 0.0, 1.0), v_h = clamp(dot(u, h), 0.0, 1.0);
    float q = 1.0 - v_h, q2 = q * q;
    fresnel = s.f0 + (1.0 - s.f0) * (q2 * q2 * q);
    float t = n_h * n_h * (s.a2 - 1.0) + 1.0;
    float gu = c_w * s.root_u, gw = s.c_u * sqrt(c_w * c_w * (1.0 - s.a2) + s.a2);
    // D·V = α²/(π t²) · 1/(2 (gu + gw)), with one reciprocal
    return s.a2 / (2.0 * PI * t * t * max(gu + gw, 1e-30));
}

void stage_vpl(uint slot, Vpl w, vec3 p, int index) {
    s_a[slot] = vec4(p, vpl_inv_clamp2(w, u_clamp2, u_clamp_cap2));
    s_c[slot] = vec4(w.flux.rgb, float(index));  // w: index, for its ISM
    if (w.normal.w < 0.0) {
        s_b[slot] = vec4(w.normal.xyz, -1.0);
        return;
    }
    vec2 lobe = unpack_lobe(w.normal.w);  // (roughness, metallic)
    vec3 incident = w.incident.rgb, wi = unpack_unit(w.incident.a);
    // flux = Φ_in ⊙ base: the base colour back, where any light arrived.
    vec3 base = mix(vec3(0.0), w.flux.rgb / max(incident, vec3(1e-30)), greaterThan(incident, vec3(0.0)));
    float n_i = dot(w.normal.xyz, wi);
    Lobe s = make_lobe(base, lobe.y, lobe.x, max(n_i, 0.0));
    // n·ω_in ≤ 0: gltf_brdf's f = 0, so the VPL sends nothing (Φ_in = kd = 0 say so)
    bool sends = n_i > 0.0;
    s_b[slot] = vec4(w.normal.xyz, s.a2);
    s_d[slot] = vec4(wi, s.c_u);
    s_e[slot] = vec4(s.f0, s.root_u);
    s_f[slot] = sends ? vec4(incident, s.kd) : vec4(0.0);
}

// What staged VPL j sends toward w (unit, from it, at cosine c_w with its normal) per
// unit G: Φ/π for a diffuse VPL, Φ_in ⊙ f_v(ω_in, w) for a glossy one.
vec3 vpl_emission(uint j, vec3 w, float c_w) {
    vec4 b = s_b[j], c = s_c[j];
    if (b.w < 0.0) return c.rgb / PI;
    vec4 d = s_d[j], e = s_e[j], f = s_f[j];
    Lobe s;
    s.f0 = e.rgb;
    s.a2 = b.w;
    s.root_u = e.w;
    s.c_u = d.w;
    vec3 fresnel;
    float dv = lobe_dv(s, b.xyz, d.xyz, w, c_w, fresnel);
    // Φ_in ⊙ base = Φ (both are 0 where no light arrived)
    return (1.0 - fresnel) * (c.rgb * f.w) + fresnel * (f.rgb * dv);
}

void main() {
    int sx = int(gl_WorkGroupID.z) % u_k, sy = int(gl_WorkGroupID.z) / u_k;
    uint tid = gl_LocalInvocationIndex;
    if (tid == 0u) {
        s_count = 0u;
        s_glossy = 0u;
    }
    barrier();
    ivec2 px = ivec2(gl_GlobalInvocationID.xy) * u_k + ivec2(sx, sy);
    bool inside = all(lessThan(px, u_image_size));
    ivec2 at = min(px, u_image_size - 1);
    vec4 p4 = texelFetch(u_position, at, 0);
    vec4 n4 = texelFetch(u_normal, at, 0);
    vec4 a4 = texelFetch(u_albedo, at, 0);
    bool live = inside && p4.w != 0.0;
    bool glossy = live && n4.w >= 0.0;
    if (glossy) atomicAdd(s_glossy, 1u);
    vec3 x = p4.xyz - u_origin, n = n4.xyz, base = a4.rgb;
    vec3 v = normalize(u_eye - p4.xyz);
    vec3 lambert = diffuse_brdf(base);
    // n·v is clamped to a small positive value rather than cut, as in gltf_brdf
    Lobe rx = make_lobe(base, a4.a, n4.w, clamp(dot(n, v), 1e-4, 1.0));
    vec3 kd_x = base * rx.kd;
    vec3 lo = live ? x : vec3(1e30), hi = live ? x : vec3(-1e30);
    tile_box(tid, lo, hi);  // its barriers also publish s_glossy
    bool tile_glossy = s_glossy != 0u;
    if (lo.x > hi.x) {  // background only (uniform across the group)
        if (inside) imageStore(u_out, px, vec4(0.0));
        return;
    }
    vec3 centre = 0.5 * (lo + hi), half_extent = 0.5 * (hi - lo);
    vec3 acc = vec3(0.0);

    int per_subset = u_count / (u_k * u_k);
    int first = int(gl_WorkGroupID.z) * per_subset;
    for (int start = 0; start < per_subset; start += THREADS) {
        int idx = start + int(tid);
        if (idx < per_subset) {
            Vpl w = vpls[first + idx];
            vec3 p = w.position.xyz - u_origin;
            bool lit = any(greaterThan(w.flux.rgb + w.incident.rgb, vec3(0.0)));
            bool wanted = tile_glossy || w.normal.w >= 0.0;
            if (lit && wanted && vpl_faces_box(p, w.normal.xyz, centre, half_extent))
                stage_vpl(atomicAdd(s_count, 1u), w, p, first + idx);
        }
        barrier();
        uint count = s_count;
        for (uint j = 0u; live && j < count; ++j) {
            vec4 a = s_a[j], b = s_b[j];
            if (!glossy && b.w < 0.0) continue;  // both diffuse: the other stages have it
            vec3 d = a.xyz - x;
            float d2 = max(dot(d, d), 1e-12);
            float c_x = dot(n, d), c_y = -dot(b.xyz, d);
            if (c_x <= 0.0 || c_y <= 0.0) continue;
            float rd = inversesqrt(d2), inv = rd * rd;
            float g = c_x * c_y * inv * min(inv, a.w);  // vpl_geometry_pi
            float dist = d2 * rd;
#if ISM
            // (the map's frame not staged: 6 vec4s a VPL already, at GL's 32 KB minimum)
            g *= ism_visibility(int(s_c[j].w), -d, dist, b.xyz, n);
            if (g <= 0.0) continue;
#endif
            vec3 l = d * rd;
            vec3 f = lambert;
            if (glossy) {
                vec3 fresnel;
                float dv = lobe_dv(rx, n, v, l, c_x * rd, fresnel);
                f = (1.0 - fresnel) * kd_x + fresnel * dv;
            }
            vec3 e = vpl_emission(j, -l, clamp(c_y * rd, 1e-4, 1.0));  // gltf_brdf's n·v
            acc += g * (f * e - lambert * (s_c[j].rgb / PI));
        }
        barrier();
        if (tid == 0u) s_count = 0u;
        barrier();
    }
    if (inside) imageStore(u_out, px, vec4(acc * float(u_k * u_k), 0.0));
}
#endif
