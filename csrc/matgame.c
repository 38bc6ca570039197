/*
 * matgame.c - zero-sum matrix games: the solver object and its workspace,
 * input validation, the exact power-of-two scaling of the input, dispatch to
 * the fast solver (matgame_fast.c) or to GLPK (matgame_glpk.c), the
 * optimality check both end with, rv_solve_matrix and rv_mg_exploitability.
 */
#include "rv_matgame.h"
#include "rv_internal.h"

#include <math.h>
#include <string.h>

/* Carves n items of size sz, aligned to 8 bytes, from a block laid out by
 * a first pass with base == NULL (which only counts). */
static void *carve(char *base, size_t *off, size_t n, size_t sz, int *ok)
{
    size_t bytes, at = (*off + 7) & ~(size_t)7;
    if (!rv_mul_size(n, sz, &bytes) || !rv_add_size(at, bytes, off)) *ok = 0;
    return base ? base + at : NULL;
}

static size_t layout(rv_mg *mg, char *base, int n, int m, int k, int fast, int *ok)
{
    size_t off = sizeof(rv_mg), un = (size_t)n, um = (size_t)m, uk = (size_t)k;
    size_t nm = un * um, tab = (un + 1) * (um + 1);
    /* games above RV_MG_TABLEAU_MAX entries never use the tableau */
    if (tab > RV_MG_TABLEAU_MAX + un + um + 1) tab = RV_MG_TABLEAU_MAX + un + um + 1;
    mg->Rs = carve(base, &off, nm, sizeof(double), ok);
    mg->colv = carve(base, &off, um, sizeof(double), ok);
    mg->idx = carve(base, &off, um, sizeof(int), ok);
    mg->N = carve(base, &off, uk * uk, sizeof(double), ok);
    mg->t1 = carve(base, &off, uk + 1, sizeof(double), ok);
    mg->t2 = carve(base, &off, uk + 1, sizeof(double), ok);
    mg->t3 = carve(base, &off, uk + 1, sizeof(double), ok);
    mg->perm = carve(base, &off, uk + 1, sizeof(int), ok);
    mg->I = carve(base, &off, uk, sizeof(int), ok);
    mg->J = carve(base, &off, uk, sizeof(int), ok);
    if (fast) {
        mg->T = carve(base, &off, tab, sizeof(double), ok);
        mg->basis = carve(base, &off, un, sizeof(int), ok);
        mg->nonb = carve(base, &off, um, sizeof(int), ok);
    }
    return off;
}

rv_mg *rv_mg_new(rv_solver kind, int max_n, int max_m, rv_error *err)
{
    if (kind != RV_SOLVER_FAST && kind != RV_SOLVER_GLPK) {
        rv_seterr(err, RV_EINVAL, "rv_mg_new: unknown solver kind %d", (int)kind);
        return NULL;
    }
    if (max_n < 1 || max_n > RV_MG_MAX_DIM || max_m < 1 || max_m > RV_MG_MAX_DIM) {
        rv_seterr(err, RV_EINVAL, "rv_mg_new: a game of %d x %d is out of range (1..%d per side)",
                  max_n, max_m, RV_MG_MAX_DIM);
        return NULL;
    }
    int fast = kind == RV_SOLVER_FAST;
    int k = max_n < max_m ? max_n : max_m;
    if (k > RV_MG_HINT_MAX) k = RV_MG_HINT_MAX;
    rv_mg probe;
    int ok = 1;
    size_t bytes = layout(&probe, NULL, max_n, max_m, k, fast, &ok);
    char *block = ok ? malloc(bytes) : NULL;
    if (!block) {
        char txt[32];
        rv_seterr(err, RV_ENOMEM, "rv_mg_new: no memory for a %d x %d solver (%s)", max_n, max_m,
                  rv_bytes_text(bytes, txt, sizeof txt));
        return NULL;
    }
    rv_mg *mg = (rv_mg *)block;
    memset(mg, 0, sizeof *mg);
    layout(mg, block, max_n, max_m, k, fast, &ok);
    mg->kind = kind;
    mg->max_n = max_n;
    mg->max_m = max_m;
    mg->kmax = k;
    mg->glpk = rv_glpk_new(max_n, max_m, !fast, err);
    if (!mg->glpk) {
        free(block);
        return NULL;
    }
    return mg;
}

