/*
 * model.c - a trained pose game at run time: interpolated values and the
 * runtime strategies of DESIGN eq. (10) and (11) at any continuous state, and
 * the paper's three rewards (chase, spring, shoot) computed in C.
 */
#include "rv_pose.h"

#include <string.h>

double rv_reward_builtin(rv_builtin_reward kind, double param, rv_pose s, rv_pose s2)
{
    double d0 = hypot(s.x, s.y), d1 = hypot(s2.x, s2.y);
    switch (kind) {
    case RV_REWARD_CHASE:
        return d0 - d1;
    case RV_REWARD_SPRING:
        return fabs(d1 - param) - fabs(d0 - param);
    case RV_REWARD_SHOOT: {
        /* (1/|p'|)(cos(p', v1) + cos(p', v2)); |p'| floored at param (> 0)
         * so that the reward stays finite when the two meet */
        double r = d1 > param ? d1 : param;
        if (r <= 0) r = 1e-9;
        return (s2.x + s2.x * cos(s2.th) + s2.y * sin(s2.th)) / (r * r);
    }
    default:
        return 0;
    }
}

void rv_model_free(rv_model *m)
{
    if (!m) return;
    rv_posegame_release(m->game);
    free(m->V);
    free(m);
}

const rv_posegame_def *rv_model_def(const rv_model *m)
{
    return &m->game->def;
}
const rv_train_info *rv_model_info(const rv_model *m)
{
    return &m->info;
}
long rv_model_cells(const rv_model *m)
{
    return m->game->ns;
}
const double *rv_model_values(const rv_model *m)
{
    return m->V;
}
const double *rv_model_rewards(const rv_model *m)
{
    return m->game->R;
}

double rv_model_value(const rv_model *m, rv_pose s)
{
    return rv_grid_interp(&m->game->def.grid, m->V, s);
}

int rv_model_strategy(const rv_model *m, rv_pose s, rv_reward_fn fn, void *ud, rv_mg *mg, double *Q,
                      double *value, double *x, double *y, rv_error *err)
{
    const rv_posegame *g = m->game;
    const int na = g->def.a.n, nb = g->def.b.n;
    if (!isfinite(s.x) || !isfinite(s.y) || !isfinite(s.th))
        return rv_seterr(err, RV_EINVAL, "state (x=%g, y=%g, theta=%g) is not finite", s.x, s.y,
                         s.th);
    if (!fn && g->def.builtin == RV_REWARD_NONE && !g->R)
        return rv_seterr(err, RV_EINVAL,
                         "model '%s' has no reward: give a reward function (its file was saved "
                         "without the reward table)",
                         g->name);
    double qbuf[64 * 64], *q = Q ? Q : qbuf;
    long idx[8];
    double w[8];
    if (!fn && g->def.builtin == RV_REWARD_NONE) rv_grid_weights(&g->def.grid, s, idx, w);
    s.th = rv_wrap_2pi(s.th);
    for (int a = 0; a < na; a++)
        for (int b = 0; b < nb; b++) {
            rv_pose s2 = rv_posegame_next(g, s, a, b);
            double r = 0;
            if (fn) {
                rv_error e;
                e.code = 0, e.msg[0] = 0;
                int rc = rv_reward_check(g, fn(ud, &s, &s2, a, b, &r, &e), e.msg, r, s, a, b, err);
                if (rc != RV_OK) return rc;
            } else if (g->def.builtin != RV_REWARD_NONE)
                r = rv_reward_builtin(g->def.builtin, g->def.builtin_param, s, s2);
            else {
                size_t nab = (size_t)na * nb, e = (size_t)a * nb + b;
                for (int c = 0; c < 8; c++)
                    if (w[c] != 0) r += w[c] * g->R[(size_t)idx[c] * nab + e];
            }
            q[a * nb + b] = r + g->def.discount * rv_grid_interp(&g->def.grid, m->V, s2);
        }
    rv_mg *own = NULL;
    if (!mg && !(own = rv_mg_new(RV_SOLVER_FAST, na, nb, err))) return err ? err->code : RV_ENOMEM;
    int rc = rv_mg_solve(mg ? mg : own, q, na, nb, value, x, y, NULL, err);
    rv_mg_free(own);
    return rc;
}
