// G-buffer from the camera: world position, normal (w = roughness, < 0: Lambertian),
// albedo (base colour, a = metallic).
#include "common.glsl"
#include "transform.glsl"

#if defined FRAGMENT_SHADER
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
#include "material.glsl"
layout(location = 0) out vec4 out_position;  // xyz world, w = 1 + facet normal (pack_unit): 0 = empty
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;

void main() {
    vec3 n = normalize(v_normal);
    vec3 facet = facet_normal(v_position, n);  // before the flip: dFdx needs uniform control
    vec3 albedo = material_albedo(v_uv);
    // Seen from behind: a one-sided surface is black there, a two-sided one turns round.
    if (!gl_FrontFacing) {
        if (u_two_sided) n = -n; else albedo = vec3(0.0);
        facet = -facet;
    }
    out_position = vec4(v_position, 1.0 + pack_unit(facet));
    vec2 lobe = material_lobe(v_uv);
    out_normal = vec4(n, lobe.x);
    out_albedo = vec4(albedo, lobe.y);
}
#endif