void rv_mg_free(rv_mg *mg)
{
    if (!mg) return;
    rv_glpk_free(mg->glpk);
    free(mg);
}

const rv_mg_stats *rv_mg_get_stats(const rv_mg *mg)
{
    return mg ? &mg->stats : NULL;
}

static const char *nonfinite_name(double a)
{
    return isnan(a) ? "nan" : (a > 0 ? "inf" : "-inf");
}

/* Points mg->A at the game.  Sums of products of entries below 2^400 in
 * magnitude and above 2^-400 stay far from overflow and underflow; other
 * games are copied into mg->Rs times 2^-e, exactly, with max |entry| then in
 * [0.5, 1).  Returns e: values are to be multiplied by 2^e. */
static int place_input(rv_mg *mg, const double *R, size_t nm)
{
    mg->A = R;
    if (mg->maxabs == 0 || (mg->maxabs < 0x1p400 && mg->maxabs > 0x1p-400)) return 0;
    int e;
    frexp(mg->maxabs, &e);
    double s1 = 1, s2 = 1;
    if (e >= -1020)
        s1 = ldexp(1.0, -e); /* a power of two, maybe subnormal: still exact */
    else {
        s1 = ldexp(1.0, 1000); /* 2^-e would overflow: two exact steps */
        s2 = ldexp(1.0, -e - 1000);
    }
    double *Rs = mg->Rs;
    for (size_t k = 0; k < nm; k++) Rs[k] = R[k] * s1 * s2;
    mg->A = Rs;
    mg->lo = mg->lo * s1 * s2;
    mg->hi = mg->hi * s1 * s2;
    mg->maxabs = mg->maxabs * s1 * s2;
    return e;
}

int rv_mg_solve(rv_mg *mg, const double *R, int n, int m, double *value, double *x, double *y,
                rv_mg_hint *hint, rv_error *err)
{
    if (!mg || !R || !value || !x || !y)
        return rv_seterr(err, RV_EINVAL, "rv_mg_solve: %s is NULL",
                         !mg      ? "the solver"
                         : !R     ? "R"
                         : !value ? "value"
                         : !x     ? "x"
                                  : "y");
    if (n < 1 || m < 1)
        return rv_seterr(err, RV_EINVAL,
                         "rv_mg_solve: a game needs at least 1 x 1 actions (got %d x %d)", n, m);
    if (n > mg->max_n || m > mg->max_m)
        return rv_seterr(err, RV_EINVAL,
                         "rv_mg_solve: a game of %d x %d is larger than this solver's %d x %d", n,
                         m, mg->max_n, mg->max_m);
    size_t nm = (size_t)n * (size_t)m;
    /* a*0 is nan exactly for nan and +-inf: one branch-free pass */
    double probe = 0, lo = R[0], hi = R[0];
    for (size_t k = 0; k < nm; k++) {
        double a = R[k];
        probe += a * 0.0;
        lo = a < lo ? a : lo;
        hi = a > hi ? a : hi;
    }
    if (probe != probe) {
        for (size_t k = 0; k < nm; k++)
            if (!isfinite(R[k]))
                return rv_seterr(err, RV_EINVAL, "rv_mg_solve: R[%d][%d] is %s",
                                 (int)(k / (size_t)m), (int)(k % (size_t)m), nonfinite_name(R[k]));
    }
    mg->stats.solves++;
    mg->lo = lo;
    mg->hi = hi;
    mg->maxabs = -lo > hi ? -lo : hi;
    int e = place_input(mg, R, nm);
    double v = 0;
    int rc;
    if (mg->kind == RV_SOLVER_FAST)
        rc = rv_mg_fast_solve(mg, n, m, &v, x, y, hint, err);
    else {
        rc = rv_glpk_solve(mg, n, m, &v, x, y, err);
        if (rc == RV_OK && hint) {
            hint->rows = hint->cols = 0;
            if (n <= 64 && m <= 64) {
                for (int i = 0; i < n; i++)
                    if (x[i] > 0) hint->rows |= (uint64_t)1 << i;
                for (int j = 0; j < m; j++)
                    if (y[j] > 0) hint->cols |= (uint64_t)1 << j;
            }
        }
    }
    if (rc != RV_OK) return rc;
    *value = e ? ldexp(v, e) : v;
    return RV_OK;
}

