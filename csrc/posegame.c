/*
 * posegame.c - the pose game of DESIGN §1: validation, the memory estimate,
 * the reward table, the compiled successor stencils and the two kernels the
 * training engine calls per state (Q(s), and policy evaluation).
 *
 * Layout: cell (i, j, k) has index (k*ny + j)*nx + i; the table entry of
 * (cell, a, b) is cell*na*nb + a*nb + b, and stencils and rewards are stored
 * in that order, the order a sweep reads them.  The value array carries one
 * extra theta slice (a copy of slice 0) so that the 8 corners of a stencil are
 * base + {0, 1, nx, nx+1} + {0, nx*ny} without wrapping, plus padding for the
 * clamped border, whose upper corners have weight 0.
 */
#include "rv_pose.h"

#include <stdio.h>
#include <string.h>

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

static int check_set(const rv_actionset_def *a, const char *side, rv_error *err)
{
    if (a->n < 1 || a->n > 64)
        return rv_seterr(err, RV_EINVAL, "action set %s must have 1 to 64 actions (got %d)", side,
                         a->n);
    if (!a->moves) return rv_seterr(err, RV_EINVAL, "action set %s has no moves", side);
    for (int i = 0; i < a->n; i++) {
        const rv_move *m = &a->moves[i];
        if (!isfinite(m->dx) || !isfinite(m->dy) || !isfinite(m->dth))
            return rv_seterr(err, RV_EINVAL,
                             "action set %s action %d has a non-finite displacement (%g, %g, %g)",
                             side, i, m->dx, m->dy, m->dth);
        if (a->names && !a->names[i])
            return rv_seterr(err, RV_EINVAL, "action set %s action %d has no name", side, i);
    }
    if (!(a->duration > 0) || !isfinite(a->duration))
        return rv_seterr(err, RV_EINVAL, "action set %s duration must be > 0 (got %g)", side,
                         a->duration);
    return RV_OK;
}

static int check_def(const rv_posegame_def *d, rv_error *err)
{
    int rc = rv_grid_check(&d->grid, err);
    if (rc) return rc;
    if ((rc = check_set(&d->a, "a", err)) || (rc = check_set(&d->b, "b", err))) return rc;
    if (!(d->discount >= 0 && d->discount < 1))
        return rv_seterr(err, RV_EINVAL, "discount must be in [0, 1) (got %g)", d->discount);
    if (d->transition != RV_TRANSITION_EXACT && d->transition != RV_TRANSITION_PAPER)
        return rv_seterr(err, RV_EINVAL, "unknown transition kind %d", (int)d->transition);
    if (d->builtin < RV_REWARD_NONE || d->builtin > RV_REWARD_SHOOT)
        return rv_seterr(err, RV_EINVAL, "unknown builtin reward %d", (int)d->builtin);
    if (!isfinite(d->builtin_param) || d->builtin_param < 0)
        return rv_seterr(err, RV_EINVAL,
                         "builtin reward parameter must be finite and >= 0 (got %g)",
                         d->builtin_param);
    return RV_OK;
}

static size_t value_size(const rv_grid *g)
{
    size_t slice = (size_t)g->nx * (size_t)g->ny;
    return slice * ((size_t)g->ntheta + 1) + (size_t)g->nx + 2;
}

int rv_posegame_estimate(const rv_posegame_def *d, size_t *bytes, rv_error *err)
{
    int rc = check_def(d, err);
    if (rc) return rc;
    double ns = (double)rv_grid_cells(&d->grid), nab = (double)d->a.n * d->b.n;
    double vs = (double)value_size(&d->grid);
    double b = ns * nab * (sizeof(double) + sizeof(rv_stencil)) /* rewards, stencils */
               + (double)d->grid.ntheta * nab * sizeof(double)  /* theta fractions */
               + vs * sizeof(double)                            /* the model's values */
               + 4.0 * vs * 8 + ns * (d->a.n + d->b.n) * 8 + ns * sizeof(rv_mg_hint) +
               ns * (8 + 8 + 32); /* compiled policies: offsets, rewards, ~1 entry */
    *bytes = b >= (double)SIZE_MAX ? SIZE_MAX : (size_t)b;
    return RV_OK;
}

