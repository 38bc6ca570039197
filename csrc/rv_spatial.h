/*
 * rv_spatial.h - a uniform grid over points on the ground, rebuilt whenever
 * the points move (a counting sort, O(n)), so that a scene with thousands of
 * characters finds the opponents within a radius, or the nearest one, by
 * looking at a few cells instead of every character.
 */
#ifndef RV_SPATIAL_H
#define RV_SPATIAL_H

#include "rv_internal.h"

typedef struct rv_spatial {
    double x0, y0, h; /* cell (i, j) covers [x0 + i h, x0 + (i+1) h) x ... */
    int nx, ny, n;
    int *start;      /* nx*ny + 1 offsets into the sorted items */
    int *ids;        /* item ids, sorted by cell, then by id */
    double *px, *py; /* their positions, in the same order */
    int *cell;       /* scratch: each input point's cell */
    size_t cap_items, cap_cells;
} rv_spatial;

void rv_spatial_init(rv_spatial *sp);
void rv_spatial_clear(rv_spatial *sp);
/* Indexes n points (ids[k], at x[k], y[k]) with cells of at least h metres
 * (larger if the points spread far, to bound the number of cells). */
int rv_spatial_build(rv_spatial *sp, int n, const int *ids, const double *x, const double *y,
                     double h, rv_error *err);
/* Writes the ids of the points within distance r of (x, y) (inclusive) to
 * out (room for sp->n) in increasing id order; returns how many. */
int rv_spatial_within(const rv_spatial *sp, double x, double y, double r, int *out);
/* The id of the point nearest to (x, y) (ties: the lowest id), -1 if empty;
 * *dist receives its distance. */
int rv_spatial_nearest(const rv_spatial *sp, double x, double y, double *dist);

#endif
