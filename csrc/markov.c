/*
 * markov.c - general finite zero-sum Markov games (DESIGN §2): states
 * 0..n-1, na x nb actions, an expected reward and a sparse successor list per
 * (s, a, b).  Successor mass missing from 1 ends the game.  The game is
 * compiled once into compressed rows in (s, a, b) order and trained by the
 * engine in vi.c; no callback runs during the sweeps.
 */
#include "rv_internal.h"

#include <string.h>

struct rv_markov {
    int refs;
    long ns;
    int na, nb;
    double discount;
    size_t nrows, next; /* rows = ns * na * nb; next row to add */
    double *R;          /* per row */
    size_t *off;        /* nrows + 1 offsets into succ / prob */
    uint32_t *succ;
    double *prob;
    size_t cap;
};

struct rv_markov_model {
    rv_markov *game;
    double *V;
    rv_train_info info;
};

static void release(rv_markov *g)
{
    if (!g || --g->refs > 0) return;
    free(g->R);
    free(g->off);
    free(g->succ);
    free(g->prob);
    free(g);
}

rv_markov *rv_markov_new(long nstates, int na, int nb, double discount, rv_error *err)
{
    if (nstates < 1 || nstates > (long)INT32_MAX) {
        rv_seterr(err, RV_EINVAL, "states must be an integer in [1, %ld] (got %ld)",
                  (long)INT32_MAX, nstates);
        return NULL;
    }
    if (na < 1 || na > 1024 || nb < 1 || nb > 1024) {
        rv_seterr(err, RV_EINVAL, "actions must be integers in [1, 1024] (got %d, %d)", na, nb);
        return NULL;
    }
    if (!(discount >= 0 && discount < 1)) {
        rv_seterr(err, RV_EINVAL, "discount must be in [0, 1) (got %g)", discount);
        return NULL;
    }
    size_t rows;
    if (!rv_mul_size((size_t)nstates, (size_t)na * (size_t)nb, &rows) || rows > SIZE_MAX / 16) {
        rv_seterr(err, RV_ENOMEM, "a game of %ld states and %d x %d actions is too large", nstates,
                  na, nb);
        return NULL;
    }
    rv_markov *g = calloc(1, sizeof *g);
    if (!g) goto oom;
    g->refs = 1, g->ns = nstates, g->na = na, g->nb = nb, g->discount = discount;
    g->nrows = rows;
    g->R = malloc(rows * sizeof(double));
    g->off = malloc((rows + 1) * sizeof(size_t));
    if (!g->R || !g->off) goto oom;
    g->off[0] = 0;
    return g;
oom:
    release(g);
    rv_seterr(err, RV_ENOMEM, "out of memory for a game of %ld states and %d x %d actions", nstates,
              na, nb);
    return NULL;
}

void rv_markov_free(rv_markov *g)
{
    release(g);
}

int rv_markov_add(rv_markov *g, long s, int a, int b, double reward, int nsucc, const long *succ,
                  const double *prob, rv_error *err)
{
    if (g->next >= g->nrows)
        return rv_seterr(err, RV_EINVAL, "every (state, a, b) has been added already");
    size_t row = ((size_t)s * g->na + (size_t)a) * g->nb + (size_t)b;
    if (s < 0 || s >= g->ns || a < 0 || a >= g->na || b < 0 || b >= g->nb || row != g->next) {
        size_t n = g->next;
        return rv_seterr(err, RV_EINVAL,
                         "entries must be added in order: expected state %zu, actions (%zu, %zu), "
                         "got state %ld, actions (%d, %d)",
                         n / ((size_t)g->na * g->nb), (n / g->nb) % g->na, n % g->nb, s, a, b);
    }
    if (!isfinite(reward))
        return rv_seterr(err, RV_EINVAL, "state %ld, actions (%d, %d): reward is not finite (%g)",
                         s, a, b, reward);
    if (nsucc < 0 || (nsucc > 0 && (!succ || !prob)))
        return rv_seterr(err, RV_EINVAL, "state %ld, actions (%d, %d): bad successor list", s, a,
                         b);
    double total = 0;
    for (int i = 0; i < nsucc; i++) {
        if (succ[i] < 0 || succ[i] >= g->ns)
            return rv_seterr(err, RV_EINVAL,
                             "state %ld, actions (%d, %d): successor %d is state %ld, out of range "
                             "[0, %ld)",
                             s, a, b, i, succ[i], g->ns);
        if (!(prob[i] >= 0) || !isfinite(prob[i]))
            return rv_seterr(err, RV_EINVAL,
                             "state %ld, actions (%d, %d): successor %d has probability %g (must "
                             "be >= 0)",
                             s, a, b, i, prob[i]);
        total += prob[i];
    }
    if (total > 1 + 1e-12)
        return rv_seterr(err, RV_EINVAL,
                         "state %ld, actions (%d, %d): successor probabilities sum to %.17g > 1", s,
                         a, b, total);
    size_t used = g->off[row];
    if (used + (size_t)nsucc > g->cap) {
        size_t cap = g->cap ? g->cap : 1024;
        while (cap < used + (size_t)nsucc) cap *= 2;
        uint32_t *ns2 = realloc(g->succ, cap * sizeof *ns2);
        if (ns2) g->succ = ns2;
        double *np = realloc(g->prob, cap * sizeof *np);
        if (np) g->prob = np;
        if (!ns2 || !np) return rv_seterr(err, RV_ENOMEM, "out of memory for the successors");
        g->cap = cap;
    }
    for (int i = 0; i < nsucc; i++) {
        g->succ[used + (size_t)i] = (uint32_t)succ[i];
        g->prob[used + (size_t)i] = prob[i];
    }
    g->R[row] = reward;
    g->off[row + 1] = used + (size_t)nsucc;
    g->next++;
    return RV_OK;
}

