// What one RSM texel holds, for the raster RSM (rsm.glsl) and the compute one
// (rsm_rebuild.glsl). Needs the light module's functions.

// The frame's signals are in units of its power scale (lights/base.py LightsSetup
// power_scale, a power of two): the RSM's flux and incident power, and so every VPL's flux
// and the indirect light, are stored multiplied by it; compose and the views divide.
uniform float u_power_scale;

// The power (W) arriving through this texel, times the power scale.
vec3 rsm_incident(vec3 p, vec2 ndc) { return light_texel_power(p, ndc) * u_power_scale; }

// The surface area this texel covers: the power through it over the irradiance it makes
// (any light kind). Grazing surfaces are capped at 20× the area seen face-on.
float texel_area(vec3 p, vec3 n, vec2 ndc) {
    vec3 toward = light_toward(p);
    float face_on = luminance(light_irradiance(p, toward));
    float power = luminance(light_texel_power(p, ndc));
    float cos_theta = max(abs(dot(n, toward)), 0.05);
    return face_on > 0.0 ? max(power / (face_on * cos_theta), 1e-30) : 1e-30;
}
