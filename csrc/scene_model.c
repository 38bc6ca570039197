/*
 * scene_model.c - a scene pairing governed by a trained pose model: V is the
 * model's interpolated value and the strategies come from one solve of the
 * matrix game at the continuous pair state (DESIGN eq. 10/11), through
 * rv_model_strategy with a solver kept for the scene's lifetime.
 */
#include "rv_internal.h"

#include <string.h>

typedef struct model_policy {
    const rv_model *m;
    rv_reward_fn fn;
    void *ud;
    rv_mg *mg;
} model_policy;

static double mp_value(void *ud, rv_pose s)
{
    const model_policy *p = ud;
    return rv_model_value(p->m, s);
}

static int mp_strategy(void *ud, rv_pose s, double *value, double *x, double *y, rv_error *err)
{
    model_policy *p = ud;
    return rv_model_strategy(p->m, s, p->fn, p->ud, p->mg, NULL, value, x, y, err);
}

static void mp_free(void *ud)
{
    model_policy *p = ud;
    if (!p) return;
    rv_mg_free(p->mg);
    free(p);
}

/* The model's set must be the scene's: same actions, moves and duration. */
static int same_set(const rv_scene *sc, int set, const rv_actionset_def *d, const char *role,
                    rv_error *err)
{
    const char *name = rv_scene_set_name(sc, set);
    int n = rv_scene_set_size(sc, set);
    if (d->n != n)
        return rv_seterr(err, RV_EINVAL,
                         "scene: the model's player %s set '%s' has %d actions, set '%s' has %d",
                         role, d->name ? d->name : "?", d->n, name, n);
    double dur = d->duration > 0 ? d->duration : 1;
    if (fabs(dur - rv_scene_set_duration(sc, set)) > 1e-9)
        return rv_seterr(err, RV_EINVAL,
                         "scene: the model's player %s actions last %g s, set '%s' actions %g s",
                         role, dur, name, rv_scene_set_duration(sc, set));
    for (int a = 0; a < n; a++) {
        rv_move u = d->moves[a], v = rv_scene_set_move(sc, set, a);
        if (fabs(u.dx - v.dx) > 1e-9 || fabs(u.dy - v.dy) > 1e-9 ||
            fabs(rv_wrap_pi(u.dth - v.dth)) > 1e-9)
            return rv_seterr(err, RV_EINVAL,
                             "scene: action %d of set '%s' moves (%g, %g, %g) but the model's "
                             "player %s action moves (%g, %g, %g)",
                             a + 1, name, v.dx, v.dy, v.dth, role, u.dx, u.dy, u.dth);
    }
    return RV_OK;
}

int rv_scene_add_model(rv_scene *sc, int set_a, int set_b, const rv_model *m, rv_reward_fn fn,
                       void *ud, rv_error *err)
{
    if (!m) return rv_seterr(err, RV_EINVAL, "scene: no model given");
    if (set_a < 0 || set_a >= rv_scene_sets(sc) || set_b < 0 || set_b >= rv_scene_sets(sc))
        return rv_seterr(err, RV_EINVAL, "scene: pairing of unknown sets %d and %d", set_a, set_b);
    const rv_posegame_def *def = rv_model_def(m);
    int rc;
    if ((rc = same_set(sc, set_a, &def->a, "A", err))) return rc;
    if ((rc = same_set(sc, set_b, &def->b, "B", err))) return rc;
    model_policy *p = calloc(1, sizeof *p);
    if (!p) return rv_seterr(err, RV_ENOMEM, "scene: out of memory");
    p->m = m, p->fn = fn, p->ud = ud;
    p->mg = rv_mg_new(RV_SOLVER_FAST, def->a.n, def->b.n, err);
    if (!p->mg) {
        free(p);
        return err ? err->code : RV_ENOMEM;
    }
    rv_scene_policy pol = {def->a.n, def->b.n, mp_value, mp_strategy, mp_free, p};
    return rv_scene_add_pairing(sc, set_a, set_b, &pol, err);
}
