/*
 * matgame_glpk.c - the reference path: a matrix game as one GLPK LP whose
 * primal gives the row strategy and whose row duals give the column one:
 *
 *     max v  s.t.  v - sum_i x_i A_ij <= 0  (j = 1..m),  sum_i x_i = 1,
 *                  x >= 0, v free;            y_j = dual of row j,
 *
 * with A the game mapped affinely onto [0, 1].  The answer is checked on the
 * game itself (rv_mg_verify); if it fails, the strategies are recomputed on
 * GLPK's final basis (GLPK's tolerances, 1e-7, can leave the numbers off
 * while the basis is right), then the LP is solved again with tight
 * tolerances, then with GLPK's rational simplex on the game rounded onto
 * the integers 0..2^52 (glp_exact reads a non-integral double as a nearby
 * fraction, within 1e-9 relative, but an integral one exactly).
 *
 * GLPK must never abort the host: every input is validated before it gets
 * here (sizes, finite entries), and each call runs under a guard that
 * routes GLPK's error hook to a longjmp and its terminal output into a
 * buffer (for the error message).  After such an error GLPK's manual says
 * the environment must be freed, which the guard does: that also ends the
 * other GLPK objects of the thread, which is why nothing may reach GLPK
 * that could make it fail.
 *
 * GLPK keeps its environment per thread.  A persistent solver (kind GLPK)
 * records the thread that made it and refuses to run on another; it frees
 * the environment only if it created it and nothing else of GLPK is left
 * alive in it, so a host program's GLPK objects are never destroyed on the
 * normal path.  The guard resets GLPK's error and terminal hooks to none
 * when it is done (GLPK has no way to read a previous hook back).
 */
#include "rv_matgame.h"
#include "rv_internal.h"

#include <glpk.h>
#include <pthread.h>
#include <setjmp.h>
#include <string.h>

struct rv_glpk {
    glp_prob *P;      /* persistent solvers keep it between solves */
    int persistent;   /* kind GLPK (else the fast solver's fallback) */
    int own_env;      /* we created this thread's GLPK environment */
    int rows, cols;   /* shape of P, 0 x 0 if not built */
    int term_out;     /* GLPK's terminal setting before the guard */
    pthread_t thread; /* the thread of a persistent solver */
    int *ind;         /* 1-based index / value buffers for one LP row */
    double *val;
    size_t msg_len;
    char msg[256]; /* what GLPK printed while failing */
    jmp_buf jb;
};

rv_glpk *rv_glpk_new(int max_n, int max_m, int persistent, rv_error *err)
{
    size_t len = (size_t)(max_n > max_m ? max_n : max_m) + 2;
    rv_glpk *g = calloc(1, sizeof *g);
    if (g) {
        g->ind = malloc(len * sizeof *g->ind);
        g->val = malloc(len * sizeof *g->val);
    }
    if (!g || !g->ind || !g->val) {
        if (g) free(g->ind), free(g->val);
        free(g);
        rv_seterr(err, RV_ENOMEM, "rv_mg_new: no memory for the GLPK workspace");
        return NULL;
    }
    g->persistent = persistent;
    if (persistent) {
        g->thread = pthread_self();
        int r = glp_init_env(); /* 0: created now, 1: already there */
        if (r != 0 && r != 1) {
            rv_glpk_free(g);
            rv_seterr(err, RV_ESOLVER, "rv_mg_new: GLPK could not set up its environment (%d)", r);
            return NULL;
        }
        g->own_env = r == 0;
    }
    return g;
}

/* Frees the thread's environment if we made it and nobody else uses it. */
static void release_env(rv_glpk *g)
{
    if (!g->own_env) return;
    int count = 0, cpeak = 0;
    size_t total = 0, tpeak = 0;
    glp_mem_usage(&count, &cpeak, &total, &tpeak);
    if (count == 0) glp_free_env();
    g->own_env = 0;
}

void rv_glpk_free(rv_glpk *g)
{
    if (!g) return;
    /* on a foreign thread GLPK's objects belong to another environment:
     * leaking them is the only safe thing to do */
    if (!g->persistent || pthread_equal(g->thread, pthread_self())) {
        if (g->P) glp_delete_prob(g->P);
        release_env(g);
    }
    free(g->ind);
    free(g->val);
    free(g);
}

static void on_error(void *info)
{
    rv_glpk *g = info;
    longjmp(g->jb, 1);
}

static int on_term(void *info, const char *s)
{
    rv_glpk *g = info;
    size_t room = sizeof g->msg - 1 - g->msg_len, len = strlen(s);
    if (len > room) len = room;
    memcpy(g->msg + g->msg_len, s, len);
    g->msg_len += len;
    g->msg[g->msg_len] = 0;
    return 1; /* never reaches the terminal */
}

typedef struct job {
    rv_mg *mg;
    int n, m;
    double v;
    double *x, *y;
    int rc, exact;
    rv_error *err;
} job;

typedef void (*guarded_fn)(rv_glpk *g, job *jb);

