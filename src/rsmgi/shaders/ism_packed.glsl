// Needs common.glsl (octahedral).
// A pool point in 8 bytes (passes/points.py): q, its offset from the scene's bounding-sphere
// centre per the sphere's radius (so |q| ≤ 1), as three half floats (an error of at most
// 2^-12 radius a coordinate: 3.6 mm in `atrium`; ISM_PLANE_EPSILON keeps it from lifting a
// VPL's own surface above its horizon), and its normal as octahedral coordinates at 8 bits
// each (at most 0.94°, 0.34° on average; the splats use it for a disc's tilt). A quarter
// of the two vec4s that `world` holds: the splats read every pool point of every VPL's
// subset.
uvec2 pack_point(vec3 q, vec3 n) {
    uvec2 o = uvec2(floor(clamp(octahedral(n) * 0.5 + 0.5, 0.0, 1.0) * 255.0 + 0.5));
    return uvec2(packHalf2x16(q.xy), (packHalf2x16(vec2(q.z, 0.0)) & 0xffffu) | o.x << 16 | o.y << 24);
}

void unpack_point(uvec2 w, out vec3 q, out vec3 n) {
    q = vec3(unpackHalf2x16(w.x), unpackHalf2x16(w.y).x);
    n = octahedral_decode(vec2(uvec2(w.y >> 16, w.y >> 24) & 0xffu) / 255.0 * 2.0 - 1.0);
}
