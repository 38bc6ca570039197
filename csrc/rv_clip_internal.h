/*
 * rv_clip_internal.h - what the clip files share (bvh.c, clip.c, clip_edit.c,
 * clip_synth.c, anim.c): the clip object, channel kinds, and the small
 * rotation algebra (3x3 matrices, quaternions, Euler angles in any channel
 * order) that moving BVH data around needs.
 */
#ifndef RV_CLIP_INTERNAL_H
#define RV_CLIP_INTERNAL_H

#include "rv_internal.h"

enum { RV_CH_XPOS = 0, RV_CH_YPOS, RV_CH_ZPOS, RV_CH_XROT, RV_CH_YROT, RV_CH_ZROT };
#define RV_CH_ISROT(c) ((c) >= RV_CH_XROT)
#define RV_CH_AXIS(c) ((c) % 3)
#define RV_DEG (RV_PI / 180.0)

/* One node of the hierarchy: a joint or an end site, in file (depth-first)
 * order, so a parent always comes before its children. */
typedef struct rv_node {
    char *name; /* end sites: NULL */
    int parent; /* node index, -1 for the root */
    int joint;  /* joint index, -1 for end sites */
    double offset[3];
    int nchan;
    unsigned char chan[6];
    int col;        /* first column of its channels in a frame */
    int rot3[3];    /* columns of three distinct rotation channels in order, or -1 */
    int rotaxes[3]; /* their axes (0 = X, 1 = Y, 2 = Z) */
    int pos[3];     /* column of the X/Y/Z position channel, or -1 */
    int has_chan;   /* a CHANNELS line was read (reader only) */
} rv_node;

struct rv_clip {
    int nnodes, njoints, nchan, nframes;
    rv_node *nodes;
    int *joint_node; /* joint index -> node index */
    double frame_time;
    double *data;   /* nframes * nchan raw channel values */
    rv_pose *track; /* ground track, phi unwrapped (continuous) */
    rv_clip_opts opts;
    int tpose_skipped;
};

/* Allocates an empty clip with the skeleton of src (names copied) and room
 * for nframes frames; src may be NULL (then nnodes nodes, zeroed). */
rv_clip *rv_clip_alloc_like(const rv_clip *src, int nframes, rv_error *err);
/* After reading: skips a synthetic T-pose (per opts.tpose), checks the
 * skeleton and computes the ground track. */
int rv_clip_prepare(rv_clip *c, rv_error *err);
/* Fills node->rot3 / rotaxes / pos from its channels. */
void rv_node_index(rv_node *n);
/* Ground track from the root motion (heading from the full rotation,
 * smoothed per opts.smooth). */
int rv_clip_compute_track(rv_clip *c, rv_error *err);
/* 1 if a and b have the same hierarchy (names, parents, channels). */
int rv_clip_same_skeleton(const rv_clip *a, const rv_clip *b, char *why, size_t len);

/* ---------------------------------------------------------------- algebra */

typedef struct {
    double m[3][3];
} rv_m3;
typedef struct {
    double w, x, y, z;
} rv_quat;

rv_m3 rv_m3_identity(void);
rv_m3 rv_m3_mul(rv_m3 a, rv_m3 b);
rv_m3 rv_m3_transpose(rv_m3 a);
void rv_m3_apply(const rv_m3 *a, const double v[3], double out[3]);
/* Rotation by angle (radians) about axis 0/1/2. */
rv_m3 rv_m3_axis(int axis, double angle);
/* Rotation about a unit vector. */
rv_m3 rv_m3_about(const double u[3], double angle);
rv_quat rv_quat_from_m3(rv_m3 r);
rv_m3 rv_m3_from_quat(rv_quat q);
rv_quat rv_quat_mul(rv_quat a, rv_quat b);
rv_quat rv_quat_conj(rv_quat q);
rv_quat rv_quat_slerp(rv_quat a, rv_quat b, double t);
/* Angle of the rotation from a to b, radians in [0, pi]. */
double rv_quat_angle(rv_quat a, rv_quat b);

/* The node's local rotation from frame values (all its rotation channels,
 * in channel order: R = R_c1 R_c2 ...). */
rv_m3 rv_node_rotation(const rv_node *n, const double *frame);
/* Writes r into the node's three rotation channels (degrees), choosing the
 * Euler solution nearest to ref[] (the node's current values, degrees).
 * The node must have rot3. */
void rv_node_set_rotation(const rv_node *n, rv_m3 r, const double *ref, double *frame);

/* Ground mapping of a file-space vector (unscaled): components along forward,
 * left and up. */
void rv_clip_axes(const rv_clip_opts *o, double F[3], double L[3], double U[3]);

/* Root world position (file units) and rotation at a frame. */
void rv_clip_root_world(const rv_clip *c, const double *frame, double p[3], rv_m3 *R);
/* Heading of a root rotation (radians) given the axes; prev if degenerate. */
double rv_heading_of(const rv_m3 *R, const double F[3], const double L[3], double prev);

/* The root needs position channels on all axes and three distinct rotation
 * channels to be moved on the ground (turning, placing). */
int rv_clip_check_root(const rv_clip *c, const char *what, rv_error *err);
/* The root of a frame relative to ground frame g: offset (forward, left, up;
 * metres) and rotation with g's heading taken out. */
void rv_root_relative(const rv_clip *c, const double *row, rv_pose g, double off[3], rv_m3 *Rrel);
/* Sets the root channels of row from a pose relative to g (the inverse of
 * rv_root_relative); Euler angles nearest to ref's root values. */
void rv_root_set_relative(const rv_clip *c, double *row, rv_pose g, const double off[3], rv_m3 Rrel,
                          const double *ref);

#endif
