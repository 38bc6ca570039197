/*
 * rivals_clip.h - motion clips: BVH files, root motion on the ground, loop
 * windows, turning variants, procedural clips and animation out.  Included by
 * rivals.h; do not include it directly.
 *
 * A clip is a skeleton (joints with offsets and channels, end sites) plus
 * frames of raw channel values, exactly as in a BVH file, plus a ground track:
 * one ground pose (x, y, phi) per frame in DESIGN's frames (metres, +x
 * forward, +y left, counter-clockwise).  The track is the root projected on
 * the ground, with the heading taken from the root's full rotation and
 * smoothed over a gait cycle, so that pelvis sway does not leak into a
 * segment's dtheta.  Frames are numbered from 0 in C.
 */
#ifndef RIVALS_CLIP_H
#define RIVALS_CLIP_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rv_clip rv_clip;

/* How the file's axes and units map to the ground (defaults fit CMU: Y up,
 * the T-pose facing +Z, 1 unit = 0.056444 m). */
typedef struct rv_clip_opts {
    int up;           /* axis 0 = X, 1 = Y, 2 = Z (default 1) */
    int up_sign;      /* +1 or -1 (default +1) */
    int forward;      /* the T-pose's facing axis (default 2) */
    int forward_sign; /* +1 or -1 (default +1) */
    double scale;     /* metres per file unit (default 0.056444) */
    double smooth;    /* heading smoothing window in seconds: < 0 = one gait
                         cycle, estimated (default), 0 = raw heading */
    int tpose;        /* synthetic T-pose in frame 0: -1 detect and skip
                         (default), 0 keep, 1 always skip */
    int smooth_path;  /* smooth the track's position over the same window
                         (default 0): for segments of a single step, whose
                         root shifts sideways from one foot to the other */
} rv_clip_opts;

void rv_clip_opts_init(rv_clip_opts *o);

/* Reads a BVH file (any channel order, CRLF or LF, any whitespace).  Errors
 * (RV_EIO, RV_EFORMAT with "file:line: expected ...", RV_ENOMEM) return NULL.
 * o may be NULL for the defaults. */
rv_clip *rv_clip_load(const char *path, const rv_clip_opts *o, rv_error *err);
/* The same from text in memory; name is used in messages. */
rv_clip *rv_clip_parse(const char *text, size_t len, const char *name, const rv_clip_opts *o,
                       rv_error *err);
/* Writes BVH text (malloc'ed, NUL-terminated, *len without the NUL).
 * decimals < 0: every value as the shortest text that reads back to the same
 * double; otherwise fixed decimals. */
char *rv_clip_write(const rv_clip *c, int decimals, size_t *len, rv_error *err);
/* Writes a BVH file atomically (a temporary file next to path, renamed). */
int rv_clip_save(const rv_clip *c, const char *path, int decimals, rv_error *err);

rv_clip *rv_clip_copy(const rv_clip *c, rv_error *err);
void rv_clip_free(rv_clip *c);

int rv_clip_frames(const rv_clip *c);
double rv_clip_frame_time(const rv_clip *c);
/* (frames - 1) * frame_time: the time from the first to the last frame. */
double rv_clip_duration(const rv_clip *c);
/* Joints (end sites excluded), in file order; joint 0 is the root. */
int rv_clip_joints(const rv_clip *c);
const char *rv_clip_joint_name(const rv_clip *c, int j);
int rv_clip_joint_parent(const rv_clip *c, int j);
/* The joint's channel count and its first column in a frame. */
int rv_clip_joint_channels(const rv_clip *c, int j, int *first);
/* Channels per frame and one frame's raw values. */
int rv_clip_channels(const rv_clip *c);
const double *rv_clip_frame(const rv_clip *c, int f);
/* 1 if a synthetic T-pose frame was skipped when the clip was read. */
int rv_clip_skipped_tpose(const rv_clip *c);
const rv_clip_opts *rv_clip_options(const rv_clip *c);

/* The ground track at frame f, and the raw root pose on the ground (root
 * projection, heading of R_root * forward) at frame f. */
rv_pose rv_clip_ground(const rv_clip *c, int f);
rv_pose rv_clip_root_raw(const rv_clip *c, int f);
/* The gait cycle in seconds that the heading is smoothed over: the lag in
 * [0.5, 2.5] s at which poses repeat best, 1 if nothing repeats clearly
 * (-1 with err set on failure). */
double rv_clip_gait_period(const rv_clip *c, rv_error *err);
/* The segment's displacement: the last frame's ground pose in the first's. */
rv_move rv_clip_deltas(const rv_clip *c);

/* Positions of every joint and end site (rv_clip_points of them) at frame f,
 * in metres in the frame's ground frame: x forward, y left, z up. */
