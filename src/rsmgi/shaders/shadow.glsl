// Shadow lookup in the light's RSM views (tiles of the atlas), from their distance
// channel, with 3x3 bilinear percentage-closer filtering kept inside the view's tile.
// Needs the light module's functions.
#include "lights/views.glsl"
uniform sampler2D u_rsm_position;  // the atlas; w = the light's distance
uniform float u_rsm_size;          // texels per view

float shadow_visibility(vec3 p, vec3 n) {
    float texel = light_texel(p);
    // The filter compares against texels up to two texels away; on a surface tilted by θ
    // from the light those lie up to 2·texel·tanθ nearer the light. A normal offset plus
    // that slope-scaled bias keep lit surfaces free of acne.
    float c = clamp(dot(n, light_toward(p)), 0.05, 1.0);
    float tan_theta = min(sqrt(1.0 - c * c) / c, 10.0);
    vec3 q = p + n * (1.0 * texel);
    int view = light_view(q);
    vec2 uv = light_uv(q, view);
    float d_recv = light_distance(q) - texel * (0.5 + 3.0 * tan_theta);
    // The 4×4 texels the filter reads stay inside this view's tile.
    vec2 tile = u_tile_origin[view];
    vec2 st = clamp(uv * u_rsm_size - 0.5, vec2(1.0), vec2(u_rsm_size - 2.001)) + tile;
    vec2 base = floor(st);
    vec2 f = st - base;
    // The tent over the 4×4 texels around the sample, from four textureGathers of the
    // distance channel (each returns 2×2 texels: (0,1), (1,1), (1,0), (0,0)).
    vec4 wx = vec4(1.0 - f.x, 1.0, 1.0, f.x), wy = vec4(1.0 - f.y, 1.0, 1.0, f.y);
    vec2 inv_size = 1.0 / vec2(textureSize(u_rsm_position, 0));
    float lit = 0.0;
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 2; ++i) {
            // The corner shared by texels base + (2i-1, 2j-1) ... base + (2i, 2j).
            vec2 corner = (base + vec2(2 * i, 2 * j)) * inv_size;
            vec4 occ = textureGather(u_rsm_position, corner, 3);
            // 0 = no surface in that texel: nothing to cast a shadow.
            vec4 pass_ = vec4(equal(occ, vec4(0.0))) + vec4(greaterThanEqual(occ, vec4(d_recv)));
            pass_ = min(pass_, vec4(1.0));
            float x0 = wx[2 * i], x1 = wx[2 * i + 1], y0 = wy[2 * j], y1 = wy[2 * j + 1];
            lit += pass_.w * x0 * y0 + pass_.z * x1 * y0 + pass_.x * x0 * y1 + pass_.y * x1 * y1;
        }
    }
    return lit / 9.0;
}
