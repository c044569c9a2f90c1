// The compute rasterizer's target (raster.glsl): two uints per pixel, row by row, the
// triangle id (as visibility.glsl writes it) then the depth's float bits. With 64-bit
// atomics the pair is one uint64 (depth in the high word), resolved by one atomicMin;
// without them a depth pass takes the min depth and an id pass the min id at that depth.
// Cleared to all ones: a depth word of all ones is an empty pixel (and an id of all ones,
// which no pixel can have once the id pass has run, is treated as one too).
const uint RASTER_EMPTY = 0xffffffffu;

#if !defined RASTER_WRITES
layout(std430, binding = RASTER_TARGET_BINDING) readonly buffer RasterTarget { uint target[]; };

// (id, depth bits) of pixel px of a target `size` wide.
uvec2 raster_hit(ivec2 px, ivec2 size) {
    int i = 2 * (px.y * size.x + px.x);
    return uvec2(target[i], target[i + 1]);
}
#endif
