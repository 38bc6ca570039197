/*
 * matgame_fast.c - the default exact solver for small dense zero-sum games.
 *
 * In order: (1) a warm start: the hint's support I x J, if square, gives
 * the two equalizing linear systems, solved with one LU factorization, and
 * the result is kept if it passes the optimality check; (2) an O(nm)
 * saddle-point check (max of the row minima equals the min of the column
 * maxima); (3) a condensed (Tucker) tableau simplex on the shifted positive
 * game max 1'u s.t. A u <= 1, u >= 0 with A = 1 + (R - min R) / (max R -
 * min R): the column strategy is u / sum(u), the row strategy the duals read
 * off the objective row.  Dantzig pricing, Bland's rule after a degenerate
 * pivot, an iteration cap; pivots tiny next to their column's largest are
 * skipped, and taken in a second pass if the first pass's answer fails the
 * check.  The final basis pairs the rows whose slack is nonbasic with the
 * basic columns, always a square support: the strategies are recomputed on
 * it from the entries (polish), which makes a cold solve and a warm solve
 * from the same support give the same bits.  Every answer passes
 * rv_mg_verify; if none does, GLPK solves the game.
 *
 * Games of more than 512 x 512 entries go to GLPK after the saddle check.
 * Everything works in the workspace of the rv_mg: nothing is allocated here
 * (the GLPK fallback allocates inside GLPK).
 */
#include "rv_matgame.h"

#include <limits.h>
#include <math.h>

#define EPS_D 1e-12     /* reduced cost below -EPS_D: the column may enter */
#define EPS_P 1e-12     /* smallest pivot element */
#define EPS_PREL 1e-9   /* smallest pivot relative to the column's largest */
#define EPS_PREL2 1e-12 /* the same, second pass */
#define EPS_R 1e-13     /* ratios this close are ties */
#define EPS_B 1e-13     /* a basic value this small makes the pivot degenerate */

static int popcount64(uint64_t v)
{
#if defined(__GNUC__)
    return __builtin_popcountll(v);
#else
    int c = 0;
    for (; v; v &= v - 1) c++;
    return c;
#endif
}

static uint64_t mask_of(const int *idx, int k)
{
    uint64_t b = 0;
    for (int a = 0; a < k; a++) b |= (uint64_t)1 << idx[a];
    return b;
}

static void set_hint(rv_mg_hint *hint, int n, int m, uint64_t rows, uint64_t cols)
{
    if (!hint) return;
    if (n > 64 || m > 64) rows = cols = 0;
    hint->rows = rows;
    hint->cols = cols;
}

/* One Tucker pivot on (r, c) of the (n+1) x ms tableau (row n: the
 * objective): the basic variable of row r and the nonbasic one of column c
 * trade places. */
static void pivot(double *restrict T, int n, int ms, int r, int c)
{
    double *restrict pr = T + (size_t)r * (size_t)ms;
    double ip = 1.0 / pr[c];
    for (int j = 0; j < ms; j++) pr[j] *= ip;
    pr[c] = ip;
    for (int i = 0; i <= n; i++) {
        double *restrict ri = T + (size_t)i * (size_t)ms;
        double f = ri[c];
        if (i == r || f == 0) continue;
        for (int j = 0; j < ms; j++) ri[j] -= f * pr[j];
        ri[c] = -f * ip;
        /* a basic value below 0 is rounding of a degenerate 0 */
        if (i < n && ri[ms - 1] < 0) ri[ms - 1] = 0;
    }
}

