// Near field of the one bounce from the light's RSM (compute; --near-field rsm): the part
// of each VPL's 1/d² that its distance clamp leaves out (vpl.glsl), as nearfield.glsl adds
// it, but gathered from the RSM texels about x's own texel in the light's view instead of
// the pixels about x on screen. The RSM holds every surface the light reaches, which are
// all the one bounce's emitters, whether the camera sees them or not: the lit face of
// `wall`'s divider, which the camera sees edge-on, is never on screen. Each texel y is an
// emitter of its reflected flux Φ_y (W, power-scaled as the RSM holds it) over its area
// A_y, and adds, where d < d_min(y),
//     Φ_y/π cosθ_x cosθ_y (1/d² − 1/d_min(y)²)
// (d_min(y) from its exitance Φ_y/A_y, as a VPL there would have it). Taps are spread
// log-uniformly in texel radius (density ∝ 1/r², like the kernel), interleaved over K×K
// pixels as nearfield.glsl's. One dispatch per light, each adding to what the lights
// before it wrote. Emitters in another view of the same light (across a cube face's edge)
// are missed, and visibility between x and y is assumed. Compiled after the light's module.
#include "common.glsl"
#include "vpl.glsl"
#include "random.glsl"
#include "nearfield_taps.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(OUT_FORMAT, binding = OUT_IMAGE) uniform image2D u_out;
uniform sampler2D u_far_irradiance;  // the VPLs' clamped irradiance (W/m²), if u_add_far
uniform bool u_add_far;
uniform bool u_accumulate;         // false for the first light
uniform int u_k;                   // the interleave filter's pattern
uniform sampler2D u_position;      // the G-buffer at this resolution
uniform sampler2D u_normal;
uniform sampler2D u_rsm_position;  // the atlas: xyz world, w = the light's distance (0: empty)
uniform sampler2D u_rsm_normal;    // w = the texel's surface area (m²)
uniform sampler2D u_rsm_flux;      // rgb reflected flux (W), a = the facet normal (pack_unit)
uniform float u_rsm_size;          // texels per view
uniform float u_clamp2;            // > 0: a global clamp, and no near field
uniform float u_clamp_cap2;
uniform int u_taps;
uniform uint u_seed;

const float MAX_RADIUS_TEXELS = 64.0;

vec3 near_field(vec3 x, vec3 n_x, ivec2 px) {
    int view = light_view(x);
    vec2 st = light_uv(x, view) * u_rsm_size;  // x's place in its view, in texels
    // Emitters nearer the light than x sit farther out in the view than their distance
    // over x's texel size: twice that reach keeps them.
    float r_max = min(2.0 * sqrt(u_clamp_cap2) / light_texel(x), MAX_RADIUS_TEXELS);
    float r_min = 0.5;
    if (r_max <= 1.0) return vec3(0.0);
    float span = log(r_max / r_min);
    int cell = px.x % u_k + u_k * (px.y % u_k), cells = u_k * u_k;
    vec2 shift = random2(0x27d4eb2fu, u_seed);  // the same for every pixel of a frame
    vec2 u0 = fract(vec2((float(cell) + 0.5) / float(cells), float(cell) * 0.618034) + shift);
    ivec2 tile = ivec2(u_tile_origin[view]);
    vec3 near = vec3(0.0);
    TapWalk walk = tap_walk(u0, r_min, span, u_taps);
    for (int k = 0; k < u_taps; ++k) {
        float r = walk.r;
        vec2 t = st + r * walk.dir;
        tap_next(walk);
        if (any(lessThan(t, vec2(0.0))) || any(greaterThanEqual(t, vec2(u_rsm_size)))) continue;
        ivec2 q = tile + ivec2(t);
        vec4 y = texelFetch(u_rsm_position, q, 0);
        vec3 d = y.xyz - x;
        float d2 = dot(d, d), cos_x = dot(n_x, d);  // × |d|
        if (y.w == 0.0 || d2 >= u_clamp_cap2 || cos_x <= 0.0) continue;
        vec4 flux = texelFetch(u_rsm_flux, q, 0);
        float exitance = luminance(flux.rgb) / max(texelFetch(u_rsm_normal, q, 0).w, 1e-30);
        if (exitance <= 0.0) continue;
        float clamp2 = emitter_clamp2(exitance, 0.0, u_clamp_cap2);
        float cos_y = -dot(unpack_unit(flux.a), d);  // × |d|
        if (d2 >= clamp2 || cos_y <= 0.0) continue;
        float kernel = cos_x * cos_y / d2 * (1.0 / d2 - 1.0 / clamp2);
        // 1/pdf of the tap, per texel: 2π r² · span, over u_taps taps.
        near += flux.rgb * (kernel / PI * 2.0 * PI * r * r * span / float(u_taps));
    }
    return near;
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(u_position, 0)))) return;
    vec3 sum = u_accumulate ? imageLoad(u_out, px).rgb
                            : (u_add_far ? texelFetch(u_far_irradiance, px, 0).rgb : vec3(0.0));
    vec4 x = texelFetch(u_position, px, 0);
    if (x.w != 0.0 && u_clamp2 <= 0.0)
        sum += near_field(x.xyz, texelFetch(u_normal, px, 0).xyz, px);
    imageStore(u_out, px, vec4(sum, 0.0));
}
#endif
