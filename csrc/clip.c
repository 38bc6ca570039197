/*
 * clip.c - the clip object: its skeleton and frames, forward kinematics, the
 * ground track (root motion on the ground in DESIGN's frames), segment
 * deltas, the pose distance, cutting, retiming and resampling, loop windows,
 * and the rotation algebra the clip files share.
 *
 * Ground frames: with U the up axis, F the T-pose's facing axis and L = U x F
 * (the character's left), a file point p maps to (p.F, p.L, p.U) * scale, so
 * +x is forward, +y left and angles are counter-clockwise seen from above.
 * The heading of a frame is that of R_root * F projected on the ground (never
 * one Euler channel), unwrapped along the clip and smoothed by a moving
 * average one gait cycle long: the pelvis yaws +-5..15 degrees per step, and
 * a one-cycle average removes that wobble and its harmonics exactly while
 * keeping the heading's trend (a turn's start and end round off over half a
 * cycle; a second pass would be more forgiving of a wrong cycle length but
 * blur turns twice as much).  The track's position is the root's own unless
 * opts.smooth_path asks for the same smoothing.
 */
#include "rv_clip_internal.h"

#include <stdio.h>
#include <string.h>

void rv_clip_opts_init(rv_clip_opts *o)
{
    o->up = 1;
    o->up_sign = 1;
    o->forward = 2;
    o->forward_sign = 1;
    o->scale = 0.056444;
    o->smooth = -1;
    o->tpose = -1;
    o->smooth_path = 0;
}

/* ---------------------------------------------------------------- algebra */

rv_m3 rv_m3_identity(void)
{
    rv_m3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    return r;
}

rv_m3 rv_m3_mul(rv_m3 a, rv_m3 b)
{
    rv_m3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}

rv_m3 rv_m3_transpose(rv_m3 a)
{
    rv_m3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r.m[i][j] = a.m[j][i];
    return r;
}

void rv_m3_apply(const rv_m3 *a, const double v[3], double out[3])
{
    double x = v[0], y = v[1], z = v[2];
    for (int i = 0; i < 3; i++) out[i] = a->m[i][0] * x + a->m[i][1] * y + a->m[i][2] * z;
}

rv_m3 rv_m3_axis(int axis, double angle)
{
    rv_m3 r = rv_m3_identity();
    double c = cos(angle), s = sin(angle);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    r.m[i][i] = c, r.m[i][j] = -s;
    r.m[j][i] = s, r.m[j][j] = c;
    return r;
}

