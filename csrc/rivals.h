/*
 * rivals.h - the public C API of the rivals core.
 *
 * The core learns optimal mixed strategies of two-player zero-sum Markov
 * games (minimax value iteration, one matrix game per state) and works on
 * the pose grid of ../DESIGN.md: states are character B's pose in A's frame,
 * actions are motion segments with a root displacement.  It does not depend
 * on Lua; csrc/lua_*.c is a thin binding on top.
 *
 * Conventions: one prefix (rv_), opaque handles, errors returned as a code
 * plus a message in an rv_error, never printed and never abort()ed.  Indices
 * are 0-based in C.  Objects may be used from several threads as long as one
 * object is not used by two threads at once; there are no globals.
 *
 * Everything a C host needs is declared here or in the headers included at
 * the bottom (clips, scenes): include only this file.
 */
#ifndef RIVALS_H
#define RIVALS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RV_VERSION "0.1.0"

/* ---------------------------------------------------------------- errors */

enum rv_code {
    RV_OK = 0,
    RV_EINVAL,    /* bad input: the message says what and where */
    RV_ENOMEM,    /* out of memory, or a table that would not fit */
    RV_EIO,       /* a file could not be read or written */
    RV_EFORMAT,   /* a file is truncated, corrupted or foreign */
    RV_ESOLVER,   /* an LP solver failed */
    RV_ECALLBACK, /* a user callback (reward, transition, ...) failed */
    RV_ECANCELED  /* a progress callback asked to stop */
};

typedef struct rv_error {
    int code;
    char msg[512];
} rv_error;