/* Runs the simplex on the shifted game; 1 at an optimum, 0 on trouble. */
static int simplex(rv_mg *mg, int n, int m, double prel)
{
    const double *A = mg->A;
    double lo = mg->lo, span = mg->hi - mg->lo;
    if (!(span > 0)) return 0;
    double inv = 1.0 / span, *T = mg->T;
    int ms = m + 1, *basis = mg->basis, *nonb = mg->nonb;
    for (int i = 0; i < n; i++) {
        double *ti = T + (size_t)i * (size_t)ms;
        const double *ai = A + (size_t)i * (size_t)m;
        for (int j = 0; j < m; j++) ti[j] = 1.0 + (ai[j] - lo) * inv;
        ti[m] = 1;
        basis[i] = m + i;
    }
    double *obj = T + (size_t)n * (size_t)ms;
    for (int j = 0; j < m; j++) obj[j] = -1, nonb[j] = j;
    obj[m] = 0;
    long cap = 50 + 10 * ((long)n + m);
    int bland = 0;
    for (long it = 0;; it++) {
        int c = -1;
        if (!bland) {
            double best = -EPS_D;
            for (int j = 0; j < m; j++)
                if (obj[j] < best) best = obj[j], c = j;
        } else {
            int lab = INT_MAX;
            for (int j = 0; j < m; j++)
                if (obj[j] < -EPS_D && nonb[j] < lab) lab = nonb[j], c = j;
        }
        if (c < 0) return 1;
        if (it >= cap) return 0;
        /* pivots tiny next to the column's largest are rounding noise of a
         * zero (degenerate games make them): never pivot on them */
        double pmax = 0;
        for (int i = 0; i < n; i++) {
            double p = T[(size_t)i * (size_t)ms + (size_t)c];
            pmax = p > pmax ? p : pmax;
        }
        double thr = prel * pmax > EPS_P ? prel * pmax : EPS_P;
        int r = -1;
        double bq = 0, bp = 0;
        for (int i = 0; i < n; i++) {
            double p = T[(size_t)i * (size_t)ms + (size_t)c];
            if (!(p > thr)) continue;
            double q = T[(size_t)i * (size_t)ms + (size_t)m] / p;
            if (r < 0 || q < bq - EPS_R) {
                r = i, bq = q, bp = p;
            } else if (q <= bq + EPS_R && (bland ? basis[i] < basis[r] : p > bp)) {
                r = i, bp = p;
                if (q < bq) bq = q;
            }
        }
        if (r < 0) return 0; /* cannot happen with A > 0: numerical trouble */
        int degenerate = T[(size_t)r * (size_t)ms + (size_t)m] <= EPS_B;
        pivot(T, n, ms, r, c);
        int t = basis[r];
        basis[r] = nonb[c];
        nonb[c] = t;
        bland = degenerate;
    }
}

/* The strategies read off the final tableau, normalized. */
static int tableau_solution(rv_mg *mg, int n, int m, double *v, double *x, double *y)
{
    const double *T = mg->T;
    int ms = m + 1;
    double sx = 0, sy = 0;
    for (int i = 0; i < n; i++) x[i] = 0;
    for (int j = 0; j < m; j++) y[j] = 0;
    for (int r = 0; r < n; r++)
        if (mg->basis[r] < m) {
            double u = T[(size_t)r * (size_t)ms + (size_t)m];
            y[mg->basis[r]] = u > 0 ? u : 0;
        }
    for (int c = 0; c < m; c++)
        if (mg->nonb[c] >= m) {
            double w = T[(size_t)n * (size_t)ms + (size_t)c];
            x[mg->nonb[c] - m] = w > 0 ? w : 0;
        }
    for (int i = 0; i < n; i++) sx += x[i];
    for (int j = 0; j < m; j++) sy += y[j];
    if (!(sx > 0 && sy > 0)) return 0;
    for (int i = 0; i < n; i++) x[i] /= sx;
    for (int j = 0; j < m; j++) y[j] /= sy;
    return rv_mg_verify(mg, n, m, x, y, v);
}

static void sort_ints(int *a, int k)
{
    for (int i = 1; i < k; i++) {
        int t = a[i], j = i;
        for (; j > 0 && a[j - 1] > t; j--) a[j] = a[j - 1];
        a[j] = t;
    }
}

