/*
 * test_matgame_diff.c - the differential test of the two solvers (issue 3):
 * 120,000 random games from 1x1 to 16x16, with a fixed seed, many of them
 * degenerate or tied: small integer ranges, 0/1 entries, duplicated rows and
 * columns, constant and separable matrices (ties everywhere), dominated
 * actions, skew-symmetric games, tiny and huge magnitudes, large offsets,
 * ties broken by noise of 1e-10.
 * Every game is solved by GLPK, by the fast solver cold and by the fast
 * solver warm-started from the previous game's support; all three answers
 * must be unexploitable (1e-9 relative to max |entry|) and the values must
 * agree within 1e-9 relative to max |entry|.
 */
#include "rivals.h"
#include "rvtest.h"

#include <time.h>

#ifndef GAMES
#define GAMES 120000
#endif
#define MAXD 16
#define KINDS 13

static const char *const KIND_NAME[KINDS] = {
    "uniform", "ints -2..2",  "0/1",        "dup rows/cols", "constant",   "separable", "dominated",
    "skew",    "tiny 1e-200", "huge 1e200", "offset 1e6",    "mixed ints", "near ties"};

static double rnd(rv_rng *r)
{
    return rv_rng_uniform(r);
}
static int rint_(rv_rng *r, int lo, int hi)
{
    return lo + (int)(rnd(r) * (hi - lo + 1));
}

static void make_game(rv_rng *r, int kind, double *R, int n, int m)
{
    for (int k = 0; k < n * m; k++) R[k] = 2 * rnd(r) - 1;
    switch (kind) {
    case 1:
        for (int k = 0; k < n * m; k++) R[k] = rint_(r, -2, 2);
        break;
    case 2:
        for (int k = 0; k < n * m; k++) R[k] = rint_(r, 0, 1);
        break;
    case 3: /* ties: copies of rows and columns, small integers */
        for (int k = 0; k < n * m; k++) R[k] = rint_(r, -3, 3);
        for (int t = 0; t < 3; t++) {
            int a = rint_(r, 0, n - 1), b = rint_(r, 0, n - 1);
            for (int j = 0; j < m; j++) R[a * m + j] = R[b * m + j];
            a = rint_(r, 0, m - 1), b = rint_(r, 0, m - 1);
            for (int i = 0; i < n; i++) R[i * m + a] = R[i * m + b];
        }
        break;
    case 4: {
        double c = rint_(r, -5, 5) * 0.5;
        for (int k = 0; k < n * m; k++) R[k] = c;
        break;
    }
    case 5: { /* a_i + b_j: every row orders the columns alike */
        double a[MAXD], b[MAXD];
        for (int i = 0; i < n; i++) a[i] = rint_(r, -2, 2);
        for (int j = 0; j < m; j++) b[j] = rint_(r, -2, 2);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < m; j++) R[i * m + j] = a[i] + b[j];
        break;
    }
    case 6: /* rows and columns dominated by others, with ties */
        for (int i = 1; i < n; i++)
            if (rnd(r) < 0.5) {
                int b = rint_(r, 0, i - 1);
                double d = rnd(r) < 0.5 ? 0 : rnd(r);
                for (int j = 0; j < m; j++) R[i * m + j] = R[b * m + j] - d;
            }
        for (int j = 1; j < m; j++)
            if (rnd(r) < 0.5) {
                int b = rint_(r, 0, j - 1);
                double d = rnd(r) < 0.5 ? 0 : rnd(r);
                for (int i = 0; i < n; i++) R[i * m + j] = R[i * m + b] + d;
            }
        break;
    case 7: /* value 0 */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < m; j++) {
                if (i >= m || j >= n) continue;
                if (i == j) R[i * m + j] = 0;
                if (j > i) R[i * m + j] = rint_(r, -3, 3);
                if (j < i) R[i * m + j] = -R[j * m + i];
            }
        break;
    case 8:
        for (int k = 0; k < n * m; k++) R[k] *= 1e-200;
        break;
    case 9:
        for (int k = 0; k < n * m; k++) R[k] = rint_(r, -2, 2) * 1e200 + R[k] * 1e199;
        break;
    case 10:
        for (int k = 0; k < n * m; k++) R[k] = 1e6 + rint_(r, -1, 1);
        break;
    case 11:
        for (int k = 0; k < n * m; k++) R[k] = rnd(r) < 0.3 ? rint_(r, -1, 1) : R[k];
        break;
    case 12: /* ties broken by noise near the tolerances */
        for (int k = 0; k < n * m; k++) R[k] = rint_(r, -1, 1) + 1e-10 * R[k];
        break;
    default:
        break;
    }
}

