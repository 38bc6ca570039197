/*
 * transition.c - poses on the ground plane and the exact rigid-body
 * transition of the pair state (DESIGN §1, "Transition").  A pose composed
 * with the inverse of itself is the identity; rv_transition(rv_pair_state(A,
 * B), a, b) equals rv_pair_state of the two composed world poses.
 */
#include "rv_internal.h"

double rv_wrap_2pi(double a)
{
    if (a >= 0 && a < RV_2PI) return a;
    double r = fmod(a, RV_2PI);
    if (r < 0) r += RV_2PI;
    if (r >= RV_2PI) r = 0; /* -tiny + 2pi rounds up to 2pi */
    return r;
}

double rv_wrap_pi(double a)
{
    double r = rv_wrap_2pi(a);
    return r > RV_PI ? r - RV_2PI : r;
}

/* p' = Rot(-dthA) (p + Rot(th) dB - dA),  th' = wrap(th + dthB - dthA).
 * The grouping of the sums is the one posegame.c uses with precomputed
 * sines and cosines, so both give bit-identical successors. */
rv_pose rv_transition(rv_pose s, rv_move a, rv_move b)
{
    double c = cos(s.th), sn = sin(s.th);
    double bx = c * b.dx - sn * b.dy, by = sn * b.dx + c * b.dy;
    double u = (s.x + bx) - a.dx, v = (s.y + by) - a.dy;
    double ca = cos(a.dth), sa = sin(a.dth);
    rv_pose r = {ca * u + sa * v, ca * v - sa * u, rv_wrap_2pi((s.th + b.dth) - a.dth)};
    return r;
}

/* Eq. (9) of the paper: exact only when th = 0 and dthA = 0. */
rv_pose rv_transition_paper(rv_pose s, rv_move a, rv_move b)
{
    rv_pose r = {s.x - a.dx + b.dx, s.y - a.dy + b.dy, rv_wrap_2pi(s.th - a.dth + b.dth)};
    return r;
}

rv_pose rv_pose_compose(rv_pose w, rv_move m)
{
    double c = cos(w.th), s = sin(w.th);
    rv_pose r = {w.x + c * m.dx - s * m.dy, w.y + s * m.dx + c * m.dy, rv_wrap_pi(w.th + m.dth)};
    return r;
}

rv_pose rv_pair_state(rv_pose A, rv_pose B)
{
    double dx = B.x - A.x, dy = B.y - A.y, c = cos(A.th), s = sin(A.th);
    rv_pose r = {c * dx + s * dy, -s * dx + c * dy, rv_wrap_2pi(B.th - A.th)};
    return r;
}

rv_move rv_pose_between(rv_pose from, rv_pose to)
{
    rv_pose p = rv_pair_state(from, to);
    rv_move m = {p.x, p.y, rv_wrap_pi(p.th)};
    return m;
}
