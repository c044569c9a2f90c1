// The VPL buffer: one point emitter per entry, flux in watts per channel times the frame's
// power scale (rsm_texel.glsl), as every power, exitance and irradiance here. Every stage
// treats a VPL as diffuse, with `flux` (its surface's base colour × the light it
// received); the glossy stage (glossy.glsl) adds the difference that a glossy VPL's lobe,
// or a glossy receiver, makes.
// Python allocates VPL_STRIDE_VEC4 vec4s per VPL; the check below keeps both in step.
struct Vpl {
    vec4 position;  // xyz world position, w = exitance luminance of its surface (W/m²)
    vec4 normal;    // xyz unit normal of the emitting surface, w = its lobe (brdf.glsl
                    // pack_lobe; LAMBERT_ROUGHNESS: diffuse)
    vec4 flux;      // rgb flux (W), a = radius of the light volume (m)
    vec4 incident;  // glossy VPLs: rgb watts received (before the base colour, scaled like
                    // flux), a = the direction toward the light (pack_unit)
};
#if VPL_STRIDE_VEC4 != 4
#error "Vpl struct and VPL_STRIDE_VEC4 disagree"
#endif

// Radius outside which a VPL's irradiance Φ cosθ_vpl cosθ_x / (π d²) is below u_e_cut
// (bounding both cosines by 1): d = sqrt(Φ / (π E_cut)), times the artist radius scale.
float volume_radius(vec3 flux, float e_cut, float radius_scale) {
    return radius_scale * sqrt(max(luminance(flux), 0.0) / (PI * e_cut));
}

// The VPL term, the one place it is written: π times the geometry factor of a diffuse
// VPL at y (normal n_y) lighting x (normal n_x), cosθ_x cosθ_y / max(d², d_min²), with
// d = y − x and cosθ = (n·d)/|d|, so (n_x·d)⁺(−n_y·d)⁺ / (d² · max(d², d_min²)), from
// inv = 1/d². d is taken as y − x directly: expanding |d|² = |y|² + |x|² − 2x·y saves two
// operations but loses all precision where a VPL nearly touches x.
float vpl_geometry_inv(vec3 d, vec3 n_x, vec3 n_y, float inv, float inv_clamp2) {
    return max(dot(n_x, d), 0.0) * max(-dot(n_y, d), 0.0) * inv * min(inv, inv_clamp2);
}

// With one reciprocal, no square root.
float vpl_geometry_pi(vec3 d, vec3 n_x, vec3 n_y, float inv_clamp2) {
    return vpl_geometry_inv(d, n_x, n_y, 1.0 / max(dot(d, d), 1e-12), inv_clamp2);
}

// With one inverse square root, which also gives 1/|d| (r), for the loops that need the
// distance too (ISM lookups, glossy lobes): one special-function op a pair fewer than a
// reciprocal and a square root (the glossy gather 0.566 -> 0.556 ms on the H100).
float vpl_geometry_pi_r(vec3 d, vec3 n_x, vec3 n_y, float inv_clamp2, out float r) {
    r = inversesqrt(max(dot(d, d), 1e-12));
    return vpl_geometry_inv(d, n_x, n_y, r * r, inv_clamp2);
}

// The distance clamp, split with the near field (docs/technique.md): a VPL stands for a
// patch of lit surface of area A = Φ/M (flux over exitance), and no point receives more
// from it than from a disc of that area, so its 1/d² is clamped at a multiple of the
// disc's radius, d_min² = VPL_DISC_SCALE · A/π (twice the radius: the clamped kernel is
// then smooth over the VPLs' spacing, and their sum of it is accurate even in corners).
// Every VPL takes A = Φ̄/M with Φ̄ the mean flux luminance of the lit VPLs,
// a function of the emitting surface alone, so that the near-field pass (nearfield.glsl),
// which adds back the clamped part Σ L cosθ cosθ' (1/d² − 1/d_min²) dA from what the
// camera sees, removes exactly what the clamp took; capped at u_clamp_cap2. A global
// clamp (--clamp-distance, clamp2 > 0) replaces it, with no near field.
#ifndef VPL_STATS_ACCESS
#define VPL_STATS_ACCESS readonly  // vpl_stats.glsl, which writes it, defines it empty
#endif
layout(std430, binding = VPL_STATS_BINDING) VPL_STATS_ACCESS buffer VplStats {
    vec4 vpl_stats;  // x = Φ̄ (W, luminance), y = lit VPLs
};

float emitter_clamp2(float exitance, float clamp2, float cap2) {
    if (clamp2 > 0.0) return clamp2;
    return min(VPL_DISC_SCALE * vpl_stats.x / (PI * max(exitance, 1e-30)), cap2);
}

float vpl_inv_clamp2(Vpl v, float clamp2, float cap2) {
    return 1.0 / max(emitter_clamp2(v.position.w, clamp2, cap2), 1e-12);
}

// Irradiance (W/m²) at x with normal n from one VPL, its singularity clamped.
vec3 vpl_irradiance(Vpl v, vec3 x, vec3 n, float clamp2, float cap2) {
    float inv = vpl_inv_clamp2(v, clamp2, cap2);
    return v.flux.rgb * (vpl_geometry_pi(v.position.xyz - x, n, v.normal.xyz, inv) / PI);
}