rv_posegame *rv_posegame_alloc(const rv_posegame_def *d, int with_rewards, rv_error *err)
{
    rv_posegame *g = calloc(1, sizeof *g);
    if (!g) goto oom;
    g->refs = 1;
    g->def = *d;
    g->ns = rv_grid_cells(&d->grid);
    g->vsize = value_size(&d->grid);
    g->name = dupstr(d->name ? d->name : "game");
    g->name_a = dupstr(d->a.name ? d->a.name : "A");
    g->name_b = dupstr(d->b.name ? d->b.name : "B");
    g->names_a = calloc((size_t)d->a.n, sizeof(char *));
    g->names_b = calloc((size_t)d->b.n, sizeof(char *));
    g->moves_a = malloc((size_t)d->a.n * sizeof(rv_move));
    g->moves_b = malloc((size_t)d->b.n * sizeof(rv_move));
    if (!g->name || !g->name_a || !g->name_b || !g->names_a || !g->names_b || !g->moves_a ||
        !g->moves_b)
        goto oom;
    for (int side = 0; side < 2; side++) {
        const rv_actionset_def *s = side ? &d->b : &d->a;
        char **names = side ? g->names_b : g->names_a;
        for (int i = 0; i < s->n; i++) {
            char num[16];
            snprintf(num, sizeof num, "%d", i + 1);
            if (!(names[i] = dupstr(s->names ? s->names[i] : num))) goto oom;
        }
        memcpy(side ? g->moves_b : g->moves_a, s->moves, (size_t)s->n * sizeof(rv_move));
    }
    g->def.name = g->name;
    g->def.a.name = g->name_a, g->def.b.name = g->name_b;
    g->def.a.names = (const char *const *)g->names_a;
    g->def.b.names = (const char *const *)g->names_b;
    g->def.a.moves = g->moves_a, g->def.b.moves = g->moves_b;
    if (with_rewards) {
        size_t n = (size_t)g->ns * (size_t)d->a.n * (size_t)d->b.n;
        if (!(g->R = malloc(n * sizeof(double)))) goto oom;
    }
    return g;
oom:
    rv_posegame_release(g);
    rv_seterr(err, RV_ENOMEM, "out of memory for the game's tables");
    return NULL;
}

int rv_posegame_check(const rv_posegame_def *d, size_t *out, rv_error *err)
{
    size_t bytes;
    int rc = rv_posegame_estimate(d, &bytes, err);
    if (rc) return rc;
    if (out) *out = bytes;
    size_t limit = d->memory_limit ? d->memory_limit : rv_physical_memory();
    if (limit && bytes > limit) {
        char b1[32], b2[32];
        return rv_seterr(err, RV_ENOMEM,
                         "grid %d x %d x %d with %d x %d actions needs %s for its tables, more "
                         "than the %s allowed",
                         d->grid.nx, d->grid.ny, d->grid.ntheta, d->a.n, d->b.n,
                         rv_bytes_text(bytes, b1, sizeof b1), rv_bytes_text(limit, b2, sizeof b2));
    }
    return RV_OK;
}

rv_posegame *rv_posegame_new(const rv_posegame_def *d, rv_error *err)
{
    if (rv_posegame_check(d, NULL, err)) return NULL;
    return rv_posegame_alloc(d, 1, err);
}

void rv_posegame_release(rv_posegame *g)
{
    if (!g || --g->refs > 0) return;
    free(g->name);
    free(g->name_a);
    free(g->name_b);
    for (int i = 0; g->names_a && i < g->def.a.n; i++) free(g->names_a[i]);
    for (int i = 0; g->names_b && i < g->def.b.n; i++) free(g->names_b[i]);
    free(g->names_a);
    free(g->names_b);
    free(g->moves_a);
    free(g->moves_b);
    free(g->R);
    free(g->st);
    free(g->tt);
    free(g);
}

void rv_posegame_free(rv_posegame *g)
{
    rv_posegame_release(g);
}

const char *rv_posegame_action_name(const rv_posegame *g, int side, int a, char *buf, size_t len)
{
    snprintf(buf, len, "%s.%s", side ? g->name_b : g->name_a, side ? g->names_b[a] : g->names_a[a]);
    return buf;
}

rv_pose rv_posegame_next(const rv_posegame *g, rv_pose s, int a, int b)
{
    if (g->def.transition == RV_TRANSITION_PAPER)
        return rv_transition_paper(s, g->moves_a[a], g->moves_b[b]);
    return rv_transition(s, g->moves_a[a], g->moves_b[b]);
}

