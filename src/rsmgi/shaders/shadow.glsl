// Shadow lookup in the light's RSM views (tiles of the atlas): the 2×2 texels around p's
// light ray, each read as a small plane (its stored position and facet normal), with
// bilinear weights. No depth bias.
//
// A depth comparison needs a bias against acne, and on grazingly lit surfaces the bias
// grows to many texels: light then leaks wherever an occluder touches its receiver (the
// lines along wall–ceiling junctions in `skylight`). Here each texel's surface is extended
// as a plane to p's own light ray instead, and the texel votes:
//   * occluder: that plane crosses p's ray nearer the light than p, and the texel's point
//     lies above p's tangent plane;
//   * lit: its plane passes through p (p's own surface), or it curves away below p;
//   * no vote: an empty texel, a surface behind p, or one that meets p's plane at an edge. These are the texels just past the
//     edge of p's own surface, where p's plane does not exist: counting them as lit (as a
//     depth test does) leaks light along every junction, and counting them as shadow
//     darkens the floor beside a lit wall.
// Visibility is the weighted share of occluder-free votes (1 where no texel votes).
// Needs the light module's functions.
#include "lights/views.glsl"
uniform sampler2D u_rsm_position;  // the atlas; xyz world, w = the light's distance (0: empty)
uniform sampler2D u_rsm_flux;      // a = the facet normal of the surface seen (pack_unit)
uniform float u_rsm_size;          // texels per view

// Tolerances of the votes, as slopes: a plane must cross p's ray more than 5% of the ray's
// lateral distance to the texel in front of p to be an occluder, and the texel's point must
// rise above p's tangent plane by more than 5% of its distance to p. Both planes are the
// facets' own (interpolated normals bend away from them by half a facet's angle).
const float SLOPE_TOLERANCE = 0.05;

// 1: lit, 0: occluded, -1: no vote.
float shadow_vote(vec3 p, vec3 n, vec3 toward, float reach, ivec2 texel) {
    vec4 y = texelFetch(u_rsm_position, texel, 0);
    if (y.w == 0.0) return -1.0;
    vec3 n_y = unpack_unit(texelFetch(u_rsm_flux, texel, 0).a);
    vec3 d = y.xyz - p;
    float along = dot(d, toward);
    float lateral = length(d - along * toward);
    float facing = dot(toward, n_y);
    // Where the texel's plane crosses p's ray (its own distance along the ray when the
    // plane is nearly edge-on to the light, and extending it would be ill-conditioned).
    float t = abs(facing) > 0.05 ? dot(d, n_y) / facing : along;
    float tol = SLOPE_TOLERANCE * lateral + 1e-6 * reach;
    if (t < -tol || t > reach) return -1.0;  // behind p, or beyond the light
    if (t <= tol) return 1.0;                  // p's own surface
    if (dot(d, n) > SLOPE_TOLERANCE * length(d)) return 0.0;  // an occluder
    // In front along the ray but not above p: p's own surface curving away (lit), or
    // another surface meeting p's plane at an edge (no vote).
    return abs(dot(n_y, n)) > 0.7 ? 1.0 : -1.0;
}

// n: the facet normal at p.
float shadow_visibility(vec3 p, vec3 n) {
    int view = light_view(p);
    vec2 uv = light_uv(p, view);
    vec3 toward = light_toward(p);
    float reach = light_distance(p);
    vec2 st = clamp(uv * u_rsm_size - 0.5, vec2(0.0), vec2(u_rsm_size - 1.001));
    vec2 base = floor(st);
    vec2 f = st - base;
    ivec2 origin = ivec2(base + u_tile_origin[view]);
    float lit = 0.0, votes = 0.0;
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 2; ++i) {
            float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
            float v = shadow_vote(p, n, toward, reach, origin + ivec2(i, j));
            if (v >= 0.0) {
                lit += w * v;
                votes += w;
            }
        }
    }
    return votes > 0.0 ? lit / votes : 1.0;
}
