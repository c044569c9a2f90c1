// Depth/normal-aware upsampling of half-resolution irradiance: the four nearest half-res
// samples, weighted bilinearly and only where they lie on this pixel's surface; if none
// does, the one closest to its tangent plane. No light crosses a depth discontinuity.
// With MATERIAL_CLASSES (--glossy-scale 0.5) only samples of this pixel's class (glossy or
// Lambertian, normal.w) count, the fallback too; a pixel with none of its class takes 0.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
uniform sampler2D u_low_irradiance;
#if SECOND  // a second signal of the same pixels (the glossy radiance), the same weights
layout(OUT_FORMAT, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_2;
uniform sampler2D u_low_second;
#endif
uniform sampler2D u_low_position;
uniform sampler2D u_low_normal;
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform vec3 u_eye;
uniform float u_plane_tolerance;
uniform float u_normal_cos;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = textureSize(u_position, 0);
    if (any(greaterThanEqual(p, size))) return;
    vec4 x = texelFetch(u_position, p, 0);
    if (x.w == 0.0) {
        imageStore(u_out, p, vec4(0.0));
#if SECOND
        imageStore(u_out_2, p, vec4(0.0));
#endif
        return;
    }
    vec4 n4 = texelFetch(u_normal, p, 0);
    vec3 n = n4.xyz;
    float tol = u_plane_tolerance * distance(x.xyz, u_eye);
    ivec2 low_size = textureSize(u_low_position, 0);
    // Half-res sample j sits at full-res pixel 2j (the downsample's top-left choice; with
    // PREFER_GLOSSY it may be another pixel of its block, weighted as if at 2j).
    vec2 f = vec2(p) * 0.5;
    ivec2 base = ivec2(floor(f));
    vec2 t = f - vec2(base);
    vec3 sum = vec3(0.0), sum2 = vec3(0.0);
    float weight = 0.0, best = 1e30;
    vec3 fallback = vec3(0.0), fallback2 = vec3(0.0);
    for (int j = 0; j < 4; ++j) {
        ivec2 o = ivec2(j & 1, j >> 1);
        ivec2 q = min(base + o, low_size - 1);
        vec4 y = texelFetch(u_low_position, q, 0);
        if (y.w == 0.0) continue;
        vec4 m4 = texelFetch(u_low_normal, q, 0);
        if (MATERIAL_CLASSES != 0 && (m4.w >= 0.0) != (n4.w >= 0.0)) continue;
        vec3 m = m4.xyz;
        float plane = abs(dot(n, y.xyz - x.xyz));
        vec3 e = texelFetch(u_low_irradiance, q, 0).rgb;
#if SECOND
        vec3 e2 = texelFetch(u_low_second, q, 0).rgb;
#else
        vec3 e2 = vec3(0.0);
#endif
        float bilinear = (o.x == 1 ? t.x : 1.0 - t.x) * (o.y == 1 ? t.y : 1.0 - t.y);
        if (plane <= tol && dot(n, m) >= u_normal_cos) {
            sum += (bilinear + 1e-3) * e;
            sum2 += (bilinear + 1e-3) * e2;
            weight += bilinear + 1e-3;
        }
        float score = plane + (1.0 - dot(n, m)) * tol;
        if (score < best) { best = score; fallback = e; fallback2 = e2; }
    }
    imageStore(u_out, p, vec4(weight > 0.0 ? sum / weight : fallback, 0.0));
#if SECOND
    imageStore(u_out_2, p, vec4(weight > 0.0 ? sum2 / weight : fallback2, 0.0));
#endif
}
#endif