/* A short class name for a code: "InvalidInput", "OutOfMemory", ... */
const char *rv_code_name(int code);
/* Sets err (if not NULL) and returns code. */
int rv_seterr(rv_error *err, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* ---------------------------------------------------------- matrix games */

/* A zero-sum matrix game R (n rows x m columns, row-major R[i*m + j]) pays
 * R[i][j] to the row player (the maximizer). */
typedef enum rv_solver {
    RV_SOLVER_FAST = 0, /* exact dense solver with warm starts (default) */
    RV_SOLVER_GLPK = 1  /* GLPK's simplex: the reference path */
} rv_solver;

/* The support of an earlier solution, used to warm-start the next solve of
 * a nearby game (value iteration solves the same state every sweep).  Bit i
 * of rows / cols set = action i in the support.  Zero = no hint. */
typedef struct rv_mg_hint {
    uint64_t rows, cols;
} rv_mg_hint;

/* How each solve was settled (counters add up over calls). */
typedef struct rv_mg_stats {
    long solves;
    long pure;    /* saddle point found by the O(nm) check */
    long support; /* warm support verified by a small linear solve */
    long simplex; /* dense tableau simplex */
    long glpk;    /* GLPK simplex (the glpk solver, or the fast solver's fallback) */
    long exact;   /* GLPK's exact rational simplex, after a failed check */
} rv_mg_stats;

/* A solver with its workspace for games up to max_n x max_m: no allocation
 * happens in rv_mg_solve.  A GLPK solver must be used and freed on the thread
 * that created it (GLPK keeps per-thread state).  Around each GLPK call the
 * solver installs its own error and terminal hooks and resets them to none
 * afterwards (GLPK cannot report a host's hooks to restore them); after a GLPK
 * error it must free the thread's GLPK environment, as GLPK requires. */
typedef struct rv_mg rv_mg;

rv_mg *rv_mg_new(rv_solver kind, int max_n, int max_m, rv_error *err);
void rv_mg_free(rv_mg *mg);
const rv_mg_stats *rv_mg_get_stats(const rv_mg *mg);

/* Solves R: *value, row strategy x[n], column strategy y[m].  hint may be
 * NULL; if given it is read as a warm start and overwritten with the support
 * found.  Every entry must be finite.  Returns RV_OK or an error code. */
int rv_mg_solve(rv_mg *mg, const double *R, int n, int m, double *value, double *x, double *y,
                rv_mg_hint *hint, rv_error *err);

/* One-shot convenience: creates a solver, solves, frees it. */
int rv_solve_matrix(rv_solver kind, const double *R, int n, int m, double *value, double *x,
                    double *y, rv_error *err);

/* How much the opponent gains by deviating: *ex = v - min_j (x^T R)_j and
 * *ey = max_i (R y)_i - v (both >= 0 up to rounding for optimal x, y).
 * Returns max(*ex, *ey). */
double rv_mg_exploitability(const double *R, int n, int m, const double *x, const double *y,
                            double v, double *ex, double *ey);

/* ------------------------------------------------------ poses and grids */

/* A world pose (X, Y, phi), or a state (x, y, theta): B's pose in A's frame.
 * Metres, radians, counter-clockwise; +x forward, +y left (DESIGN §1). */
typedef struct rv_pose {
    double x, y, th;
} rv_pose;

/* An action's root displacement: its last frame's pose in its first frame. */
typedef struct rv_move {
    double dx, dy, dth;
} rv_move;

/* Wraps an angle into [0, 2*pi). */
double rv_wrap_2pi(double a);
/* Wraps an angle into (-pi, pi]. */
double rv_wrap_pi(double a);

/* Exact rigid-body transition (DESIGN §1): state s after A plays a and B
 * plays b, each in its own start frame. */
rv_pose rv_transition(rv_pose s, rv_move a, rv_move b);
/* The paper's eq. (9), for reproducing the paper only. */
rv_pose rv_transition_paper(rv_pose s, rv_move a, rv_move b);
/* World pose after playing m from world pose w. */
rv_pose rv_pose_compose(rv_pose w, rv_move m);
/* The state of the pair: B's world pose expressed in A's frame. */
rv_pose rv_pair_state(rv_pose A, rv_pose B);
/* The move that takes world pose from to world pose to. */
rv_move rv_pose_between(rv_pose from, rv_pose to);

/* Cell-centre grid (DESIGN §1). */
typedef struct rv_grid {
    double radius;      /* x, y in [-radius, radius] */
    int nx, ny, ntheta; /* cells per axis (>= 2 each) */
} rv_grid;

int rv_grid_check(const rv_grid *g, rv_error *err);
long rv_grid_cells(const rv_grid *g);
/* Cell index of (i, j, k): x fastest, theta slowest. */
long rv_grid_index(const rv_grid *g, int i, int j, int k);
/* The state at the centre of a cell. */
rv_pose rv_grid_centre(const rv_grid *g, long cell);
/* Trilinear weights of the 8 cell centres around s (clamped in x and y,
 * periodic in theta).  idx[] are cell indices, w[] >= 0 and sum to 1. */
void rv_grid_weights(const rv_grid *g, rv_pose s, long idx[8], double w[8]);
/* V (one value per cell) interpolated at s. */
double rv_grid_interp(const rv_grid *g, const double *V, rv_pose s);

/* ---------------------------------------------------------------- RNG */

/* A small seeded generator (xoshiro256**); same seed, same stream, on every
 * platform. */
typedef struct rv_rng {
    uint64_t s[4];
} rv_rng;

void rv_rng_seed(rv_rng *r, uint64_t seed);
uint64_t rv_rng_next(rv_rng *r);
/* Uniform in [0, 1), 53 random bits. */
double rv_rng_uniform(rv_rng *r);
/* Samples an index from probabilities p[0..n-1] (need not sum exactly to 1). */
int rv_rng_pick(rv_rng *r, const double *p, int n);

/* -------------------------------------------------------------- training */

typedef enum rv_scheme {
    RV_SCHEME_PI = 0, /* safeguarded modified policy iteration (default) */
    RV_SCHEME_VI = 1  /* plain minimax value iteration */
} rv_scheme;

typedef struct rv_train_info {
    int sweeps;      /* Bellman sweeps (one matrix game per state each) */
    int eval_sweeps; /* policy-evaluation sweeps (no LP), PI only */
    int fallbacks;   /* PI steps rejected by the safeguard (VI step taken) */
    double residual; /* max_s |V_{k+1}(s) - V_k(s)| of the last sweep */
    int converged;   /* residual <= tolerance */
    double tolerance;
    double train_seconds;
    double compile_seconds; /* reward table (set by whoever compiled it) */
    double setup_seconds;   /* building the successor stencils */
    double lp_seconds;      /* time inside Bellman sweeps */
    double eval_seconds;    /* time inside evaluation sweeps */
    int threads;
    rv_solver solver;
    rv_scheme scheme;
    int gauss_seidel;
    rv_mg_stats lp; /* how the matrix games were settled */
} rv_train_info;

/* Called after every sweep; return nonzero to stop training (RV_ECANCELED). */
typedef int (*rv_progress_fn)(void *ud, const rv_train_info *info);

typedef struct rv_train_opts {
    double tolerance; /* default 1e-6 */
    int max_sweeps;   /* Bellman sweeps, default 1000 */
    int threads;      /* 0 = every core */
    rv_solver solver; /* default RV_SOLVER_FAST */
    rv_scheme scheme; /* default RV_SCHEME_PI */
    int gauss_seidel; /* in-place sweeps (default 0: Jacobi) */
    int eval_sweeps;  /* max evaluation sweeps per PI step, default 50 */
    const double *v0; /* initial values (one per state) or NULL for 0 */
    rv_progress_fn progress;
    void *progress_ud;
} rv_train_opts;

void rv_train_opts_init(rv_train_opts *o);

/* ------------------------------------------- general finite Markov games */

/* States 0..n-1, na x nb actions in every state.  Each (s, a, b) has an
 * expected reward and a list of successors with probabilities; mass missing
 * from 1 ends the game (DESIGN §2). */
typedef struct rv_markov rv_markov;

rv_markov *rv_markov_new(long nstates, int na, int nb, double discount, rv_error *err);
void rv_markov_free(rv_markov *g);
/* Entries must be added in order s = 0.., a = 0.., b = 0..; exactly one per
 * (s, a, b).  Successor states must be in range, probabilities >= 0 and sum
 * to at most 1 (+1e-12). */
int rv_markov_add(rv_markov *g, long s, int a, int b, double reward, int nsucc, const long *succ,
                  const double *prob, rv_error *err);

typedef struct rv_markov_model rv_markov_model;

rv_markov_model *rv_markov_train(const rv_markov *g, const rv_train_opts *o, rv_error *err);
void rv_markov_model_free(rv_markov_model *m);
long rv_markov_model_states(const rv_markov_model *m);
double rv_markov_model_value(const rv_markov_model *m, long s);
/* The state's matrix game at the trained values, solved: value and both
 * strategies (x[na], y[nb]). */
int rv_markov_model_strategy(const rv_markov_model *m, long s, double *value, double *x, double *y,
                             rv_error *err);
const rv_train_info *rv_markov_model_info(const rv_markov_model *m);
void rv_markov_model_actions(const rv_markov_model *m, int *na, int *nb);

/* --------------------------------------------------------- pose games */

/* Reward of A at cell centre s when A plays a and B plays b; s2 is the exact
 * successor.  Return RV_OK and set *r, or an error code with err set. */
typedef int (*rv_reward_fn)(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                            rv_error *err);

typedef enum rv_transition_kind {
    RV_TRANSITION_EXACT = 0, /* DESIGN §1 (default) */
    RV_TRANSITION_PAPER = 1  /* the paper's eq. (9) */
} rv_transition_kind;

/* The paper's rewards, computed in C (DESIGN §1, Rewards). */
typedef enum rv_builtin_reward {
    RV_REWARD_NONE = 0, /* a user callback */
    RV_REWARD_CHASE = 1,
    RV_REWARD_SPRING = 2, /* param = d */
    RV_REWARD_SHOOT = 3
} rv_builtin_reward;

typedef struct rv_actionset_def {
    const char *name; /* the set's name, e.g. "JOY" */
    int n;            /* number of actions (1..64) */
    const rv_move *moves;
    const char *const *names; /* n action names (may be NULL: "1", "2", ...) */
    double duration;          /* seconds per segment (default 1) */
} rv_actionset_def;

typedef struct rv_posegame_def {
    const char *name; /* the game's name, e.g. "chase" */
    rv_grid grid;
    rv_actionset_def a, b;
    double discount; /* in [0, 1) */
    rv_transition_kind transition;
    rv_builtin_reward builtin; /* RV_REWARD_NONE: rewards come from a callback */
    double builtin_param;
    size_t memory_limit; /* bytes; 0 = physical memory */
} rv_posegame_def;

typedef struct rv_posegame rv_posegame;

/* Bytes the game's tables will take (rewards, stencils, values, strategies). */
int rv_posegame_estimate(const rv_posegame_def *def, size_t *bytes, rv_error *err);
/* Validates def and estimates its tables (*bytes, may be NULL); refuses with
 * RV_ENOMEM, giving the size, if they exceed def's memory limit. */
int rv_posegame_check(const rv_posegame_def *def, size_t *bytes, rv_error *err);
/* rv_posegame_check, then allocates. */
rv_posegame *rv_posegame_new(const rv_posegame_def *def, rv_error *err);
void rv_posegame_free(rv_posegame *g);
/* Fills the reward table, calling fn (or the builtin if fn is NULL) once per
 * (cell, a, b).  Records the time taken as compile_seconds. */
int rv_posegame_compile(rv_posegame *g, rv_reward_fn fn, void *ud, rv_error *err);
const rv_posegame_def *rv_posegame_get_def(const rv_posegame *g);
double rv_posegame_compile_seconds(const rv_posegame *g);
/* A trained pose game: the game (shared, reference counted) plus values. */
typedef struct rv_model rv_model;

rv_model *rv_posegame_train(rv_posegame *g, const rv_train_opts *o, rv_error *err);

void rv_model_free(rv_model *m);
const rv_posegame_def *rv_model_def(const rv_model *m);
const rv_train_info *rv_model_info(const rv_model *m);
long rv_model_cells(const rv_model *m);
const double *rv_model_values(const rv_model *m);
/* Interpolated V at a continuous state. */
double rv_model_value(const rv_model *m, rv_pose s);
/* Reward table (cell-major, then a, then b), or NULL if the model was loaded
 * without one. */
const double *rv_model_rewards(const rv_model *m);

/* Runtime strategies (DESIGN eq. 10, 11) at a continuous state s: builds
 * Q[a][b] = R(s,a,b) + discount * V(T(s,a,b)) and solves it.  R comes from
 * fn (if not NULL), else the builtin reward, else the stored reward table
 * interpolated at s.  mg must hold na x nb games (NULL: a temporary one).
 * Writes Q (may be NULL), value, x[na] (A's strategy), y[nb] (B's). */
int rv_model_strategy(const rv_model *m, rv_pose s, rv_reward_fn fn, void *ud, rv_mg *mg, double *Q,
                      double *value, double *x, double *y, rv_error *err);

/* Model files (zlib-compressed, versioned, checksummed).  Saving writes a
 * temporary file next to path and renames it.  with_rewards: store the reward
 * table (needed to use a callback-reward model without its script). */
int rv_model_save(const rv_model *m, const char *path, int with_rewards, rv_error *err);
/* Returns NULL with err set (RV_EIO, RV_EFORMAT, RV_ENOMEM) on failure. */
rv_model *rv_model_load(const char *path, rv_error *err);

#ifdef __cplusplus
}
#endif

#include "rivals_clip.h"
#include "rivals_scene.h"

#endif
