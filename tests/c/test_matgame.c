/*
 * test_matgame.c - the matrix-game solvers: known games with exact answers,
 * thousands of random games checked by optimality (both solvers), extreme
 * magnitudes, warm hints (correct, wrong, stale), the statistics, every
 * error path, and GLPK's guard (errors come back as codes; a host program's
 * GLPK objects survive; a GLPK solver stays on its thread).
 */
#include "rivals.h"
#include "rv_matgame.h"
#include "rvtest.h"

#include <float.h>
#include <glpk.h>
#include <pthread.h>

#define MAXN 64

static const rv_solver KINDS[2] = {RV_SOLVER_FAST, RV_SOLVER_GLPK};
static const char *const KIND_NAME[2] = {"fast", "glpk"};

static double max_abs(const double *R, int n, int m)
{
    double s = 0;
    for (int k = 0; k < n * m; k++) s = fabs(R[k]) > s ? fabs(R[k]) : s;
    return s;
}

/* x is a probability distribution (exactly nonnegative, sums to 1). */
static int is_distribution(const double *x, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) {
        if (!(x[i] >= 0 && x[i] <= 1)) return 0;
        s += x[i];
    }
    return fabs(s - 1) <= 1e-12;
}

/* Checks an answer by optimality: both strategies are distributions and
 * neither can be exploited by more than 1e-9 relative to max |R|. */
static int optimal(const double *R, int n, int m, double v, const double *x, const double *y,
                   const char *what)
{
    double ex, ey, sc = max_abs(R, n, m);
    rv_mg_exploitability(R, n, m, x, y, v, &ex, &ey);
    int ok = is_distribution(x, n) && is_distribution(y, m) && ex <= 1e-9 * sc && ey <= 1e-9 * sc &&
             isfinite(v);
    CHECKF(ok, "%s (%d x %d): ex = %g, ey = %g, scale %g", what, n, m, ex, ey, sc);
    return ok;
}

static void known(const char *name, const double *R, int n, int m, double value, const double *xs,
                  const double *ys)
{
    for (int k = 0; k < 2; k++) {
        double v = NAN, x[MAXN], y[MAXN];
        rv_error err = {0, ""};
        int rc = rv_solve_matrix(KINDS[k], R, n, m, &v, x, y, &err);
        CHECKF(rc == RV_OK, "%s/%s: %s", name, KIND_NAME[k], err.msg);
        if (rc != RV_OK) continue;
        CHECKF(fabs(v - value) <= 1e-12, "%s/%s: value %.17g, expected %.17g", name, KIND_NAME[k],
               v, value);
        optimal(R, n, m, v, x, y, name);
        for (int i = 0; xs && i < n; i++)
            CHECKF(fabs(x[i] - xs[i]) <= 1e-12, "%s/%s: x[%d] = %.17g, expected %.17g", name,
                   KIND_NAME[k], i, x[i], xs[i]);
        for (int j = 0; ys && j < m; j++)
            CHECKF(fabs(y[j] - ys[j]) <= 1e-12, "%s/%s: y[%d] = %.17g, expected %.17g", name,
                   KIND_NAME[k], j, y[j], ys[j]);
    }
}

