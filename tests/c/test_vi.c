/*
 * test_vi.c - the training engine: tiny games against a brute-force value
 * iteration written here (with its own support-enumeration matrix solver),
 * every scheme and solver reaching the same fixed point, bit-identical
 * results for any number of threads, progress and cancelation, and every
 * error path of Markov and pose games.
 */
#include "rivals.h"
#include "rvtest.h"

/* ------------------------------------------- an independent game solver */

/* Solves A x = b (k x k, row-major) by Gauss-Jordan with partial pivoting. */
static int lin_solve(double *A, double *b, int k)
{
    for (int c = 0; c < k; c++) {
        int p = c;
        for (int r = c + 1; r < k; r++)
            if (fabs(A[r * k + c]) > fabs(A[p * k + c])) p = r;
        if (fabs(A[p * k + c]) < 1e-12) return 0;
        for (int j = 0; j < k; j++) {
            double t = A[c * k + j];
            A[c * k + j] = A[p * k + j], A[p * k + j] = t;
        }
        double t = b[c];
        b[c] = b[p], b[p] = t;
        for (int r = 0; r < k; r++) {
            if (r == c) continue;
            double f = A[r * k + c] / A[c * k + c];
            for (int j = 0; j < k; j++) A[r * k + j] -= f * A[c * k + j];
            b[r] -= f * b[c];
        }
    }
    for (int c = 0; c < k; c++) b[c] /= A[c * k + c];
    return 1;
}

/* Value of the matrix game Q (n x m <= 4 x 4) by enumerating supports. */
static double brute_value(const double *Q, int n, int m)
{
    for (int I = 1; I < (1 << n); I++)
        for (int J = 1; J < (1 << m); J++) {
            int ri[4], cj[4], k = 0, l = 0;
            for (int i = 0; i < n; i++)
                if (I >> i & 1) ri[k++] = i;
            for (int j = 0; j < m; j++)
                if (J >> j & 1) cj[l++] = j;
            if (k != l) continue;
            /* x over ri equalizes columns cj; y over cj equalizes rows ri */
            double A[25], b[5], A2[25], b2[5];
            int K = k + 1;
            for (int r = 0; r < K; r++)
                for (int c = 0; c < K; c++) {
                    if (r < k && c < k) {
                        A[r * K + c] = Q[ri[c] * m + cj[r]];
                        A2[r * K + c] = Q[ri[r] * m + cj[c]];
                    } else if (r < k) {
                        A[r * K + c] = -1, A2[r * K + c] = -1;
                    } else {
                        A[r * K + c] = c < k ? 1 : 0, A2[r * K + c] = c < k ? 1 : 0;
                    }
                }
            for (int r = 0; r < K; r++) b[r] = b2[r] = r == k;
            if (!lin_solve(A, b, K) || !lin_solve(A2, b2, K)) continue;
            double v = b[k], x[4] = {0}, y[4] = {0};
            int ok = 1;
            for (int c = 0; c < k; c++) {
                if (b[c] < -1e-12 || b2[c] < -1e-12) ok = 0;
                x[ri[c]] = b[c], y[cj[c]] = b2[c];
            }
            for (int j = 0; j < m && ok; j++) {
                double s = 0;
                for (int i = 0; i < n; i++) s += x[i] * Q[i * m + j];
                if (s < v - 1e-10) ok = 0;
            }
            for (int i = 0; i < n && ok; i++) {
                double s = 0;
                for (int j = 0; j < m; j++) s += y[j] * Q[i * m + j];
                if (s > v + 1e-10) ok = 0;
            }
            if (ok) return v;
        }
    return NAN;
}

static double urand(rv_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rv_rng_uniform(r);
}

/* ------------------------------------------------------ Markov games */

#define MS 6
#define MA 3
#define MB 2

typedef struct {
    double R[MS][MA][MB];
    int n[MS][MA][MB];
    long succ[MS][MA][MB][3];
    double p[MS][MA][MB][3];
} tiny_markov;

