// Near field of the one bounce (compute): the part of each VPL's 1/d² that its distance
// clamp leaves out (vpl.glsl), gathered from what the camera sees. For a receiver x, the
// surfaces y within their clamp radius d_min(y) add
//     L_direct(y) cosθ_x cosθ_y (1/d² − 1/d_min(y)²) dA_y,
// which together with the clamped VPL sum is the whole one-bounce integral again: corners
// keep their light, and no VPL makes a dot. Taps are spread log-uniformly in screen radius
// (density ∝ 1/r², like the kernel) out to the largest clamp radius; pixel (x, y) takes
// offset (x mod K) + K·(y mod K) of K² stratified rotations, and the interleave filter
// (gather_filter.glsl) averages each K×K block, as for the VPL subsets.
// Surfaces off screen or hidden from the camera are missed, and visibility between x and
// y is assumed (they are centimetres apart).
#include "common.glsl"
#include "vpl.glsl"
#include "random.glsl"
#include "nearfield_taps.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_far;       // the VPLs' clamped irradiance (W/m²), if u_add_far
uniform bool u_add_far;
uniform int u_k;               // the interleave filter's pattern
uniform sampler2D u_position;  // the G-buffer at this resolution
uniform sampler2D u_normal;
uniform sampler2D u_direct;    // direct radiance, at u_direct_scale × this resolution
uniform int u_direct_scale;
uniform float u_power_scale;   // the VPLs' flux unit (LightsSetup.power_scale)
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform float u_pixel_angle;   // a pixel's size at unit distance on the axis
uniform float u_clamp2;        // > 0: a global clamp, and no near field
uniform float u_clamp_cap2;
uniform int u_taps;
uniform uint u_seed;

const float MAX_RADIUS_PX = 64.0;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = textureSize(u_position, 0);
    if (any(greaterThanEqual(px, size))) return;
    vec3 far = u_add_far ? texelFetch(u_far, px, 0).rgb : vec3(0.0);
    vec4 x = texelFetch(u_position, px, 0);
    if (x.w == 0.0 || u_clamp2 > 0.0) {
        imageStore(u_out, px, vec4(far, 0.0));
        return;
    }
    vec3 n_x = texelFetch(u_normal, px, 0).xyz;
    float world_px = length(x.xyz - u_eye) * u_pixel_angle;  // metres per pixel at x
    float r_max = min(sqrt(u_clamp_cap2) / world_px, MAX_RADIUS_PX), r_min = 0.5;
    vec3 near = vec3(0.0);
    if (r_max > 1.0) {
        float span = log(r_max / r_min);
        int cell = px.x % u_k + u_k * (px.y % u_k), cells = u_k * u_k;
        vec2 shift = random2(0x85ebca6bu, u_seed);  // the same for every pixel of a frame
        vec2 u0 = fract(vec2((float(cell) + 0.5) / float(cells), float(cell) * 0.618034) + shift);
        TapWalk walk = tap_walk(u0, r_min, span, u_taps);
        for (int k = 0; k < u_taps; ++k) {
            float r = walk.r;
            ivec2 q = px + ivec2(round(r * walk.dir));
            tap_next(walk);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size)) || q == px) continue;
            // The tests that need only y's position first: most taps that fail do so
            // before their direct light and normal are fetched.
            vec4 y = texelFetch(u_position, q, 0);
            vec3 d = y.xyz - x.xyz;
            float d2 = dot(d, d), cos_x = dot(n_x, d);  // × |d|
            if (y.w == 0.0 || d2 >= u_clamp_cap2 || cos_x <= 0.0) continue;
            vec3 radiance =
                texelFetch(u_direct, min(q * u_direct_scale, textureSize(u_direct, 0) - 1), 0).rgb *
                u_power_scale;
            float exitance = PI * luminance(radiance);
            if (exitance <= 0.0) continue;
            float clamp2 = emitter_clamp2(exitance, 0.0, u_clamp_cap2);
            if (d2 >= clamp2) continue;
            // y's facet normal, packed in its position's w (gbuffer.glsl): one fetch less
            // per tap than the normal texture, and the same on the planes where the near
            // field matters most (corners).
            vec3 n_y = unpack_unit(y.w - 1.0);
            float cos_y = -dot(n_y, d);  // × |d|
            if (cos_y <= 0.0) continue;
            // World area of pixel q: its solid angle (cos³ off the axis) times distance²
            // over the cosine it is seen at.
            vec3 to_y = y.xyz - u_eye;
            float dist2 = dot(to_y, to_y);
            vec3 view = to_y * inversesqrt(dist2);
            float off_axis = max(dot(view, u_forward), 0.05);
            float area = u_pixel_angle * u_pixel_angle * off_axis * off_axis * off_axis * dist2
                       / max(abs(dot(n_y, view)), 0.05);
            float kernel = cos_x * cos_y / d2 * (1.0 / d2 - 1.0 / clamp2);
            // 1/pdf of the tap, per pixel²: 2π r² · span, over u_taps taps.
            near += radiance * (kernel * area * 2.0 * PI * r * r * span / float(u_taps));
        }
    }
    imageStore(u_out, px, vec4(far + near, 0.0));
}
#endif
