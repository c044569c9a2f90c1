// What one RSM texel holds, for the raster RSM (rsm.glsl) and the compute one
// (rsm_rebuild.glsl). Needs the light module's functions.

// The surface area this texel covers: the power through it over the irradiance it makes
// (any light kind). Grazing surfaces are capped at 20× the area seen face-on.
float texel_area(vec3 p, vec3 n, vec2 ndc) {
    vec3 toward = light_toward(p);
    float face_on = luminance(light_irradiance(p, toward));
    float power = luminance(light_texel_power(p, ndc));
    float cos_theta = max(abs(dot(n, toward)), 0.05);
    return face_on > 0.0 ? max(power / (face_on * cos_theta), 1e-30) : 1e-30;
}