static double row_value(const rv_markov *g, size_t row, const rv_vview *V)
{
    double acc = 0;
    for (size_t k = g->off[row]; k < g->off[row + 1]; k++)
        acc += g->prob[k] * rv_vget(V, g->succ[k]);
    return g->R[row] + g->discount * acc;
}

static void mk_q(const rv_vi_game *vg, long s, const rv_vview *V, double *Q)
{
    const rv_markov *g = vg->data;
    size_t nab = (size_t)g->na * g->nb, row = (size_t)s * nab;
    for (size_t e = 0; e < nab; e++) Q[e] = row_value(g, row + e, V);
}

static double mk_q1(const rv_vi_game *vg, long s, const rv_vview *V, int a, int b)
{
    const rv_markov *g = vg->data;
    return row_value(g, ((size_t)s * g->na + (size_t)a) * g->nb + (size_t)b, V);
}

static double mk_eval(const rv_vi_game *vg, long s, const rv_vview *V, const double *x,
                      const double *y)
{
    const rv_markov *g = vg->data;
    size_t row = (size_t)s * g->na * g->nb;
    double v = 0;
    for (int a = 0; a < g->na; a++) {
        if (x[a] == 0) continue;
        double acc = 0;
        for (int b = 0; b < g->nb; b++)
            if (y[b] != 0) acc += y[b] * row_value(g, row + (size_t)a * g->nb + b, V);
        v += x[a] * acc;
    }
    return v;
}

typedef struct mk_pentry {
    size_t row;
    double w; /* discount * x[a] * y[b] */
} mk_pentry;

static void mk_pfill(const rv_vi_game *vg, long s, const double *x, const double *y, void *dst,
                     double *rbar)
{
    const rv_markov *g = vg->data;
    size_t row = (size_t)s * g->na * g->nb;
    mk_pentry *p = dst;
    double r = 0;
    for (int a = 0; a < g->na; a++) {
        if (x[a] == 0) continue;
        for (int b = 0; b < g->nb; b++) {
            if (y[b] == 0) continue;
            size_t e = row + (size_t)a * g->nb + b;
            double w = x[a] * y[b];
            r += w * g->R[e];
            p->row = e, p->w = g->discount * w;
            p++;
        }
    }
    *rbar = r;
}

static double mk_peval(const rv_vi_game *vg, const rv_vview *V, const void *entries, int n)
{
    const rv_markov *g = vg->data;
    const mk_pentry *p = entries;
    double v = 0;
    for (int i = 0; i < n; i++) {
        double acc = 0;
        for (size_t k = g->off[p[i].row]; k < g->off[p[i].row + 1]; k++)
            acc += g->prob[k] * rv_vget(V, g->succ[k]);
        v += p[i].w * acc;
    }
    return v;
}

rv_markov_model *rv_markov_train(const rv_markov *gc, const rv_train_opts *o, rv_error *err)
{
    rv_markov *g = (rv_markov *)gc; /* only the reference count changes */
    if (g->next != g->nrows) {
        size_t n = g->next;
        rv_seterr(err, RV_EINVAL,
                  "the game is incomplete: state %zu, actions (%zu, %zu) is missing",
                  n / ((size_t)g->na * g->nb), (n / g->nb) % g->na, n % g->nb);
        return NULL;
    }
    rv_vi_game vg = {g->ns, g->na,   g->nb, g->discount,       (size_t)g->ns, g,       mk_q,
                     mk_q1, mk_eval, NULL,  sizeof(mk_pentry), mk_pfill,      mk_peval};
    rv_vi_result r;
    if (rv_vi_train(&vg, o, &r, err) != RV_OK) return NULL;
    rv_markov_model *m = calloc(1, sizeof *m);
    if (!m) {
        free(r.V);
        rv_seterr(err, RV_ENOMEM, "out of memory for the model");
        return NULL;
    }
    m->V = r.V;
    m->info = r.info;
    m->game = g;
    g->refs++;
    return m;
}

void rv_markov_model_free(rv_markov_model *m)
{
    if (!m) return;
    release(m->game);
    free(m->V);
    free(m);
}

long rv_markov_model_states(const rv_markov_model *m)
{
    return m->game->ns;
}
double rv_markov_model_value(const rv_markov_model *m, long s)
{
    return m->V[s];
}
const rv_train_info *rv_markov_model_info(const rv_markov_model *m)
{
    return &m->info;
}

int rv_markov_model_strategy(const rv_markov_model *m, long s, double *value, double *x, double *y,
                             rv_error *err)
{
    const rv_markov *g = m->game;
    if (s < 0 || s >= g->ns)
        return rv_seterr(err, RV_EINVAL, "state %ld is out of range [0, %ld)", s, g->ns);
    size_t nab = (size_t)g->na * g->nb;
    double *Q = malloc(nab * sizeof(double));
    if (!Q) return rv_seterr(err, RV_ENOMEM, "out of memory");
    rv_vview V = {m->V, m->V, 0, 0};
    rv_vi_game vg = {g->ns, g->na,   g->nb, g->discount, (size_t)g->ns, (void *)g, mk_q,
                     NULL,  mk_eval, NULL,  0,           NULL,          NULL};
    mk_q(&vg, s, &V, Q);
    int rc = rv_solve_matrix(RV_SOLVER_FAST, Q, g->na, g->nb, value, x, y, err);
    free(Q);
    return rc;
}

void rv_markov_model_actions(const rv_markov_model *m, int *na, int *nb)
{
    *na = m->game->na, *nb = m->game->nb;
}
