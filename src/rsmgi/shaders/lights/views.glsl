// The RSM views of the light being shaded, for light modules and shadow.glsl.
uniform mat4 u_light_view_proj[LIGHT_VIEWS];  // world → clip (or → the view's frame)
uniform vec2 u_tile_origin[LIGHT_VIEWS];      // their tiles' origins in the atlas (texels)

// [0, 1]² coordinates of p in a perspective or orthographic view.
vec2 projected_uv(vec3 p, int view) {
    vec4 clip = u_light_view_proj[view] * vec4(p, 1.0);
    return clip.xy / clip.w * 0.5 + 0.5;
}
