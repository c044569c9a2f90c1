// Shared by every rsmgi shader. Constants that Python also knows arrive as #defines
// (VPL_BINDING, IMAGE_GROUP, ...), never written here a second time.
const float PI = 3.14159265358979;

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

// The diffuse (Lambertian) BRDF: the one place it is written.
vec3 diffuse_brdf(vec3 albedo) { return albedo / PI; }

// Spot profile of Mitsuba's `spot` emitter: 1 inside the beam width, falling linearly in
// angle to 0 at the cutoff angle.
float spot_falloff(float cos_theta, float beam, float cutoff) {
    float theta = acos(clamp(cos_theta, -1.0, 1.0));
    if (theta >= cutoff) return 0.0;
    if (theta <= beam) return 1.0;
    return (cutoff - theta) / max(cutoff - beam, 1e-6);
}

// Solid angle of the texel at `ndc` of a perspective view with tan(half fov) `tan_half`
// and texel size `texel` at unit distance: texel² · cos³α.
float perspective_texel_solid_angle(vec2 ndc, float tan_half, float texel) {
    vec2 plane = ndc * tan_half;
    return texel * texel * pow(1.0 + dot(plane, plane), -1.5);
}
