/*
 * bench_matgame.c - microseconds per matrix game, fast solver against GLPK,
 * at 2x2, 5x5, 9x9 and 16x16, for two families:
 *
 *   random  entries uniform in [-1, 1];
 *   chase   the games value iteration solves for the paper's chase: at a
 *           random state s within 6 m, Q[a][b] = |p| - |p'| + 0.9 V(s') with the exact
 *           transition, fans of turning moves for both players and V a
 *           smooth stand-in for a learned value (V = -0.8 |p'| + 0.3 cos th').
 *
 * "cold" solves with no hint; "warm" solves each game with the support of
 * a nearby game as hint, the way value iteration reuses a state's support
 * from the previous sweep (random: the same game with 1e-3 noise; chase: V
 * of the previous sweep, 2 % away).  GLPK ignores hints.
 *
 *   build/bench_matgame [seconds per measurement, default 0.3]
 */
#include "rivals.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define POOL 512
#define MAXD 16

/* CPU time of this thread: other processes on the machine do not count. */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct pool {
    int n;
    double R[POOL][MAXD * MAXD];    /* the games solved */
    double prev[POOL][MAXD * MAXD]; /* nearby games: their supports are the hints */
    rv_mg_hint hint[POOL];
} pool;

static void fan(rv_move *mv, int k, double step, double turn)
{
    for (int i = 0; i < k; i++) {
        double f = k == 1 ? 0 : (double)i / (k - 1) * 2 - 1, th = f * turn;
        /* an arc of length step turning by th */
        double r = fabs(th) < 1e-9 ? 0 : step / th;
        mv[i].dth = th;
        mv[i].dx = fabs(th) < 1e-9 ? step : r * sin(th);
        mv[i].dy = fabs(th) < 1e-9 ? 0 : r * (1 - cos(th));
    }
}

static double value_standin(rv_pose s, double c)
{
    return -c * sqrt(s.x * s.x + s.y * s.y) + 0.3 * cos(s.th);
}

static void chase_game(rv_rng *r, int k, double *Q, double *Qprev)
{
    rv_move a[MAXD], b[MAXD];
    fan(a, k, 1.2, 1.0);
    fan(b, k, 0.9, 1.3);
    /* within 6 m, where the chase's strategies are mixed */
    double rho = 6 * rv_rng_uniform(r), phi = 6.283185307179586 * rv_rng_uniform(r);
    rv_pose s = {rho * cos(phi), rho * sin(phi), 6.283185307179586 * rv_rng_uniform(r)};
    double d = sqrt(s.x * s.x + s.y * s.y);
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) {
            rv_pose s2 = rv_transition(s, a[i], b[j]);
            double d2 = sqrt(s2.x * s2.x + s2.y * s2.y);
            Q[i * k + j] = d - d2 + 0.9 * value_standin(s2, 0.8);
            Qprev[i * k + j] = d - d2 + 0.9 * value_standin(s2, 0.8 * 0.98);
        }
}

static void make_pool(pool *p, int k, int chase, uint64_t seed)
{
    rv_rng r;
    rv_rng_seed(&r, seed);
    p->n = k;
    rv_mg *mg = rv_mg_new(RV_SOLVER_FAST, k, k, NULL);
    double v, x[MAXD], y[MAXD];
    for (int g = 0; g < POOL; g++) {
        if (chase)
            chase_game(&r, k, p->R[g], p->prev[g]);
        else
            for (int e = 0; e < k * k; e++) {
                p->R[g][e] = 2 * rv_rng_uniform(&r) - 1;
                p->prev[g][e] = p->R[g][e] + 1e-3 * (2 * rv_rng_uniform(&r) - 1);
            }
        p->hint[g].rows = p->hint[g].cols = 0;
        rv_mg_solve(mg, p->prev[g], k, k, &v, x, y, &p->hint[g], NULL);
    }
    rv_mg_free(mg);
}

typedef struct result {
    double us;
    rv_mg_stats st;
} result;

/* Solves the pool over and over for at least secs; microseconds per game. */
static result run(const pool *p, rv_solver kind, int warm, double secs)
{
    int k = p->n;
    rv_mg *mg = rv_mg_new(kind, k, k, NULL);
    double v, x[MAXD], y[MAXD], sink = 0;
    long games = 0;
    double t0 = now(), t;
    do {
        for (int g = 0; g < POOL; g++) {
            rv_mg_hint h = p->hint[g];
            rv_mg_solve(mg, p->R[g], k, k, &v, x, y, warm ? &h : NULL, NULL);
            sink += v;
        }
        games += POOL;
        t = now() - t0;
    } while (t < secs);
    result res = {1e6 * t / (double)games, *rv_mg_get_stats(mg)};
    rv_mg_free(mg);
    if (sink == 12345.678) printf(" "); /* keep the work */
    return res;
}

static void path_mix(const rv_mg_stats *s, char *buf, size_t len)
{
    double n = (double)s->solves;
    snprintf(buf, len, "pure %2.0f%% warm %3.0f%% simplex %3.0f%% glpk %.1f%%", 100 * s->pure / n,
             100 * s->support / n, 100 * s->simplex / n, 100 * s->glpk / n);
}

int main(int argc, char **argv)
{
    double secs = argc > 1 ? atof(argv[1]) : 0.3;
    if (!(secs > 0)) secs = 0.3;
    pool *p = malloc(sizeof *p);
    if (!p) return 1;
    static const int sizes[] = {2, 5, 9, 16};
    printf("CPU microseconds per game (pool of %d games, each measurement >= %.2f s of CPU)\n",
           POOL, secs);
    printf("%-6s %-6s %10s %10s %10s %11s %11s   %s\n", "family", "size", "fast cold", "fast warm",
           "glpk", "glpk/cold", "glpk/warm", "fast warm settled by");
    for (int chase = 0; chase < 2; chase++)
        for (int s = 0; s < 4; s++) {
            int k = sizes[s];
            make_pool(p, k, chase, 1000 + (uint64_t)k);
            result cold = run(p, RV_SOLVER_FAST, 0, secs);
            result warm = run(p, RV_SOLVER_FAST, 1, secs);
            result glpk = run(p, RV_SOLVER_GLPK, 0, secs);
            char mix[96];
            path_mix(&warm.st, mix, sizeof mix);
            printf("%-6s %2dx%-3d %10.3f %10.3f %10.3f %10.1fx %10.1fx   %s\n",
                   chase ? "chase" : "random", k, k, cold.us, warm.us, glpk.us, glpk.us / cold.us,
                   glpk.us / warm.us, mix);
        }
    free(p);
    return 0;
}
