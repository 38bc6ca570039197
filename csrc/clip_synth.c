/*
 * clip_synth.c - procedural clips for machines without captures: a
 * CMU-compatible skeleton (the 31 joints, names and channel layout of the
 * cgspeed MotionBuilder-friendly BVH files, with bone lengths of our own for
 * a person about 1.75 m tall) walking, hopping or marching along a
 * constant-curvature path at a given speed, step rate and total turn.
 *
 * The joint curves are simple periodic shapes (cosines and bumps per gait
 * phase) with the usual landmarks: hip flexion at heel strike, knee flexion
 * in stance and swing, ankle push-off, arms swinging against the legs, pelvis
 * yaw and roll, trunk counter-rotation.  The root height is chosen every
 * frame so that the lowest foot point touches the ground, which gives the
 * vertical bob; hops add a ballistic flight.  The ground track is the exact
 * path, so the deltas of a synthetic clip are known in closed form.
 */
#include "rv_clip_internal.h"

#include <string.h>

typedef struct bone {
    const char *name; /* NULL: end site */
    int parent;
    double off[3]; /* CMU units */
} bone;

/* Depth-first, as in the CMU files; end sites after their joint. */
static const bone skeleton[] = {
    {"Hips", -1, {0, 0, 0}},
    {"LHipJoint", 0, {0, 0, 0}},
    {"LeftUpLeg", 1, {1.55, -1.9, 0.5}},
    {"LeftLeg", 2, {0, -7.5, 0}},
    {"LeftFoot", 3, {0, -7.3, 0}},
    {"LeftToeBase", 4, {0, -0.6, 2.2}},
    {NULL, 5, {0, 0, 1.0}},
    {"RHipJoint", 0, {0, 0, 0}},
    {"RightUpLeg", 7, {-1.55, -1.9, 0.5}},
    {"RightLeg", 8, {0, -7.5, 0}},
    {"RightFoot", 9, {0, -7.3, 0}},
    {"RightToeBase", 10, {0, -0.6, 2.2}},
    {NULL, 11, {0, 0, 1.0}},
    {"LowerBack", 0, {0, 0.2, -0.1}},
    {"Spine", 13, {0, 2.0, 0}},
    {"Spine1", 14, {0, 2.0, 0}},
    {"Neck", 15, {0, 1.9, 0}},
    {"Neck1", 16, {0, 0.9, 0}},
    {"Head", 17, {0, 0.9, 0}},
    {NULL, 18, {0, 1.7, 0}},
    {"LeftShoulder", 15, {0.3, 1.5, 0}},
    {"LeftArm", 20, {2.8, 0, 0}},
    {"LeftForeArm", 21, {5.1, 0, 0}},
    {"LeftHand", 22, {4.3, 0, 0}},
    {"LeftFingerBase", 23, {0.6, 0, 0}},
    {"LeftHandIndex1", 24, {0.6, 0, 0}},
    {NULL, 25, {0.5, 0, 0}},
    {"LThumb", 23, {0.4, 0, 0.4}},
    {NULL, 27, {0.5, 0, 0.5}},
    {"RightShoulder", 15, {-0.3, 1.5, 0}},
    {"RightArm", 29, {-2.8, 0, 0}},
    {"RightForeArm", 30, {-5.1, 0, 0}},
    {"RightHand", 31, {-4.3, 0, 0}},
    {"RightFingerBase", 32, {-0.6, 0, 0}},
    {"RightHandIndex1", 33, {-0.6, 0, 0}},
    {NULL, 34, {-0.5, 0, 0}},
    {"RThumb", 32, {-0.4, 0, 0.4}},
    {NULL, 36, {-0.5, 0, 0.5}},
};
#define NBONES ((int)(sizeof skeleton / sizeof skeleton[0]))

/* Node indices used below. */
enum {
    HIPS = 0,
    LUPLEG = 2,
    LLEG,
    LFOOT,
    LTOE,
    LTOE_END,
    RUPLEG = 8,
    RLEG,
    RFOOT,
    RTOE,
    RTOE_END,
    LOWERBACK = 13,
    SPINE,
    SPINE1,
    NECK,
    NECK1,
    HEAD,
    LARM = 21,
    LFOREARM,
    RARM = 30,
    RFOREARM
};

