/*
 * clip_edit.c - moving a clip's root on the ground: the root's pose relative
 * to the ground track (shared with anim.c, which places segments in the
 * world), and turning variants by path editing.
 *
 * A turning variant keeps every joint rotation and the root's sway about the
 * track as captured; only the track bends: the added heading change grows
 * linearly in time, each step of the track is rotated by the added heading at
 * its midpoint and re-integrated, and the root is carried along rigidly.
 */
#include "rv_clip_internal.h"

#include <string.h>

int rv_clip_check_root(const rv_clip *c, const char *what, rv_error *err)
{
    const rv_node *r = &c->nodes[0];
    double F[3], L[3], U[3];
    rv_clip_axes(&c->opts, F, L, U);
    int fa = c->opts.forward, la = -1;
    for (int k = 0; k < 3; k++)
        if (L[k] != 0) la = k;
    if (r->rot3[0] < 0 || r->pos[fa] < 0 || r->pos[la] < 0 || r->pos[c->opts.up] < 0)
        return rv_seterr(err, RV_EINVAL,
                         "%s: the root '%s' needs three position channels and three different "
                         "rotation channels (it has %d channels)",
                         what, r->name, r->nchan);
    return RV_OK;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void rv_root_relative(const rv_clip *c, const double *row, rv_pose g, double off[3], rv_m3 *Rrel)
{
    double F[3], L[3], U[3], p[3], s = c->opts.scale;
    rv_m3 R;
    rv_clip_axes(&c->opts, F, L, U);
    rv_clip_root_world(c, row, p, &R);
    double dx = dot3(p, F) * s - g.x, dy = dot3(p, L) * s - g.y;
    double cs = cos(g.th), sn = sin(g.th);
    off[0] = cs * dx + sn * dy;
    off[1] = -sn * dx + cs * dy;
    off[2] = dot3(p, U) * s;
    *Rrel = rv_m3_mul(rv_m3_about(U, -g.th), R);
}

void rv_root_set_relative(const rv_clip *c, double *row, rv_pose g, const double off[3], rv_m3 Rrel,
                          const double *ref)
{
    double F[3], L[3], U[3], s = c->opts.scale;
    rv_clip_axes(&c->opts, F, L, U);
    const rv_node *r = &c->nodes[0];
    double cs = cos(g.th), sn = sin(g.th);
    double gx = g.x + cs * off[0] - sn * off[1], gy = g.y + sn * off[0] + cs * off[1];
    for (int k = 0; k < 3; k++) {
        double p = (gx * F[k] + gy * L[k] + off[2] * U[k]) / s;
        if (r->pos[k] >= 0) row[r->pos[k]] = p - r->offset[k];
    }
    double rf[3] = {ref[r->rot3[0]], ref[r->rot3[1]], ref[r->rot3[2]]};
    rv_node_set_rotation(r, rv_m3_mul(rv_m3_about(U, g.th), Rrel), rf, row);
}

rv_clip *rv_clip_turn(const rv_clip *c, double total, rv_error *err)
{
    if (!c) {
        rv_seterr(err, RV_EINVAL, "turn: no clip");
        return NULL;
    }
    if (!isfinite(total)) {
        rv_seterr(err, RV_EINVAL, "turn: the turn must be a finite number of radians");
        return NULL;
    }
    if (c->nframes < 2) {
        rv_seterr(err, RV_EINVAL, "turn: a clip of one frame has no path to bend");
        return NULL;
    }
    if (rv_clip_check_root(c, "turn", err)) return NULL;
    rv_clip *o = rv_clip_copy(c, err);
    if (!o) return NULL;
    int n = c->nframes, nc = c->nchan;
    double add = total - (c->track[n - 1].th - c->track[0].th);
    for (int f = 0; f < n; f++) {
        rv_pose g = c->track[f], g2 = g;
        double b = add * f / (n - 1);
        if (f > 0) {
            double bm = add * (f - 0.5) / (n - 1), cb = cos(bm), sb = sin(bm);
            double dx = g.x - c->track[f - 1].x, dy = g.y - c->track[f - 1].y;
            g2.x = o->track[f - 1].x + cb * dx - sb * dy;
            g2.y = o->track[f - 1].y + sb * dx + cb * dy;
        }
        g2.th = g.th + b;
        o->track[f] = g2;
        double off[3];
        rv_m3 Rrel;
        const double *row = c->data + (size_t)f * (size_t)nc;
        rv_root_relative(c, row, g, off, &Rrel);
        double *out = o->data + (size_t)f * (size_t)nc;
        /* Euler reference: the previous edited frame, so channels stay continuous */
        rv_root_set_relative(o, out, g2, off, Rrel, f > 0 ? out - nc : row);
    }
    return o;
}
