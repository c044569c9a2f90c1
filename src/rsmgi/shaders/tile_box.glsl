// The bounding box of a work group's live pixels, for the gathers' exact per-tile VPL
// cull, by a tree reduction in shared memory (contended atomics on six words cost more
// than the whole gather of an interleaved subset). Every thread of the group calls it
// with its own pixels' box; it needs `shared vec4 s_a[THREADS], s_b[THREADS]` declared
// before the include, and leaves both free on return. lo.x > hi.x: no live pixel.
void tile_box(uint tid, inout vec3 lo, inout vec3 hi) {
    s_a[tid] = vec4(lo, 0.0);
    s_b[tid] = vec4(hi, 0.0);
    barrier();
    for (uint stride = uint(THREADS) / 2u; stride > 0u; stride >>= 1) {
        if (tid < stride) {
            s_a[tid] = min(s_a[tid], s_a[tid + stride]);
            s_b[tid] = max(s_b[tid], s_b[tid + stride]);
        }
        barrier();
    }
    lo = s_a[0].xyz;
    hi = s_b[0].xyz;
    barrier();  // everyone has read the box before the VPL batches overwrite s_a, s_b
}

// Whether a VPL at p with normal n can light any point of the box (centre, half_extent):
// max over the box of n·(x − p) > 0 is needed for cosθ_vpl > 0 anywhere.
bool vpl_faces_box(vec3 p, vec3 n, vec3 centre, vec3 half_extent) {
    return dot(n, centre) + dot(abs(n), half_extent) - dot(n, p) > 0.0;
}
