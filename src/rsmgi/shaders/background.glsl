// "Clears" a G-buffer or RSM by drawing one full-screen triangle on the far plane with
// the depth test set to always: depth becomes 1 and every colour target 0. On compute
// GPUs such as the H100, glClear of float targets costs far more than this draw
// (1.3 ms against 0.07 ms for three 1080p targets, bench/raster_probe.py).
#if defined VERTEX_SHADER
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
#endif

#if defined FRAGMENT_SHADER
layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out vec4 out2;
void main() {
    out0 = vec4(0.0);
    out1 = vec4(0.0);
    out2 = vec4(0.0);
}
#endif
