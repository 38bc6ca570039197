/*
 * rv_grid.h - locating a continuous state among the grid's cell centres,
 * shared by the interpolation (grid.c) and the compiled stencils (posegame.c)
 * so that both agree.
 */
#ifndef RV_GRID_H
#define RV_GRID_H

#include "rv_internal.h"

#define RV_GRID_MAX_AXIS (1 << 16)
#define RV_GRID_MAX_CELLS 2000000000L /* stencil bases are 32-bit */

/* The lower corner (i, j, k) and fractions in [0, 1] towards the upper one.
 * In x and y the upper corner index is i + 1 unless t == 0 at the last
 * centre; in theta it is (k + 1) mod ntheta. */
typedef struct rv_gridloc {
    int i, j, k;
    double tx, ty, tt;
} rv_gridloc;

void rv_grid_locate(const rv_grid *g, rv_pose s, rv_gridloc *loc);

/* x clamped to [x_0, x_{n-1}]; x_i = -r + (i + 1/2) h. */
static inline void rv_grid_axis(double x, double r, int n, int *i, double *t)
{
    double h = 2 * r / n, u = (x + r) / h - 0.5;
    if (!(u > 0)) u = 0; /* also catches NaN */
    if (u >= n - 1) {
        *i = n - 1, *t = 0;
        return;
    }
    int k = (int)u;
    *i = k, *t = u - k;
}

static inline void rv_grid_theta(double th, int n, int *k, double *t)
{
    double u = rv_wrap_2pi(th) * (n / RV_2PI);
    if (!(u >= 0)) u = 0;
    int q = (int)u;
    if (q >= n) q = n - 1, u = n - 1; /* rounding at the top of the period */
    *k = q, *t = u - q;
}

#endif
