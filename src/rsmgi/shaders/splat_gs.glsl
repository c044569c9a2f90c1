// Indirect light by splatting, geometry-shader form: one point per VPL; the geometry
// shader emits a screen-aligned quad that bounds the projected sphere, at the depth of the
// sphere's farthest point, or a full-screen quad when the sphere reaches the near plane
// (the camera may be inside). Same fragment stage and depth test as `splat`.
#include "common.glsl"
#include "vpl.glsl"

#if defined VERTEX_SHADER
flat out int v_index;
void main() { v_index = gl_VertexID; }
#endif

#if defined GEOMETRY_SHADER
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
layout(std430, binding = VPL_BINDING) readonly buffer VplBuffer { Vpl vpls[]; };
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_near;
flat in int v_index[];
flat out int v_vpl;

void emit_quad(vec2 lo, vec2 hi, vec4 depth_clip) {
    // depth_clip = a clip-space point at the quad's depth; keep its z/w ratio.
    float zw = min(depth_clip.z / depth_clip.w, 1.0);
    vec2 corners[4] = vec2[](vec2(lo.x, lo.y), vec2(hi.x, lo.y), vec2(lo.x, hi.y), vec2(hi.x, hi.y));
    for (int k = 0; k < 4; ++k) {
        v_vpl = v_index[0];
        gl_Position = vec4(corners[k], zw, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}

void main() {
    Vpl v = vpls[v_index[0]];
    float r = v.flux.a;
    if (r <= 0.0) return;
    vec3 c = (u_view * vec4(v.position.xyz, 1.0)).xyz;  // view space, camera looks down -z
    if (-c.z - r <= u_near * 1.001) {
        emit_quad(vec2(-1.0), vec2(1.0), vec4(0.0, 0.0, 1.0, 1.0));
        return;
    }
    // The projections of the 8 corners of the sphere's view-space box bound its projection.
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 8; ++k) {
        vec3 q = c + r * vec3((k & 1) != 0 ? 1.0 : -1.0, (k & 2) != 0 ? 1.0 : -1.0,
                            (k & 4) != 0 ? 1.0 : -1.0);
        vec4 clip = u_proj * vec4(q, 1.0);
        vec2 ndc = clip.xy / clip.w;
        lo = min(lo, ndc);
        hi = max(hi, ndc);
    }
    if (any(greaterThan(lo, vec2(1.0))) || any(lessThan(hi, vec2(-1.0)))) return;
    emit_quad(max(lo, vec2(-1.0)), min(hi, vec2(1.0)), u_proj * vec4(c + vec3(0, 0, -r), 1.0));
}
#endif

#include "splat_shade.glsl"