rv_m3 rv_m3_about(const double u[3], double angle)
{
    double c = cos(angle), s = sin(angle), t = 1 - c;
    double x = u[0], y = u[1], z = u[2];
    rv_m3 r = {{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
                {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
                {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
    return r;
}

rv_quat rv_quat_from_m3(rv_m3 r)
{
    rv_quat q;
    double(*m)[3] = r.m, tr = m[0][0] + m[1][1] + m[2][2];
    if (tr > 0) {
        double s = sqrt(tr + 1.0) * 2;
        q.w = 0.25 * s;
        q.x = (m[2][1] - m[1][2]) / s;
        q.y = (m[0][2] - m[2][0]) / s;
        q.z = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        double s = sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
        q.w = (m[2][1] - m[1][2]) / s;
        q.x = 0.25 * s;
        q.y = (m[0][1] + m[1][0]) / s;
        q.z = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        double s = sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
        q.w = (m[0][2] - m[2][0]) / s;
        q.x = (m[0][1] + m[1][0]) / s;
        q.y = 0.25 * s;
        q.z = (m[1][2] + m[2][1]) / s;
    } else {
        double s = sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
        q.w = (m[1][0] - m[0][1]) / s;
        q.x = (m[0][2] + m[2][0]) / s;
        q.y = (m[1][2] + m[2][1]) / s;
        q.z = 0.25 * s;
    }
    double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    q.w /= n, q.x /= n, q.y /= n, q.z /= n;
    return q;
}

rv_m3 rv_m3_from_quat(rv_quat q)
{
    double w = q.w, x = q.x, y = q.y, z = q.z;
    rv_m3 r = {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
    return r;
}

rv_quat rv_quat_mul(rv_quat a, rv_quat b)
{
    rv_quat r = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                 a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                 a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                 a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
    return r;
}

rv_quat rv_quat_conj(rv_quat q)
{
    rv_quat r = {q.w, -q.x, -q.y, -q.z};
    return r;
}

rv_quat rv_quat_slerp(rv_quat a, rv_quat b, double t)
{
    double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
    if (d < 0) d = -d, b.w = -b.w, b.x = -b.x, b.y = -b.y, b.z = -b.z;
    double ka, kb;
    if (d > 0.9995) {
        ka = 1 - t, kb = t; /* nearly equal: lerp, normalized below */
    } else {
        double th = acos(d), s = sin(th);
        ka = sin((1 - t) * th) / s, kb = sin(t * th) / s;
    }
    rv_quat r = {ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y,
                 ka * a.z + kb * b.z};
    double n = sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
    r.w /= n, r.x /= n, r.y /= n, r.z /= n;
    return r;
}

double rv_quat_angle(rv_quat a, rv_quat b)
{
    double d = fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
    if (d > 1) d = 1;
    return 2 * acos(d);
}

rv_m3 rv_node_rotation(const rv_node *n, const double *frame)
{
    rv_m3 r = rv_m3_identity();
    int any = 0;
    for (int k = 0; k < n->nchan; k++) {
        int ch = n->chan[k];
        if (!RV_CH_ISROT(ch)) continue;
        rv_m3 a = rv_m3_axis(RV_CH_AXIS(ch), frame[n->col + k] * RV_DEG);
        r = any ? rv_m3_mul(r, a) : a;
        any = 1;
    }
    return r;
}

/* The angle nearest to ref among a + 360 k (degrees). */
static double near_deg(double a, double ref)
{
    return a + 360.0 * nearbyint((ref - a) / 360.0);
}

void rv_node_set_rotation(const rv_node *n, rv_m3 r, const double *ref, double *frame)
{
    int i = n->rotaxes[0], j = n->rotaxes[1], k = n->rotaxes[2];
    double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0; /* even permutation of XYZ */
    double(*m)[3] = r.m, sb = s * m[i][k], a, b, g;
    double r0 = ref[0], r1 = ref[1], r2 = ref[2];
    if (sb > 1) sb = 1;
    if (sb < -1) sb = -1;
    b = asin(sb);
    if (fabs(sb) < 1 - 1e-12) {
        a = atan2(-s * m[j][k], m[k][k]);
        g = atan2(-s * m[i][j], m[i][i]);
    } else {
        /* gimbal lock: keep the reference's last angle, solve the first */
        g = r2 * RV_DEG;
        rv_m3 mm = rv_m3_mul(r, rv_m3_axis(k, -g));
        a = atan2(s * mm.m[k][j], mm.m[j][j]);
    }
    double A[2][3] = {{a / RV_DEG, b / RV_DEG, g / RV_DEG},
                      {a / RV_DEG + 180, 180 - b / RV_DEG, g / RV_DEG + 180}};
    double best = INFINITY;
    int pick = 0;
    for (int q = 0; q < 2; q++) {
        A[q][0] = near_deg(A[q][0], r0);
        A[q][1] = near_deg(A[q][1], r1);
        A[q][2] = near_deg(A[q][2], r2);
        double d = (A[q][0] - r0) * (A[q][0] - r0) + (A[q][1] - r1) * (A[q][1] - r1) +
                   (A[q][2] - r2) * (A[q][2] - r2);
        if (d < best) best = d, pick = q;
    }
    for (int q = 0; q < 3; q++) frame[n->rot3[q]] = A[pick][q];
}

void rv_node_index(rv_node *n)
{
    int nrot = 0, cols[6], axes[6];
    for (int q = 0; q < 3; q++) n->pos[q] = -1, n->rot3[q] = -1, n->rotaxes[q] = -1;
    for (int k = 0; k < n->nchan; k++) {
        int ch = n->chan[k];
        if (RV_CH_ISROT(ch))
            cols[nrot] = n->col + k, axes[nrot] = RV_CH_AXIS(ch), nrot++;
        else
            n->pos[RV_CH_AXIS(ch)] = n->col + k;
    }
    if (nrot == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2])
        for (int q = 0; q < 3; q++) n->rot3[q] = cols[q], n->rotaxes[q] = axes[q];
}

/* --------------------------------------------------------- the object */

void rv_clip_free(rv_clip *c)
{
    if (!c) return;
    for (int i = 0; i < c->nnodes; i++) free(c->nodes[i].name);
    free(c->nodes);
    free(c->joint_node);
    free(c->data);
    free(c->track);
    free(c);
}

rv_clip *rv_clip_alloc_like(const rv_clip *src, int nframes, rv_error *err)
{
    rv_clip *c = calloc(1, sizeof *c);
    size_t cells;
    if (!c) goto oom;
    if (src) {
        c->nnodes = src->nnodes, c->njoints = src->njoints, c->nchan = src->nchan;
        c->frame_time = src->frame_time;
        c->opts = src->opts;
        c->tpose_skipped = src->tpose_skipped;
        c->nodes = calloc((size_t)(c->nnodes ? c->nnodes : 1), sizeof *c->nodes);
        c->joint_node = malloc((size_t)(c->njoints ? c->njoints : 1) * sizeof *c->joint_node);
        if (!c->nodes || !c->joint_node) goto oom;
        for (int i = 0; i < c->nnodes; i++) {
            c->nodes[i] = src->nodes[i];
            c->nodes[i].name = NULL;
            if (src->nodes[i].name) {
                size_t n = strlen(src->nodes[i].name) + 1;
                if (!(c->nodes[i].name = malloc(n))) goto oom;
                memcpy(c->nodes[i].name, src->nodes[i].name, n);
            }
        }
        memcpy(c->joint_node, src->joint_node, (size_t)c->njoints * sizeof *c->joint_node);
    } else
        rv_clip_opts_init(&c->opts);
    c->nframes = nframes;
    if (!rv_mul_size((size_t)nframes, (size_t)(c->nchan ? c->nchan : 1), &cells)) goto oom;
    c->data = calloc(cells ? cells : 1, sizeof *c->data);
    c->track = calloc((size_t)(nframes ? nframes : 1), sizeof *c->track);
    if (!c->data || !c->track) goto oom;
    return c;
oom:
    rv_clip_free(c);
    rv_seterr(err, RV_ENOMEM, "out of memory for a clip of %d frames", nframes);
    return NULL;
}

rv_clip *rv_clip_copy(const rv_clip *c, rv_error *err)
{
    if (!c) {
        rv_seterr(err, RV_EINVAL, "rv_clip_copy: no clip");
        return NULL;
    }
    return rv_clip_cut(c, 0, c->nframes - 1, err);
}

int rv_clip_frames(const rv_clip *c)
{
    return c->nframes;
}
double rv_clip_frame_time(const rv_clip *c)
{
    return c->frame_time;
}
double rv_clip_duration(const rv_clip *c)
{
    return (c->nframes - 1) * c->frame_time;
}
int rv_clip_joints(const rv_clip *c)
{
    return c->njoints;
}
int rv_clip_channels(const rv_clip *c)
{
    return c->nchan;
}
int rv_clip_points(const rv_clip *c)
{
    return c->nnodes;
}
int rv_clip_skipped_tpose(const rv_clip *c)
{
    return c->tpose_skipped;
}
const rv_clip_opts *rv_clip_options(const rv_clip *c)
{
    return &c->opts;
}

const char *rv_clip_joint_name(const rv_clip *c, int j)
{
    return j >= 0 && j < c->njoints ? c->nodes[c->joint_node[j]].name : NULL;
}

int rv_clip_joint_parent(const rv_clip *c, int j)
{
    if (j < 0 || j >= c->njoints) return -1;
    int p = c->nodes[c->joint_node[j]].parent;
    return p < 0 ? -1 : c->nodes[p].joint;
}

int rv_clip_joint_channels(const rv_clip *c, int j, int *first)
{
    if (j < 0 || j >= c->njoints) return -1;
    const rv_node *n = &c->nodes[c->joint_node[j]];
    if (first) *first = n->col;
    return n->nchan;
}

const double *rv_clip_frame(const rv_clip *c, int f)
{
    return f >= 0 && f < c->nframes ? c->data + (size_t)f * (size_t)c->nchan : NULL;
}

int rv_clip_same_skeleton(const rv_clip *a, const rv_clip *b, char *why, size_t len)
{
    if (a->nnodes != b->nnodes || a->nchan != b->nchan) {
        snprintf(why, len, "%d joints and end sites with %d channels vs %d with %d", a->nnodes,
                 a->nchan, b->nnodes, b->nchan);
        return 0;
    }
    for (int i = 0; i < a->nnodes; i++) {
        const rv_node *p = &a->nodes[i], *q = &b->nodes[i];
        int names = (!p->name && !q->name) || (p->name && q->name && !strcmp(p->name, q->name));
        if (!names || p->parent != q->parent || p->nchan != q->nchan ||
            memcmp(p->chan, q->chan, (size_t)p->nchan)) {
            snprintf(why, len, "node %d differs ('%s' vs '%s')", i + 1,
                     p->name ? p->name : "End Site", q->name ? q->name : "End Site");
            return 0;
        }
    }
    return 1;
}

/* ------------------------------------------------------------ kinematics */

void rv_clip_axes(const rv_clip_opts *o, double F[3], double L[3], double U[3])
{
    for (int k = 0; k < 3; k++) F[k] = L[k] = U[k] = 0;
    U[o->up] = o->up_sign;
    F[o->forward] = o->forward_sign;
    L[0] = U[1] * F[2] - U[2] * F[1];
    L[1] = U[2] * F[0] - U[0] * F[2];
    L[2] = U[0] * F[1] - U[1] * F[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void rv_clip_root_world(const rv_clip *c, const double *frame, double p[3], rv_m3 *R)
{
    const rv_node *n = &c->nodes[0];
    for (int k = 0; k < 3; k++) p[k] = n->offset[k] + (n->pos[k] >= 0 ? frame[n->pos[k]] : 0);
    *R = rv_node_rotation(n, frame);
}

double rv_heading_of(const rv_m3 *R, const double F[3], const double L[3], double prev)
{
    double f[3];
    rv_m3_apply(R, F, f);
    double gx = dot3(f, F), gy = dot3(f, L);
    if (gx * gx + gy * gy < 1e-12) return prev; /* facing straight up or down */
    return atan2(gy, gx);
}

/* World positions (file units) of every node at one frame. */
static void fk(const rv_clip *c, const double *frame, double (*pw)[3], rv_m3 *Rw)
{
    for (int i = 0; i < c->nnodes; i++) {
        const rv_node *n = &c->nodes[i];
        double t[3];
        for (int k = 0; k < 3; k++) t[k] = n->offset[k] + (n->pos[k] >= 0 ? frame[n->pos[k]] : 0);
        rv_m3 Rl = rv_node_rotation(n, frame);
        if (n->parent < 0) {
            memcpy(pw[i], t, sizeof pw[i]);
            Rw[i] = Rl;
        } else {
            double u[3];
            rv_m3_apply(&Rw[n->parent], t, u);
            for (int k = 0; k < 3; k++) pw[i][k] = pw[n->parent][k] + u[k];
            Rw[i] = rv_m3_mul(Rw[n->parent], Rl);
        }
    }
}

/* Points of frame f in the ground frame g (metres, x forward, y left, z up),
 * using workspace pw / Rw of nnodes entries. */
static void local_points(const rv_clip *c, int f, rv_pose g, double (*pw)[3], rv_m3 *Rw,
                         double *out)
{
    double F[3], L[3], U[3], s = c->opts.scale;
    rv_clip_axes(&c->opts, F, L, U);
    fk(c, c->data + (size_t)f * (size_t)c->nchan, pw, Rw);
    double cs = cos(g.th), sn = sin(g.th);
    for (int i = 0; i < c->nnodes; i++) {
        double dx = dot3(pw[i], F) * s - g.x, dy = dot3(pw[i], L) * s - g.y;
        out[3 * i] = cs * dx + sn * dy;
        out[3 * i + 1] = -sn * dx + cs * dy;
        out[3 * i + 2] = dot3(pw[i], U) * s;
    }
}

rv_pose rv_clip_root_raw(const rv_clip *c, int f)
{
    rv_pose r = {0, 0, 0};
    if (f < 0 || f >= c->nframes) return r;
    double F[3], L[3], U[3], p[3];
    rv_m3 R;
    rv_clip_axes(&c->opts, F, L, U);
    rv_clip_root_world(c, c->data + (size_t)f * (size_t)c->nchan, p, &R);
    r.x = dot3(p, F) * c->opts.scale;
    r.y = dot3(p, L) * c->opts.scale;
    r.th = rv_heading_of(&R, F, L, 0);
    return r;
}

rv_pose rv_clip_ground(const rv_clip *c, int f)
{
    rv_pose r = {0, 0, 0};
    if (f < 0 || f >= c->nframes) return r;
    return c->track[f];
}

rv_move rv_clip_deltas(const rv_clip *c)
{
    rv_pose a = c->track[0], b = c->track[c->nframes - 1];
    rv_move m = rv_pose_between(a, b);
    m.dth = b.th - a.th; /* the whole turn, not wrapped */
    return m;
}

/* All points of all frames in their own ground frames (nframes * nnodes * 3),
 * or in the raw root frames if raw. */
static double *all_points(const rv_clip *c, int f0, int f1, int raw, rv_error *err)
{
    size_t per = (size_t)c->nnodes * 3, n;
    double *out = NULL;
    double(*pw)[3] = malloc((size_t)c->nnodes * sizeof *pw);
    rv_m3 *Rw = malloc((size_t)c->nnodes * sizeof *Rw);
    if (pw && Rw && rv_mul_size(per, (size_t)(f1 - f0 + 1), &n)) out = malloc(n * sizeof *out);
    if (out)
        for (int f = f0; f <= f1; f++)
            local_points(c, f, raw ? rv_clip_root_raw(c, f) : c->track[f], pw, Rw,
                         out + (size_t)(f - f0) * per);
    free(pw);
    free(Rw);
    if (!out) rv_seterr(err, RV_ENOMEM, "out of memory for the joint positions");
    return out;
}

int rv_clip_positions(const rv_clip *c, int f, double *xyz, rv_error *err)
{
    if (f < 0 || f >= c->nframes)
        return rv_seterr(err, RV_EINVAL, "frame %d is outside the clip (0..%d)", f, c->nframes - 1);
    double(*pw)[3] = malloc((size_t)c->nnodes * sizeof *pw);
    rv_m3 *Rw = malloc((size_t)c->nnodes * sizeof *Rw);
    if (!pw || !Rw) {
        free(pw), free(Rw);
        return rv_seterr(err, RV_ENOMEM, "out of memory");
    }
    local_points(c, f, c->track[f], pw, Rw, xyz);
    free(pw), free(Rw);
    return RV_OK;
}

static double rms(const double *a, const double *b, int npts)
{
    double s = 0;
    for (int i = 0; i < 3 * npts; i++) s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s / (npts > 0 ? npts : 1));
}

double rv_clip_pose_distance(const rv_clip *a, int fa, const rv_clip *b, int fb, rv_error *err)
{
    char why[160];
    if (!rv_clip_same_skeleton(a, b, why, sizeof why)) {
        rv_seterr(err, RV_EINVAL, "pose distance: the clips have different skeletons: %s", why);
        return -1;
    }
    if (fa < 0 || fa >= a->nframes || fb < 0 || fb >= b->nframes) {
        rv_seterr(err, RV_EINVAL, "pose distance: frame outside the clip");
        return -1;
    }
    size_t per = (size_t)a->nnodes * 3;
    double *pa = malloc(2 * per * sizeof *pa);
    if (!pa) {
        rv_seterr(err, RV_ENOMEM, "out of memory");
        return -1;
    }
    rv_clip_positions(a, fa, pa, NULL);
    rv_clip_positions(b, fb, pa + per, NULL);
    double d = rms(pa, pa + per, a->nnodes);
    free(pa);
    return d;
}

double rv_clip_loop_error(const rv_clip *c, rv_error *err)
{
    return rv_clip_pose_distance(c, c->nframes - 1, c, 0, err);
}

/* ------------------------------------------------------------ the track */

/* A centred moving average of half-width hw (shrinking at the ends so that a
 * linear trend is kept exactly). */
static int smooth_box(double *v, int n, int hw, rv_error *err)
{
    if (hw < 1 || n < 3) return RV_OK;
    double *pre = malloc((size_t)(n + 1) * sizeof *pre);
    if (!pre) return rv_seterr(err, RV_ENOMEM, "out of memory");
    pre[0] = 0;
    for (int i = 0; i < n; i++) pre[i + 1] = pre[i] + v[i];
    for (int i = 0; i < n; i++) {
        int h = hw;
        if (h > i) h = i;
        if (h > n - 1 - i) h = n - 1 - i;
        v[i] = (pre[i + h + 1] - pre[i - h]) / (2 * h + 1);
    }
    free(pre);
    return RV_OK;
}

/* The gait cycle in seconds, from the pelvis's own yaw: its rate of turn,
 * less the slow trend of a turn (a 1.25 s moving average), repeats once per
 * cycle (a step later the yaw is mirrored, so not per step).  The period is
 * the first peak of the rate's normalized autocorrelation over lags in
 * [0.5, 2.5] s that comes close to the highest; 1 s when nothing repeats. */
static double gait_period(const rv_clip *c, rv_error *err, int *rc)
{
    double h = c->frame_time, F[3], L[3], U[3], prev = 0;
    int n = c->nframes, lmin = (int)ceil(0.5 / h), lmax = (int)floor(2.5 / h);
    *rc = RV_OK;
    if (n < 2 * lmin + 2) return 1.0;
    if (lmax > n / 2) lmax = n / 2; /* at least half the clip overlaps */
    rv_clip_axes(&c->opts, F, L, U);
    double *d = malloc(2 * (size_t)n * sizeof *d), *tr = d + n;
    if (!d) {
        *rc = rv_seterr(err, RV_ENOMEM, "out of memory");
        return 1.0;
    }
    for (int f = 0; f < n; f++) {
        double p[3];
        rv_m3 R;
        rv_clip_root_world(c, c->data + (size_t)f * (size_t)c->nchan, p, &R);
        double a = rv_heading_of(&R, F, L, prev);
        if (f > 0) a = prev + rv_wrap_pi(a - prev);
        tr[f] = prev = a;
    }
    int k = (int)nearbyint(0.05 / h);
    if (k < 1) k = 1;
    for (int f = 0; f < n; f++) d[f] = tr[f + k < n ? f + k : n - 1] - tr[f - k >= 0 ? f - k : 0];
    memcpy(tr, d, (size_t)n * sizeof *tr);
    *rc = smooth_box(tr, n, (int)nearbyint(0.625 / h), err);
    for (int f = 0; f < n; f++) d[f] -= tr[f];
    double best = -1, period = 1.0;
    int nl = lmax - lmin + 1, step = (int)nearbyint(1.0 / (120.0 * h));
    if (step < 1) step = 1;
    double *r = malloc((size_t)(nl > 0 ? nl : 1) * sizeof *r);
    if (!r || *rc) {
        free(d), free(r);
        if (!*rc) *rc = rv_seterr(err, RV_ENOMEM, "out of memory");
        return 1.0;
    }
    for (int q = 0; q < nl; q++) {
        int lag = lmin + q;
        double sab = 0, saa = 0, sbb = 0;
        for (int t = 0; t + lag < n; t += step) {
            double a = d[t], b = d[t + lag];
            sab += a * b, saa += a * a, sbb += b * b;
        }
        r[q] = saa > 0 && sbb > 0 ? sab / sqrt(saa * sbb) : 0;
        if (r[q] > best) best = r[q];
    }
    if (best > 0.1)
        for (int q = 1; q + 1 < nl; q++)
            if (r[q] >= r[q - 1] && r[q] >= r[q + 1] && r[q] >= 0.85 * best) {
                period = (lmin + q) * h;
                break;
            }
    free(r);
    free(d);
    return period;
}

double rv_clip_gait_period(const rv_clip *c, rv_error *err)
{
    int rc;
    double p = gait_period(c, err, &rc);
    return rc ? -1 : p;
}

int rv_clip_compute_track(rv_clip *c, rv_error *err)
{
    double F[3], L[3], U[3], s = c->opts.scale, prev = 0;
    int n = c->nframes;
    rv_clip_axes(&c->opts, F, L, U);
    double *v = malloc(3 * (size_t)n * sizeof *v); /* x, y, heading */
    if (!v) return rv_seterr(err, RV_ENOMEM, "out of memory");
    for (int f = 0; f < n; f++) {
        double p[3];
        rv_m3 R;
        rv_clip_root_world(c, c->data + (size_t)f * (size_t)c->nchan, p, &R);
        v[f] = dot3(p, F) * s;
        v[n + f] = dot3(p, L) * s;
        double a = rv_heading_of(&R, F, L, prev);
        if (f > 0) a = prev + rv_wrap_pi(a - prev); /* unwrap */
        v[2 * n + f] = prev = a;
    }
    double w = c->opts.smooth;
    int rc = RV_OK;
    if (w < 0) w = gait_period(c, err, &rc);
    int hw = (int)nearbyint(w / (2 * c->frame_time));
    /* the heading only: smoothing the position too would move the track off
     * the root by the sideways sway, differently at a window's two ends,
     * and make loops match worse */
    if (!rc && w > 0) rc = smooth_box(v + 2 * (size_t)n, n, hw, err);
    for (int k = 0; k < 2 && !rc && w > 0 && c->opts.smooth_path; k++)
        rc = smooth_box(v + (size_t)k * (size_t)n, n, hw, err);
    for (int f = 0; f < n; f++) {
        c->track[f].x = v[f];
        c->track[f].y = v[n + f];
        c->track[f].th = v[2 * n + f];
    }
    free(v);
    return rc;
}

static int check_opts(const rv_clip_opts *o, rv_error *err)
{
    if (o->up < 0 || o->up > 2 || o->forward < 0 || o->forward > 2 || o->up == o->forward ||
        (o->up_sign != 1 && o->up_sign != -1) || (o->forward_sign != 1 && o->forward_sign != -1))
        return rv_seterr(err, RV_EINVAL,
                         "clip options: the up and forward axes must be two different axes "
                         "with signs +1 or -1");
    if (!(o->scale > 0) || !isfinite(o->scale))
        return rv_seterr(err, RV_EINVAL, "clip options: scale must be a number > 0 (got %g)",
                         o->scale);
    if (!isfinite(o->smooth))
        return rv_seterr(err, RV_EINVAL, "clip options: smooth must be finite");
    return RV_OK;
}

int rv_clip_prepare(rv_clip *c, rv_error *err)
{
    int rc = check_opts(&c->opts, err);
    if (rc) return rc;
    c->track = calloc((size_t)c->nframes, sizeof *c->track);
    if (!c->track) return rv_seterr(err, RV_ENOMEM, "out of memory");
    int skip = c->opts.tpose == 1 && c->nframes >= 2;
    if (c->opts.tpose < 0 && c->nframes >= 3) {
        /* a synthetic T-pose: one frame far from the next while the rest of
         * the take moves smoothly */
        int last = c->nframes - 1 < 61 ? c->nframes - 1 : 61;
        double *P = all_points(c, 0, last, 1, err);
        if (!P) return RV_ENOMEM;
        int per = c->nnodes * 3, m = 0;
        double d01 = rms(P, P + per, c->nnodes), d[64];
        for (int f = 1; f < last; f++)
            d[m++] = rms(P + (size_t)f * (size_t)per, P + (size_t)(f + 1) * (size_t)per, c->nnodes);
        free(P);
        for (int i = 1; i < m; i++) /* insertion sort: m <= 60 */
            for (int j = i; j > 0 && d[j] < d[j - 1]; j--) {
                double t = d[j];
                d[j] = d[j - 1], d[j - 1] = t;
            }
        double med = m ? d[m / 2] : 0;
        skip = d01 > 0.05 && d01 > 10 * med;
    }
    if (skip) {
        c->nframes--;
        memmove(c->data, c->data + c->nchan,
                (size_t)c->nframes * (size_t)c->nchan * sizeof *c->data);
        c->tpose_skipped = 1;
    }
    return rv_clip_compute_track(c, err);
}

/* ------------------------------------------------- cutting and retiming */

rv_clip *rv_clip_cut(const rv_clip *c, int first, int last, rv_error *err)
{
    if (!c || first < 0 || last >= c->nframes || first > last) {
        rv_seterr(err, RV_EINVAL, "cut: frames %d..%d are not a window of the clip (0..%d)", first,
                  last, c ? c->nframes - 1 : -1);
        return NULL;
    }
    rv_clip *o = rv_clip_alloc_like(c, last - first + 1, err);
    if (!o) return NULL;
    memcpy(o->data, c->data + (size_t)first * (size_t)c->nchan,
           (size_t)o->nframes * (size_t)c->nchan * sizeof *o->data);
    memcpy(o->track, c->track + first, (size_t)o->nframes * sizeof *o->track);
    return o;
}

/* The clip at time t (seconds from its first frame) into row / *g. */
static void sample(const rv_clip *c, double t, double *row, rv_pose *g)
{
    double u = t / c->frame_time;
    int i = (int)floor(u);
    double a = u - i;
    if (c->nframes == 1 || i < 0) i = 0, a = 0;
    if (i >= c->nframes - 1) i = c->nframes > 1 ? c->nframes - 2 : 0, a = c->nframes > 1 ? 1 : 0;
    int j = c->nframes > 1 ? i + 1 : i;
    const double *r0 = c->data + (size_t)i * (size_t)c->nchan;
    const double *r1 = c->data + (size_t)j * (size_t)c->nchan;
    for (int k = 0; k < c->nchan; k++) row[k] = r0[k] + a * (r1[k] - r0[k]);
    for (int n = 0; n < c->nnodes; n++) {
        const rv_node *nd = &c->nodes[n];
        if (nd->rot3[0] < 0) continue; /* linear (single-axis rotations are exact) */
        rv_quat q0 = rv_quat_from_m3(rv_node_rotation(nd, r0));
        rv_quat q1 = rv_quat_from_m3(rv_node_rotation(nd, r1));
        const double *rr = a < 0.5 ? r0 : r1;
        double ref[3] = {rr[nd->rot3[0]], rr[nd->rot3[1]], rr[nd->rot3[2]]};
        rv_node_set_rotation(nd, rv_m3_from_quat(rv_quat_slerp(q0, q1, a)), ref, row);
    }
    g->x = c->track[i].x + a * (c->track[j].x - c->track[i].x);
    g->y = c->track[i].y + a * (c->track[j].y - c->track[i].y);
    g->th = c->track[i].th + a * (c->track[j].th - c->track[i].th);
}

/* m frames at frame time ft spanning the source's whole duration (the first
 * and last frames are kept exactly). */
static rv_clip *stretch(const rv_clip *c, int m, double ft, rv_error *err)
{
    rv_clip *o = rv_clip_alloc_like(c, m, err);
    if (!o) return NULL;
    o->frame_time = ft;
    double d = rv_clip_duration(c);
    for (int k = 0; k < m; k++) {
        double t = m > 1 ? d * k / (m - 1) : 0;
        sample(c, t, o->data + (size_t)k * (size_t)c->nchan, &o->track[k]);
    }
    return o;
}

rv_clip *rv_clip_retime(const rv_clip *c, double duration, rv_error *err)
{
    if (!c || !(duration > 0) || !isfinite(duration) || duration / c->frame_time > 1e7) {
        rv_seterr(err, RV_EINVAL, "retime: the duration must be a number > 0 (got %g)", duration);
        return NULL;
    }
    if (c->nframes < 2) {
        rv_seterr(err, RV_EINVAL, "retime: a clip of one frame has no duration to change");
        return NULL;
    }
    int m = (int)nearbyint(duration / c->frame_time) + 1;
    if (m < 2) m = 2;
    /* the frame time moves by a hair (1/120 s for CMU's .0083333) so that the
     * duration is exactly the one asked for */
    return stretch(c, m, duration / (m - 1), err);
}

rv_clip *rv_clip_resample(const rv_clip *c, double frame_time, rv_error *err)
{
    if (!c || !(frame_time > 0) || !isfinite(frame_time) ||
        rv_clip_duration(c) / frame_time > 1e7) {
        rv_seterr(err, RV_EINVAL, "resample: the frame time must be a number > 0 (got %g)",
                  frame_time);
        return NULL;
    }
    int m = (int)nearbyint(rv_clip_duration(c) / frame_time) + 1;
    return stretch(c, m, frame_time, err);
}

/* ------------------------------------------------------------ loop windows */

void rv_cycle_opts_init(rv_cycle_opts *o)
{
    o->duration = 1;
    o->tolerance = 0.2;
    o->min_speed = 0.2;
    o->window = 0.05;
    o->separation = 0.25;
    o->first = 0;
    o->last = -1;
}

int rv_clip_cycles(const rv_clip *c, const rv_cycle_opts *o, rv_cycle *out, int max, int *count,
                   rv_error *err)
{
    rv_cycle_opts def;
    if (!o) rv_cycle_opts_init(&def), o = &def;
    *count = 0;
    double h = c->frame_time;
    if (!(o->duration > 0) || !(o->tolerance >= 0 && o->tolerance < 1) || !(o->min_speed >= 0) ||
        !(o->window >= 0) || !(o->separation >= 0))
        return rv_seterr(err, RV_EINVAL,
                         "cycles: duration must be > 0, tolerance in [0, 1), min_speed, window "
                         "and separation >= 0");
    int first = o->first, last = o->last < 0 ? c->nframes - 1 : o->last;
    if (first < 0 || last >= c->nframes || first >= last)
        return rv_seterr(err, RV_EINVAL,
                         "cycles: frames %d..%d are not a window of the clip (0..%d)", first, last,
                         c->nframes - 1);
    int lmin = (int)ceil(o->duration * (1 - o->tolerance) / h - 1e-9);
    int lmax = (int)floor(o->duration * (1 + o->tolerance) / h + 1e-9);
    if (lmin < 1) lmin = 1;
    if (lmax > last - first) lmax = last - first;
    if (lmin > lmax) return RV_OK; /* the clip is too short: no window */
    int w = (int)nearbyint(o->window / h), per = c->nnodes * 3;
    double *P = all_points(c, 0, c->nframes - 1, 0, err);
    if (!P) return RV_ENOMEM;
    int ns = last - lmin - first + 1;
    rv_cycle *cand = malloc((size_t)ns * sizeof *cand);
    if (!cand) {
        free(P);
        return rv_seterr(err, RV_ENOMEM, "out of memory");
    }
    int nc = 0;
#define PT(f) (P + (size_t)(f) * (size_t)per)
    for (int i = first; i + lmin <= last; i++) {
        rv_cycle best = {0, 0, INFINITY, INFINITY, {0, 0, 0}};
        for (int L = lmin; L <= lmax && i + L <= last; L++) {
            int j = i + L;
            double dx = c->track[j].x - c->track[i].x, dy = c->track[j].y - c->track[i].y;
            if (sqrt(dx * dx + dy * dy) < o->min_speed * L * h) continue;
            double e0 = rms(PT(i), PT(j), c->nnodes), s2 = e0 * e0;
            int terms = 1;
            if (w > 0 && i - w >= 0) {
                double e = rms(PT(i - w), PT(j - w), c->nnodes);
                s2 += e * e, terms++;
            }
            if (w > 0 && j + w < c->nframes) {
                double e = rms(PT(i + w), PT(j + w), c->nnodes);
                s2 += e * e, terms++;
            }
            double score = sqrt(s2 / terms);
            if (score < best.score) {
                best.first = i, best.last = j, best.error = e0, best.score = score;
            }
        }
        if (isfinite(best.score)) cand[nc++] = best;
    }
#undef PT
    free(P);
    /* best first, windows starting at least `separation` apart */
    int sep = (int)nearbyint(o->separation / h);
    while (*count < max) {
        int pick = -1;
        for (int q = 0; q < nc; q++) {
            if (!isfinite(cand[q].score)) continue;
            if (pick < 0 || cand[q].score < cand[pick].score) pick = q;
        }
        if (pick < 0) break;
        rv_cycle cy = cand[pick];
        rv_pose a = c->track[cy.first], b = c->track[cy.last];
        cy.move = rv_pose_between(a, b);
        cy.move.dth = b.th - a.th;
        out[(*count)++] = cy;
        for (int q = 0; q < nc; q++)
            if (abs(cand[q].first - cy.first) < (sep > 0 ? sep : 1)) cand[q].score = INFINITY;
    }
    free(cand);
    return RV_OK;
}