void rv_synth_opts_init(rv_synth_opts *o)
{
    o->style = RV_SYNTH_WALK;
    o->speed = 1.2;
    o->step_rate = 0; /* per style */
    o->turn = 0;
    o->duration = 1;
    o->fps = 120;
    o->loop = 1;
}

static rv_clip *make_skeleton(int nframes, double ft, rv_error *err)
{
    rv_clip *c = rv_clip_alloc_like(NULL, 0, err);
    if (!c) return NULL;
    c->nodes = calloc(NBONES, sizeof *c->nodes);
    c->joint_node = calloc(NBONES, sizeof *c->joint_node);
    if (!c->nodes || !c->joint_node) goto oom;
    c->nnodes = NBONES;
    for (int i = 0; i < NBONES; i++) {
        rv_node *n = &c->nodes[i];
        n->parent = skeleton[i].parent;
        memcpy(n->offset, skeleton[i].off, sizeof n->offset);
        n->joint = -1;
        if (skeleton[i].name) {
            size_t len = strlen(skeleton[i].name) + 1;
            if (!(n->name = malloc(len))) goto oom;
            memcpy(n->name, skeleton[i].name, len);
            n->joint = c->njoints;
            c->joint_node[c->njoints++] = i;
            n->col = c->nchan;
            if (i == HIPS) {
                static const unsigned char root[6] = {RV_CH_XPOS, RV_CH_YPOS, RV_CH_ZPOS,
                                                      RV_CH_ZROT, RV_CH_YROT, RV_CH_XROT};
                memcpy(n->chan, root, 6);
                n->nchan = 6;
            } else {
                n->chan[0] = RV_CH_ZROT, n->chan[1] = RV_CH_YROT, n->chan[2] = RV_CH_XROT;
                n->nchan = 3;
            }
            c->nchan += n->nchan;
        }
        rv_node_index(n);
    }
    free(c->data);
    free(c->track);
    c->nframes = nframes;
    c->frame_time = ft;
    c->data = calloc((size_t)nframes * (size_t)c->nchan, sizeof *c->data);
    c->track = calloc((size_t)nframes, sizeof *c->track);
    if (!c->data || !c->track) goto oom;
    return c;
oom:
    rv_clip_free(c);
    rv_seterr(err, RV_ENOMEM, "out of memory for a procedural clip");
    return NULL;
}

/* A bump of width sd centred at phase mu, on the unit circle of phases. */
static double bump(double p, double mu, double sd)
{
    double d = p - mu;
    d -= nearbyint(d);
    return exp(-0.5 * d * d / (sd * sd));
}

static double frac(double x)
{
    return x - floor(x);
}

/* Sets joint angles (degrees) in Z, Y, X channel order. */
static void set_zyx(const rv_clip *c, double *row, int node, double z, double y, double x)
{
    int col = c->nodes[node].col;
    row[col] = z, row[col + 1] = y, row[col + 2] = x;
}

typedef struct style_params {
    double hip, knee_swing, knee_stance, arm, elbow, lean, sway, roll, high_knee;
} style_params;

/* One frame's joint angles for walking and marching at leg phase pl of the
 * left leg (0 = left heel strike). */
static void gait_pose(const rv_clip *c, double *row, double pl, const style_params *s)
{
    for (int side = 0; side < 2; side++) {
        double p = frac(pl + 0.5 * side);
        double hip = -s->hip * cos(2 * RV_PI * p) - s->high_knee * bump(p, 0.82, 0.09);
        double knee = 4 + s->knee_stance * bump(p, 0.12, 0.07) + s->knee_swing * bump(p, 0.72, 0.1);
        double ankle = -4 * bump(p, 0.02, 0.05) + 14 * bump(p, 0.58, 0.06) - 6 * bump(p, 0.8, 0.08);
        double toe = -18 * bump(p, 0.55, 0.05);
        int up = side ? RUPLEG : LUPLEG, leg = side ? RLEG : LLEG;
        int foot = side ? RFOOT : LFOOT, tb = side ? RTOE : LTOE;
        double splay = side ? -2 : 2;
        set_zyx(c, row, up, splay, 0, hip);
        set_zyx(c, row, leg, 0, 0, knee);
        set_zyx(c, row, foot, 0, 0, ankle);
        set_zyx(c, row, tb, 0, 0, toe);
        /* the arm swings against the leg of its side */
        double sw = s->arm * cos(2 * RV_PI * p),
               el = s->elbow + 0.5 * s->elbow * (1 - cos(2 * RV_PI * p)) * 0.5;
        if (side == 0) {
            set_zyx(c, row, LARM, -78, sw, 0);
            set_zyx(c, row, LFOREARM, 0, -el, 0);
        } else {
            set_zyx(c, row, RARM, 78, -sw, 0);
            set_zyx(c, row, RFOREARM, 0, el, 0);
        }
    }
    double yaw = s->sway * sin(2 * RV_PI * pl);
    set_zyx(c, row, SPINE1, 0, -0.7 * yaw, 0);
    set_zyx(c, row, NECK, 0, 0, -0.5 * s->lean);
    set_zyx(c, row, HEAD, 0, 0.4 * yaw, 0);
}

