// A mesh's material, the same in the G-buffer and the RSM: albedo = base colour factor ×
// base colour texture (sRGB-decoded by the texture format, mipmapped), and the lobe
// (roughness, metallic) of glTF materials = factors × the metallic-roughness texture's
// G and B (linear); roughness LAMBERT_ROUGHNESS for Lambertian ones. Untextured meshes
// bind a 1×1 white texture, so there is no branch.
uniform vec3 u_albedo;          // base colour factor, linear
uniform sampler2D u_albedo_tex;
uniform bool u_two_sided;
uniform vec2 u_lobe;            // (roughness, metallic): scene/material.py shading_lobe
uniform sampler2D u_lobe_tex;

vec3 material_albedo(vec2 uv) { return u_albedo * texture(u_albedo_tex, uv).rgb; }
vec2 material_lobe(vec2 uv) {
    vec2 t = texture(u_lobe_tex, uv).gb;
    return u_lobe.x < 0.0 ? u_lobe : u_lobe * t;
}