int rv_mg_fast_solve(rv_mg *mg, int n, int m, double *v, double *x, double *y, rv_mg_hint *hint,
                     rv_error *err)
{
    const double *A = mg->A;
    double *colmax = mg->colv;
    /* (1) warm start from the hint's support: first, because in value
     * iteration it settles most games, saddle points included */
    if (hint && n <= RV_MG_HINT_MAX && m <= RV_MG_HINT_MAX && (hint->rows || hint->cols)) {
        uint64_t rows = hint->rows, cols = hint->cols;
        int k = popcount64(rows);
        int inside = (n == 64 || rows >> n == 0) && (m == 64 || cols >> m == 0);
        if (inside && k >= 1 && k == popcount64(cols) && k <= mg->kmax) {
            int a = 0, b = 0;
            for (int i = 0; i < n; i++)
                if (rows >> i & 1) mg->I[a++] = i;
            for (int j = 0; j < m; j++)
                if (cols >> j & 1) mg->J[b++] = j;
            if (rv_mg_solve_support(mg, n, m, mg->I, mg->J, k, v, x, y)) {
                mg->stats.support++;
                return RV_OK;
            }
        }
    }

    /* (2) saddle point: exact comparisons, no rounding involved */
    int ib = 0, jb = 0;
    double maxmin = -HUGE_VAL;
    for (int j = 0; j < m; j++) colmax[j] = A[j];
    for (int i = 0; i < n; i++) {
        const double *row = A + (size_t)i * (size_t)m;
        double rmin = row[0];
        for (int j = 0; j < m; j++) {
            double a = row[j];
            rmin = a < rmin ? a : rmin;
            colmax[j] = a > colmax[j] ? a : colmax[j];
        }
        if (rmin > maxmin) maxmin = rmin, ib = i;
    }
    double minmax = colmax[0];
    for (int j = 1; j < m; j++)
        if (colmax[j] < minmax) minmax = colmax[j], jb = j;
    if (maxmin == minmax) {
        for (int i = 0; i < n; i++) x[i] = 0;
        for (int j = 0; j < m; j++) y[j] = 0;
        x[ib] = y[jb] = 1;
        *v = maxmin;
        mg->stats.pure++;
        set_hint(hint, n, m, (uint64_t)1 << (ib & 63), (uint64_t)1 << (jb & 63));
        return RV_OK;
    }

    /* (3) simplex, then polish on the final basis's support.  Skipping tiny
     * pivots keeps the tableau accurate, but in games whose entries nearly
     * tie the tiny ones can be real: a second pass takes them. */
    for (int pass = 0; pass < 2 && (size_t)n * (size_t)m <= RV_MG_TABLEAU_MAX; pass++) {
        if (!simplex(mg, n, m, pass ? EPS_PREL2 : EPS_PREL)) continue;
        int k = 0, kb = 0, *I = mg->I, *J = mg->J;
        for (int r = 0; r < n; r++)
            if (mg->basis[r] < m) kb++;
        uint64_t rows = 0, cols = 0;
        if (kb <= mg->kmax) {
            for (int c = 0; c < m; c++)
                if (mg->nonb[c] >= m) I[k++] = mg->nonb[c] - m;
            kb = 0;
            for (int r = 0; r < n; r++)
                if (mg->basis[r] < m) J[kb++] = mg->basis[r];
            sort_ints(I, k);
            sort_ints(J, kb);
            if (n <= 64 && m <= 64) rows = mask_of(I, k), cols = mask_of(J, kb);
        }
        if ((k == kb && k >= 1 && k <= mg->kmax &&
             rv_mg_solve_support(mg, n, m, I, J, k, v, x, y)) ||
            tableau_solution(mg, n, m, v, x, y)) {
            mg->stats.simplex++;
            set_hint(hint, n, m, rows, cols);
            return RV_OK;
        }
    }

    /* numerical trouble, the iteration cap or a big game: GLPK settles it */
    int rc = rv_glpk_solve(mg, n, m, v, x, y, err);
    if (rc != RV_OK) return rc;
    uint64_t rows = 0, cols = 0;
    if (n <= 64 && m <= 64) {
        for (int i = 0; i < n; i++)
            if (x[i] > 0) rows |= (uint64_t)1 << i;
        for (int j = 0; j < m; j++)
            if (y[j] > 0) cols |= (uint64_t)1 << j;
    }
    set_hint(hint, n, m, rows, cols);
    return RV_OK;
}