/* Runs fn with GLPK's hooks pointed at g.  Returns 0 if GLPK raised an
 * error (then the environment is gone and g->msg says why). */
static int guarded(rv_glpk *g, guarded_fn fn, job *jb)
{
    g->msg_len = 0;
    g->msg[0] = 0;
    glp_term_hook(on_term, g);
    glp_error_hook(on_error, g);
    g->term_out = glp_term_out(GLP_OFF);
    if (setjmp(g->jb)) {
        glp_free_env(); /* GLPK's state is undefined after an error */
        g->P = NULL;
        g->rows = g->cols = 0;
        g->own_env = 0;
        return 0;
    }
    fn(g, jb);
    glp_term_out(g->term_out);
    glp_error_hook(NULL, NULL);
    glp_term_hook(NULL, NULL);
    return 1;
}

/* Loads the game mapped affinely onto [0, 1]: the strategies are the same,
 * and GLPK's absolute tolerances then mean the same for every game (a game
 * such as 1e6 + {-1, 0, 1} made it cycle without the shift).  integral:
 * onto the integers 0..2^52 instead, which glp_exact reads exactly. */
static void build(rv_glpk *g, const double *A, int n, int m, int integral)
{
    size_t nm = (size_t)n * (size_t)m;
    double lo = A[0], hi = A[0];
    for (size_t k = 1; k < nm; k++) {
        lo = A[k] < lo ? A[k] : lo;
        hi = A[k] > hi ? A[k] : hi;
    }
    double inv = hi > lo ? 1.0 / (hi - lo) : 0;
    if (!g->P) g->P = glp_create_prob(), g->rows = g->cols = 0;
    glp_prob *P = g->P;
    int *ind = g->ind;
    double *val = g->val;
    if (g->rows != m + 1 || g->cols != n + 1) {
        glp_erase_prob(P);
        glp_set_obj_dir(P, GLP_MAX);
        glp_add_rows(P, m + 1);
        glp_add_cols(P, n + 1);
        for (int j = 1; j <= m; j++) glp_set_row_bnds(P, j, GLP_UP, 0, 0);
        glp_set_row_bnds(P, m + 1, GLP_FX, 1, 1);
        for (int i = 1; i <= n; i++) glp_set_col_bnds(P, i, GLP_LO, 0, 0);
        glp_set_col_bnds(P, n + 1, GLP_FR, 0, 0);
        glp_set_obj_coef(P, n + 1, 1);
        for (int i = 1; i <= n; i++) ind[i] = i, val[i] = 1;
        glp_set_mat_row(P, m + 1, n, ind, val);
        g->rows = m + 1;
        g->cols = n + 1;
    }
    for (int j = 0; j < m; j++) {
        int len = 0;
        for (int i = 0; i < n; i++) {
            double a = (A[(size_t)i * (size_t)m + (size_t)j] - lo) * inv;
            if (integral) a = nearbyint(a * 0x1p52);
            if (a != 0) ind[++len] = i + 1, val[len] = -a;
        }
        ind[++len] = n + 1, val[len] = 1;
        glp_set_mat_row(P, j + 1, len, ind, val);
    }
}

/* Reads and checks the current solution: 1 if it passes. */
static int extract(rv_glpk *g, job *jb)
{
    rv_mg *mg = jb->mg;
    int n = jb->n, m = jb->m;
    double sx = 0, sy = 0;
    for (int i = 0; i < n; i++) {
        double a = glp_get_col_prim(g->P, i + 1);
        jb->x[i] = a > 0 ? a : 0;
        sx += jb->x[i];
    }
    for (int j = 0; j < m; j++) {
        double a = glp_get_row_dual(g->P, j + 1);
        jb->y[j] = a > 0 ? a : 0;
        sy += jb->y[j];
    }
    if (sx > 0 && sy > 0) {
        for (int i = 0; i < n; i++) jb->x[i] /= sx;
        for (int j = 0; j < m; j++) jb->y[j] /= sy;
        if (rv_mg_verify(mg, n, m, jb->x, jb->y, &jb->v)) return 1;
    }
    /* GLPK's basis may be right and its numbers off by its tolerances:
     * recompute the strategies on the basis (basic x_i, tight rows j) */
    int k = 0, kb = 0;
    for (int i = 0; i < n; i++)
        if (glp_get_col_stat(g->P, i + 1) == GLP_BS) k++;
    for (int j = 0; j < m; j++)
        if (glp_get_row_stat(g->P, j + 1) != GLP_BS) kb++;
    if (k != kb || k < 1 || k > mg->kmax) return 0;
    k = kb = 0;
    for (int i = 0; i < n; i++)
        if (glp_get_col_stat(g->P, i + 1) == GLP_BS) mg->I[k++] = i;
    for (int j = 0; j < m; j++)
        if (glp_get_row_stat(g->P, j + 1) != GLP_BS) mg->J[kb++] = j;
    return rv_mg_solve_support(mg, n, m, mg->I, mg->J, k, &jb->v, jb->x, jb->y);
}

