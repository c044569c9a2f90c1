// Reflective shadow map: what one view of one light sees, and the flux each texel reflects.
// Compiled after the light's module (lights/*.glsl), drawn into that view's atlas tile.
#include "common.glsl"
#include "transform.glsl"

#if defined FRAGMENT_SHADER
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
#include "material.glsl"
uniform vec2 u_tile;            // the view's tile origin in the atlas (texels)
uniform float u_tile_size;      // RSM size of one view

layout(location = 0) out vec4 out_position;  // xyz world, w = the light's distance
layout(location = 1) out vec4 out_normal;    // xyz, w = the texel's surface area (m², > 0: seen)
// rgb: watts reflected (out_flux) and arriving (out_incident), power-scaled (rsm_texel.glsl)
layout(location = 2) out vec4 out_flux;      // a = facet normal (pack_unit)
#if GLOSSY
#include "brdf.glsl"
layout(location = 3) out vec4 out_incident;  // rgb watts arriving, a = toward the light (pack_unit)
layout(location = 4) out vec4 out_lobe;      // x = pack_lobe(roughness, metallic)
#endif

#include "rsm_texel.glsl"

void main() {
    vec3 n = normalize(v_normal);
    vec3 facet = facet_normal(v_position, n);  // the plane the shadow test extends
    vec2 ndc = (gl_FragCoord.xy - u_tile) / u_tile_size * 2.0 - 1.0;
    vec3 incident = rsm_incident(v_position, ndc);  // watts arriving, power-scaled
#if defined LIGHT_CLIP
    // A module with its own projection: which side faces the light, geometrically.
    if (!light_texel_valid(v_position, ndc)) discard;
    bool front = dot(n, light_toward(v_position)) > 0.0;
#else
    bool front = gl_FrontFacing;
#endif
    // The light sees this face from behind: a one-sided surface reflects nothing there.
    if (!front) {
        if (u_two_sided) n = -n; else incident = vec3(0.0);
    }
    out_position = vec4(v_position, light_distance(v_position));
    out_normal = vec4(n, texel_area(v_position, n, ndc));
    out_flux = vec4(incident * material_albedo(v_uv), pack_unit(facet));
#if GLOSSY
    out_incident = vec4(incident, pack_unit(light_toward(v_position)));
    vec2 lobe = material_lobe(v_uv);
    out_lobe = vec4(pack_lobe(lobe.x, lobe.y), 0.0, 0.0, 0.0);
#endif
}
#endif