/* Successors of a whole theta slice with the sines and cosines computed once:
 * the same sums, grouped as in rv_transition, so every successor is
 * bit-identical to rv_posegame_next at the cell centre. */
typedef struct slice_walk {
    const rv_posegame *g;
    double th;             /* theta_k */
    double bx[64], by[64]; /* Rot(theta_k) dB */
    double ca[64], sa[64]; /* cos, sin of dthA */
    double th2[64 * 64];   /* theta' per (a, b) */
} slice_walk;

static void slice_init(slice_walk *w, const rv_posegame *g, int k)
{
    const rv_grid *G = &g->def.grid;
    int na = g->def.a.n, nb = g->def.b.n;
    w->g = g;
    w->th = (double)k * (RV_2PI / G->ntheta);
    double c = cos(w->th), sn = sin(w->th);
    for (int b = 0; b < nb; b++) {
        const rv_move *m = &g->moves_b[b];
        w->bx[b] = c * m->dx - sn * m->dy, w->by[b] = sn * m->dx + c * m->dy;
    }
    for (int a = 0; a < na; a++) {
        w->ca[a] = cos(g->moves_a[a].dth), w->sa[a] = sin(g->moves_a[a].dth);
        for (int b = 0; b < nb; b++)
            w->th2[a * nb + b] = g->def.transition == RV_TRANSITION_PAPER
                                     ? rv_wrap_2pi(w->th - g->moves_a[a].dth + g->moves_b[b].dth)
                                     : rv_wrap_2pi((w->th + g->moves_b[b].dth) - g->moves_a[a].dth);
    }
}

static inline rv_pose slice_next(const slice_walk *w, double x, double y, int a, int b)
{
    const rv_posegame *g = w->g;
    const rv_move *ma = &g->moves_a[a];
    rv_pose r;
    r.th = w->th2[a * g->def.b.n + b];
    if (g->def.transition == RV_TRANSITION_PAPER) {
        r.x = x - ma->dx + g->moves_b[b].dx, r.y = y - ma->dy + g->moves_b[b].dy;
        return r;
    }
    double u = (x + w->bx[b]) - ma->dx, v = (y + w->by[b]) - ma->dy;
    r.x = w->ca[a] * u + w->sa[a] * v, r.y = w->ca[a] * v - w->sa[a] * u;
    return r;
}

/* Cell centres per axis, as rv_grid_centre computes them. */
static void centres(const rv_grid *G, double *xs, double *ys)
{
    double hx = 2 * G->radius / G->nx, hy = 2 * G->radius / G->ny;
    for (int i = 0; i < G->nx; i++) xs[i] = -G->radius + ((double)i + 0.5) * hx;
    for (int j = 0; j < G->ny; j++) ys[j] = -G->radius + ((double)j + 0.5) * hy;
}

int rv_reward_check(const rv_posegame *g, int rc, const char *why, double r, rv_pose s, int a,
                    int b, rv_error *err)
{
    if (rc == RV_OK && isfinite(r)) return RV_OK;
    char an[160], bn[160], what[sizeof err->msg];
    if (rc != RV_OK)
        snprintf(what, sizeof what, "failed");
    else
        snprintf(what, sizeof what, "returned %s", isnan(r) ? "nan" : (r > 0 ? "inf" : "-inf"));
    return rv_seterr(err, rc != RV_OK ? rc : RV_ECALLBACK,
                     "reward %s at state (x=%.6g, y=%.6g, theta=%.6g), actions %s/%s%s%s", what,
                     s.x, s.y, s.th, rv_posegame_action_name(g, 0, a, an, sizeof an),
                     rv_posegame_action_name(g, 1, b, bn, sizeof bn), rc != RV_OK ? ": " : "",
                     rc != RV_OK ? why : "");
}