static int bad_basis(int r)
{
    return r == GLP_EBADB || r == GLP_ESING || r == GLP_ECOND;
}

static void solve_lp(rv_glpk *g, job *jb)
{
    build(g, jb->mg->A, jb->n, jb->m, 0);
    glp_std_basis(g->P); /* the same start every time: results never depend on history */
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    parm.presolve = GLP_OFF;
    parm.it_lim = 1000 + 20 * (jb->n + jb->m); /* never hang on cycling */
    int r = glp_simplex(g->P, &parm);
    if (r == 0 && glp_get_status(g->P) == GLP_OPT && extract(g, jb)) return;
    /* the default tolerances (1e-7) let a slightly wrong basis pass */
    parm.tol_bnd = 1e-12;
    parm.tol_dj = 1e-12;
    if (bad_basis(r)) glp_std_basis(g->P);
    r = glp_simplex(g->P, &parm);
    if (r == 0 && glp_get_status(g->P) == GLP_OPT && extract(g, jb)) return;
    /* rational arithmetic from the current basis, on integer data (the game
     * rounded to 2^-52 of its range), which glp_exact takes as it is */
    if (bad_basis(r)) glp_std_basis(g->P);
    build(g, jb->mg->A, jb->n, jb->m, 1);
    jb->exact = 1;
    parm.it_lim = 100000;
    r = glp_exact(g->P, &parm);
    if (r == 0 && glp_get_status(g->P) == GLP_OPT && extract(g, jb)) return;
    jb->rc = rv_seterr(jb->err, RV_ESOLVER,
                       "rv_mg_solve: GLPK found no verified solution of a %d x %d game "
                       "(glp_exact returned %d, status %d)",
                       jb->n, jb->m, r, glp_get_status(g->P));
}

static int check_thread(rv_glpk *g, rv_error *err)
{
    if (g->persistent && !pthread_equal(g->thread, pthread_self()))
        return rv_seterr(err, RV_EINVAL,
                         "rv_mg_solve: a GLPK solver must be used on the thread that created it");
    return RV_OK;
}

static int guard_failed(rv_glpk *g, rv_error *err)
{
    size_t len = g->msg_len;
    while (len > 0 && (g->msg[len - 1] == '\n' || g->msg[len - 1] == ' ')) g->msg[--len] = 0;
    for (size_t k = 0; k < len; k++)
        if (g->msg[k] == '\n') g->msg[k] = ' ';
    return rv_seterr(err, RV_ESOLVER, "GLPK failed: %s", len ? g->msg : "(no message)");
}

/* Sets up the environment for one call: persistent solvers re-create theirs
 * if an earlier error freed it; transient ones note whether they made it. */
static int enter(rv_glpk *g, rv_error *err)
{
    int r = glp_init_env();
    if (r != 0 && r != 1)
        return rv_seterr(err, RV_ESOLVER, "GLPK could not set up its environment (%d)", r);
    if (r == 0) {
        g->P = NULL; /* a fresh environment: nothing of ours survives */
        g->rows = g->cols = 0;
        g->own_env = 1;
    } else if (!g->persistent)
        g->own_env = 0;
    return RV_OK;
}

static void leave(rv_glpk *g)
{
    if (g->persistent) return;
    if (g->P) glp_delete_prob(g->P);
    g->P = NULL;
    g->rows = g->cols = 0;
    release_env(g);
}

int rv_glpk_solve(rv_mg *mg, int n, int m, double *v, double *x, double *y, rv_error *err)
{
    rv_glpk *g = mg->glpk;
    int rc = check_thread(g, err);
    if (rc != RV_OK) return rc;
    if ((rc = enter(g, err)) != RV_OK) return rc;
    job jb = {mg, n, m, 0, x, y, RV_OK, 0, err};
    mg->stats.glpk++;
    int ok = guarded(g, solve_lp, &jb);
    if (jb.exact) mg->stats.exact++;
    leave(g);
    if (!ok) return guard_failed(g, err);
    if (jb.rc == RV_OK) *v = jb.v;
    return jb.rc;
}

static void bad_call(rv_glpk *g, job *jb)
{
    (void)jb;
    if (!g->P) g->P = glp_create_prob();
    glp_add_rows(g->P, 1);
    glp_set_row_bnds(g->P, 7, GLP_UP, 0, 0); /* row 7 does not exist: GLPK errors */
}

int rv_mg_provoke_glpk_error(rv_mg *mg, rv_error *err)
{
    rv_glpk *g = mg->glpk;
    int rc = check_thread(g, err);
    if (rc != RV_OK) return rc;
    if ((rc = enter(g, err)) != RV_OK) return rc;
    job jb = {mg, 0, 0, 0, NULL, NULL, RV_OK, 0, err};
    g->rows = g->cols = 0; /* bad_call changes P's shape */
    int ok = guarded(g, bad_call, &jb);
    leave(g);
    return ok ? rv_seterr(err, RV_OK, "GLPK raised no error") : guard_failed(g, err);
}
