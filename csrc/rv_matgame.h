/*
 * rv_matgame.h - what the matrix-game files share: the solver object, the
 * optimality check both solvers end with, and the entry points of the fast
 * solver (matgame_fast.c) and of the GLPK path (matgame_glpk.c).
 *
 * rv_mg_solve (matgame.c) validates the input in one pass that also finds
 * its smallest and largest entries.  The solvers read the game through
 * mg->A: the caller's matrix, or, for magnitudes where sums could overflow
 * or underflow, a copy in mg->Rs scaled by a power of two (exact, so the
 * strategies are those of the caller's game).  Tolerances are relative to
 * mg->maxabs.
 */
#ifndef RV_MATGAME_H
#define RV_MATGAME_H

#include "rivals.h"

/* Largest max_n / max_m of a solver object. */
#define RV_MG_MAX_DIM 4096
/* The fast solver's tableau takes games of at most this many entries;
 * beyond it GLPK's simplex (sparse LU, better pricing) is faster anyway
 * (600 x 600 takes both about 2 s). */
#define RV_MG_TABLEAU_MAX (512 * 512)
/* Warm hints and support polishing work on supports of at most this size. */
#define RV_MG_HINT_MAX 64
/* A solution is accepted when max_i (R y)_i - min_j (x'R)_j, the sum of
 * both players' gains from deviating, is at most this times max |R|. */
#define RV_MG_GAP_TOL 1e-11

typedef struct rv_glpk rv_glpk;

struct rv_mg {
    rv_solver kind;
    int max_n, max_m, kmax; /* kmax: largest support polished */
    rv_mg_stats stats;
    const double *A;       /* the game being solved (n x m, row-major) */
    double lo, hi, maxabs; /* its smallest, largest and largest |entry| */
    double *Rs;            /* n x m: room for a scaled copy */
    double *colv;          /* m: x'A during checks */
    int *idx;              /* m: the support of y during checks */
    /* fast solver only */
    double *T;            /* (n+1) x (m+1) condensed simplex tableau */
    double *N;            /* (kmax+1)^2: LU of the equalizing system */
    double *t1, *t2, *t3; /* kmax+1 each */
    int *basis, *nonb;    /* tableau labels: n basic, m nonbasic */
    int *perm, *I, *J;    /* kmax+1, kmax, kmax */
    rv_glpk *glpk;        /* GLPK solver, or the fast solver's fallback */
};

/* Checks x (n) and y (m) on mg->A: sets *v to the midpoint of min_j (x'A)_j
 * and max_i (A y)_i and returns 1 if their gap is at most RV_MG_GAP_TOL *
 * mg->maxabs. */
int rv_mg_verify(rv_mg *mg, int n, int m, const double *x, const double *y, double *v);

/* Strategies equalizing the square support I x J (sorted, k <= kmax each)
 * of mg->A, from one LU factorization of the k x k block of the game shifted
 * onto [1, 2] (whose value is positive): A_IJ u = 1, A_IJ' w = 1, y = u /
 * sum(u), x = w / sum(w).  Writes x, y and *v and returns 1 if they pass the
 * optimality check (polishing a basis, or checking a warm start). */
int rv_mg_solve_support(rv_mg *mg, int n, int m, const int *I, const int *J, int k, double *v,
                        double *x, double *y);

/* The fast solver on mg->A (n x m, validated). */
int rv_mg_fast_solve(rv_mg *mg, int n, int m, double *v, double *x, double *y, rv_mg_hint *hint,
                     rv_error *err);

/* GLPK.  A persistent solver keeps its glp_prob and lives on the thread that
 * made it; a transient one (the fast solver's fallback) sets GLPK up and
 * tears it down inside each solve, on whatever thread calls it. */
rv_glpk *rv_glpk_new(int max_n, int max_m, int persistent, rv_error *err);
void rv_glpk_free(rv_glpk *g);
/* Solves mg->A with mg->glpk and verifies the result, polishing on GLPK's
 * basis and retrying with tight tolerances and then with GLPK's exact
 * simplex where the check fails; counts stats.glpk and stats.exact. */
int rv_glpk_solve(rv_mg *mg, int n, int m, double *v, double *x, double *y, rv_error *err);

/* For the tests: makes GLPK raise an error under the solver's guard, which
 * must come back as RV_ESOLVER with GLPK's message and leave the solver
 * usable. */
int rv_mg_provoke_glpk_error(rv_mg *mg, rv_error *err);

#endif
