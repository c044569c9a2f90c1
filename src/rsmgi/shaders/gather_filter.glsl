// Interleaved sampling's geometry-aware filter: a (2K−1)² tent, weights (K−|dx|)(K−|dy|),
// applied as a horizontal then a vertical pass of 2K−1 taps. Along each axis the K
// residues of the interleaving pattern get the same total weight (K), so every VPL subset
// counts equally, and the tent is centred (a K×K box would shift the image by half a
// pixel and, measured, leaves 2–3× the error). A neighbour counts only if it lies on this
// pixel's surface: close to its tangent plane (relative to the distance from the camera)
// and with a similar normal. Each group stages its strip of pixels, with an apron of K−1
// on both sides, in shared memory, so every pixel is fetched once per pass. With SECOND,
// a second signal of the same pixels (the glossy radiance) is filtered with the same
// weights in the same pass: the G-buffer's taps, most of the bytes, are read once. With
// MATERIAL_CLASSES (--glossy-scale 0.5, whose signals differ between glossy and Lambertian
// receivers: docs/technique.md) a neighbour counts only if it is of this pixel's class
// too (normal.w: roughness, < 0 Lambertian). With UPSAMPLE (the vertical pass, there)
// the pass also upsamples the glossy part from half resolution (upsample_taps.glsl): it
// adds the upsampled irradiance to the filtered one and writes the upsampled radiance as
// its second output, so the upsample reads no G-buffer of its own and its irradiance is
// never stored.
#include "common.glsl"
#if MATERIAL_CLASSES && COMPACT
#error "the compact G-buffer carries no roughness"
#endif
#if UPSAMPLE && (SECOND || ADD)
#error "UPSAMPLE's radiance is the second output, and its irradiance the added signal"
#endif

#if defined COMPUTE_SHADER
#if HORIZONTAL
layout(local_size_x = FILTER_LONG, local_size_y = FILTER_SHORT) in;
const int ALONG = 64, ACROSS = 4;
const ivec2 STEP = ivec2(1, 0);
#else
layout(local_size_x = FILTER_SHORT, local_size_y = FILTER_LONG) in;
const int ALONG = 64, ACROSS = 4;
const ivec2 STEP = ivec2(0, 1);
#endif
const int APRON = K - 1, ROW = ALONG + 2 * APRON;
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_irradiance;
#if COMPACT
#include "compact.glsl"
#else
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform vec3 u_eye;
#endif
uniform float u_plane_tolerance;  // allowed plane distance / camera distance
uniform float u_normal_cos;       // smallest accepted n_i · n_j
#if ADD
uniform sampler2D u_add;          // added after filtering (the vertical pass)
#endif
#if SECOND
layout(OUT_FORMAT, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_2;
uniform sampler2D u_second;
shared vec4 s_sec[ACROSS * ROW];
#endif
#if UPSAMPLE
#define UPSAMPLE_SECOND 1
#include "upsample_taps.glsl"
layout(OUT_FORMAT, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_2;
#endif

shared vec4 s_pos[ACROSS * ROW];
shared vec4 s_nrm[ACROSS * ROW];
shared vec4 s_irr[ACROSS * ROW];

void main() {
    ivec2 size = textureSize(u_irradiance, 0);
    ivec2 lid = ivec2(gl_LocalInvocationID.xy);
    int a = HORIZONTAL != 0 ? lid.x : lid.y, b = HORIZONTAL != 0 ? lid.y : lid.x;
    ivec2 group = ivec2(gl_WorkGroupID.xy) * ivec2(gl_WorkGroupSize.xy);
    ivec2 across = HORIZONTAL != 0 ? ivec2(0, b) : ivec2(b, 0);
    for (int t = a; t < ROW; t += ALONG) {
        ivec2 q = group + across + STEP * (t - APRON);
        bool ok = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, size));
        ivec2 c = clamp(q, ivec2(0), size - 1);
#if COMPACT
        vec3 nrm;
        vec4 pos = compact_position(c, nrm);
        s_nrm[b * ROW + t] = vec4(nrm, 0.0);
#else
        vec4 pos = texelFetch(u_position, c, 0);
        s_nrm[b * ROW + t] = texelFetch(u_normal, c, 0);
#endif
        s_pos[b * ROW + t] = ok ? pos : vec4(0.0);
        s_irr[b * ROW + t] = texelFetch(u_irradiance, c, 0);
#if SECOND
        s_sec[b * ROW + t] = texelFetch(u_second, c, 0);
#endif
    }
    barrier();
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, size))) return;
    int centre = b * ROW + a + APRON;
    vec4 x = s_pos[centre];
    if (x.w == 0.0) {  // no light, nothing to add
        imageStore(u_out, p, vec4(0.0));
#if SECOND || UPSAMPLE
        imageStore(u_out_2, p, vec4(0.0));
#endif
        return;
    }
    vec3 n = s_nrm[centre].xyz;
    bool glossy = s_nrm[centre].w >= 0.0;
    float tol = u_plane_tolerance * distance(x.xyz, u_eye);
    vec3 sum = vec3(0.0), sum_2 = vec3(0.0);
    float weight = 0.0;
    for (int t = 1 - K; t < K; ++t) {
        vec4 y = s_pos[centre + t];
        vec3 m = s_nrm[centre + t].xyz;
        bool same = MATERIAL_CLASSES == 0 || (s_nrm[centre + t].w >= 0.0) == glossy;
        if (y.w != 0.0 && same && abs(dot(n, y.xyz - x.xyz)) <= tol && dot(n, m) >= u_normal_cos) {
            float w = float(K - abs(t));
            sum += w * s_irr[centre + t].rgb;
#if SECOND
            sum_2 += w * s_sec[centre + t].rgb;
#endif
            weight += w;
        }
    }
    vec3 filtered = sum / max(weight, 1.0);
#if ADD
    filtered += texelFetch(u_add, p, 0).rgb;
#endif
#if UPSAMPLE
    vec3 up, up_2;
    upsample_taps(p, x.xyz, s_nrm[centre], tol, u_normal_cos, up, up_2);
    // At a Lambertian receiver the sum is its irradiance, never below 0. Its two terms are
    // estimates from different VPL subsets, at different pixels: with few VPLs in a tiny
    // image, what the half-resolution term takes away for the glossy VPLs (ΔE′, signed)
    // could exceed what the full-resolution gather gave them (tests/test_glossy.py test11c).
    filtered = glossy ? filtered + up : max(filtered + up, vec3(0.0));
#endif
    imageStore(u_out, p, vec4(filtered, 0.0));
#if SECOND
    imageStore(u_out_2, p, vec4(sum_2 / max(weight, 1.0), 0.0));
#elif UPSAMPLE
    imageStore(u_out_2, p, vec4(up_2, 0.0));
#endif
}
#endif
