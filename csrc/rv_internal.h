/*
 * rv_internal.h - what the core's files share and users do not see: checked
 * size arithmetic, the clock, the thread pool and the value-iteration engine's
 * view of a game.
 */
#ifndef RV_INTERNAL_H
#define RV_INTERNAL_H

#include "rivals.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define RV_PI 3.14159265358979323846
#define RV_2PI 6.28318530717958647692

/* a * b into *out; returns 0 on overflow. */
static inline int rv_mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a) return 0;
    *out = a * b;
    return 1;
}

static inline int rv_add_size(size_t a, size_t b, size_t *out)
{
    if (b > SIZE_MAX - a) return 0;
    *out = a + b;
    return 1;
}

/* Monotonic seconds. */
double rv_now(void);
/* Physical memory in bytes (0 if unknown). */
size_t rv_physical_memory(void);
/* Number of online cores (>= 1). */
int rv_cores(void);
/* "1.5 GB" style text for a byte count. */
const char *rv_bytes_text(size_t bytes, char *buf, size_t len);

/* ------------------------------------------------------- atomic writes */

/* Every file the core writes goes to a temporary file beside path (mode
 * 0644), which rv_atomic_end renames over path, so a reader never sees a
 * half-written file.  begin returns the open file and sets *tmp (NULL and an
 * RV_EIO / RV_ENOMEM error on failure). */
FILE *rv_atomic_begin(const char *path, char **tmp, rv_error *err);
/* Ends an atomic write: with ok, flushes, syncs, closes and renames; else (or
 * if any step fails) closes and removes the temporary file.  Frees tmp.
 * Returns RV_OK, or RV_EIO with "cannot write '<path>': <reason>". */
int rv_atomic_end(FILE *f, char *tmp, const char *path, int ok, rv_error *err);

/* ------------------------------------------------------------ thread pool */

/* Runs fn(ctx, worker, item) for item = 0..nitems-1 over nthreads workers
 * (the calling thread is worker 0).  Items are handed out dynamically, so fn
 * must make each item's result independent of which worker ran it. */
typedef void (*rv_pool_fn)(void *ctx, int worker, long item);
typedef struct rv_pool rv_pool;

rv_pool *rv_pool_new(int nthreads, rv_error *err);
void rv_pool_free(rv_pool *p);
int rv_pool_threads(const rv_pool *p);
void rv_pool_run(rv_pool *p, rv_pool_fn fn, void *ctx, long nitems);
/* Runs fn(ctx, worker) once on each worker thread (for per-thread setup and
 * teardown, such as GLPK solvers, which live on the thread that made them). */
typedef void (*rv_pool_each_fn)(void *ctx, int worker);
void rv_pool_each(rv_pool *p, rv_pool_each_fn fn, void *ctx);

/* ------------------------------------------------- value-iteration engine */

/* What the engine needs of a game.  Q(s) and policy evaluation are computed
 * by the game; values are read through a view so that Gauss-Seidel sweeps can
 * read their own block's fresh values and every other value from the start
 * of the sweep (deterministic for any number of threads). */
typedef struct rv_vview {
    const double *cur; /* values being written this sweep */
    const double *old; /* values at the start of the sweep */
    size_t lo, hi;     /* cells [lo, hi) are read from cur, others from old */
} rv_vview;

static inline double rv_vget(const rv_vview *v, size_t i)
{
    return (i - v->lo < v->hi - v->lo) ? v->cur[i] : v->old[i];
}

typedef struct rv_vi_game {
    long nstates;
    int na, nb;
    double discount;
    size_t vsize; /* values array length (>= nstates: ghost cells allowed) */
    void *data;
    /* Q[a*nb + b] = R(s,a,b) + discount * sum_s' T(s,a,b,s') V(s') */
    void (*q)(const struct rv_vi_game *g, long s, const rv_vview *V, double *Q);
    /* the single entry Q(s)[a][b] (may be NULL) */
    double (*q1)(const struct rv_vi_game *g, long s, const rv_vview *V, int a, int b);
    /* sum_a sum_b x[a] y[b] Q(s)[a][b], skipping zero probabilities */
    double (*eval)(const struct rv_vi_game *g, long s, const rv_vview *V, const double *x,
                   const double *y);
    /* refresh ghost cells of V after a sweep (may be NULL) */
    void (*sync)(const struct rv_vi_game *g, double *V);
    /* Compiled policy evaluation (optional): pfill writes one entry of
     * pentry bytes per pair (a, b) with x[a] y[b] > 0, in (a, b) order, and
     * the expected reward *rbar; peval returns the discounted expected value
     * of the n entries, so that V(s) = rbar + peval(...). */
    size_t pentry;
    void (*pfill)(const struct rv_vi_game *g, long s, const double *x, const double *y, void *dst,
                  double *rbar);
    double (*peval)(const struct rv_vi_game *g, const rv_vview *V, const void *entries, int n);
} rv_vi_game;

/* The result of training: values (vsize entries, owned by the caller after
 * rv_vi_train returns) and the training info. */
typedef struct rv_vi_result {
    double *V;
    rv_train_info info;
} rv_vi_result;

int rv_vi_train(const rv_vi_game *g, const rv_train_opts *o, rv_vi_result *out, rv_error *err);

/* Bytes rv_vi_train allocates for a game of this size (for estimates). */
size_t rv_vi_bytes(long nstates, size_t vsize, int na, int nb);

#endif