static double scale_of(const double *R, int n, int m)
{
    double s = 0;
    for (int k = 0; k < n * m; k++) s = fabs(R[k]) > s ? fabs(R[k]) : s;
    return s;
}

static int dist_ok(const double *x, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) {
        if (!(x[i] >= 0)) return 0;
        s += x[i];
    }
    return fabs(s - 1) <= 1e-12;
}

static int answer_ok(const double *R, int n, int m, double v, const double *x, const double *y,
                     double sc)
{
    double ex, ey;
    rv_mg_exploitability(R, n, m, x, y, v, &ex, &ey);
    return dist_ok(x, n) && dist_ok(y, m) && ex <= 1e-9 * sc && ey <= 1e-9 * sc;
}

int main(void)
{
    rv_rng r;
    rv_rng_seed(&r, 31415926);
    rv_error err;
    rv_mg *fast = rv_mg_new(RV_SOLVER_FAST, MAXD, MAXD, &err);
    rv_mg *glpk = rv_mg_new(RV_SOLVER_GLPK, MAXD, MAXD, &err);
    if (!fast || !glpk) {
        CHECKF(0, "%s", err.msg);
        return rvt_finish();
    }
    static double R[MAXD * MAXD];
    double x[3][MAXD], y[3][MAXD], v[3];
    rv_mg_hint hints[MAXD][MAXD];
    memset(hints, 0, sizeof hints);
    long fails[KINDS] = {0}, count[KINDS] = {0}, fallbacks[KINDS] = {0};
    int reported = 0;
    clock_t t0 = clock();
    for (long g = 0; g < GAMES; g++) {
        int kind = (int)(g % KINDS);
        int n = rint_(&r, 1, MAXD), m = rint_(&r, 1, MAXD);
        if (g % 7 == 0) n = m; /* square games are the degenerate ones */
        make_game(&r, kind, R, n, m);
        double sc = scale_of(R, n, m);
        rv_mg_hint *h = &hints[n - 1][m - 1];
        int rc[3];
        rc[0] = rv_mg_solve(glpk, R, n, m, &v[0], x[0], y[0], NULL, &err);
        long fb = rv_mg_get_stats(fast)->glpk;
        rc[1] = rv_mg_solve(fast, R, n, m, &v[1], x[1], y[1], NULL, &err);
        rc[2] = rv_mg_solve(fast, R, n, m, &v[2], x[2], y[2], h, &err); /* stale hint */
        fallbacks[kind] += rv_mg_get_stats(fast)->glpk - fb;
        int ok = 1;
        for (int s = 0; s < 3; s++)
            ok = ok && rc[s] == RV_OK && answer_ok(R, n, m, v[s], x[s], y[s], sc);
        ok = ok && fabs(v[0] - v[1]) <= 1e-9 * sc && fabs(v[0] - v[2]) <= 1e-9 * sc;
        count[kind]++;
        if (!ok) {
            fails[kind]++;
            if (reported++ < 10)
                CHECKF(0, "game %ld (%s, %d x %d): rc %d %d %d, values %.17g %.17g %.17g", g,
                       KIND_NAME[kind], n, m, rc[0], rc[1], rc[2], v[0], v[1], v[2]);
        }
    }
    double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    long total = 0;
    for (int k = 0; k < KINDS; k++) {
        CHECKF(fails[k] == 0, "%s: %ld of %ld games failed", KIND_NAME[k], fails[k], count[k]);
        total += count[k];
    }
    CHECK(total == GAMES);
    const rv_mg_stats *sf = rv_mg_get_stats(fast), *sg = rv_mg_get_stats(glpk);
    CHECK(sf->solves == 2 * GAMES && sg->solves == GAMES);
    CHECK(sf->pure + sf->support + sf->simplex + sf->glpk == sf->solves);
    printf("%d games (1x1 to %dx%d) in %.1f s\n", GAMES, MAXD, MAXD, secs);
    printf("fast: %ld pure, %ld warm support, %ld simplex, %ld GLPK fallbacks (%ld exact)\n",
           sf->pure, sf->support, sf->simplex, sf->glpk, sf->exact);
    printf("glpk: %ld solves, %ld exact retries\n", sg->glpk, sg->exact);
    printf("fast solver's GLPK fallbacks by kind (of %ld solves each):", 2 * count[0]);
    for (int k = 0; k < KINDS; k++) printf("%s %s: %ld", k ? "," : "", KIND_NAME[k], fallbacks[k]);
    printf("\n");
    rv_mg_free(fast);
    rv_mg_free(glpk);
    return rvt_finish();
}
