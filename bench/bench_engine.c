/*
 * bench_engine.c - the training engine alone, from C: the paper-size chase
 * game (builtin reward) trained with each scheme, solver and thread count,
 * printing sweeps, seconds per sweep and the values' agreement.
 *
 *   build/bench_engine [nx ny ntheta [discount [actions]]]
 */
#include "rivals.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void moves(int n, double speed, rv_move *m)
{
    for (int i = 0; i < n; i++) {
        double turn = (n == 1) ? 0 : (-1 + 2.0 * i / (n - 1)) * (60 * 3.14159265358979323846 / 180);
        /* an arc of length speed turning by turn */
        double dx = turn == 0 ? speed : speed * sin(turn) / turn;
        double dy = turn == 0 ? 0 : speed * (1 - cos(turn)) / turn;
        m[i].dx = dx, m[i].dy = dy, m[i].dth = turn;
    }
}

static double run(rv_posegame *g, const char *label, rv_train_opts *o, const double *ref,
                  double **out)
{
    rv_error err;
    rv_model *m = rv_posegame_train(g, o, &err);
    if (!m) {
        fprintf(stderr, "%s: %s\n", label, err.msg);
        exit(1);
    }
    const rv_train_info *i = rv_model_info(m);
    long n = rv_model_cells(m);
    const double *V = rv_model_values(m);
    double diff = 0;
    if (ref)
        for (long c = 0; c < n; c++) diff = fmax(diff, fabs(V[c] - ref[c]));
    printf("%-26s sweeps %3d eval %4d fb %2d  lp %.4f s (%.2f ms/sweep)  eval %.4f s (%.3f "
           "ms/sweep)  total %.4f s  res %.2e  maxdiff %.2e  [pure %ld support %ld simplex %ld "
           "glpk %ld]\n",
           label, i->sweeps, i->eval_sweeps, i->fallbacks, i->lp_seconds,
           1e3 * i->lp_seconds / i->sweeps, i->eval_seconds,
           i->eval_sweeps ? 1e3 * i->eval_seconds / i->eval_sweeps : 0, i->train_seconds,
           i->residual, diff, i->lp.pure, i->lp.support, i->lp.simplex, i->lp.glpk);
    double t = i->train_seconds;
    if (out) {
        *out = malloc((size_t)n * sizeof(double));
        memcpy(*out, V, (size_t)n * sizeof(double));
    }
    rv_model_free(m);
    return t;
}

int main(int argc, char **argv)
{
    int nx = argc > 3 ? atoi(argv[1]) : 40, ny = argc > 3 ? atoi(argv[2]) : 40;
    int nt = argc > 3 ? atoi(argv[3]) : 36;
    double gamma = argc > 4 ? atof(argv[4]) : 0.9;
    int na = argc > 5 ? atoi(argv[5]) : 5;
    int glpk = getenv("BENCH_GLPK") != NULL;
    rv_move A[64], B[64];
    moves(na, 1.5, A);
    moves(na, 0.47, B);
    rv_posegame_def d;
    memset(&d, 0, sizeof d);
    d.name = "chase";
    d.grid = (rv_grid){20, nx, ny, nt};
    d.a = (rv_actionset_def){"JOY", na, A, NULL, 1};
    d.b = (rv_actionset_def){"SLOW", na, B, NULL, 1};
    d.discount = gamma;
    d.builtin = RV_REWARD_CHASE;
    rv_error err;
    rv_posegame *g = rv_posegame_new(&d, &err);
    if (!g || rv_posegame_compile(g, NULL, NULL, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("grid %dx%dx%d, %dx%d actions, discount %g\n", nx, ny, nt, na, na, gamma);
    rv_train_opts o;
    if (getenv("BENCH_ONLY")) { /* one default run, for profilers */
        rv_train_opts_init(&o);
        o.threads = 1;
        if (getenv("BENCH_EVAL")) o.eval_sweeps = atoi(getenv("BENCH_EVAL"));
        if (strcmp(getenv("BENCH_ONLY"), "vi") == 0) o.scheme = RV_SCHEME_VI;
        run(g, "only", &o, NULL, NULL);
        rv_posegame_free(g);
        return 0;
    }
    double *ref = NULL;
    rv_train_opts_init(&o);
    o.scheme = RV_SCHEME_VI;
    o.tolerance = 1e-10;
    o.max_sweeps = 5000;
    run(g, "reference vi tol 1e-10", &o, NULL, &ref);
    rv_train_opts_init(&o);
    run(g, "pi (default)", &o, ref, NULL);
    o.threads = 1;
    run(g, "pi threads=1", &o, ref, NULL);
    rv_train_opts_init(&o);
    o.gauss_seidel = 1;
    run(g, "pi gauss-seidel", &o, ref, NULL);
    rv_train_opts_init(&o);
    o.scheme = RV_SCHEME_VI;
    run(g, "vi", &o, ref, NULL);
    o.gauss_seidel = 1;
    run(g, "vi gauss-seidel", &o, ref, NULL);
    if (glpk) {
        rv_train_opts_init(&o);
        o.solver = RV_SOLVER_GLPK;
        run(g, "pi glpk", &o, ref, NULL);
        o.scheme = RV_SCHEME_VI;
        run(g, "vi glpk", &o, ref, NULL);
    }
    free(ref);
    rv_posegame_free(g);
    return 0;
}