static void test_known(void)
{
    const double third = 1.0 / 3;
    double rps[] = {0, -1, 1, 1, 0, -1, -1, 1, 0}, u3[] = {third, third, third};
    known("rock-paper-scissors", rps, 3, 3, 0, u3, u3);
    double mp[] = {1, -1, -1, 1}, u2[] = {0.5, 0.5};
    known("matching pennies", mp, 2, 2, 0, u2, u2);
    double mp2[] = {3, -1, -2, 4}; /* x = (0.6, 0.4), y = (0.5, 0.5), v = 1 */
    double mx[] = {0.6, 0.4};
    known("asymmetric pennies", mp2, 2, 2, 1, mx, u2);
    double brps[] = {0, -.25, .5, .25, 0, -.05, -.5, .05, 0};
    double bs[] = {1.0 / 16, 10.0 / 16, 5.0 / 16};
    known("biased rps", brps, 3, 3, 0, bs, bs);
    double pure[] = {2, 1, 5, -3, -4, -2}, px[] = {1, 0}, py[] = {0, 1, 0};
    known("pure 2x3", pure, 2, 3, 1, px, py);
    double g49[] = {0, 1, -1, -1, 0, 1, 1, -1, 0, 1, -1, 1};
    known("4x3 value 1/9", g49, 4, 3, 1.0 / 9, NULL, NULL);
    double one[] = {3.5}, e1[] = {1};
    known("1x1", one, 1, 1, 3.5, e1, e1);
    double row[] = {3, -1, 2}, ry[] = {0, 1, 0};
    known("1x3", row, 1, 3, -1, e1, ry);
    double col[] = {3, -1, 2}, cx[] = {1, 0, 0};
    known("3x1", col, 3, 1, 3, cx, e1);
    double zero[] = {0, 0, 0, 0, 0, 0};
    known("all zero", zero, 2, 3, 0, NULL, NULL);
    double cst[] = {-7, -7, -7, -7};
    known("constant", cst, 2, 2, -7, NULL, NULL);
    /* x dominated row, then a 2x2 mixed core: x = (1/2, 1/2, 0), v = 0 */
    double dom[] = {1, -1, -1, 1, -2, -2};
    double dx[] = {0.5, 0.5, 0};
    known("dominated row", dom, 3, 2, 0, dx, u2);
}

static double rnd(rv_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rv_rng_uniform(r);
}

/* A random game of one of several kinds: uniform, small integers (ties),
 * duplicated rows and columns, a constant block, scaled magnitudes. */
static void random_game(rv_rng *r, double *R, int n, int m, int kind)
{
    for (int k = 0; k < n * m; k++) {
        switch (kind % 4) {
        case 0:
            R[k] = rnd(r, -1, 1);
            break;
        case 1:
            R[k] = (double)(int)rnd(r, -3, 4);
            break;
        case 2:
            R[k] = (double)(int)rnd(r, 0, 2);
            break;
        default:
            R[k] = rnd(r, 0, 10) > 9 ? 5 : rnd(r, -1, 1);
            break;
        }
    }
    if (kind % 3 == 1 && n > 1) { /* duplicate a row */
        int a = (int)(rv_rng_uniform(r) * n), b = (int)(rv_rng_uniform(r) * n);
        for (int j = 0; j < m; j++) R[a * m + j] = R[b * m + j];
    }
    if (kind % 5 == 2 && m > 1) { /* duplicate a column */
        int a = (int)(rv_rng_uniform(r) * m), b = (int)(rv_rng_uniform(r) * m);
        for (int i = 0; i < n; i++) R[i * m + a] = R[i * m + b];
    }
    static const double scales[] = {1, 1e-6, 1e6, 1e-150, 1e150, 3.7};
    double s = scales[kind % 6];
    for (int k = 0; k < n * m; k++) R[k] *= s;
}

static void test_random(void)
{
    rv_rng r;
    rv_rng_seed(&r, 20261214);
    rv_error err;
    rv_mg *mg[2] = {rv_mg_new(RV_SOLVER_FAST, 16, 16, &err),
                    rv_mg_new(RV_SOLVER_GLPK, 16, 16, &err)};
    CHECK(mg[0] && mg[1]);
    if (!mg[0] || !mg[1]) return;
    static double R[16 * 16];
    double x[16], y[16], v[2];
    int bad = 0, disagree = 0;
    for (int t = 0; t < 4000; t++) {
        int n = 1 + (int)(rv_rng_uniform(&r) * 16), m = 1 + (int)(rv_rng_uniform(&r) * 16);
        random_game(&r, R, n, m, t);
        for (int k = 0; k < 2; k++) {
            int rc = rv_mg_solve(mg[k], R, n, m, &v[k], x, y, NULL, &err);
            if (rc != RV_OK) {
                CHECKF(0, "random game %d (%s): %s", t, KIND_NAME[k], err.msg);
                bad++;
            } else if (!optimal(R, n, m, v[k], x, y, KIND_NAME[k]))
                bad++;
        }
        if (!(fabs(v[0] - v[1]) <= 1e-9 * max_abs(R, n, m))) disagree++;
        if (bad + disagree > 10) break;
    }
    CHECKF(bad == 0, "%d random games failed", bad);
    CHECKF(disagree == 0, "%d random games with different values", disagree);
    const rv_mg_stats *s = rv_mg_get_stats(mg[0]);
    CHECK(s->solves == 4000);
    CHECK(s->pure + s->support + s->simplex + s->glpk == s->solves);
    CHECK(s->pure > 0 && s->simplex > 0);
    CHECK(s->support == 0); /* no hints given */
    s = rv_mg_get_stats(mg[1]);
    CHECK(s->solves == 4000 && s->glpk == 4000 && s->pure == 0 && s->simplex == 0);
    rv_mg_free(mg[0]);
    rv_mg_free(mg[1]);
}