int rv_mg_verify(rv_mg *mg, int n, int m, const double *x, const double *y, double *v)
{
    const double *A = mg->A;
    double *colv = mg->colv;
    int *J = mg->idx, k = 0;
    for (int j = 0; j < m; j++) colv[j] = 0;
    for (int i = 0; i < n; i++) {
        double xi = x[i];
        if (xi == 0) continue;
        const double *row = A + (size_t)i * (size_t)m;
        for (int j = 0; j < m; j++) colv[j] += xi * row[j];
    }
    double lo = colv[0];
    for (int j = 1; j < m; j++) lo = colv[j] < lo ? colv[j] : lo;
    for (int j = 0; j < m; j++)
        if (y[j] != 0) J[k++] = j; /* (A y)_i over the support of y */
    double hi = -HUGE_VAL;
    for (int i = 0; i < n; i++) {
        const double *row = A + (size_t)i * (size_t)m;
        double s = 0;
        for (int b = 0; b < k; b++) s += row[J[b]] * y[J[b]];
        hi = s > hi ? s : hi;
    }
    *v = 0.5 * (lo + hi);
    return hi - lo <= RV_MG_GAP_TOL * mg->maxabs; /* false for nan */
}

#define EPS_LU 1e-13 /* smallest LU pivot (entries lie in [1, 2]) */
#define NEG_TOL 1e-9 /* a probability below -NEG_TOL rejects the support */

/* In-place LU with partial pivoting of the k x k row-major matrix N; row r
 * of the factors is row perm[r] of N.  0 if (nearly) singular. */
static int lu_factor(double *restrict N, int k, int *restrict perm)
{
    for (int r = 0; r < k; r++) perm[r] = r;
    for (int c = 0; c < k; c++) {
        int p = c;
        double best = fabs(N[c * k + c]);
        for (int r = c + 1; r < k; r++) {
            double a = fabs(N[r * k + c]);
            if (a > best) best = a, p = r;
        }
        if (!(best > EPS_LU)) return 0;
        if (p != c) {
            for (int j = 0; j < k; j++) {
                double t = N[c * k + j];
                N[c * k + j] = N[p * k + j];
                N[p * k + j] = t;
            }
            int t = perm[c];
            perm[c] = perm[p];
            perm[p] = t;
        }
        const double *restrict pc = N + c * k;
        double inv = 1.0 / pc[c];
        for (int r = c + 1; r < k; r++) {
            double *restrict nr = N + r * k;
            double f = nr[c] * inv;
            nr[c] = f;
            for (int j = c + 1; j < k; j++) nr[j] -= f * pc[j];
        }
    }
    return 1;
}

/* u = N^-1 1 (P 1 = 1: no permutation needed). */
static void lu_solve_ones(const double *restrict N, int k, double *restrict u)
{
    for (int r = 0; r < k; r++) {
        double s = 1;
        for (int j = 0; j < r; j++) s -= N[r * k + j] * u[j];
        u[r] = s;
    }
    for (int r = k - 1; r >= 0; r--) {
        double s = u[r];
        for (int j = r + 1; j < k; j++) s -= N[r * k + j] * u[j];
        u[r] = s / N[r * k + r];
    }
}

