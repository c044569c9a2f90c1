// The near fields' taps (nearfield.glsl, nearfield_rsm.glsl): tap k of n at radius
// r_min·(r_max/r_min)^((k + u.x)/n), log-uniform like the 1/r² kernel, and at angle
// 2π(u.y + 0.618034·k), golden-angle steps. Walked with one exp pair and one sincos a
// pixel, then a multiply and a rotation a tap, instead of an exp, a sin and a cos a tap.
// Include after common.glsl.
struct TapWalk {
    float r;     // this tap's radius
    float grow;  // the next one's over this one's
    vec2 dir;    // this tap's unit direction
};

const float TAP_TURN_ANGLE = 2.0 * PI * 0.618034;
const vec2 TAP_TURN = vec2(cos(TAP_TURN_ANGLE), sin(TAP_TURN_ANGLE));

TapWalk tap_walk(vec2 u, float r_min, float span, int taps) {
    float phi = 2.0 * PI * u.y;
    return TapWalk(r_min * exp(u.x / float(taps) * span), exp(span / float(taps)),
                   vec2(cos(phi), sin(phi)));
}

void tap_next(inout TapWalk w) {
    w.r *= w.grow;
    w.dir = vec2(w.dir.x * TAP_TURN.x - w.dir.y * TAP_TURN.y,
                 w.dir.x * TAP_TURN.y + w.dir.y * TAP_TURN.x);
}
