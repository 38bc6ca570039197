/*
 * vi.c - the training engine shared by every game: minimax value iteration
 * (Shapley / Littman, DESIGN §1) and safeguarded modified policy iteration.
 *
 * A Bellman sweep builds each state's matrix game Q(s) from the values and
 * solves it (one LP per state, warm-started from the state's previous
 * support).  Policy iteration then evaluates the fixed pair of mixed
 * strategies with cheap sweeps that call no LP, and keeps the evaluated
 * values only if the next Bellman residual shrank by the discount; otherwise
 * it falls back to a plain value-iteration step (the safeguard against the
 * cycling of Pollatschek-Avi-Itzhak steps, as in RCPI).
 *
 * States are processed in fixed blocks handed out to the threads.  Jacobi
 * sweeps read only the previous values; Gauss-Seidel sweeps update in place
 * within a block and read other blocks' values from the start of the sweep.
 * Either way a state's result does not depend on which thread ran it, so
 * results are bit-identical for any number of threads.  Nothing is
 * allocated inside a sweep.
 */
#include "rv_internal.h"

#include <pthread.h>
#include <string.h>

#define RV_BLOCK 2048 /* states per block: the unit of work and of Gauss-Seidel */

typedef enum { SWEEP_BELLMAN, SWEEP_EVAL } sweep_kind;

typedef struct vi_ctx {
    const rv_vi_game *g;
    const rv_train_opts *o;
    int nw;
    rv_mg **mg;       /* one per worker */
    double **Q;       /* one per worker, na * nb */
    rv_mg_hint *hint; /* one per state */
    double *strat;    /* x then y, per state */
    long nblocks;
    double *blockres; /* max |change| per block */
    /* the compiled policy of the last Bellman sweep (games with pfill) */
    size_t *blockoff; /* first entry of each block */
    size_t *poff;     /* first entry of each state, nstates + 1 */
    double *rbar;     /* expected reward per state */
    unsigned char *pbuf;
    size_t pcap;  /* entries pbuf holds */
    int compiled; /* pbuf matches c.strat */
    /* the current sweep */
    sweep_kind kind;
    int gs;
    const double *src; /* values read (Jacobi), or the snapshot (Gauss-Seidel) */
    double *dst;       /* values written */
    /* first error of any worker */
    pthread_mutex_t mu;
    int failed;
    rv_error err;
    rv_solver solver;
    int mg_failed;
    long *shortcut; /* per worker: states settled by the saddle-point shortcut */
} vi_ctx;

/* With a pure hint (a0, b0), the state is settled by 1 + (na-1) + (nb-1)
 * entries of Q when (a0, b0) is still a saddle point: Q[a0][b0] is the
 * minimum of its row and the maximum of its column, whatever the other
 * entries are.  Returns 1 and the value if so. */
static int saddle_shortcut(const rv_vi_game *g, long s, const rv_vview *V, const rv_mg_hint *h,
                           double *v, double *x, double *y)
{
    uint64_t r = h->rows, c = h->cols;
    if (!r || (r & (r - 1)) || !c || (c & (c - 1))) return 0;
    int a0 = 0, b0 = 0;
    while (!(r >> a0 & 1)) a0++;
    while (!(c >> b0 & 1)) b0++;
    if (a0 >= g->na || b0 >= g->nb) return 0;
    double q = g->q1(g, s, V, a0, b0);
    for (int b = 0; b < g->nb; b++)
        if (b != b0 && g->q1(g, s, V, a0, b) < q) return 0;
    for (int a = 0; a < g->na; a++)
        if (a != a0 && g->q1(g, s, V, a, b0) > q) return 0;
    for (int a = 0; a < g->na; a++) x[a] = a == a0;
    for (int b = 0; b < g->nb; b++) y[b] = b == b0;
    *v = q;
    return 1;
}

/* States [*lo, *hi) of block blk. */
static void block_range(const rv_vi_game *g, long blk, long *lo, long *hi)
{
    *lo = blk * RV_BLOCK, *hi = *lo + RV_BLOCK;
    if (*hi > g->nstates) *hi = g->nstates;
}

