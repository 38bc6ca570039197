/*
 * rv_pose.h - the pose game and model objects, shared by posegame.c (tables,
 * stencils, training), model.c (runtime values and strategies, rewards) and
 * modelfile.c (save and load).
 */
#ifndef RV_POSE_H
#define RV_POSE_H

#include "rv_grid.h"
#include "rv_internal.h"

/* A compiled successor: the lower corner's value index (with the theta ghost
 * slice, see posegame.c) and the x, y fractions in 0.32 fixed point.  The
 * theta fraction depends only on (theta cell, a, b) and sits in a table. */
typedef struct rv_stencil {
    uint32_t base, fx, fy;
} rv_stencil;

#define RV_FIX_ONE 4294967296.0 /* 2^32 */

struct rv_posegame {
    int refs;            /* the game and every model trained from it */
    rv_posegame_def def; /* strings and moves below are owned copies */
    char *name, *name_a, *name_b;
    char **names_a, **names_b;
    rv_move *moves_a, *moves_b;
    long ns;      /* cells */
    size_t vsize; /* values array length: cells + theta ghost slice + padding */
    double *R;    /* ns * na * nb rewards, or NULL */
    int compiled; /* R filled */
    double compile_seconds;
    rv_stencil *st; /* ns * na * nb, built on first training */
    double *tt;     /* ntheta * na * nb theta fractions */
    double setup_seconds;
};

struct rv_model {
    rv_posegame *game; /* shared */
    double *V;         /* vsize values (ghost slice filled) */
    rv_train_info info;
};

/* Allocates a game from a validated definition (copies strings and moves);
 * with_rewards: allocate the reward table. */
rv_posegame *rv_posegame_alloc(const rv_posegame_def *def, int with_rewards, rv_error *err);
void rv_posegame_release(rv_posegame *g);
/* The successor state of cell centre s under (a, b) for this game. */
rv_pose rv_posegame_next(const rv_posegame *g, rv_pose s, int a, int b);
/* Builtin reward of A at s -> s2. */
double rv_reward_builtin(rv_builtin_reward kind, double param, rv_pose s, rv_pose s2);
/* RV_OK if a reward callback returned rc = RV_OK and a finite r; else an
 * error naming the state and both actions (and why, the callback's message). */
int rv_reward_check(const rv_posegame *g, int rc, const char *why, double r, rv_pose s, int a,
                    int b, rv_error *err);
/* Sets V's theta ghost slice from slice 0. */
void rv_posegame_sync(const rv_posegame *g, double *V);
/* Describes action a of set A (side 0) or B (side 1): "JOY.left". */
const char *rv_posegame_action_name(const rv_posegame *g, int side, int a, char *buf, size_t len);

#endif
