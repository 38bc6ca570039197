/*
 * grid.c - the cell-centre pose grid and its trilinear interpolation
 * (DESIGN §1, "Grid" and "Interpolation"): clamped in x and y, periodic in
 * theta.  The 8 weights are the transition probabilities T(s, a, b, .).
 */
#include "rv_internal.h"
#include "rv_grid.h"

#include <limits.h>

int rv_grid_check(const rv_grid *g, rv_error *err)
{
    if (!(g->radius > 0) || !isfinite(g->radius))
        return rv_seterr(err, RV_EINVAL, "grid.radius must be a finite number > 0 (got %g)",
                         g->radius);
    if (g->nx < 2 || g->nx > RV_GRID_MAX_AXIS)
        return rv_seterr(err, RV_EINVAL, "grid.nx must be an integer in [2, %d] (got %d)",
                         RV_GRID_MAX_AXIS, g->nx);
    if (g->ny < 2 || g->ny > RV_GRID_MAX_AXIS)
        return rv_seterr(err, RV_EINVAL, "grid.ny must be an integer in [2, %d] (got %d)",
                         RV_GRID_MAX_AXIS, g->ny);
    if (g->ntheta < 1 || g->ntheta > RV_GRID_MAX_AXIS)
        return rv_seterr(err, RV_EINVAL, "grid.ntheta must be an integer in [1, %d] (got %d)",
                         RV_GRID_MAX_AXIS, g->ntheta);
    double cells = (double)g->nx * g->ny * g->ntheta;
    if (cells > (double)RV_GRID_MAX_CELLS)
        return rv_seterr(err, RV_ENOMEM,
                         "grid of %d x %d x %d = %.0f cells exceeds the limit of %ld cells", g->nx,
                         g->ny, g->ntheta, cells, (long)RV_GRID_MAX_CELLS);
    return RV_OK;
}

long rv_grid_cells(const rv_grid *g)
{
    return (long)g->nx * g->ny * g->ntheta;
}

long rv_grid_index(const rv_grid *g, int i, int j, int k)
{
    return ((long)k * g->ny + j) * g->nx + i;
}

rv_pose rv_grid_centre(const rv_grid *g, long cell)
{
    long i = cell % g->nx, j = (cell / g->nx) % g->ny, k = cell / ((long)g->nx * g->ny);
    double hx = 2 * g->radius / g->nx, hy = 2 * g->radius / g->ny, ht = RV_2PI / g->ntheta;
    rv_pose s = {-g->radius + ((double)i + 0.5) * hx, -g->radius + ((double)j + 0.5) * hy,
                 (double)k * ht};
    return s;
}

void rv_grid_locate(const rv_grid *g, rv_pose s, rv_gridloc *loc)
{
    rv_grid_axis(s.x, g->radius, g->nx, &loc->i, &loc->tx);
    rv_grid_axis(s.y, g->radius, g->ny, &loc->j, &loc->ty);
    rv_grid_theta(s.th, g->ntheta, &loc->k, &loc->tt);
}

void rv_grid_weights(const rv_grid *g, rv_pose s, long idx[8], double w[8])
{
    rv_gridloc L;
    rv_grid_locate(g, s, &L);
    int i1 = L.i + 1 < g->nx ? L.i + 1 : L.i, j1 = L.j + 1 < g->ny ? L.j + 1 : L.j;
    int k1 = L.k + 1 < g->ntheta ? L.k + 1 : 0;
    for (int c = 0; c < 8; c++) {
        int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
        idx[c] = rv_grid_index(g, di ? i1 : L.i, dj ? j1 : L.j, dk ? k1 : L.k);
        w[c] = (di ? L.tx : 1 - L.tx) * (dj ? L.ty : 1 - L.ty) * (dk ? L.tt : 1 - L.tt);
    }
}

double rv_grid_interp(const rv_grid *g, const double *V, rv_pose s)
{
    long idx[8];
    double w[8], v = 0;
    rv_grid_weights(g, s, idx, w);
    for (int c = 0; c < 8; c++)
        if (w[c] != 0) v += w[c] * V[idx[c]];
    return v;
}
