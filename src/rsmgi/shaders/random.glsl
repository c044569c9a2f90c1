// Deterministic per-frame randomness for VPL sampling.
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

float to_unit(uint v) { return float(v >> 8) * (1.0 / 16777216.0); }  // [0, 1)

vec2 random2(uint index, uint seed) {
    uint h = pcg_hash(index ^ pcg_hash(seed));
    return vec2(to_unit(h), to_unit(pcg_hash(h)));
}

// Hammersley point i of n, rotated by a per-seed offset (Cranley–Patterson): stratified,
// and uniform over seeds, which keeps importance sampling unbiased.
vec2 hammersley(uint i, uint n, uint seed) {
    vec2 u = vec2((float(i) + 0.5) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
    return fract(u + random2(0x9e3779b9u, seed));
}