static void sweep_block(void *vctx, int worker, long blk)
{
    vi_ctx *c = vctx;
    const rv_vi_game *g = c->g;
    long lo, hi;
    block_range(g, blk, &lo, &hi);
    rv_vview view;
    if (c->gs)
        view.cur = c->dst, view.old = c->src, view.lo = (size_t)lo, view.hi = (size_t)hi;
    else
        view.cur = c->src, view.old = c->src, view.lo = 0, view.hi = 0;
    int na = g->na, nb = g->nb;
    double res = 0;
    if (c->kind == SWEEP_BELLMAN) {
        double *Q = c->Q[worker];
        rv_mg *mg = c->mg[worker];
        const int shortcut = c->solver == RV_SOLVER_FAST && g->q1;
        long hits = 0;
        for (long s = lo; s < hi; s++) {
            if (c->failed) return;
            double v, *x = c->strat + (size_t)s * (na + nb), *y = x + na;
            if (shortcut && saddle_shortcut(g, s, &view, &c->hint[s], &v, x, y)) {
                hits++;
                double d = fabs(v - c->src[s]);
                if (d > res) res = d;
                c->dst[s] = v;
                continue;
            }
            g->q(g, s, &view, Q);
            rv_error e;
            if (rv_mg_solve(mg, Q, na, nb, &v, x, y, &c->hint[s], &e) != RV_OK) {
                pthread_mutex_lock(&c->mu);
                if (!c->failed) {
                    c->failed = 1;
                    rv_seterr(&c->err, e.code, "state %ld: %s", s, e.msg);
                }
                pthread_mutex_unlock(&c->mu);
                return;
            }
            double d = fabs(v - c->src[s]);
            if (d > res) res = d;
            c->dst[s] = v;
        }
        c->shortcut[worker] += hits;
    } else if (c->compiled) {
        const size_t pe = g->pentry;
        for (long s = lo; s < hi; s++) {
            size_t o = c->poff[s];
            double v = c->rbar[s] + g->peval(g, &view, c->pbuf + o * pe, (int)(c->poff[s + 1] - o));
            double d = fabs(v - c->src[s]);
            if (d > res) res = d;
            c->dst[s] = v;
        }
    } else {
        for (long s = lo; s < hi; s++) {
            const double *x = c->strat + (size_t)s * (na + nb), *y = x + na;
            double v = g->eval(g, s, &view, x, y);
            double d = fabs(v - c->src[s]);
            if (d > res) res = d;
            c->dst[s] = v;
        }
    }
    c->blockres[blk] = res;
}

/* One sweep reading src and writing dst; returns max |dst - src| over states. */
static double sweep(rv_pool *pool, vi_ctx *c, sweep_kind kind, const double *src, double *dst)
{
    const rv_vi_game *g = c->g;
    c->kind = kind;
    if (c->gs) {
        /* in place: dst starts as src; src stays the sweep's snapshot */
        memcpy(dst, src, g->vsize * sizeof *dst);
    }
    c->src = src, c->dst = dst;
    rv_pool_run(pool, sweep_block, c, c->nblocks);
    if (g->sync) g->sync(g, dst);
    double res = 0;
    for (long b = 0; b < c->nblocks; b++)
        if (c->blockres[b] > res) res = c->blockres[b];
    return res;
}

static int support(const double *p, int n)
{
    int k = 0;
    for (int i = 0; i < n; i++) k += p[i] != 0;
    return k;
}

static void policy_count(void *vctx, int worker, long blk)
{
    (void)worker;
    vi_ctx *c = vctx;
    const rv_vi_game *g = c->g;
    long lo, hi;
    block_range(g, blk, &lo, &hi);
    size_t n = 0;
    for (long s = lo; s < hi; s++) {
        const double *x = c->strat + (size_t)s * (g->na + g->nb);
        n += (size_t)support(x, g->na) * (size_t)support(x + g->na, g->nb);
    }
    c->blockoff[blk] = n;
}