static void make_tiny(tiny_markov *t, rv_rng *r)
{
    for (int s = 0; s < MS; s++)
        for (int a = 0; a < MA; a++)
            for (int b = 0; b < MB; b++) {
                t->R[s][a][b] = urand(r, -1, 1);
                int n = (int)(rv_rng_next(r) % 4); /* 0..3 successors */
                double left = 1;
                for (int k = 0; k < n; k++) {
                    t->succ[s][a][b][k] = (long)(rv_rng_next(r) % MS);
                    double q = k == n - 1 ? left * urand(r, 0.5, 1) : left * urand(r, 0, 1);
                    t->p[s][a][b][k] = q;
                    left -= q;
                }
                t->n[s][a][b] = n;
            }
}

static rv_markov *build(const tiny_markov *t, double gamma)
{
    rv_error err;
    rv_markov *g = rv_markov_new(MS, MA, MB, gamma, &err);
    for (int s = 0; s < MS; s++)
        for (int a = 0; a < MA; a++)
            for (int b = 0; b < MB; b++)
                if (rv_markov_add(g, s, a, b, t->R[s][a][b], t->n[s][a][b], t->succ[s][a][b],
                                  t->p[s][a][b], &err) != RV_OK) {
                    fprintf(stderr, "add: %s\n", err.msg);
                    exit(1);
                }
    return g;
}

static void brute_markov(const tiny_markov *t, double gamma, double *V)
{
    double W[MS];
    for (int s = 0; s < MS; s++) V[s] = 0;
    for (int it = 0; it < 5000; it++) {
        double d = 0;
        for (int s = 0; s < MS; s++) {
            double Q[MA * MB];
            for (int a = 0; a < MA; a++)
                for (int b = 0; b < MB; b++) {
                    double acc = 0;
                    for (int k = 0; k < t->n[s][a][b]; k++)
                        acc += t->p[s][a][b][k] * V[t->succ[s][a][b][k]];
                    Q[a * MB + b] = t->R[s][a][b] + gamma * acc;
                }
            W[s] = brute_value(Q, MA, MB);
            d = fmax(d, fabs(W[s] - V[s]));
        }
        for (int s = 0; s < MS; s++) V[s] = W[s];
        if (d < 1e-14) break;
    }
}

static void test_markov_brute(void)
{
    rv_rng r;
    rv_rng_seed(&r, 3);
    for (int trial = 0; trial < 30; trial++) {
        tiny_markov t;
        make_tiny(&t, &r);
        double gamma = trial % 3 == 0 ? 0.5 : (trial % 3 == 1 ? 0.9 : 0.97);
        double ref[MS];
        brute_markov(&t, gamma, ref);
        rv_markov *g = build(&t, gamma);
        for (int variant = 0; variant < 4; variant++) {
            rv_train_opts o;
            rv_train_opts_init(&o);
            o.tolerance = 1e-12;
            o.max_sweeps = 10000;
            o.scheme = variant & 1 ? RV_SCHEME_VI : RV_SCHEME_PI;
            o.solver = variant & 2 ? RV_SOLVER_GLPK : RV_SOLVER_FAST;
            rv_error err;
            rv_markov_model *m = rv_markov_train(g, &o, &err);
            CHECKF(m != NULL, "train: %s", err.msg);
            if (!m) continue;
            const rv_train_info *i = rv_markov_model_info(m);
            CHECK(i->converged);
            double bound = 1e-12 * gamma / (1 - gamma) + 1e-11;
            for (int s = 0; s < MS; s++)
                CHECKF(fabs(rv_markov_model_value(m, s) - ref[s]) <= bound,
                       "trial %d variant %d state %d: %.15g vs brute force %.15g", trial, variant,
                       s, rv_markov_model_value(m, s), ref[s]);
            /* the strategy at a state is optimal for the state's game */
            double v, x[MA], y[MB];
            CHECK(rv_markov_model_strategy(m, 0, &v, x, y, &err) == RV_OK);
            CHECK_NEAR(v, rv_markov_model_value(m, 0), 1e-9);
            rv_markov_model_free(m);
        }
        rv_markov_free(g);
    }
}

