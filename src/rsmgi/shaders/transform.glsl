// Mesh vertex stage shared by the RSM and G-buffer passes.
#if defined VERTEX_SHADER
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
#if !defined LIGHT_CLIP
uniform mat4 u_view_proj;
#endif
out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_position = world.xyz;
    v_normal = u_normal_matrix * in_normal;
    v_uv = in_uv;
#if defined LIGHT_CLIP
    gl_Position = light_clip(world.xyz);  // the light module's own projection
#else
    gl_Position = u_view_proj * world;
#endif
}
#endif
