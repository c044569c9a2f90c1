// A few milliseconds of GPU work, queued before each benchmarked frame so that the CPU has
// submitted the whole frame before the GPU reaches it: the frame's timer queries then
// measure the GPU's work, not the gaps while Python issues commands.
#if defined COMPUTE_SHADER
layout(local_size_x = POINT_GROUP) in;
layout(std430, binding = PAD_BINDING) buffer Sink { float sink[]; };
uniform int u_iterations;
void main() {
    float a = float(gl_GlobalInvocationID.x) * 1e-7, b = 0.9999, c = 1e-7;
    for (int i = 0; i < u_iterations; ++i) a = fma(a, b, c);
    if (a == 12345.678) sink[0] = a;  // never true; keeps the loop alive
}
#endif
