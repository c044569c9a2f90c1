// The depth/normal-aware upsample's taps, shared by upsample.glsl and the interleave
// filter's vertical pass with UPSAMPLE (--glossy-scale 0.5, where the filter adds the
// glossy part's upsampled irradiance itself: the full-resolution G-buffer is read once and
// the upsampled irradiance never stored). The four nearest half-res samples, weighted
// bilinearly and only where they lie on this pixel's surface; if none does, the one
// closest to its tangent plane. No light crosses a depth discontinuity. With
// MATERIAL_CLASSES only samples of this pixel's class (glossy or Lambertian, normal.w)
// count, the fallback too; a pixel with none of its class takes 0.
// UPSAMPLE_SECOND: a second signal of the same samples (the glossy radiance), the same weights.
uniform sampler2D u_low_irradiance;
#if UPSAMPLE_SECOND
uniform sampler2D u_low_second;
#endif
uniform sampler2D u_low_position;
uniform sampler2D u_low_normal;

// Pixel p's values of the half-resolution signals: x its position, n4 its normal (w:
// roughness, < 0 Lambertian), tol its plane tolerance (world units), normal_cos the
// smallest accepted n · m.
void upsample_taps(ivec2 p, vec3 x, vec4 n4, float tol, float normal_cos, out vec3 e_out,
                   out vec3 e2_out) {
    vec3 n = n4.xyz;
    ivec2 low_size = textureSize(u_low_position, 0);
    // Half-res sample j sits at full-res pixel 2j (the downsample's top-left choice; with
    // PREFER_GLOSSY it may be another pixel of its block, weighted as if at 2j).
    vec2 f = vec2(p) * 0.5;
    ivec2 base = ivec2(floor(f));
    vec2 t = f - vec2(base);
    vec3 sum = vec3(0.0), sum2 = vec3(0.0);
    float weight = 0.0, best = 1e30;
    vec3 fallback = vec3(0.0), fallback2 = vec3(0.0);
    // Each tap's texels fetched after its tests: fetching all four taps' first, so that
    // they overlap, measured slower (the fused filter 0.183 -> 0.264 ms on the H100).
    for (int j = 0; j < 4; ++j) {
        ivec2 o = ivec2(j & 1, j >> 1);
        ivec2 q = min(base + o, low_size - 1);
        vec4 y = texelFetch(u_low_position, q, 0);
        if (y.w == 0.0) continue;
        vec4 m4 = texelFetch(u_low_normal, q, 0);
        if (MATERIAL_CLASSES != 0 && (m4.w >= 0.0) != (n4.w >= 0.0)) continue;
        vec3 m = m4.xyz;
        float plane = abs(dot(n, y.xyz - x));
        vec3 e = texelFetch(u_low_irradiance, q, 0).rgb;
#if UPSAMPLE_SECOND
        vec3 e2 = texelFetch(u_low_second, q, 0).rgb;
#else
        vec3 e2 = vec3(0.0);
#endif
        float bilinear = (o.x == 1 ? t.x : 1.0 - t.x) * (o.y == 1 ? t.y : 1.0 - t.y);
        if (plane <= tol && dot(n, m) >= normal_cos) {
            sum += (bilinear + 1e-3) * e;
            sum2 += (bilinear + 1e-3) * e2;
            weight += bilinear + 1e-3;
        }
        float score = plane + (1.0 - dot(n, m)) * tol;
        if (score < best) { best = score; fallback = e; fallback2 = e2; }
    }
    e_out = weight > 0.0 ? sum / weight : fallback;
    e2_out = weight > 0.0 ? sum2 / weight : fallback2;
}