/* A terminal state: no successors, so the game ends there. A two-state
 * example with a known answer: state 0 plays matching pennies for +-1 and
 * moves to state 1 w.p. 1/2 (else the game ends); state 1 pays 1 forever. */
static void test_markov_known(void)
{
    rv_error err;
    double gamma = 0.8;
    rv_markov *g = rv_markov_new(2, 2, 2, gamma, &err);
    long one = 1;
    double half = 0.5, full = 1;
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            CHECK(rv_markov_add(g, 0, a, b, a == b ? 1 : -1, 1, &one, &half, &err) == RV_OK);
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            CHECK(rv_markov_add(g, 1, a, b, 1, 1, &one, &full, &err) == RV_OK);
    rv_train_opts o;
    rv_train_opts_init(&o);
    o.tolerance = 1e-13;
    rv_markov_model *m = rv_markov_train(g, &o, &err);
    CHECK(m != NULL);
    double v1 = 1 / (1 - gamma), v0 = 0 + gamma * 0.5 * v1;
    CHECK_NEAR(rv_markov_model_value(m, 1), v1, 1e-11);
    CHECK_NEAR(rv_markov_model_value(m, 0), v0, 1e-11);
    double v, x[2], y[2];
    CHECK(rv_markov_model_strategy(m, 0, &v, x, y, &err) == RV_OK);
    CHECK_NEAR(x[0], 0.5, 1e-12);
    CHECK_NEAR(y[0], 0.5, 1e-12);
    rv_markov_model_free(m);
    rv_markov_free(g);
}