/* Hopping on both feet at hop phase p (0 = landing, flight 0.3 .. 0.85). */
static void hop_pose(const rv_clip *c, double *row, double p)
{
    double crouch = bump(p, 0.12, 0.09), tuck = bump(p, 0.58, 0.12);
    double hip = -40 * crouch - 30 * tuck + 8 * bump(p, 0.3, 0.04);
    double knee = 6 + 55 * crouch + 45 * tuck;
    double ankle = -18 * crouch + 25 * bump(p, 0.3, 0.05) + 10 * tuck;
    double arm = 30 * crouch - 55 * bump(p, 0.42, 0.12);
    for (int side = 0; side < 2; side++) {
        set_zyx(c, row, side ? RUPLEG : LUPLEG, side ? -3 : 3, 0, hip);
        set_zyx(c, row, side ? RLEG : LLEG, 0, 0, knee);
        set_zyx(c, row, side ? RFOOT : LFOOT, 0, 0, ankle);
        set_zyx(c, row, side ? RTOE : LTOE, 0, 0, -15 * bump(p, 0.28, 0.04));
    }
    set_zyx(c, row, LARM, -70, arm, 0);
    set_zyx(c, row, RARM, 70, -arm, 0);
    set_zyx(c, row, LFOREARM, 0, -25 - 15 * tuck, 0);
    set_zyx(c, row, RFOREARM, 0, 25 + 15 * tuck, 0);
    set_zyx(c, row, SPINE, 0, 0, 8 * crouch);
    set_zyx(c, row, NECK, 0, 0, -10 * crouch);
}

/* Root world position and rotation: heading phi + yaw sway, then lean and
 * roll. */
static void place_root(const rv_clip *c, double *row, const double *prev, double gx, double gy,
                       double height, double phi, double lean, double roll)
{
    double s = c->opts.scale;
    const rv_node *r = &c->nodes[HIPS];
    row[r->pos[0]] = gy / s; /* CMU: left = +X, up = +Y, forward = +Z */
    row[r->pos[1]] = height / s;
    row[r->pos[2]] = gx / s;
    rv_m3 R = rv_m3_mul(rv_m3_axis(1, phi), rv_m3_mul(rv_m3_axis(0, lean), rv_m3_axis(2, roll)));
    double ref[3] = {0, 0, 0};
    if (prev) ref[0] = prev[r->rot3[0]], ref[1] = prev[r->rot3[1]], ref[2] = prev[r->rot3[2]];
    rv_node_set_rotation(r, R, ref, row);
}

/* Height of the lowest foot point above the root, in metres (negative). */
static double lowest_foot(const rv_clip *c, const double *row)
{
    static const int pts[] = {LFOOT, LTOE, LTOE_END, RFOOT, RTOE, RTOE_END};
    double pw[NBONES][3];
    rv_m3 Rw[NBONES];
    /* forward kinematics with the root at the origin (rotation kept) */
    for (int i = 0; i < NBONES; i++) {
        const rv_node *n = &c->nodes[i];
        rv_m3 Rl = rv_node_rotation(n, row);
        if (n->parent < 0) {
            pw[i][0] = pw[i][1] = pw[i][2] = 0;
            Rw[i] = Rl;
        } else {
            double u[3];
            rv_m3_apply(&Rw[n->parent], n->offset, u);
            for (int k = 0; k < 3; k++) pw[i][k] = pw[n->parent][k] + u[k];
            Rw[i] = rv_m3_mul(Rw[n->parent], Rl);
        }
    }
    double lo = INFINITY;
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++)
        if (pw[pts[k]][1] < lo) lo = pw[pts[k]][1];
    return lo * c->opts.scale;
}