int rv_posegame_compile(rv_posegame *g, rv_reward_fn fn, void *ud, rv_error *err)
{
    if (!g->R) return rv_seterr(err, RV_EINVAL, "game has no reward table");
    if (!fn && g->def.builtin == RV_REWARD_NONE)
        return rv_seterr(err, RV_EINVAL, "game has neither a reward callback nor a builtin reward");
    double t0 = rv_now();
    const rv_grid *G = &g->def.grid;
    int na = g->def.a.n, nb = g->def.b.n;
    double *xs = malloc(((size_t)G->nx + (size_t)G->ny) * sizeof(double)), *ys;
    slice_walk *w = malloc(sizeof *w);
    if (!xs || !w) {
        free(xs), free(w);
        return rv_seterr(err, RV_ENOMEM, "out of memory");
    }
    ys = xs + G->nx;
    centres(G, xs, ys);
    double *R = g->R;
    int rc = RV_OK;
    for (int k = 0; k < G->ntheta && rc == RV_OK; k++) {
        slice_init(w, g, k);
        for (int j = 0; j < G->ny && rc == RV_OK; j++)
            for (int i = 0; i < G->nx && rc == RV_OK; i++) {
                rv_pose s = {xs[i], ys[j], w->th};
                for (int a = 0; a < na && rc == RV_OK; a++)
                    for (int b = 0; b < nb; b++, R++) {
                        rv_pose s2 = slice_next(w, s.x, s.y, a, b);
                        double r = 0;
                        rv_error e;
                        e.code = 0, e.msg[0] = 0;
                        int frc = fn ? fn(ud, &s, &s2, a, b, &r, &e) : RV_OK;
                        if (!fn) r = rv_reward_builtin(g->def.builtin, g->def.builtin_param, s, s2);
                        if ((rc = rv_reward_check(g, frc, e.msg, r, s, a, b, err)) != RV_OK) {
                            g->compiled = 0;
                            break;
                        }
                        *R = r;
                    }
            }
    }
    free(xs);
    free(w);
    if (rc != RV_OK) return rc;
    g->compiled = 1;
    g->compile_seconds = rv_now() - t0;
    return RV_OK;
}

static uint32_t fix32(double t)
{
    double f = t * RV_FIX_ONE + 0.5;
    return f >= 4294967295.0 ? 4294967295u : (uint32_t)f;
}

typedef struct stencil_job {
    rv_posegame *g;
    const double *xs, *ys;
    int failed;
} stencil_job;

/* The stencils and theta fractions of theta slice k. */
static void stencil_slice(void *ctx, int worker, long k)
{
    (void)worker;
    stencil_job *J = ctx;
    rv_posegame *g = J->g;
    const rv_grid *G = &g->def.grid;
    int na = g->def.a.n, nb = g->def.b.n;
    size_t nab = (size_t)na * nb, slice = (size_t)G->nx * G->ny;
    slice_walk *w = malloc(sizeof *w);
    if (!w) {
        J->failed = 1;
        return;
    }
    slice_init(w, g, (int)k);
    for (size_t e = 0; e < nab; e++) {
        int q;
        double t;
        rv_grid_theta(w->th2[e], G->ntheta, &q, &t);
        g->tt[(size_t)k * nab + e] = t;
    }
    rv_stencil *st = g->st + (size_t)k * slice * nab;
    for (int j = 0; j < G->ny; j++)
        for (int i = 0; i < G->nx; i++)
            for (int a = 0; a < na; a++)
                for (int b = 0; b < nb; b++, st++) {
                    rv_pose s2 = slice_next(w, J->xs[i], J->ys[j], a, b);
                    int ci, cj, ck;
                    double tx, ty, tt;
                    rv_grid_axis(s2.x, G->radius, G->nx, &ci, &tx);
                    rv_grid_axis(s2.y, G->radius, G->ny, &cj, &ty);
                    rv_grid_theta(s2.th, G->ntheta, &ck, &tt);
                    st->base = (uint32_t)((size_t)ck * slice + (size_t)cj * G->nx + (size_t)ci);
                    st->fx = fix32(tx), st->fy = fix32(ty);
                }
    free(w);
}

/* Builds the stencils and theta fractions (once per game), one theta slice
 * per work item. */
static int build_stencils(rv_posegame *g, int threads, rv_error *err)
{
    if (g->st) return RV_OK;
    double t0 = rv_now();
    const rv_grid *G = &g->def.grid;
    size_t nab = (size_t)g->def.a.n * g->def.b.n;
    g->st = malloc((size_t)g->ns * nab * sizeof(rv_stencil));
    g->tt = malloc((size_t)G->ntheta * nab * sizeof(double));
    double *xs = malloc(((size_t)G->nx + (size_t)G->ny) * sizeof(double));
    rv_pool *pool = NULL;
    stencil_job J = {g, xs, xs ? xs + G->nx : NULL, 0};
    if (g->st && g->tt && xs) {
        centres(G, xs, xs + G->nx);
        pool = rv_pool_new(threads > 0 ? threads : rv_cores(), err);
        if (pool) rv_pool_run(pool, stencil_slice, &J, G->ntheta);
    }
    rv_pool_free(pool);
    free(xs);
    if (!pool || J.failed) {
        free(g->st), free(g->tt);
        g->st = NULL, g->tt = NULL;
        return rv_seterr(err, RV_ENOMEM, "out of memory for the successor stencils");
    }
    g->setup_seconds = rv_now() - t0;
    return RV_OK;
}

