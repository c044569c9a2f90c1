// Imperfect shadow maps, step 3: pull-push hole filling over each VPL's map. Level 0 is
// the splatted atlas (empty = -1); pull averages the valid texels of each 2×2 block into
// the next level; push fills every empty texel from its (already filled) parent. Levels
// stop at one texel per map, so maps never mix.
#if defined COMPUTE_SHADER
layout(local_size_x = PYRAMID_GROUP, local_size_y = PYRAMID_GROUP) in;
layout(r32f, binding = OUT_IMAGE) uniform image2D u_dst;
layout(r32ui, binding = OUT_IMAGE_2) uniform uimage2D u_atlas;
uniform sampler2D u_raster_atlas;  // --ism-splat raster: R32F nearest distances, 1e30 = empty
uniform sampler2D u_pyramid;
// 3: empty the atlas (all bits set) before splatting; 0: level 0 from the atlas;
// 1: pull into level l; 2: push into level l; 4: empty the raster atlas (u_dst = it);
// 5: level 0 from the raster atlas.
uniform int u_stage;
uniform int u_level;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(u_dst)))) return;
    if (u_stage == 3) {
        imageStore(u_atlas, p, uvec4(0xffffffffu));
    } else if (u_stage == 4) {
        imageStore(u_dst, p, vec4(1e30));
    } else if (u_stage == 5) {
        float v = texelFetch(u_raster_atlas, p, 0).r;
        imageStore(u_dst, p, vec4(v >= 1e29 ? -1.0 : v));
    } else if (u_stage == 0) {
        uint bits = imageLoad(u_atlas, p).r;
        imageStore(u_dst, p, vec4(bits == 0xffffffffu ? -1.0 : uintBitsToFloat(bits)));
    } else if (u_stage == 1) {
        float sum = 0.0, count = 0.0;
        for (int k = 0; k < 4; ++k) {
            float v = texelFetch(u_pyramid, p * 2 + ivec2(k & 1, k >> 1), u_level - 1).r;
            if (v >= 0.0) { sum += v; count += 1.0; }
        }
        imageStore(u_dst, p, vec4(count > 0.0 ? sum / count : -1.0));
    } else {
        float v = texelFetch(u_pyramid, p, u_level).r;
        if (v < 0.0) imageStore(u_dst, p, vec4(texelFetch(u_pyramid, p / 2, u_level + 1).r));
    }
}
#endif