rv_clip *rv_clip_synth(const rv_synth_opts *o, rv_error *err)
{
    rv_synth_opts def;
    if (!o) rv_synth_opts_init(&def), o = &def;
    if (o->style < RV_SYNTH_WALK || o->style > RV_SYNTH_MARCH) {
        rv_seterr(err, RV_EINVAL, "procedural clip: unknown style %d", (int)o->style);
        return NULL;
    }
    if (!(o->speed >= 0 && o->speed <= 10) || !(o->duration > 0 && o->duration <= 600) ||
        !(o->fps >= 1 && o->fps <= 1000) || !(o->step_rate >= 0 && o->step_rate <= 10) ||
        !isfinite(o->turn)) {
        rv_seterr(err, RV_EINVAL,
                  "procedural clip: speed must be in [0, 10] m/s, step_rate in [0, 10] per "
                  "second (0 = the style's), duration in (0, 600] s, fps in [1, 1000] and turn "
                  "finite (got speed %g, step_rate %g, duration %g, fps %g, turn %g)",
                  o->speed, o->step_rate, o->duration, o->fps, o->turn);
        return NULL;
    }
    int hop = o->style == RV_SYNTH_HOP, march = o->style == RV_SYNTH_MARCH;
    double rate = o->step_rate > 0 ? o->step_rate : (hop ? 1.0 : (march ? 2.0 : 1.9));
    /* cycles per second: strides (two steps) or hops */
    double cyc = hop ? rate : rate / 2;
    if (o->loop) {
        double n = nearbyint(o->duration * cyc);
        if (n < 1) n = 1;
        cyc = n / o->duration;
    }
    int nf = (int)nearbyint(o->duration * o->fps) + 1;
    double ft = 1.0 / o->fps, T = (nf - 1) * ft;
    rv_clip *c = make_skeleton(nf, ft, err);
    if (!c) return NULL;
    /* hip swing from the step length: feet at +-L/2 at double support */
    double leg = 0.93, step = o->speed / (hop ? cyc : 2 * cyc);
    double a = step / (2 * leg);
    if (a > 0.6) a = 0.6;
    style_params sp = {asin(a) / RV_DEG, 55, 12, 6 + 12 * o->speed, 18, 3, 6, 3, 0};
    if (march) sp.knee_swing = 80, sp.high_knee = 30, sp.arm = 35, sp.elbow = 8, sp.lean = 0;
    double w = o->turn / T; /* turn rate */
    for (int f = 0; f < nf; f++) {
        double t = f * ft, phi = w * t, gx, gy;
        if (fabs(w) > 1e-12) {
            gx = o->speed / w * sin(phi);
            gy = o->speed / w * (1 - cos(phi));
        } else
            gx = o->speed * t, gy = 0;
        double *row = c->data + (size_t)f * (size_t)c->nchan;
        double ph = frac(cyc * t), yaw = 0, roll = 0, lean, lat = 0, flight = 0;
        if (hop) {
            hop_pose(c, row, ph);
            lean = (8 + 10 * bump(ph, 0.12, 0.09)) * RV_DEG;
            if (ph > 0.3 && ph < 0.85) {
                double tf = 0.55 / cyc, u = (ph - 0.3) / 0.55;
                flight = 4 * (9.81 * tf * tf / 8) * u * (1 - u);
            }
        } else {
            gait_pose(c, row, ph, &sp);
            yaw = sp.sway * sin(2 * RV_PI * ph) * RV_DEG;
            roll = sp.roll * cos(4 * RV_PI * ph) * RV_DEG;
            lean = sp.lean * RV_DEG;
            lat = 0.02 * sin(2 * RV_PI * ph); /* over the stance foot */
        }
        /* first with the root at height 0 to find how far the feet reach */
        place_root(c, row, f ? row - c->nchan : NULL, 0, 0, 0, phi + yaw, lean, roll);
        double height = -lowest_foot(c, row) + flight;
        double lx = gx - sin(phi) * lat, ly = gy + cos(phi) * lat;
        place_root(c, row, f ? row - c->nchan : NULL, lx, ly, height, phi + yaw, lean, roll);
        c->track[f].x = gx, c->track[f].y = gy, c->track[f].th = phi;
    }
    return c;
}