/* Extreme magnitudes: the scaling is exact, the answer is the same game's. */
static void test_magnitudes(void)
{
    double base[] = {0, -.25, .5, .25, 0, -.05, -.5, .05, 0}, R[9];
    static const double scales[] = {1e-300, 4e-320, 1e300, 1.7e308, 1e-12, 1e12};
    for (int s = 0; s < 6; s++) {
        for (int k = 0; k < 9; k++) R[k] = base[k] * scales[s];
        for (int k = 0; k < 2; k++) {
            double v, x[3], y[3];
            rv_error err;
            int rc = rv_solve_matrix(KINDS[k], R, 3, 3, &v, x, y, &err);
            CHECKF(rc == RV_OK, "scale %g: %s", scales[s], err.msg);
            if (rc != RV_OK) continue;
            /* subnormal entries lose bits: compare the strategies loosely there */
            double tol = scales[s] < 1e-307 ? 1e-3 : 1e-12;
            CHECKF(fabs(x[1] - 10.0 / 16) <= tol && fabs(y[2] - 5.0 / 16) <= tol,
                   "scale %g (%s): x[1] = %.17g, y[2] = %.17g", scales[s], KIND_NAME[k], x[1],
                   y[2]);
            CHECK(fabs(v) <= 1e-12 * scales[s]);
        }
    }
    /* a game far from zero: value 1e6 + biased-rps value */
    for (int k = 0; k < 9; k++) R[k] = 1e6 + base[k];
    double v, x[3], y[3];
    CHECK(rv_solve_matrix(RV_SOLVER_FAST, R, 3, 3, &v, x, y, NULL) == RV_OK);
    CHECK_NEAR(v, 1e6, 1e-9);
    optimal(R, 3, 3, v, x, y, "offset 1e6");
}

static void same_answer(const double *a, const double *b, int n, int *same)
{
    for (int i = 0; i < n; i++)
        if (a[i] != b[i]) *same = 0;
}

