// The glTF 2.0 metallic-roughness BRDF (the specification's appendix B), the GLSL twin of
// reference/brdf.py's gltf_brdf (tests/test_glossy.py holds them to each other):
//   f = (1 − F)·base·(1 − metallic)/π + F·D·V,  F = F0 + (1 − F0)(1 − v·h)⁵,
//   F0 = mix(DIELECTRIC_F0, base, metallic),  D: GGX, V: height-correlated Smith,
//   α = max(roughness, floor)² (scene/material.py gives the floors and why).
// A surface of roughness < 0 (LAMBERT_ROUGHNESS) is Lambertian: f = base/π.

// D·V: GGX's D = α²/(π t²), t = (n·h)²(α² − 1) + 1, times height-correlated Smith's
// V = 0.5/(n·l √((n·v)²(1 − α²) + α²) + n·v √((n·l)²(1 − α²) + α²)), with one reciprocal
// for both (with one inverse square root a pair, the glossy gather 0.566 → 0.556 ms on the
// H100). Neither denominator vanishes: t ≥ α² and n·v ≥ 1e-4 (gltf_split), α above its floor.
float ggx_dv(float n_h, float n_l, float n_v, float a2) {
    float t = n_h * n_h * (a2 - 1.0) + 1.0;
    float gv = n_l * sqrt(n_v * n_v * (1.0 - a2) + a2);
    float gl = n_v * sqrt(n_l * n_l * (1.0 - a2) + a2);
    return 0.5 * a2 / (PI * t * t * max(gv + gl, 1e-30));
}

// f(l, v) for unit world vectors toward the light (l) and the viewer (v) at normal n, as
// f = c.x + base·c.y − base²·c.z with scalars c: what does not, what does linearly and
// what does quadratically depend on the base colour (F = a + b·base with
// a = 0.04(1 − m)(1 − s⁵) + s⁵, b = m(1 − s⁵), s = 1 − v·h; c.z ≠ 0 only for 0 < m < 1).
// A filter can then smooth light demodulated by the base colour (glossy.glsl).
// n·v is clamped to a small positive value rather than cut: interpolated normals turn
// away from the camera at silhouettes, where a cut would leave black pixels.
vec3 gltf_split(float metallic, float roughness, float floor_roughness, vec3 n, vec3 l,
                vec3 v) {
    float n_l = dot(n, l);
    if (n_l <= 0.0) return vec3(0.0);
    float n_v = clamp(dot(n, v), 1e-4, 1.0);
    vec3 h = normalize(l + v);
    float n_h = clamp(dot(n, h), 0.0, 1.0), v_h = clamp(dot(v, h), 0.0, 1.0);
    float r = max(roughness, floor_roughness), a2 = r * r * r * r, m = metallic;
    float s = 1.0 - v_h, s2 = s * s, s5 = s2 * s2 * s;
    float dv = ggx_dv(n_h, n_l, n_v, a2);
    float a = DIELECTRIC_F0 * (1.0 - m) * (1.0 - s5) + s5, b = m * (1.0 - s5);
    return vec3(a * dv, (1.0 - a) * (1.0 - m) / PI + b * dv, b * (1.0 - m) / PI);
}

vec3 gltf_brdf(vec3 base, float metallic, float roughness, float floor_roughness, vec3 n,
               vec3 l, vec3 v) {
    vec3 c = gltf_split(metallic, roughness, floor_roughness, n, l, v);
    return c.x + base * c.y - base * base * c.z;
}

// What a surface that received power Φ_in from direction l sends toward v: Φ_in ⊙ f(l, v),
// from Φ = Φ_in ⊙ base (a VPL's flux) rather than base, which only Φ / Φ_in gives (three
// reciprocals a pair in the glossy gather): Φ_in·c.x + Φ·c.y − Φ⊙Φ/Φ_in·c.z, the last
// only for 0 < m < 1.
vec3 gltf_reflected(vec3 incident, vec3 flux, float metallic, float roughness,
                    float floor_roughness, vec3 n, vec3 l, vec3 v) {
    vec3 c = gltf_split(metallic, roughness, floor_roughness, n, l, v);
    vec3 reflected = incident * c.x + flux * c.y;
    if (metallic > 0.0 && metallic < 1.0)
        reflected -= c.z * mix(vec3(0.0), flux * (flux / max(incident, vec3(1e-30))),
                               greaterThan(incident, vec3(0.0)));
    return reflected;
}

// The BRDF of a G-buffer or VPL surface: Lambertian where roughness < 0.
vec3 surface_brdf(vec3 base, float metallic, float roughness, float floor_roughness, vec3 n,
                  vec3 l, vec3 v) {
    if (roughness < 0.0) return dot(n, l) > 0.0 ? diffuse_brdf(base) : vec3(0.0);
    return gltf_brdf(base, metallic, roughness, floor_roughness, n, l, v);
}

// (roughness, metallic) of a VPL, packed into one float as an integer below 2^24 (exact
// in float32): 12 bits each; LAMBERT_ROUGHNESS (< 0) for a Lambertian one.
float pack_lobe(float roughness, float metallic) {
    if (roughness < 0.0) return LAMBERT_ROUGHNESS;
    return floor(clamp(roughness, 0.0, 1.0) * 4095.0 + 0.5) * 4096.0
         + floor(clamp(metallic, 0.0, 1.0) * 4095.0 + 0.5);
}

vec2 unpack_lobe(float code) {
    if (code < 0.0) return vec2(LAMBERT_ROUGHNESS, 0.0);
    float r = floor(code / 4096.0);
    return vec2(r, code - r * 4096.0) / 4095.0;
}
