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

// A unit vector in one float channel: octahedral coordinates at 12 bits each, stored as an
// integer below 2^24 (exact in float32 and never a NaN pattern). Angular error < 0.06°.
vec2 sign_not_zero(vec2 v) { return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0); }

float pack_unit(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 o = n.z >= 0.0 ? n.xy : (1.0 - abs(n.yx)) * sign_not_zero(n.xy);
    vec2 q = floor(clamp(o * 0.5 + 0.5, 0.0, 1.0) * 4095.0 + 0.5);
    return q.x * 4096.0 + q.y;
}

vec3 unpack_unit(float f) {
    float qx = floor(f / 4096.0);
    vec2 o = vec2(qx, f - qx * 4096.0) / 4095.0 * 2.0 - 1.0;
    vec3 n = vec3(o, 1.0 - abs(o.x) - abs(o.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * sign_not_zero(n.xy);
    return normalize(n);
}

#if defined FRAGMENT_SHADER
// The plane of the triangle being rasterised (interpolated normals bend away from it, and
// the shadow test extends surfaces as planes), oriented like the shading normal n.
vec3 facet_normal(vec3 position, vec3 n) {
    vec3 g = cross(dFdx(position), dFdy(position));
    float len = length(g);
    if (len == 0.0) return n;
    g /= len;
    return dot(g, n) < 0.0 ? -g : g;
}
#endif