static void test_markov_errors(void)
{
    rv_error err;
    CHECK(rv_markov_new(0, 2, 2, 0.9, &err) == NULL);
    CHECK_STR_HAS(err.msg, "states");
    CHECK(rv_markov_new(3, 0, 2, 0.9, &err) == NULL);
    CHECK_STR_HAS(err.msg, "actions");
    CHECK(rv_markov_new(3, 2, 2, 1.0, &err) == NULL);
    CHECK_STR_HAS(err.msg, "discount");
    CHECK(rv_markov_new(3, 2, 2, -0.1, &err) == NULL);
    CHECK(rv_markov_new(3, 2, 2, NAN, &err) == NULL);
    rv_markov *g = rv_markov_new(3, 1, 1, 0.9, &err);
    long s[2] = {0, 3};
    double p[2] = {0.5, 0.5};
    CHECK(rv_markov_add(g, 0, 0, 0, 1, 2, s, p, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "out of range");
    s[1] = 1, p[1] = -0.1;
    CHECK(rv_markov_add(g, 0, 0, 0, 1, 2, s, p, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "probability");
    p[0] = 0.6, p[1] = 0.5;
    CHECK(rv_markov_add(g, 0, 0, 0, 1, 2, s, p, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "sum to");
    p[1] = NAN;
    CHECK(rv_markov_add(g, 0, 0, 0, 1, 2, s, p, &err) == RV_EINVAL);
    p[1] = 0.4;
    CHECK(rv_markov_add(g, 0, 0, 0, NAN, 2, s, p, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "reward");
    CHECK(rv_markov_add(g, 1, 0, 0, 1, 2, s, p, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "order");
    CHECK(rv_markov_add(g, 0, 0, 0, 1, 2, s, p, &err) == RV_OK);
    CHECK(rv_markov_train(g, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "incomplete");
    CHECK(rv_markov_add(g, 1, 0, 0, 1, 0, NULL, NULL, &err) == RV_OK);
    CHECK(rv_markov_add(g, 2, 0, 0, 1, 0, NULL, NULL, &err) == RV_OK);
    CHECK(rv_markov_add(g, 2, 0, 0, 1, 0, NULL, NULL, &err) == RV_EINVAL);
    rv_train_opts o;
    rv_train_opts_init(&o);
    o.tolerance = -1;
    CHECK(rv_markov_train(g, &o, &err) == NULL);
    CHECK_STR_HAS(err.msg, "tolerance");
    rv_train_opts_init(&o);
    o.max_sweeps = 0;
    CHECK(rv_markov_train(g, &o, &err) == NULL);
    CHECK_STR_HAS(err.msg, "max_sweeps");
    rv_train_opts_init(&o);
    o.threads = -2;
    CHECK(rv_markov_train(g, &o, &err) == NULL);
    rv_train_opts_init(&o);
    rv_markov_model *m = rv_markov_train(g, &o, &err);
    CHECK(m != NULL);
    double v, x[1], y[1];
    CHECK(rv_markov_model_strategy(m, 3, &v, x, y, &err) == RV_EINVAL);
    rv_markov_model_free(m);
    rv_markov_free(g);
}

/* ---------------------------------------------------------- pose games */

static rv_move MA_[3] = {{1.0, 0.2, 0.5}, {1.2, 0, 0}, {1.0, -0.2, -0.5}};
static rv_move MB_[2] = {{0.5, 0.1, 0.8}, {0.6, -0.1, -0.3}};

static rv_posegame_def tiny_def(rv_grid grid, double gamma)
{
    rv_posegame_def d;
    memset(&d, 0, sizeof d);
    d.name = "tiny";
    d.grid = grid;
    d.a = (rv_actionset_def){"A", 3, MA_, NULL, 1};
    d.b = (rv_actionset_def){"B", 2, MB_, NULL, 1};
    d.discount = gamma;
    d.builtin = RV_REWARD_CHASE;
    return d;
}

static void brute_pose(const rv_grid *g, double gamma, double *V)
{
    long n = rv_grid_cells(g);
    double *W = malloc((size_t)n * sizeof(double));
    for (long c = 0; c < n; c++) V[c] = 0;
    for (int it = 0; it < 3000; it++) {
        double d = 0;
        for (long c = 0; c < n; c++) {
            rv_pose s = rv_grid_centre(g, c);
            double Q[6];
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 2; b++) {
                    rv_pose s2 = rv_transition(s, MA_[a], MB_[b]);
                    double r = hypot(s.x, s.y) - hypot(s2.x, s2.y);
                    Q[a * 2 + b] = r + gamma * rv_grid_interp(g, V, s2);
                }
            W[c] = brute_value(Q, 3, 2);
            d = fmax(d, fabs(W[c] - V[c]));
        }
        memcpy(V, W, (size_t)n * sizeof(double));
        if (d < 1e-13) break;
    }
    free(W);
}

static rv_model *train(rv_posegame *g, rv_scheme scheme, rv_solver solver, int threads, int gs,
                       double tol)
{
    rv_train_opts o;
    rv_train_opts_init(&o);
    o.scheme = scheme, o.solver = solver, o.threads = threads, o.gauss_seidel = gs;
    o.tolerance = tol, o.max_sweeps = 20000;
    rv_error err;
    rv_model *m = rv_posegame_train(g, &o, &err);
    if (!m) fprintf(stderr, "train: %s\n", err.msg);
    return m;
}

static void test_pose_brute(void)
{
    rv_grid grids[] = {{3, 4, 4, 4}, {5, 5, 3, 6}, {2, 2, 2, 1}};
    for (size_t gi = 0; gi < sizeof grids / sizeof grids[0]; gi++) {
        double gamma = 0.8;
        rv_posegame_def d = tiny_def(grids[gi], gamma);
        rv_error err;
        rv_posegame *g = rv_posegame_new(&d, &err);
        CHECK(g != NULL);
        CHECK(rv_posegame_compile(g, NULL, NULL, &err) == RV_OK);
        long n = rv_grid_cells(&grids[gi]);
        double *ref = malloc((size_t)n * sizeof(double));
        brute_pose(&grids[gi], gamma, ref);
        for (int variant = 0; variant < 6; variant++) {
            rv_model *m =
                train(g, variant & 1 ? RV_SCHEME_VI : RV_SCHEME_PI,
                      variant & 2 ? RV_SOLVER_GLPK : RV_SOLVER_FAST, 0, variant >= 4, 1e-12);
            CHECK(m != NULL);
            if (!m) continue;
            const double *V = rv_model_values(m);
            double diff = 0;
            for (long c = 0; c < n; c++) diff = fmax(diff, fabs(V[c] - ref[c]));
            /* weights are stored to 2^-33: values agree to ~1e-9 */
            CHECKF(diff < 1e-8, "grid %zu variant %d: max diff %g from brute force", gi, variant,
                   diff);
            /* model:value is exact at the centres; the strategy's value there
             * is one more Bellman step: equal at the fixed point */
            rv_pose s = rv_grid_centre(&grids[gi], n / 2);
            CHECK_NEAR(rv_model_value(m, s), V[n / 2], 1e-12);
            double v, x[3], y[2];
            CHECK(rv_model_strategy(m, s, NULL, NULL, NULL, NULL, &v, x, y, &err) == RV_OK);
            CHECK_NEAR(v, V[n / 2], 1e-8);
            rv_model_free(m);
        }
        free(ref);
        rv_posegame_free(g);
    }
}

static int count_progress(void *ud, const rv_train_info *info)
{
    int *n = ud;
    (*n)++;
    return info->sweeps >= 3; /* stop after three Bellman sweeps */
}

static void test_pose_engine(void)
{
    /* the paper's size but few actions: big enough for many blocks */
    rv_grid grid = {20, 24, 20, 12};
    rv_posegame_def d = tiny_def(grid, 0.9);
    rv_error err;
    rv_posegame *g = rv_posegame_new(&d, &err);
    CHECK(rv_posegame_compile(g, NULL, NULL, &err) == RV_OK);
    long n = rv_grid_cells(&grid);
    size_t bytes = (size_t)n * sizeof(double);

    /* bit-identical for any number of threads, in every scheme */
    for (int variant = 0; variant < 4; variant++) {
        rv_scheme sc = variant & 1 ? RV_SCHEME_VI : RV_SCHEME_PI;
        int gs = variant >= 2;
        rv_model *m1 = train(g, sc, RV_SOLVER_FAST, 1, gs, 1e-8);
        int threads[] = {2, 3, 7};
        for (int t = 0; t < 3; t++) {
            rv_model *mt = train(g, sc, RV_SOLVER_FAST, threads[t], gs, 1e-8);
            CHECK(mt && memcmp(rv_model_values(m1), rv_model_values(mt), bytes) == 0);
            CHECK(mt && rv_model_info(mt)->sweeps == rv_model_info(m1)->sweeps);
            rv_model_free(mt);
        }
        rv_model_free(m1);
    }

    /* every scheme and solver reaches the same fixed point (GLPK's plain
     * value iteration is slow: its iterates are checked below instead) */
    rv_model *ref = train(g, RV_SCHEME_VI, RV_SOLVER_FAST, 0, 0, 1e-12);
    double gamma = 0.9, tol = 1e-7;
    for (int variant = 0; variant < 8; variant++) {
        if ((variant & 3) == 3) continue;
        rv_model *m = train(g, variant & 1 ? RV_SCHEME_VI : RV_SCHEME_PI,
                            variant & 2 ? RV_SOLVER_GLPK : RV_SOLVER_FAST, 0, variant & 4, tol);
        const rv_train_info *i = rv_model_info(m);
        CHECK(i->converged && i->residual <= tol);
        double diff = 0;
        for (long c = 0; c < n; c++)
            diff = fmax(diff, fabs(rv_model_values(m)[c] - rv_model_values(ref)[c]));
        /* |V - V*| <= residual * gamma / (1 - gamma) */
        CHECKF(diff <= tol * gamma / (1 - gamma) + 1e-11, "variant %d: diff %g", variant, diff);
        if (!(variant & 1)) CHECK(i->eval_sweeps > 0);
        CHECK(i->lp.solves == (long)i->sweeps * n);
        rv_model_free(m);
    }
    /* the fast and GLPK solvers give the same iterates (30 sweeps of plain
     * value iteration; tolerance 0 never stops them early) */
    rv_train_opts oi;
    rv_train_opts_init(&oi);
    oi.scheme = RV_SCHEME_VI, oi.tolerance = 0, oi.max_sweeps = 30;
    rv_model *f = rv_posegame_train(g, &oi, &err);
    oi.solver = RV_SOLVER_GLPK;
    rv_model *q = rv_posegame_train(g, &oi, &err);
    double diff = 0;
    for (long c = 0; c < n; c++)
        diff = fmax(diff, fabs(rv_model_values(f)[c] - rv_model_values(q)[c]));
    CHECKF(diff < 1e-10, "fast vs glpk: %g", diff);
    CHECK(rv_model_info(f)->sweeps == rv_model_info(q)->sweeps);
    rv_model_free(f);
    rv_model_free(q);
    rv_model_free(ref);

    /* max_sweeps stops without convergence */
    rv_train_opts o;
    rv_train_opts_init(&o);
    o.max_sweeps = 2;
    o.scheme = RV_SCHEME_VI;
    rv_model *m = rv_posegame_train(g, &o, &err);
    CHECK(m && rv_model_info(m)->sweeps == 2 && !rv_model_info(m)->converged);
    rv_model_free(m);
    /* a progress callback sees every sweep and can stop training */
    int calls = 0;
    rv_train_opts_init(&o);
    o.scheme = RV_SCHEME_VI;
    o.progress = count_progress, o.progress_ud = &calls;
    CHECK(rv_posegame_train(g, &o, &err) == NULL);
    CHECK(err.code == RV_ECANCELED);
    CHECK(calls == 3);
    /* the model outlives its game */
    m = train(g, RV_SCHEME_PI, RV_SOLVER_FAST, 0, 0, 1e-6);
    rv_posegame_free(g);
    rv_pose s = {1, 2, 3};
    CHECK(isfinite(rv_model_value(m, s)));
    rv_model_free(m);
}

static int nan_reward(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                      rv_error *err)
{
    (void)ud, (void)s2, (void)err;
    *r = (s->x > 0 && a == 1 && b == 0) ? NAN : 1.0;
    return RV_OK;
}

static int failing_reward(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                          rv_error *err)
{
    (void)ud, (void)s, (void)s2, (void)a, (void)b, (void)r;
    return rv_seterr(err, RV_ECALLBACK, "boom");
}

typedef struct {
    const rv_grid *grid;
    const rv_move *A, *B;
    long cell, entry, bad, calls;
    rv_transition_kind kind;
} succ_check;

/* The successors given to the reward are bit-identical to the exact
 * transition at the cell centre (cells and actions in table order). */
static int check_succ(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                      rv_error *err)
{
    (void)err;
    succ_check *c = ud;
    long cell = c->calls / 6;
    rv_pose want_s = rv_grid_centre(c->grid, cell);
    rv_pose want = c->kind == RV_TRANSITION_PAPER ? rv_transition_paper(want_s, c->A[a], c->B[b])
                                                  : rv_transition(want_s, c->A[a], c->B[b]);
    if (memcmp(s, &want_s, sizeof *s) || memcmp(s2, &want, sizeof *s2) || c->calls % 6 != a * 2 + b)
        c->bad++;
    c->calls++;
    *r = 0;
    return RV_OK;
}

static void test_pose_successors(void)
{
    rv_grid grid = {7, 9, 6, 10};
    for (int kind = 0; kind < 2; kind++) {
        rv_posegame_def d = tiny_def(grid, 0.9);
        d.builtin = RV_REWARD_NONE;
        d.transition = kind ? RV_TRANSITION_PAPER : RV_TRANSITION_EXACT;
        rv_error err;
        rv_posegame *g = rv_posegame_new(&d, &err);
        succ_check c = {&grid, MA_, MB_, 0, 0, 0, 0, d.transition};
        CHECK(rv_posegame_compile(g, check_succ, &c, &err) == RV_OK);
        CHECK(c.calls == rv_grid_cells(&grid) * 6);
        CHECKF(c.bad == 0, "%ld successors differ from the exact transition", c.bad);
        rv_posegame_free(g);
    }
}

static void test_pose_errors(void)
{
    rv_error err;
    rv_grid grid = {3, 4, 4, 4};
    rv_posegame_def d = tiny_def(grid, 0.9);
    d.discount = 1;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK_STR_HAS(err.msg, "discount");
    d = tiny_def(grid, 0.9);
    d.grid.ny = 1;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK_STR_HAS(err.msg, "grid.ny");
    d = tiny_def(grid, 0.9);
    d.a.n = 0;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    d = tiny_def(grid, 0.9);
    rv_move bad[2] = {{NAN, 0, 0}, {0, 0, 0}};
    d.b.moves = bad;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK_STR_HAS(err.msg, "non-finite");
    d = tiny_def(grid, 0.9);
    d.a.duration = 0;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK_STR_HAS(err.msg, "duration");
    /* a grid whose tables would not fit: refused before allocating, with its size */
    d = tiny_def((rv_grid){20, 2000, 2000, 360}, 0.9);
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK(err.code == RV_ENOMEM);
    CHECK_STR_HAS(err.msg, "380.3 GB");
    d = tiny_def((rv_grid){20, 100, 100, 36}, 0.9);
    d.memory_limit = 1000000;
    CHECK(rv_posegame_new(&d, &err) == NULL);
    CHECK_STR_HAS(err.msg, "MB");
    CHECK_STR_HAS(err.msg, "1.0 MB allowed");
    size_t bytes = 0;
    CHECK(rv_posegame_estimate(&d, &bytes, &err) == RV_OK && bytes > 1000000);

    /* rewards: non-finite values and failures name the state and actions */
    d = tiny_def(grid, 0.9);
    d.builtin = RV_REWARD_NONE;
    const char *na[3] = {"left", "straight", "right"}, *nb[2] = {"l", "r"};
    d.a.names = na, d.b.names = nb;
    rv_posegame *g = rv_posegame_new(&d, &err);
    CHECK(rv_posegame_train(g, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "compile");
    CHECK(rv_posegame_compile(g, NULL, NULL, &err) == RV_EINVAL);
    CHECK(rv_posegame_compile(g, nan_reward, NULL, &err) == RV_ECALLBACK);
    CHECK_STR_HAS(err.msg, "nan");
    CHECK_STR_HAS(err.msg, "state (x=");
    CHECK_STR_HAS(err.msg, "A.straight/B.l");
    CHECK(rv_posegame_compile(g, failing_reward, NULL, &err) == RV_ECALLBACK);
    CHECK_STR_HAS(err.msg, "boom");
    CHECK_STR_HAS(err.msg, "A.left/B.l");
    CHECK(rv_posegame_train(g, NULL, &err) == NULL);
    rv_posegame_free(g);
}

int main(void)
{
    test_markov_brute();
    test_markov_known();
    test_markov_errors();
    test_pose_brute();
    test_pose_successors();
    test_pose_engine();
    test_pose_errors();
    return rvt_finish();
}