static void policy_fill(void *vctx, int worker, long blk)
{
    (void)worker;
    vi_ctx *c = vctx;
    const rv_vi_game *g = c->g;
    long lo, hi;
    block_range(g, blk, &lo, &hi);
    size_t o = c->blockoff[blk];
    for (long s = lo; s < hi; s++) {
        const double *x = c->strat + (size_t)s * (g->na + g->nb), *y = x + g->na;
        c->poff[s] = o;
        g->pfill(g, s, x, y, c->pbuf + o * g->pentry, &c->rbar[s]);
        o += (size_t)support(x, g->na) * (size_t)support(y, g->nb);
    }
}

/* Compiles the strategies of the last Bellman sweep for evaluation sweeps;
 * without memory for it, evaluation reads the strategies directly. */
static void compile_policy(rv_pool *pool, vi_ctx *c)
{
    const rv_vi_game *g = c->g;
    c->compiled = 0;
    if (!g->pfill || !c->poff) return;
    rv_pool_run(pool, policy_count, c, c->nblocks);
    size_t total = 0;
    for (long b = 0; b < c->nblocks; b++) {
        size_t n = c->blockoff[b];
        c->blockoff[b] = total;
        total += n;
    }
    if (total > c->pcap) {
        size_t cap = total + total / 4 + 16;
        unsigned char *p = realloc(c->pbuf, cap * g->pentry);
        if (!p) return;
        c->pbuf = p, c->pcap = cap;
    }
    rv_pool_run(pool, policy_fill, c, c->nblocks);
    c->poff[g->nstates] = total;
    c->compiled = 1;
}

static void make_solvers(void *vctx, int worker)
{
    vi_ctx *c = vctx;
    rv_error e;
    c->mg[worker] = rv_mg_new(c->solver, c->g->na, c->g->nb, &e);
    if (!c->mg[worker]) {
        pthread_mutex_lock(&c->mu);
        if (!c->mg_failed) c->mg_failed = 1, c->err = e;
        pthread_mutex_unlock(&c->mu);
    }
}

static void free_solvers(void *vctx, int worker)
{
    vi_ctx *c = vctx;
    rv_mg_free(c->mg[worker]);
    c->mg[worker] = NULL;
}

size_t rv_vi_bytes(long nstates, size_t vsize, int na, int nb)
{
    /* 4 value arrays, strategies, hints, block residuals */
    double n = (double)nstates;
    double b = 4.0 * (double)vsize * 8 + n * (na + nb) * 8 + n * sizeof(rv_mg_hint) +
               (n / RV_BLOCK + 1) * 8;
    return b > (double)SIZE_MAX ? SIZE_MAX : (size_t)b;
}

void rv_train_opts_init(rv_train_opts *o)
{
    memset(o, 0, sizeof *o);
    o->tolerance = 1e-6;
    o->max_sweeps = 1000;
    o->threads = 0;
    o->solver = RV_SOLVER_FAST;
    o->scheme = RV_SCHEME_PI;
    o->gauss_seidel = 0;
    o->eval_sweeps = 50;
}

static int check_opts(const rv_train_opts *o, rv_error *err)
{
    if (!(o->tolerance >= 0) || !isfinite(o->tolerance))
        return rv_seterr(err, RV_EINVAL, "tolerance must be a finite number >= 0 (got %g)",
                         o->tolerance);
    if (o->max_sweeps < 1)
        return rv_seterr(err, RV_EINVAL, "max_sweeps must be an integer >= 1 (got %d)",
                         o->max_sweeps);
    if (o->threads < 0 || o->threads > 1024)
        return rv_seterr(err, RV_EINVAL, "threads must be an integer in [0, 1024] (got %d)",
                         o->threads);
    if (o->solver != RV_SOLVER_FAST && o->solver != RV_SOLVER_GLPK)
        return rv_seterr(err, RV_EINVAL, "unknown solver %d", (int)o->solver);
    if (o->scheme != RV_SCHEME_PI && o->scheme != RV_SCHEME_VI)
        return rv_seterr(err, RV_EINVAL, "unknown scheme %d", (int)o->scheme);
    if (o->eval_sweeps < 0)
        return rv_seterr(err, RV_EINVAL, "eval_sweeps must be an integer >= 0 (got %d)",
                         o->eval_sweeps);
    return RV_OK;
}

