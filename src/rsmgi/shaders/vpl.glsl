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

// Irradiance (W/m²) at x with normal n from one VPL, singularity clamped at clamp_d.
vec3 vpl_irradiance(Vpl v, vec3 x, vec3 n, float clamp_d) {
    vec3 d = v.position.xyz - x;
    float d2 = dot(d, d);
    vec3 w = d * inversesqrt(max(d2, 1e-20));
    float cos_x = max(dot(n, w), 0.0);
    float cos_v = max(dot(v.normal.xyz, -w), 0.0);
    return v.flux.rgb * (cos_x * cos_v / (PI * max(d2, clamp_d * clamp_d)));
}