void rv_posegame_sync(const rv_posegame *g, double *V)
{
    size_t slice = (size_t)g->def.grid.nx * g->def.grid.ny;
    memcpy(V + slice * (size_t)g->def.grid.ntheta, V, slice * sizeof(double));
}

/* One interpolated successor value; DIRECT reads V->old only (Jacobi). */
#define RV_LERP(a, b, t) ((a) + (t) * ((b) - (a)))
static inline double succ_value(const rv_vview *V, int direct, const rv_stencil *st, double tt,
                                size_t nx, size_t slice)
{
    const double fx = st->fx * (1.0 / RV_FIX_ONE), fy = st->fy * (1.0 / RV_FIX_ONE);
    const size_t b0 = st->base, b1 = b0 + slice;
    double v000, v100, v010, v110, v001, v101, v011, v111;
    if (direct) {
        const double *p = V->old;
        v000 = p[b0], v100 = p[b0 + 1], v010 = p[b0 + nx], v110 = p[b0 + nx + 1];
        v001 = p[b1], v101 = p[b1 + 1], v011 = p[b1 + nx], v111 = p[b1 + nx + 1];
    } else {
        v000 = rv_vget(V, b0), v100 = rv_vget(V, b0 + 1), v010 = rv_vget(V, b0 + nx);
        v110 = rv_vget(V, b0 + nx + 1), v001 = rv_vget(V, b1), v101 = rv_vget(V, b1 + 1);
        v011 = rv_vget(V, b1 + nx), v111 = rv_vget(V, b1 + nx + 1);
    }
    double c0 = RV_LERP(RV_LERP(v000, v100, fx), RV_LERP(v010, v110, fx), fy);
    double c1 = RV_LERP(RV_LERP(v001, v101, fx), RV_LERP(v011, v111, fx), fy);
    return RV_LERP(c0, c1, tt);
}

static void pose_q(const rv_vi_game *vg, long s, const rv_vview *V, double *Q)
{
    const rv_posegame *g = vg->data;
    const size_t nab = (size_t)vg->na * vg->nb, nx = (size_t)g->def.grid.nx;
    const size_t slice = nx * (size_t)g->def.grid.ny;
    const rv_stencil *st = g->st + (size_t)s * nab;
    const double *R = g->R + (size_t)s * nab, *tt = g->tt + ((size_t)s / slice) * nab;
    const double gamma = vg->discount;
    if (V->lo == V->hi)
        for (size_t e = 0; e < nab; e++)
            Q[e] = R[e] + gamma * succ_value(V, 1, st + e, tt[e], nx, slice);
    else
        for (size_t e = 0; e < nab; e++)
            Q[e] = R[e] + gamma * succ_value(V, 0, st + e, tt[e], nx, slice);
}

static double pose_q1(const rv_vi_game *vg, long s, const rv_vview *V, int a, int b)
{
    const rv_posegame *g = vg->data;
    const size_t nab = (size_t)vg->na * vg->nb, nx = (size_t)g->def.grid.nx;
    const size_t slice = nx * (size_t)g->def.grid.ny, e = (size_t)s * nab + (size_t)a * vg->nb + b;
    const double tt = g->tt[((size_t)s / slice) * nab + (size_t)a * vg->nb + b];
    return g->R[e] + vg->discount * (V->lo == V->hi ? succ_value(V, 1, g->st + e, tt, nx, slice)
                                                    : succ_value(V, 0, g->st + e, tt, nx, slice));
}

