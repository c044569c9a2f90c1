// Interleaved sampling's geometry-aware filter: a (2K−1)² tent, weights (K−|dx|)(K−|dy|),
// applied as a horizontal then a vertical pass of 2K−1 taps. Along each axis the K
// residues of the interleaving pattern get the same total weight (K), so every VPL subset
// counts equally, and the tent is centred (a K×K box would shift the image by half a
// pixel and, measured, leaves 2–3× the error). A neighbour counts only if it lies on this
// pixel's surface: close to its tangent plane (relative to the distance from the camera)
// and with a similar normal.
#include "common.glsl"

#if defined COMPUTE_SHADER
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) writeonly uniform image2D u_out;
uniform sampler2D u_irradiance;
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform vec3 u_eye;
uniform int u_k;
uniform ivec2 u_step;             // (1, 0) horizontal or (0, 1) vertical
uniform float u_plane_tolerance;  // allowed plane distance / camera distance
uniform float u_normal_cos;       // smallest accepted n_i · n_j

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = textureSize(u_position, 0);
    if (any(greaterThanEqual(p, size))) return;
    vec4 x = texelFetch(u_position, p, 0);
    if (x.w == 0.0) { imageStore(u_out, p, vec4(0.0)); return; }
    vec3 n = texelFetch(u_normal, p, 0).xyz;
    float tol = u_plane_tolerance * distance(x.xyz, u_eye);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int t = 1 - u_k; t < u_k; ++t) {
        ivec2 q = p + u_step * t;
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
        vec4 y = texelFetch(u_position, q, 0);
        vec3 m = texelFetch(u_normal, q, 0).xyz;
        if (y.w != 0.0 && abs(dot(n, y.xyz - x.xyz)) <= tol && dot(n, m) >= u_normal_cos) {
            float w = float(u_k - abs(t));
            sum += w * texelFetch(u_irradiance, q, 0).rgb;
            weight += w;
        }
    }
    imageStore(u_out, p, vec4(sum / max(weight, 1.0), 0.0));
}
#endif
