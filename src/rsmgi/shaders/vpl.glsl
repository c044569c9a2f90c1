// The VPL buffer: one diffuse point emitter per entry, flux in watts per channel.
// Python allocates VPL_STRIDE_VEC4 vec4s per VPL; the check below keeps both in step.
struct Vpl {
    vec4 position;  // xyz world position, w unused
    vec4 normal;    // xyz unit normal of the emitting surface
    vec4 flux;      // rgb flux (W), a = radius of the light volume (m)
};
#if VPL_STRIDE_VEC4 != 3
#error "Vpl struct and VPL_STRIDE_VEC4 disagree"
#endif

// Radius outside which a VPL's irradiance Φ cosθ_vpl cosθ_x / (π d²) is below u_e_cut
// (bounding both cosines by 1): d = sqrt(Φ / (π E_cut)), times the artist radius scale.
float volume_radius(vec3 flux, float e_cut, float radius_scale) {
    return radius_scale * sqrt(max(luminance(flux), 0.0) / (PI * e_cut));
}

// The VPL term, the one place it is written: π times the geometry factor of a diffuse
// VPL at y (normal n_y) lighting x (normal n_x), cosθ_x cosθ_y / max(d², d_min²), with
// d = y − x and cosθ = (n·d)/|d|, so (n_x·d)⁺(−n_y·d)⁺ / (d² · max(d², d_min²)): one
// reciprocal, no square root. d is taken as y − x directly: expanding |d|² = |y|² + |x|²
// − 2x·y saves two operations but loses all precision where a VPL nearly touches x.
float vpl_geometry_pi(vec3 d, vec3 n_x, vec3 n_y, float inv_clamp2) {
    float inv = 1.0 / max(dot(d, d), 1e-12);
    return max(dot(n_x, d), 0.0) * max(-dot(n_y, d), 0.0) * inv * min(inv, inv_clamp2);
}

// Irradiance (W/m²) at x with normal n from one VPL, singularity clamped at clamp_d.
vec3 vpl_irradiance(Vpl v, vec3 x, vec3 n, float clamp_d) {
    float w = vpl_geometry_pi(v.position.xyz - x, n, v.normal.xyz, 1.0 / (clamp_d * clamp_d));
    return v.flux.rgb * (w / PI);
}