int rv_clip_points(const rv_clip *c);
int rv_clip_positions(const rv_clip *c, int f, double *xyz, rv_error *err);
/* RMS distance in metres between the joint positions of a at frame fa and b
 * at frame fb, each in its own ground frame (the clips need the same
 * hierarchy).  Returns a negative number with err set on bad input. */
double rv_clip_pose_distance(const rv_clip *a, int fa, const rv_clip *b, int fb, rv_error *err);
/* The loop error of a segment: pose distance of its last and first frames. */
double rv_clip_loop_error(const rv_clip *c, rv_error *err);

/* Frames first..last (inclusive) as a new clip, ground track included. */
rv_clip *rv_clip_cut(const rv_clip *c, int first, int last, rv_error *err);
/* The clip played over a new duration (seconds) at about the same frame
 * rate (the frame time adjusted by at most half a frame over the clip so that
 * the duration is exact): positions interpolated linearly, rotations by
 * quaternion slerp, the first and last frames kept. */
rv_clip *rv_clip_retime(const rv_clip *c, double duration, rv_error *err);
/* The clip resampled to another frame time, same duration. */
rv_clip *rv_clip_resample(const rv_clip *c, double frame_time, rv_error *err);

/* Loop windows: [first, last] of about the given duration whose first and
 * last poses nearly match. */
typedef struct rv_cycle_opts {
    double duration;   /* seconds (default 1) */
    double tolerance;  /* window lengths within duration * (1 +- tolerance) (0.2) */
    double min_speed;  /* mean ground speed over the window, m/s (default 0.2) */
    double window;     /* seconds either side compared too, for velocity (0.05) */
    double separation; /* seconds between two windows' starts (default 0.25) */
    int first, last;   /* search inside these frames (default 0, frames - 1) */
} rv_cycle_opts;

typedef struct rv_cycle {
    int first, last;
    double error; /* pose distance of first and last, metres */
    double score; /* error with the frames around them (velocity), for ranking */
    rv_move move;
} rv_cycle;

void rv_cycle_opts_init(rv_cycle_opts *o);
/* Writes up to max windows into out, best first; *count = how many. */
int rv_clip_cycles(const rv_clip *c, const rv_cycle_opts *o, rv_cycle *out, int max, int *count,
                   rv_error *err);

/* Path editing: the same body motion on a root path bent so that the
 * segment's total heading change is `total` radians.  The added turn is spread
 * evenly over time and the ground path re-integrated; joint rotations (and the
 * root's sway about the path) stay as captured. */
rv_clip *rv_clip_turn(const rv_clip *c, double total, rv_error *err);

/* Procedural CMU-compatible 31-joint clips (for machines without captures). */
typedef enum rv_synth_style { RV_SYNTH_WALK = 0, RV_SYNTH_HOP, RV_SYNTH_MARCH } rv_synth_style;

typedef struct rv_synth_opts {
    rv_synth_style style;
    double speed;     /* m/s along the path (default 1.2) */
    double step_rate; /* steps (hops) per second (default 2 walk/march, 1 hop) */
    double turn;      /* total heading change over the clip, radians (0) */
    double duration;  /* seconds (default 1) */
    double fps;       /* frames per second (default 120) */
    int loop;         /* round step_rate so that whole gait cycles fit (1) */
} rv_synth_opts;

void rv_synth_opts_init(rv_synth_opts *o);
rv_clip *rv_clip_synth(const rv_synth_opts *o, rv_error *err);

/* Animation out: segments in time order, each placed so that its first
 * frame's ground pose is `start`.  Consecutive segments share their seam
 * frame (the last frame of one is dropped); every seam is blended over
 * `blend` seconds: the root stays on the placed track and the joint rotations
 * (and the root's offset from the track) ease from the previous segment's
 * last pose into the new segment's motion, as quaternions.  All segments need
 * the same hierarchy and frame rate (within 0.01 %); the output uses the
 * first's skeleton and frame rate. */
typedef struct rv_anim_segment {
    const rv_clip *clip;
    rv_pose start;
} rv_anim_segment;

typedef struct rv_anim_opts {
    double blend; /* seconds (default 0.2) */
} rv_anim_opts;

void rv_anim_opts_init(rv_anim_opts *o);
/* The whole animation as one clip; seg_first[i] (may be NULL) receives the
 * output frame where segment i starts. */
rv_clip *rv_anim_build(const rv_anim_segment *seg, int n, const rv_anim_opts *o, int *seg_first,
                       rv_error *err);
/* rv_anim_build then rv_clip_save with 6 decimals. */
int rv_anim_write(const char *path, const rv_anim_segment *seg, int n, const rv_anim_opts *o,
                  rv_error *err);

#ifdef __cplusplus
}
#endif

#endif
