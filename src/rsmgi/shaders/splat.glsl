// Indirect light by splatting: one instanced low-poly sphere per VPL.
// Only back faces are drawn, with depth test GEQUAL against the G-buffer depth: a pixel's
// point can lie inside a convex volume only if the volume's back face lies behind it.
// That holds whether the camera is outside or inside the volume, so no per-VPL test is
// needed anywhere. The camera's far plane is at infinity, so no back face is clipped.
#include "common.glsl"
#include "vpl.glsl"

#if defined VERTEX_SHADER
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
in vec3 in_position;  // unit polyhedron that encloses the unit sphere
uniform mat4 u_view_proj;
flat out int v_vpl;
void main() {
    Vpl v = vpls[gl_InstanceID];
    v_vpl = gl_InstanceID;
    gl_Position = u_view_proj * vec4(v.position.xyz + in_position * v.flux.a, 1.0);
}
#endif

#include "splat_shade.glsl"
