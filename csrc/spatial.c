/*
 * spatial.c - the uniform grid of rv_spatial.h: a counting sort of points
 * into square cells over their bounding box, disk queries over the cells a
 * disk overlaps, and nearest-point search in growing rings of cells.
 */
#include "rv_spatial.h"

#include <float.h>
#include <string.h>

void rv_spatial_init(rv_spatial *sp)
{
    memset(sp, 0, sizeof *sp);
}

void rv_spatial_clear(rv_spatial *sp)
{
    free(sp->start);
    free(sp->ids);
    free(sp->px);
    free(sp->py);
    free(sp->cell);
    rv_spatial_init(sp);
}

static int reserve(rv_spatial *sp, size_t items, size_t cells, rv_error *err)
{
    if (items > sp->cap_items) {
        size_t cap = items < 64 ? 64 : items + items / 2;
        int *ids = realloc(sp->ids, cap * sizeof *ids);
        if (ids) sp->ids = ids;
        double *px = ids ? realloc(sp->px, cap * sizeof *px) : NULL;
        if (px) sp->px = px;
        double *py = px ? realloc(sp->py, cap * sizeof *py) : NULL;
        if (py) sp->py = py;
        int *cell = py ? realloc(sp->cell, cap * sizeof *cell) : NULL;
        if (cell) sp->cell = cell;
        if (!cell) return rv_seterr(err, RV_ENOMEM, "out of memory indexing %zu points", items);
        sp->cap_items = cap;
    }
    if (cells + 1 > sp->cap_cells) {
        size_t cap = cells + 1 + cells / 2;
        int *start = realloc(sp->start, cap * sizeof *start);
        if (!start) return rv_seterr(err, RV_ENOMEM, "out of memory for %zu grid cells", cells);
        sp->start = start;
        sp->cap_cells = cap;
    }
    return RV_OK;
}

int rv_spatial_build(rv_spatial *sp, int n, const int *ids, const double *x, const double *y,
                     double h, rv_error *err)
{
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    for (int k = 0; k < n; k++) {
        if (k == 0 || x[k] < x0) x0 = x[k];
        if (k == 0 || y[k] < y0) y0 = y[k];
        if (k == 0 || x[k] > x1) x1 = x[k];
        if (k == 0 || y[k] > y1) y1 = y[k];
    }
    /* At most about 2 cells per point (and at least one cell): memory and
     * build time stay O(n) however far the points spread. */
    double maxcells = 2.0 * n + 4, w = x1 - x0, ht = y1 - y0;
    if (!(h > 0) || !isfinite(h)) h = 1;
    while ((floor(w / h) + 1) * (floor(ht / h) + 1) > maxcells) h *= 1.5;
    int nx = (int)floor(w / h) + 1, ny = (int)floor(ht / h) + 1;
    int rc = reserve(sp, (size_t)n, (size_t)nx * (size_t)ny, err);
    if (rc) return rc;
    sp->x0 = x0, sp->y0 = y0, sp->h = h, sp->nx = nx, sp->ny = ny, sp->n = n;
    int ncell = nx * ny;
    memset(sp->start, 0, (size_t)(ncell + 1) * sizeof *sp->start);
    for (int k = 0; k < n; k++) {
        int i = (int)((x[k] - x0) / h), j = (int)((y[k] - y0) / h);
        if (i >= nx) i = nx - 1;
        if (j >= ny) j = ny - 1;
        sp->cell[k] = j * nx + i;
        sp->start[sp->cell[k] + 1]++;
    }
    for (int c = 0; c < ncell; c++) sp->start[c + 1] += sp->start[c];
    /* Stable placement keeps each cell in input order; callers pass ids in
     * increasing order, so cells are sorted by id. */
    for (int k = 0; k < n; k++) {
        int c = sp->cell[k], at = sp->start[c]++;
        sp->ids[at] = ids[k], sp->px[at] = x[k], sp->py[at] = y[k];
    }
    for (int c = ncell; c > 0; c--) sp->start[c] = sp->start[c - 1];
    sp->start[0] = 0;
    return RV_OK;
}

