// Depth/normal-aware upsampling of half-resolution irradiance (upsample_taps.glsl); with
// SECOND a second signal of the same pixels (the glossy radiance), the same weights.
#include "common.glsl"

#if defined COMPUTE_SHADER
#define UPSAMPLE_SECOND SECOND
#include "upsample_taps.glsl"
layout(local_size_x = IMAGE_GROUP, local_size_y = IMAGE_GROUP) in;
layout(OUT_FORMAT, binding = OUT_IMAGE) writeonly uniform image2D u_out;
#if SECOND
layout(OUT_FORMAT, binding = OUT_IMAGE_2) writeonly uniform image2D u_out_2;
#endif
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
    vec3 e = vec3(0.0), e2 = vec3(0.0);
    if (x.w != 0.0) {
        float tol = u_plane_tolerance * distance(x.xyz, u_eye);
        upsample_taps(p, x.xyz, texelFetch(u_normal, p, 0), tol, u_normal_cos, e, e2);
    }
    imageStore(u_out, p, vec4(e, 0.0));
#if SECOND
    imageStore(u_out_2, p, vec4(e2, 0.0));
#endif
}
#endif