static double pose_eval(const rv_vi_game *vg, long s, const rv_vview *V, const double *x,
                        const double *y)
{
    const rv_posegame *g = vg->data;
    const int na = vg->na, nb = vg->nb;
    const size_t nab = (size_t)na * nb, nx = (size_t)g->def.grid.nx;
    const size_t slice = nx * (size_t)g->def.grid.ny;
    const rv_stencil *st = g->st + (size_t)s * nab;
    const double *R = g->R + (size_t)s * nab, *tt = g->tt + ((size_t)s / slice) * nab;
    const int direct = V->lo == V->hi;
    double v = 0;
    for (int a = 0; a < na; a++) {
        if (x[a] == 0) continue;
        double row = 0;
        for (int b = 0; b < nb; b++) {
            if (y[b] == 0) continue;
            size_t e = (size_t)a * nb + b;
            double q = R[e] + vg->discount * (direct ? succ_value(V, 1, st + e, tt[e], nx, slice)
                                                     : succ_value(V, 0, st + e, tt[e], nx, slice));
            row += y[b] * q;
        }
        v += x[a] * row;
    }
    return v;
}

static void pose_sync(const rv_vi_game *vg, double *V)
{
    rv_posegame_sync(vg->data, V);
}

/* A compiled policy entry: one supported pair's stencil and its weight
 * discount * x[a] * y[b]. */
typedef struct pose_pentry {
    rv_stencil st;
    uint32_t pad;
    double tt, w;
} pose_pentry;

static void pose_pfill(const rv_vi_game *vg, long s, const double *x, const double *y, void *dst,
                       double *rbar)
{
    const rv_posegame *g = vg->data;
    const int na = vg->na, nb = vg->nb;
    const size_t nab = (size_t)na * nb, slice = (size_t)g->def.grid.nx * g->def.grid.ny;
    const rv_stencil *st = g->st + (size_t)s * nab;
    const double *R = g->R + (size_t)s * nab, *tt = g->tt + ((size_t)s / slice) * nab;
    pose_pentry *p = dst;
    double r = 0;
    for (int a = 0; a < na; a++) {
        if (x[a] == 0) continue;
        for (int b = 0; b < nb; b++) {
            if (y[b] == 0) continue;
            size_t e = (size_t)a * nb + b;
            double w = x[a] * y[b];
            r += w * R[e];
            p->st = st[e], p->pad = 0, p->tt = tt[e], p->w = vg->discount * w;
            p++;
        }
    }
    *rbar = r;
}

static double pose_peval(const rv_vi_game *vg, const rv_vview *V, const void *entries, int n)
{
    const rv_posegame *g = vg->data;
    const size_t nx = (size_t)g->def.grid.nx, slice = nx * (size_t)g->def.grid.ny;
    const pose_pentry *p = entries;
    double v = 0;
    if (V->lo == V->hi)
        for (int i = 0; i < n; i++) v += p[i].w * succ_value(V, 1, &p[i].st, p[i].tt, nx, slice);
    else
        for (int i = 0; i < n; i++) v += p[i].w * succ_value(V, 0, &p[i].st, p[i].tt, nx, slice);
    return v;
}

rv_model *rv_posegame_train(rv_posegame *g, const rv_train_opts *o, rv_error *err)
{
    if (!g->compiled) {
        rv_seterr(err, RV_EINVAL, "game '%s' has no reward table: compile it first", g->name);
        return NULL;
    }
    if (build_stencils(g, o ? o->threads : 0, err)) return NULL;
    rv_vi_game vg = {
        g->ns,   g->def.a.n, g->def.b.n, g->def.discount,     g->vsize,   g,         pose_q,
        pose_q1, pose_eval,  pose_sync,  sizeof(pose_pentry), pose_pfill, pose_peval};
    rv_train_opts dflt;
    if (!o) rv_train_opts_init(&dflt), o = &dflt;
    if (o->v0) {
        rv_seterr(err, RV_EINVAL, "initial values are not supported for pose games");
        return NULL;
    }
    rv_vi_result r;
    if (rv_vi_train(&vg, o, &r, err) != RV_OK) return NULL;
    rv_model *m = calloc(1, sizeof *m);
    if (!m) {
        free(r.V);
        rv_seterr(err, RV_ENOMEM, "out of memory for the model");
        return NULL;
    }
    m->game = g;
    g->refs++;
    m->V = r.V;
    m->info = r.info;
    m->info.compile_seconds = g->compile_seconds;
    m->info.setup_seconds = g->setup_seconds;
    return m;
}

const rv_posegame_def *rv_posegame_get_def(const rv_posegame *g)
{
    return &g->def;
}
double rv_posegame_compile_seconds(const rv_posegame *g)
{
    return g->compile_seconds;
}
