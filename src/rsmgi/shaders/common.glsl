// Shared by every rsmgi shader. Constants that Python also knows arrive as #defines
// (LIGHT_SPOT, LIGHT_DIRECTIONAL, VPL_BINDING, ...), never written here a second time.
const float PI = 3.14159265358979;

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

// Spot profile of Mitsuba's `spot` emitter: 1 inside the beam width, falling linearly in
// angle to 0 at the cutoff angle.
float spot_falloff(float cos_theta, float beam, float cutoff) {
    float theta = acos(clamp(cos_theta, -1.0, 1.0));
    if (theta >= cutoff) return 0.0;
    if (theta <= beam) return 1.0;
    return (cutoff - theta) / max(cutoff - beam, 1e-6);
}
