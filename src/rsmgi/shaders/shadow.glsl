// Shadow lookup in the RSM's distance channel with 3x3 bilinear percentage-closer filtering.
uniform sampler2D u_rsm_position;  // w = distance along the light
uniform mat4 u_light_view_proj;
uniform float u_texel_world;       // world size of one RSM texel at unit distance (spot) or absolute

float light_distance(vec3 p) {
    if (u_light_kind == LIGHT_SPOT) return length(p - u_light_pos);
    return dot(p - u_light_pos, u_light_axis);
}

float shadow_visibility(vec3 p, vec3 n) {
    float dist = light_distance(p);
    float texel = u_light_kind == LIGHT_SPOT ? u_texel_world * dist : u_texel_world;
    // The filter compares against texels up to two texels away; on a surface tilted by θ
    // from the light those lie up to 2·texel·tanθ nearer the light. A normal offset plus
    // that slope-scaled bias keep lit surfaces free of acne.
    vec3 wl = u_light_kind == LIGHT_SPOT ? normalize(u_light_pos - p) : -u_light_axis;
    float c = clamp(dot(n, wl), 0.05, 1.0);
    float tan_theta = min(sqrt(1.0 - c * c) / c, 10.0);
    vec3 q = p + n * (1.0 * texel);
    vec4 clip = u_light_view_proj * vec4(q, 1.0);
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    float d_recv = light_distance(q) - texel * (0.5 + 3.0 * tan_theta);
    ivec2 size = textureSize(u_rsm_position, 0);
    vec2 st = uv * vec2(size) - 0.5;
    ivec2 base = ivec2(floor(st));
    vec2 f = st - floor(st);
    float lit = 0.0;
    for (int j = 0; j < 4; ++j) {
        float wy = j == 0 ? 1.0 - f.y : (j == 3 ? f.y : 1.0);
        for (int i = 0; i < 4; ++i) {
            float wx = i == 0 ? 1.0 - f.x : (i == 3 ? f.x : 1.0);
            ivec2 t = clamp(base + ivec2(i - 1, j - 1), ivec2(0), size - 1);
            float occluder = texelFetch(u_rsm_position, t, 0).w;
            // 0 = no surface in that texel: nothing to cast a shadow.
            lit += wx * wy * (occluder == 0.0 || occluder >= d_recv ? 1.0 : 0.0);
        }
    }
    return lit / 9.0;
}