static void test_hints(void)
{
    rv_rng r;
    rv_rng_seed(&r, 99);
    rv_error err;
    rv_mg *mg = rv_mg_new(RV_SOLVER_FAST, 64, 64, &err);
    CHECK(mg != NULL);
    if (!mg) return;
    static double R[64 * 64], R2[64 * 64];
    double x[64], y[64], x2[64], y2[64], v, v2;
    int correct_same = 1, stale_ok = 1, wrong_ok = 1, used = 0, stale_used = 0;
    for (int t = 0; t < 2000; t++) {
        int n = 1 + (int)(rv_rng_uniform(&r) * (t % 10 == 0 ? 64 : 9));
        int m = 1 + (int)(rv_rng_uniform(&r) * (t % 10 == 0 ? 64 : 9));
        random_game(&r, R, n, m, t % 2 ? 0 : t);
        rv_mg_hint h = {0, 0};
        long glpk = rv_mg_get_stats(mg)->glpk;
        CHECK(rv_mg_solve(mg, R, n, m, &v, x, y, &h, &err) == RV_OK);
        int fell_back = rv_mg_get_stats(mg)->glpk > glpk;
        optimal(R, n, m, v, x, y, "cold with hint output");
        /* the hint is a square support holding the strategies' supports */
        int rows = 0, cols = 0;
        for (int i = 0; i < n; i++) {
            rows += (int)(h.rows >> i & 1);
            if (x[i] > 0 && !(h.rows >> i & 1)) correct_same = 0;
        }
        for (int j = 0; j < m; j++) {
            cols += (int)(h.cols >> j & 1);
            if (y[j] > 0 && !(h.cols >> j & 1)) correct_same = 0;
        }
        CHECKF(rows == cols && rows >= 1, "hint %d x %d", rows, cols);
        CHECK((n == 64 || h.rows >> n == 0) && (m == 64 || h.cols >> m == 0));

        /* the correct hint: settled by the support check, same bits */
        long before = rv_mg_get_stats(mg)->support, pure = rv_mg_get_stats(mg)->pure;
        rv_mg_hint h2 = h;
        CHECK(rv_mg_solve(mg, R, n, m, &v2, x2, y2, &h2, &err) == RV_OK);
        int pure_game = rv_mg_get_stats(mg)->pure > pure;
        if (!pure_game && !fell_back) {
            CHECK(rv_mg_get_stats(mg)->support == before + 1);
            used++;
        }
        CHECK(h2.rows == h.rows && h2.cols == h.cols);
        /* polishing makes a cold simplex solve and a warm one from its basis
         * compute the same thing: same bits (a GLPK fallback: same value) */
        if (!(fabs(v2 - v) <= 1e-9 * max_abs(R, n, m))) correct_same = 0;
        if (!fell_back) {
            if (v2 != v) correct_same = 0;
            same_answer(x, x2, n, &correct_same);
            same_answer(y, y2, m, &correct_same);
        }

        /* a stale hint: the support of a nearby game */
        for (int k = 0; k < n * m; k++) R2[k] = R[k] + 1e-3 * rnd(&r, -1, 1) * fabs(R[k]);
        h2 = h;
        before = rv_mg_get_stats(mg)->support;
        CHECK(rv_mg_solve(mg, R2, n, m, &v2, x2, y2, &h2, &err) == RV_OK);
        stale_used += rv_mg_get_stats(mg)->support > before;
        if (!optimal(R2, n, m, v2, x2, y2, "stale hint")) stale_ok = 0;

        /* wrong hints: random masks, bits beyond the game, all bits */
        rv_mg_hint wrong[4] = {{rv_rng_next(&r), rv_rng_next(&r)},
                               {rv_rng_next(&r) & 7, rv_rng_next(&r) & 7},
                               {~(uint64_t)0, ~(uint64_t)0},
                               {h.cols, h.rows}};
        for (int w = 0; w < 4; w++) {
            CHECK(rv_mg_solve(mg, R, n, m, &v2, x2, y2, &wrong[w], &err) == RV_OK);
            if (!optimal(R, n, m, v2, x2, y2, "wrong hint") ||
                !(fabs(v2 - v) <= 1e-9 * max_abs(R, n, m)))
                wrong_ok = 0;
        }
    }
    CHECKF(correct_same, "a correct hint changed the answer");
    CHECK(stale_ok && wrong_ok);
    CHECKF(used > 1000, "support check used %d times", used);
    CHECKF(stale_used > 500, "stale hints used %d times", stale_used);

    /* games larger than 64: hints are not used and come back empty */
    static double B[100 * 80];
    double bx[100], by[80], bv;
    for (int k = 0; k < 100 * 80; k++) B[k] = rnd(&r, -1, 1);
    rv_mg *big = rv_mg_new(RV_SOLVER_FAST, 100, 80, &err);
    rv_mg_hint h = {5, 5};
    CHECK(big && rv_mg_solve(big, B, 100, 80, &bv, bx, by, &h, &err) == RV_OK);
    CHECK(h.rows == 0 && h.cols == 0);
    optimal(B, 100, 80, bv, bx, by, "100 x 80");
    double gv, gx[100], gy[80];
    CHECK(rv_solve_matrix(RV_SOLVER_GLPK, B, 100, 80, &gv, gx, gy, &err) == RV_OK);
    CHECK(fabs(gv - bv) <= 1e-9);
    rv_mg_free(big);
    rv_mg_free(mg);
}