static int clampi(double v, int lo, int hi)
{
    if (!(v > lo)) return lo;
    if (v > hi) return hi;
    return (int)v;
}

int rv_spatial_within(const rv_spatial *sp, double x, double y, double r, int *out)
{
    if (sp->n == 0 || !(r >= 0)) return 0;
    double gx0 = (x - r - sp->x0) / sp->h, gx1 = (x + r - sp->x0) / sp->h;
    double gy0 = (y - r - sp->y0) / sp->h, gy1 = (y + r - sp->y0) / sp->h;
    if (gx1 < 0 || gy1 < 0 || gx0 >= sp->nx || gy0 >= sp->ny) return 0;
    int i0 = clampi(floor(gx0), 0, sp->nx - 1), i1 = clampi(floor(gx1), 0, sp->nx - 1);
    int j0 = clampi(floor(gy0), 0, sp->ny - 1), j1 = clampi(floor(gy1), 0, sp->ny - 1);
    int m = 0;
    double r2 = r * r;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++) {
            int c = j * sp->nx + i;
            for (int k = sp->start[c]; k < sp->start[c + 1]; k++) {
                double dx = sp->px[k] - x, dy = sp->py[k] - y;
                if (dx * dx + dy * dy <= r2) out[m++] = sp->ids[k];
            }
        }
    /* insertion sort: the lists are short */
    for (int a = 1; a < m; a++) {
        int v = out[a], b = a - 1;
        while (b >= 0 && out[b] > v) out[b + 1] = out[b], b--;
        out[b + 1] = v;
    }
    return m;
}

static void scan_cell(const rv_spatial *sp, int c, double x, double y, int *best, double *bd2)
{
    for (int k = sp->start[c]; k < sp->start[c + 1]; k++) {
        double dx = sp->px[k] - x, dy = sp->py[k] - y, d2 = dx * dx + dy * dy;
        if (d2 < *bd2 || (d2 == *bd2 && sp->ids[k] < *best)) *bd2 = d2, *best = sp->ids[k];
    }
}

int rv_spatial_nearest(const rv_spatial *sp, double x, double y, double *dist)
{
    int best = -1;
    double bd2 = DBL_MAX;
    if (sp->n == 0) {
        if (dist) *dist = INFINITY;
        return -1;
    }
    /* query cell coordinates (may lie outside the grid) */
    double gx = floor((x - sp->x0) / sp->h), gy = floor((y - sp->y0) / sp->h);
    if (!isfinite(gx) || !isfinite(gy) || fabs(gx) > 1e6 || fabs(gy) > 1e6) {
        for (int c = 0; c < sp->nx * sp->ny; c++) scan_cell(sp, c, x, y, &best, &bd2);
    } else {
        long ci = (long)gx, cj = (long)gy;
        /* the first ring that touches the grid */
        long di = ci < 0 ? -ci : (ci >= sp->nx ? ci - sp->nx + 1 : 0);
        long dj = cj < 0 ? -cj : (cj >= sp->ny ? cj - sp->ny + 1 : 0);
        long k0 = di > dj ? di : dj;
        long kmax = k0 + sp->nx + sp->ny;
        for (long k = k0; k <= kmax; k++) {
            /* every point in ring k and beyond is at least (k - 1) h away */
            double gap = ((double)k - 1) * sp->h;
            if (best >= 0 && k >= 1 && bd2 < gap * gap) break;
            for (long j = cj - k; j <= cj + k; j++) {
                if (j < 0 || j >= sp->ny) continue;
                int edge = (j == cj - k || j == cj + k);
                for (long i = ci - k; i <= ci + k; i += (edge || k == 0) ? 1 : 2 * k) {
                    if (i < 0 || i >= sp->nx) continue;
                    scan_cell(sp, (int)(j * sp->nx + i), x, y, &best, &bd2);
                }
            }
        }
    }
    if (dist) *dist = sqrt(bd2);
    return best;
}