/* w = N^-T 1: P N = L U, so N^T = U^T L^T P; t is scratch. */
static void lu_solve_ones_t(const double *restrict N, int k, const int *restrict perm,
                            double *restrict t, double *restrict w)
{
    for (int r = 0; r < k; r++) {
        double s = 1;
        for (int j = 0; j < r; j++) s -= N[j * k + r] * t[j];
        t[r] = s / N[r * k + r];
    }
    for (int r = k - 1; r >= 0; r--) {
        double s = t[r];
        for (int j = r + 1; j < k; j++) s -= N[j * k + r] * t[j];
        t[r] = s;
    }
    for (int r = 0; r < k; r++) w[perm[r]] = t[r];
}

int rv_mg_solve_support(rv_mg *mg, int n, int m, const int *I, const int *J, int k, double *v,
                        double *x, double *y)
{
    if (k == 1) { /* a saddle point: nothing to solve */
        for (int i = 0; i < n; i++) x[i] = 0;
        for (int j = 0; j < m; j++) y[j] = 0;
        x[I[0]] = y[J[0]] = 1;
        return rv_mg_verify(mg, n, m, x, y, v);
    }
    const double *A = mg->A;
    double *N = mg->N, *u = mg->t1, *w = mg->t2, span = mg->hi - mg->lo;
    if (!(span > 0)) return 0; /* a constant game: the saddle check's */
    double inv = 1.0 / span, lo = mg->lo;
    for (int a = 0; a < k; a++) {
        const double *row = A + (size_t)I[a] * (size_t)m;
        for (int b = 0; b < k; b++) N[a * k + b] = 1.0 + (row[J[b]] - lo) * inv;
    }
    if (!lu_factor(N, k, mg->perm)) return 0;
    lu_solve_ones(N, k, u);
    lu_solve_ones_t(N, k, mg->perm, mg->t3, w);
    double sx = 0, sy = 0;
    for (int a = 0; a < k; a++) {
        if (!(u[a] >= -NEG_TOL && w[a] >= -NEG_TOL)) return 0; /* also rejects nan */
        u[a] = u[a] > 0 ? u[a] : 0;
        w[a] = w[a] > 0 ? w[a] : 0;
        sy += u[a];
        sx += w[a];
    }
    if (!(sx > 0 && sy > 0)) return 0;
    for (int i = 0; i < n; i++) x[i] = 0;
    for (int j = 0; j < m; j++) y[j] = 0;
    for (int a = 0; a < k; a++) x[I[a]] = w[a] / sx;
    for (int b = 0; b < k; b++) y[J[b]] = u[b] / sy;
    return rv_mg_verify(mg, n, m, x, y, v);
}

int rv_solve_matrix(rv_solver kind, const double *R, int n, int m, double *value, double *x,
                    double *y, rv_error *err)
{
    if (n < 1 || m < 1)
        return rv_seterr(err, RV_EINVAL,
                         "rv_solve_matrix: a game needs at least 1 x 1 actions (got %d x %d)", n,
                         m);
    rv_mg *mg = rv_mg_new(kind, n, m, err);
    if (!mg) return err ? err->code : RV_ENOMEM;
    int rc = rv_mg_solve(mg, R, n, m, value, x, y, NULL, err);
    rv_mg_free(mg);
    return rc;
}

double rv_mg_exploitability(const double *R, int n, int m, const double *x, const double *y,
                            double v, double *ex, double *ey)
{
    double gx = NAN, gy = NAN;
    if (R && x && y && n >= 1 && m >= 1) {
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int j = 0; j < m; j++) {
            double s = 0;
            for (int i = 0; i < n; i++) s += x[i] * R[(size_t)i * (size_t)m + (size_t)j];
            lo = s < lo ? s : lo;
        }
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int j = 0; j < m; j++) s += R[(size_t)i * (size_t)m + (size_t)j] * y[j];
            hi = s > hi ? s : hi;
        }
        gx = v - lo;
        gy = hi - v;
    }
    if (ex) *ex = gx;
    if (ey) *ey = gy;
    return gx > gy ? gx : gy;
}