static int report(const rv_train_opts *o, rv_train_info *info, double t0)
{
    if (!o->progress) return 0;
    info->train_seconds = rv_now() - t0;
    return o->progress(o->progress_ud, info);
}

int rv_vi_train(const rv_vi_game *g, const rv_train_opts *opts, rv_vi_result *out, rv_error *err)
{
    rv_train_opts dflt;
    if (!opts) rv_train_opts_init(&dflt), opts = &dflt;
    memset(out, 0, sizeof *out);
    int rc = check_opts(opts, err);
    if (rc) return rc;
    if (g->nstates < 1 || g->na < 1 || g->nb < 1 || g->vsize < (size_t)g->nstates)
        return rv_seterr(err, RV_EINVAL, "game has no states or no actions");

    double t0 = rv_now();
    vi_ctx c;
    memset(&c, 0, sizeof c);
    c.g = g, c.o = opts, c.gs = opts->gauss_seidel, c.solver = opts->solver;
    c.nblocks = (g->nstates + RV_BLOCK - 1) / RV_BLOCK;
    int nthreads = opts->threads ? opts->threads : rv_cores();
    if (nthreads > c.nblocks) nthreads = (int)c.nblocks;
    pthread_mutex_init(&c.mu, NULL);

    size_t vs = g->vsize, ns = (size_t)g->nstates, nab = (size_t)g->na * g->nb;
    double *buf[4] = {0};
    for (int i = 0; i < 4; i++) buf[i] = calloc(vs, sizeof(double));
    c.strat = calloc(ns * (size_t)(g->na + g->nb), sizeof(double));
    c.hint = calloc(ns, sizeof *c.hint);
    c.blockres = calloc((size_t)c.nblocks, sizeof(double));
    if (g->pfill && opts->scheme == RV_SCHEME_PI) {
        /* optional: without it evaluation reads the strategies */
        c.blockoff = malloc((size_t)c.nblocks * sizeof(size_t));
        c.poff = malloc((ns + 1) * sizeof(size_t));
        c.rbar = malloc(ns * sizeof(double));
        if (!c.blockoff || !c.poff || !c.rbar) {
            free(c.blockoff), free(c.poff), free(c.rbar);
            c.blockoff = NULL, c.poff = NULL, c.rbar = NULL;
        }
    }
    rv_pool *pool = NULL;
    if (!buf[0] || !buf[1] || !buf[2] || !buf[3] || !c.strat || !c.hint || !c.blockres) {
        char b[32];
        rc = rv_seterr(err, RV_ENOMEM, "out of memory for the value tables (%s)",
                       rv_bytes_text(rv_vi_bytes(g->nstates, vs, g->na, g->nb), b, sizeof b));
        goto done;
    }
    pool = rv_pool_new(nthreads, err);
    if (!pool) {
        rc = err ? err->code : RV_ENOMEM;
        goto done;
    }
    c.nw = rv_pool_threads(pool);
    c.mg = calloc((size_t)c.nw, sizeof *c.mg);
    c.Q = calloc((size_t)c.nw, sizeof *c.Q);
    c.shortcut = calloc((size_t)c.nw, sizeof *c.shortcut);
    if (!c.mg || !c.Q || !c.shortcut) {
        rc = rv_seterr(err, RV_ENOMEM, "out of memory for the solvers");
        goto done;
    }
    for (int w = 0; w < c.nw; w++)
        if (!(c.Q[w] = malloc(nab * sizeof(double)))) {
            rc = rv_seterr(err, RV_ENOMEM, "out of memory for the solvers");
            goto done;
        }
    rv_pool_each(pool, make_solvers, &c);
    if (c.mg_failed) {
        rc = rv_seterr(err, c.err.code, "%s", c.err.msg);
        goto done;
    }
    if (opts->v0) {
        memcpy(buf[0], opts->v0, ns * sizeof(double));
        for (size_t s = 0; s < ns; s++)
            if (!isfinite(buf[0][s])) {
                rc = rv_seterr(err, RV_EINVAL, "initial value of state %zu is not finite", s);
                goto done;
            }
    }
    if (g->sync) g->sync(g, buf[0]);

    rv_train_info *info = &out->info;
    info->tolerance = opts->tolerance;
    info->threads = c.nw;
    info->solver = opts->solver;
    info->scheme = opts->scheme;
    info->gauss_seidel = opts->gauss_seidel;

    /* V: current iterate, TV: its Bellman image (strategies in c.strat). */
    double *V = buf[0], *TV = buf[1], *E = buf[2], *F = buf[3];
#define BELLMAN(src, dst, res)                                                                     \
    do {                                                                                           \
        double t1 = rv_now();                                                                      \
        res = sweep(pool, &c, SWEEP_BELLMAN, src, dst);                                            \
        info->lp_seconds += rv_now() - t1;                                                         \
        info->sweeps++;                                                                            \
        if (c.failed) {                                                                            \
            rc = rv_seterr(err, c.err.code, "%s", c.err.msg);                                      \
            goto done;                                                                             \
        }                                                                                          \
    } while (0)
    double res;
    BELLMAN(V, TV, res);
    info->residual = res;
    int canceled = report(opts, info, t0);
    while (!(res <= opts->tolerance) && info->sweeps < opts->max_sweeps && !canceled) {
        if (opts->scheme == RV_SCHEME_VI || opts->eval_sweeps == 0) {
            double *tmp = V;
            V = TV, TV = tmp;
            BELLMAN(V, TV, res);
        } else {
            /* evaluate the strategies of TV, starting from TV */
            double t1 = rv_now(), *src = TV, *dst = E;
            compile_policy(pool, &c);
            for (int k = 0; k < opts->eval_sweeps; k++) {
                double d = sweep(pool, &c, SWEEP_EVAL, src, dst);
                info->eval_sweeps++;
                src = dst, dst = (dst == E) ? F : E;
                if (d <= 0.05 * res || d <= 0.1 * opts->tolerance) break;
            }
            info->eval_seconds += rv_now() - t1;
            /* at least one evaluation sweep ran: the candidate is in E or F */
            double *cand = src, *free1 = (src == E) ? F : E, rc2;
            BELLMAN(cand, free1, rc2);
            if (rc2 <= g->discount * res) {
                double *oldV = V, *oldTV = TV;
                V = cand, TV = free1, E = oldV, F = oldTV;
                res = rc2;
            } else {
                /* safeguard: the step did not contract; take the VI step from V */
                info->fallbacks++;
                double *oldV = V;
                V = TV;
                TV = oldV;
                E = cand, F = free1;
                BELLMAN(V, TV, res);
            }
        }
        info->residual = res;
        canceled = report(opts, info, t0);
    }
#undef BELLMAN
    info->converged = res <= opts->tolerance;
    info->train_seconds = rv_now() - t0;
    for (int w = 0; w < c.nw; w++) {
        const rv_mg_stats *st = rv_mg_get_stats(c.mg[w]);
        info->lp.solves += st->solves, info->lp.pure += st->pure;
        info->lp.support += st->support, info->lp.simplex += st->simplex;
        info->lp.glpk += st->glpk, info->lp.exact += st->exact;
        info->lp.solves += c.shortcut[w], info->lp.pure += c.shortcut[w];
    }
    if (canceled) {
        rc = rv_seterr(err, RV_ECANCELED,
                       "training stopped by the progress callback after %d sweeps", info->sweeps);
        goto done;
    }
    out->V = TV;
    for (int i = 0; i < 4; i++)
        if (buf[i] == TV) buf[i] = NULL;
    rc = RV_OK;
done:
    if (pool && c.mg) rv_pool_each(pool, free_solvers, &c);
    rv_pool_free(pool);
    if (c.Q)
        for (int w = 0; w < c.nw; w++) free(c.Q[w]);
    free(c.Q);
    free(c.mg);
    free(c.shortcut);
    for (int i = 0; i < 4; i++) free(buf[i]);
    free(c.strat);
    free(c.hint);
    free(c.blockres);
    free(c.blockoff);
    free(c.poff);
    free(c.rbar);
    free(c.pbuf);
    pthread_mutex_destroy(&c.mu);
    return rc;
}