/* A game beyond 512 x 512 entries goes from the fast solver to GLPK: a
 * 520-action cycle (each action beats the next and loses to the one
 * before), value 0. */
static void test_big_game(void)
{
    int n = 520;
    double *R = calloc((size_t)n * (size_t)n, sizeof *R), *x = malloc(sizeof *x * (size_t)n),
           *y = malloc(sizeof *y * (size_t)n), v;
    for (int i = 0; i < n; i++) {
        R[(size_t)i * (size_t)n + (size_t)((i + 1) % n)] = 1;
        R[(size_t)i * (size_t)n + (size_t)((i + n - 1) % n)] = -1;
    }
    rv_error err;
    rv_mg *mg = rv_mg_new(RV_SOLVER_FAST, n, n, &err);
    CHECK(mg && rv_mg_solve(mg, R, n, n, &v, x, y, NULL, &err) == RV_OK);
    if (mg) CHECK(rv_mg_get_stats(mg)->glpk == 1 && rv_mg_get_stats(mg)->simplex == 0);
    CHECK(fabs(v) < 1e-12);
    optimal(R, n, n, v, x, y, "520-cycle");
    rv_mg_free(mg);
    free(R);
    free(x);
    free(y);
}

static void test_errors(void)
{
    rv_error err;
    double R[6] = {1, 2, 3, 4, 5, 6}, v = 42, x[3], y[3];
    for (int k = 0; k < 2; k++) {
        rv_mg *mg = rv_mg_new(KINDS[k], 2, 3, &err);
        CHECK(mg != NULL);
        if (!mg) continue;
        R[5] = NAN;
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK(err.code == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "R[1][2] is nan");
        R[5] = 6;
        R[1] = INFINITY;
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "R[0][1] is inf");
        R[1] = -INFINITY;
        R[4] = NAN; /* the first one in row-major order is named */
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "R[0][1] is -inf");
        R[1] = 2;
        R[4] = 5;
        CHECK(rv_mg_solve(mg, R, 0, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "0 x 3");
        CHECK(rv_mg_solve(mg, R, 2, -1, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK(rv_mg_solve(mg, R, 3, 2, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "larger than this solver's 2 x 3");
        CHECK(rv_mg_solve(mg, NULL, 2, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK_STR_HAS(err.msg, "R is NULL");
        CHECK(rv_mg_solve(mg, R, 2, 3, NULL, x, y, NULL, &err) == RV_EINVAL);
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, NULL, y, NULL, &err) == RV_EINVAL);
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, x, NULL, NULL, &err) == RV_EINVAL);
        CHECK(rv_mg_solve(NULL, R, 2, 3, &v, x, y, NULL, &err) == RV_EINVAL);
        CHECK(rv_mg_solve(mg, R, 2, 3, &v, x, y, NULL, NULL) == RV_OK); /* err may be NULL */
        CHECK(v == 4);                           /* a saddle point at R[1][0] */
        CHECK(rv_mg_get_stats(mg)->solves == 1); /* errors are not solves */
        rv_mg_free(mg);
    }
    CHECK(rv_mg_new(RV_SOLVER_FAST, 0, 3, &err) == NULL && err.code == RV_EINVAL);
    CHECK(rv_mg_new(RV_SOLVER_FAST, 3, 5000, &err) == NULL && err.code == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "3 x 5000");
    CHECK(rv_mg_new((rv_solver)7, 3, 3, &err) == NULL && err.code == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "unknown solver");
    CHECK(rv_solve_matrix(RV_SOLVER_GLPK, R, 0, 0, &v, x, y, &err) == RV_EINVAL);
    R[0] = NAN;
    CHECK(rv_solve_matrix(RV_SOLVER_GLPK, R, 2, 3, &v, x, y, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "R[0][0] is nan");
    rv_mg_free(NULL);
    CHECK(rv_mg_get_stats(NULL) == NULL);
    double ex, ey;
    CHECK(isnan(rv_mg_exploitability(NULL, 2, 3, x, y, 0, &ex, &ey)) && isnan(ex) && isnan(ey));
    CHECK(isnan(rv_mg_exploitability(R, 0, 3, x, y, 0, NULL, NULL)));
}

static void test_exploitability(void)
{
    double R[] = {1, -1, -1, 1}, x[] = {1, 0}, y[] = {0.5, 0.5}, ex, ey;
    double e = rv_mg_exploitability(R, 2, 2, x, y, 0, &ex, &ey);
    CHECK(ex == 1 && ey == 0 && e == 1); /* column 1 takes 1 from the pure row */
    x[0] = x[1] = 0.5;
    e = rv_mg_exploitability(R, 2, 2, x, y, 0, &ex, &ey);
    CHECK(ex == 0 && ey == 0 && e == 0);
    e = rv_mg_exploitability(R, 2, 2, x, y, 0.25, &ex, &ey);
    CHECK(ex == 0.25 && ey == -0.25 && e == 0.25);
}

static void test_stats(void)
{
    rv_error err;
    rv_mg *mg = rv_mg_new(RV_SOLVER_FAST, 4, 4, &err);
    double pure[] = {2, 1, 5, -3, -4, -2}, rps[] = {0, -1, 1, 1, 0, -1, -1, 1, 0}, v, x[4], y[4];
    rv_mg_hint h = {0, 0};
    CHECK(rv_mg_solve(mg, pure, 2, 3, &v, x, y, &h, &err) == RV_OK);
    CHECK(h.rows == 1 && h.cols == 2);
    h.rows = h.cols = 0;
    CHECK(rv_mg_solve(mg, rps, 3, 3, &v, x, y, &h, &err) == RV_OK);
    CHECK(h.rows == 7 && h.cols == 7);
    CHECK(rv_mg_solve(mg, rps, 3, 3, &v, x, y, &h, &err) == RV_OK);
    const rv_mg_stats *s = rv_mg_get_stats(mg);
    CHECK(s->solves == 3 && s->pure == 1 && s->simplex == 1 && s->support == 1);
    CHECK(s->glpk == 0 && s->exact == 0);
    rv_mg_free(mg);
}

/* GLPK raises an error under the guard: a code and GLPK's message come
 * back, nothing aborts, and the solver works afterwards. */
static void test_glpk_guard(void)
{
    rv_error err;
    for (int k = 0; k < 2; k++) {
        rv_mg *mg = rv_mg_new(KINDS[k], 3, 3, &err);
        CHECK(rv_mg_provoke_glpk_error(mg, &err) == RV_ESOLVER);
        CHECK_STR_HAS(err.msg, "GLPK failed: ");
        CHECK_STR_HAS(err.msg, "glp_set_row_bnds");
        double rps[] = {0, -1, 1, 1, 0, -1, -1, 1, 0}, v, x[3], y[3];
        CHECK(rv_mg_solve(mg, rps, 3, 3, &v, x, y, NULL, &err) == RV_OK);
        CHECK(fabs(v) < 1e-15 && fabs(x[0] - 1.0 / 3) < 1e-12);
        CHECK(rv_mg_provoke_glpk_error(mg, &err) == RV_ESOLVER);
        CHECK(rv_mg_solve(mg, rps, 3, 3, &v, x, y, NULL, &err) == RV_OK);
        rv_mg_free(mg);
    }
}

/* A host's own GLPK problem outlives our solvers, and our solvers leave
 * no GLPK memory behind. */
static void test_glpk_host(void)
{
    glp_prob *host = glp_create_prob();
    glp_add_rows(host, 3);
    int count0 = 0, cp;
    size_t tot, tp;
    glp_mem_usage(&count0, &cp, &tot, &tp);
    double g[] = {3, -1, -2, 4}, v, x[2], y[2];
    rv_error err;
    for (int k = 0; k < 2; k++) {
        rv_mg *mg = rv_mg_new(KINDS[k], 2, 2, &err);
        CHECK(rv_mg_solve(mg, g, 2, 2, &v, x, y, NULL, &err) == RV_OK && fabs(v - 1) < 1e-12);
        rv_mg_free(mg);
        CHECK(rv_solve_matrix(KINDS[k], g, 2, 2, &v, x, y, &err) == RV_OK);
    }
    int count = -1;
    glp_mem_usage(&count, &cp, &tot, &tp);
    CHECK(count == count0);
    CHECK(glp_get_num_rows(host) == 3);
    glp_delete_prob(host);
    glp_free_env();
}

typedef struct thread_arg {
    rv_mg *mg;
    int rc;
    char msg[512];
    double v;
} thread_arg;

static void *solve_on_thread(void *p)
{
    thread_arg *a = p;
    double g[] = {3, -1, -2, 4}, x[2], y[2];
    rv_error err = {0, ""};
    a->rc = rv_mg_solve(a->mg, g, 2, 2, &a->v, x, y, NULL, &err);
    memcpy(a->msg, err.msg, sizeof a->msg);
    return NULL;
}

static void *own_solvers(void *p)
{
    thread_arg *a = p;
    a->mg = rv_mg_new(RV_SOLVER_GLPK, 2, 2, NULL);
    solve_on_thread(a);
    rv_mg_free(a->mg);
    return NULL;
}

/* A GLPK solver refuses another thread; a fast solver (its fallback sets
 * GLPK up per call) and per-thread GLPK solvers work on any thread. */
static void test_threads(void)
{
    rv_error err;
    for (int k = 0; k < 2; k++) {
        thread_arg a = {rv_mg_new(KINDS[k], 2, 2, &err), -1, "", 0};
        pthread_t t;
        CHECK(pthread_create(&t, NULL, solve_on_thread, &a) == 0);
        pthread_join(t, NULL);
        if (k == 0)
            CHECK(a.rc == RV_OK && fabs(a.v - 1) < 1e-12);
        else {
            CHECK(a.rc == RV_EINVAL);
            CHECK_STR_HAS(a.msg, "thread that created it");
        }
        rv_mg_free(a.mg);
    }
    thread_arg b[2] = {{NULL, -1, "", 0}, {NULL, -1, "", 0}};
    pthread_t t[2];
    for (int i = 0; i < 2; i++) CHECK(pthread_create(&t[i], NULL, own_solvers, &b[i]) == 0);
    for (int i = 0; i < 2; i++) {
        pthread_join(t[i], NULL);
        CHECK(b[i].rc == RV_OK && fabs(b[i].v - 1) < 1e-12);
    }
}

/* Two GLPK solvers on one thread, freed in either order. */
static void test_two_glpk_solvers(void)
{
    double g[] = {3, -1, -2, 4}, v, x[2], y[2];
    for (int order = 0; order < 2; order++) {
        rv_mg *a = rv_mg_new(RV_SOLVER_GLPK, 2, 2, NULL),
              *b = rv_mg_new(RV_SOLVER_GLPK, 2, 2, NULL);
        CHECK(rv_mg_solve(a, g, 2, 2, &v, x, y, NULL, NULL) == RV_OK);
        CHECK(rv_mg_solve(b, g, 2, 2, &v, x, y, NULL, NULL) == RV_OK);
        rv_mg_free(order ? b : a);
        CHECK(rv_mg_solve(order ? a : b, g, 2, 2, &v, x, y, NULL, NULL) == RV_OK);
        CHECK(fabs(v - 1) < 1e-12);
        rv_mg_free(order ? a : b);
    }
    glp_free_env(); /* the environment a second solver could not free */
}

int main(void)
{
    test_known();
    test_random();
    test_magnitudes();
    test_hints();
    test_big_game();
    test_errors();
    test_exploitability();
    test_stats();
    test_glpk_guard();
    test_glpk_host();
    test_threads();
    test_two_glpk_solvers();
    return rvt_finish();
}
