/*
 * test_clip.c - root motion on the ground and what is built on it: Euler
 * angles in every channel order, deltas of clips with known root paths (lines
 * and arcs, in Y-up and Z-up files, in any unit), heading from the full root
 * rotation, pelvis sway kept out of dtheta, cutting, retiming, resampling,
 * loop windows, path-edited turns (ending at the requested heading, body
 * motion untouched) and the procedural clips.  Real captures are used where
 * RIVALS_MOCAP has them (a SKIP line otherwise).
 */
#include "rv_clip_internal.h"
#include "rvtest.h"

#include <stdio.h>
#include <unistd.h>

#define DEG (RV_PI / 180)

static char *mocap_file(const char *name)
{
    static char path[1024];
    const char *dir = getenv("RIVALS_MOCAP");
    if (!dir || !*dir) return NULL;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return access(path, R_OK) == 0 ? path : NULL;
}

/* ------------------------------------------------------------- algebra */

static double m3_diff(rv_m3 a, rv_m3 b)
{
    double d = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) d = fmax(d, fabs(a.m[i][j] - b.m[i][j]));
    return d;
}

static void test_euler(void)
{
    static const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                     {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    rv_rng rng;
    rv_rng_seed(&rng, 7);
    double worst = 0, worst_ref = 0;
    for (int o = 0; o < 6; o++) {
        rv_node n;
        memset(&n, 0, sizeof n);
        n.nchan = 3;
        for (int k = 0; k < 3; k++) n.chan[k] = (unsigned char)(RV_CH_XROT + orders[o][k]);
        rv_node_index(&n);
        CHECK(n.rot3[0] == 0 && n.rot3[2] == 2);
        for (int t = 0; t < 2000; t++) {
            double a[3], b[3];
            for (int k = 0; k < 3; k++) a[k] = 360 * rv_rng_uniform(&rng) - 180;
            a[1] = 178 * rv_rng_uniform(&rng) - 89;
            if (t % 100 == 0) a[1] = (t % 200 ? 90 : -90); /* gimbal lock */
            rv_m3 R = rv_node_rotation(&n, a);
            rv_node_set_rotation(&n, R, a, b);
            worst = fmax(worst, m3_diff(R, rv_node_rotation(&n, b)));
            if (fabs(a[1]) < 89)
                for (int k = 0; k < 3; k++) worst_ref = fmax(worst_ref, fabs(a[k] - b[k]));
        }
    }
    CHECKF(worst < 1e-9, "Euler round trip: matrix error %g", worst);
    CHECKF(worst_ref < 1e-6, "Euler round trip: angle error %g degrees", worst_ref);
    /* the representation nearest to the reference: 190 stays 190, not -170 */
    rv_node n;
    memset(&n, 0, sizeof n);
    n.nchan = 3;
    n.chan[0] = RV_CH_ZROT, n.chan[1] = RV_CH_YROT, n.chan[2] = RV_CH_XROT;
    rv_node_index(&n);
    double a[3] = {10, 20, 190}, b[3];
    rv_node_set_rotation(&n, rv_node_rotation(&n, a), a, b);
    CHECK_NEAR(b[2], 190, 1e-9);
    /* quaternions */
    rv_quat q = rv_quat_from_m3(rv_m3_axis(1, 0.7)), I = {1, 0, 0, 0};
    CHECK_NEAR(rv_quat_angle(I, q), 0.7, 1e-12);
    CHECK_NEAR(rv_quat_angle(I, rv_quat_slerp(I, q, 0.25)), 0.175, 1e-12);
    CHECK(m3_diff(rv_m3_from_quat(q), rv_m3_axis(1, 0.7)) < 1e-12);
}

/* ------------------------------------------------ clips with known paths */

typedef struct path_def {
    double speed, turn_rate; /* m/s, rad/s along the path */
    double phi0;             /* initial heading */
    double sway, sway_period;
    double duration, fps;
    int zup;        /* Z up, T-pose facing -Y */
    double scale;   /* metres per unit */
    double lateral; /* sideways sway of the root, metres, at the sway period */
} path_def;

/* A root walking a line or arc, its heading swaying, one leg swinging at the
 * sway period (so that the gait cycle can be found). */
static char *path_bvh(const path_def *p, rv_move *expect)
{
    int n = (int)nearbyint(p->duration * p->fps) + 1;
    size_t cap = 4096 + (size_t)n * 200;
    char *t = malloc(cap);
    size_t o = 0;
    /* Y up facing +Z, or Z up facing -Y: the leg hangs down, the foot points forward */
    o += (size_t)snprintf(t + o, cap - o,
                          "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition "
                          "Yposition Zposition Zrotation Yrotation Xrotation\n JOINT Leg\n {\n"
                          "  OFFSET %s\n  CHANNELS 3 Zrotation Yrotation Xrotation\n"
                          "  End Site\n  {\n   OFFSET %s\n  }\n }\n}\n",
                          p->zup ? "0 0 -0.9" : "0 -0.9 0", p->zup ? "0 -0.2 -0.5" : "0 -0.5 0.2");
    o += (size_t)snprintf(t + o, cap - o, "MOTION\nFrames: %d\nFrame Time: %.17g\n", n, 1 / p->fps);
    double x = 0, y = 0;
    for (int f = 0; f < n; f++) {
        double tt = f / p->fps, phi = p->phi0 + p->turn_rate * tt;
        if (p->turn_rate != 0) {
            double r = p->speed / p->turn_rate;
            x = r * (sin(phi) - sin(p->phi0));
            y = -r * (cos(phi) - cos(p->phi0));
        } else
            x = p->speed * tt * cos(phi), y = p->speed * tt * sin(phi);
        double sway = p->sway * sin(2 * RV_PI * tt / (p->sway_period > 0 ? p->sway_period : 1));
        double leg = 30 * sin(2 * RV_PI * tt / (p->sway_period > 0 ? p->sway_period : 1));
        double lat = p->lateral * sin(2 * RV_PI * tt / (p->sway_period > 0 ? p->sway_period : 1));
        x -= sin(phi) * lat, y += cos(phi) * lat;
        double s = p->scale;
        if (!p->zup)
            o += (size_t)snprintf(t + o, cap - o, "%.17g %.17g %.17g 0 %.17g 0 0 0 %.17g\n", y / s,
                                  1 / s, x / s, (phi + sway) / DEG, leg);
        else
            o += (size_t)snprintf(t + o, cap - o, "%.17g %.17g %.17g %.17g 0 0 0 0 %.17g\n", y / s,
                                  -x / s, 1 / s, (phi + sway) / DEG, leg);
        x += sin(phi) * lat, y -= cos(phi) * lat; /* the path itself has no sway */
        if (f == n - 1 && expect) {
            double c = cos(p->phi0), sn = sin(p->phi0);
            expect->dx = c * x + sn * y;
            expect->dy = -sn * x + c * y;
            expect->dth = p->turn_rate * tt;
        }
    }
    return t;
}

static rv_clip *path_clip(const path_def *p, double smooth, rv_move *expect)
{
    char *t = path_bvh(p, expect);
    rv_clip_opts o;
    rv_clip_opts_init(&o);
    o.smooth = smooth;
    o.tpose = 0;
    o.scale = p->scale;
    if (p->zup) o.up = 2, o.forward = 1, o.forward_sign = -1;
    rv_error err;
    rv_clip *c = rv_clip_parse(t, strlen(t), "path.bvh", &o, &err);
    if (!c) fprintf(stderr, "path clip: %s\n", err.msg);
    free(t);
    return c;
}

static void test_deltas(void)
{
    path_def lines[] = {
        {1.0, 0, 30 * DEG, 0, 0, 2, 120, 0, 0.056444, 0},
        {1.3, 40 * DEG, -10 * DEG, 0, 0, 1.5, 120, 0, 0.056444, 0},
        {0.7, -90 * DEG, 170 * DEG, 0, 0, 1, 60, 0, 0.01, 0},
        {1.3, 40 * DEG, -10 * DEG, 0, 0, 1.5, 120, 1, 0.01, 0}, /* Z up, facing -Y, cm */
        {1.3, 40 * DEG, -10 * DEG, 0, 0, 1.5, 120, 1, 1.0, 0},
    };
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        for (int sm = 0; sm < 2; sm++) {
            rv_move e;
            rv_clip *c = path_clip(&lines[i], sm ? -1 : 0, &e);
            CHECK(c != NULL);
            if (!c) continue;
            rv_move m = rv_clip_deltas(c);
            CHECKF(fabs(m.dx - e.dx) < 1e-9 && fabs(m.dy - e.dy) < 1e-9 &&
                       fabs(m.dth - e.dth) < 1e-9,
                   "path %zu smooth %d: (%g %g %g) expected (%g %g %g)", i, sm, m.dx, m.dy, m.dth,
                   e.dx, e.dy, e.dth);
            rv_pose g = rv_clip_ground(c, 0);
            CHECK_NEAR(g.th, lines[i].phi0, 1e-9);
            CHECK_NEAR(g.x, 0, 1e-9);
            rv_clip_free(c);
        }
    }
}

/* The pelvis yaws +-10 degrees once per gait cycle: the track's heading must
 * not, whatever the phase a window starts at. */
static void test_sway(void)
{
    path_def p = {1.2, 0, 20 * DEG, 10 * DEG, 1.1, 6, 120, 0, 0.056444, 0};
    rv_clip *raw = path_clip(&p, 0, NULL), *sm = path_clip(&p, -1, NULL);
    CHECK(raw && sm);
    if (!raw || !sm) return;
    double worst_raw = 0, worst = 0;
    int L = 120, n = rv_clip_frames(sm);
    for (int i = 150; i + L < n - 150; i += 7) {
        rv_clip *a = rv_clip_cut(sm, i, i + L, NULL), *b = rv_clip_cut(raw, i, i + L, NULL);
        worst = fmax(worst, fabs(rv_clip_deltas(a).dth));
        worst_raw = fmax(worst_raw, fabs(rv_clip_deltas(b).dth));
        /* the straight path stays straight in the segment's own frame */
        CHECKF(fabs(rv_clip_deltas(a).dy) < 0.01, "window at %d: dy %g", i, rv_clip_deltas(a).dy);
        rv_clip_free(a), rv_clip_free(b);
    }
    CHECKF(worst < 0.5 * DEG, "sway leaks into dtheta: %g degrees", worst / DEG);
    CHECKF(worst_raw > 5 * DEG, "the raw heading should sway (%g degrees)", worst_raw / DEG);
    /* the raw root heading still sways: only the track is smoothed */
    double mx = 0;
    for (int f = 150; f < n - 150; f++)
        mx = fmax(mx, fabs(rv_wrap_pi(rv_clip_root_raw(sm, f).th - rv_clip_ground(sm, f).th)));
    CHECK(mx > 8 * DEG && mx < 12 * DEG);
    rv_clip_free(raw), rv_clip_free(sm);
}

/* A slow walk whose root shifts 5 cm to each side once per 2.2 s cycle: a
 * one-step window (half a cycle) drifts sideways unless the path is smoothed
 * too (smooth_path). */
static void test_smooth_path(void)
{
    path_def p = {0.5, 0, 0, 8 * DEG, 2.2, 9, 120, 0, 0.056444, 0.05};
    char *t = path_bvh(&p, NULL);
    rv_clip_opts o;
    rv_clip_opts_init(&o);
    rv_clip *raw = rv_clip_parse(t, strlen(t), "step.bvh", &o, NULL);
    o.smooth_path = 1;
    rv_clip *sm = rv_clip_parse(t, strlen(t), "step.bvh", &o, NULL);
    free(t);
    CHECK(raw && sm);
    if (!raw || !sm) return;
    CHECK_NEAR(rv_clip_gait_period(sm, NULL), 2.2, 0.05);
    double worst = 0, worst_raw = 0;
    for (int i = 300; i + 132 < rv_clip_frames(sm) - 300; i += 11) {
        rv_clip *a = rv_clip_cut(sm, i, i + 132, NULL), *b = rv_clip_cut(raw, i, i + 132, NULL);
        worst = fmax(worst, fabs(rv_clip_deltas(a).dy));
        worst_raw = fmax(worst_raw, fabs(rv_clip_deltas(b).dy));
        rv_clip_free(a), rv_clip_free(b);
    }
    CHECKF(worst < 0.01, "one step drifts %g m sideways on the smoothed path", worst);
    CHECKF(worst_raw > 0.05, "one step should drift on the root's path (%g m)", worst_raw);
    rv_clip_free(raw), rv_clip_free(sm);
}

/* Z = 180, Y = 80, X = 180 is a yaw of 100 degrees: the heading comes from
 * the matrix, not from the Y channel. */
static void test_full_rotation(void)
{
    const char *t = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition "
                    "Zposition Zrotation Yrotation Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n"
                    "MOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 180 80 180\n0 0 0 -180 80 -180\n";
    rv_clip_opts o;
    rv_clip_opts_init(&o);
    o.smooth = 0;
    rv_error err;
    rv_clip *c = rv_clip_parse(t, strlen(t), "flip.bvh", &o, &err);
    CHECKF(c != NULL, "%s", err.msg);
    if (!c) return;
    CHECK_NEAR(rv_clip_root_raw(c, 0).th, 100 * DEG, 1e-9);
    CHECK_NEAR(rv_clip_deltas(c).dth, 0, 1e-9);
    rv_clip_free(c);
}

static rv_clip *walk(double speed, double rate, double turn, double dur, int style)
{
    rv_synth_opts so;
    rv_synth_opts_init(&so);
    so.speed = speed, so.step_rate = rate, so.turn = turn, so.duration = dur;
    so.style = (rv_synth_style)style;
    rv_error err;
    rv_clip *c = rv_clip_synth(&so, &err);
    if (!c) fprintf(stderr, "synth: %s\n", err.msg);
    return c;
}

static void test_cut_retime(void)
{
    rv_clip *w = walk(1.2, 2, 0.5, 2, RV_SYNTH_WALK);
    if (!w) return;
    rv_error err;
    rv_clip *c = rv_clip_cut(w, 10, 130, &err);
    CHECK(c && rv_clip_frames(c) == 121);
    CHECK(!memcmp(rv_clip_frame(c, 0), rv_clip_frame(w, 10), (size_t)rv_clip_channels(w) * 8));
    CHECK(rv_clip_ground(c, 120).x == rv_clip_ground(w, 130).x);
    CHECK(rv_clip_cut(w, 10, 500, &err) == NULL && err.code == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "10..500");
    CHECK(rv_clip_cut(w, 20, 10, &err) == NULL);

    rv_clip *r = rv_clip_retime(c, 1.1, &err);
    CHECK(r && rv_clip_frames(r) == 133);
    CHECK_NEAR(rv_clip_duration(r), 1.1, 1e-12);
    rv_move a = rv_clip_deltas(c), b = rv_clip_deltas(r);
    CHECK_NEAR(a.dx, b.dx, 1e-12);
    CHECK_NEAR(a.dy, b.dy, 1e-12);
    CHECK_NEAR(a.dth, b.dth, 1e-12);
    double d0 = 0, d1 = 0;
    for (int k = 0; k < rv_clip_channels(c); k++) {
        d0 = fmax(d0, fabs(rv_clip_frame(c, 0)[k] - rv_clip_frame(r, 0)[k]));
        d1 = fmax(d1, fabs(rv_clip_frame(c, 120)[k] - rv_clip_frame(r, 132)[k]));
    }
    CHECKF(d0 < 1e-9 && d1 < 1e-9, "retime keeps the end frames (%g, %g)", d0, d1);
    /* the middle frame of the retimed clip is the middle of the original */
    CHECK(rv_clip_pose_distance(r, 66, c, 60, NULL) < 1e-9);
    CHECK(rv_clip_retime(c, -1, &err) == NULL && err.code == RV_EINVAL);
    CHECK(rv_clip_retime(c, NAN, &err) == NULL);

    rv_clip *s = rv_clip_resample(c, 1.0 / 60, &err);
    CHECK(s && rv_clip_frames(s) == 61);
    CHECK_NEAR(rv_clip_duration(s), 1.0, 1e-12);
    CHECK(s && rv_clip_pose_distance(s, 30, c, 60, NULL) < 1e-9);
    CHECK(rv_clip_resample(c, 0, &err) == NULL);
    rv_clip_free(s), rv_clip_free(r), rv_clip_free(c), rv_clip_free(w);
}

static void test_cycles(void)
{
    /* strides of 1.2 s */
    rv_clip *w = walk(1.1, 1 / 0.6, 0, 4.8, RV_SYNTH_WALK);
    if (!w) return;
    rv_cycle cy[8];
    int n;
    rv_cycle_opts o;
    rv_cycle_opts_init(&o);
    o.duration = 1.1;
    rv_error err;
    CHECK(rv_clip_cycles(w, &o, cy, 8, &n, &err) == RV_OK);
    CHECK(n >= 3);
    if (n > 0) {
        CHECKF(abs(cy[0].last - cy[0].first - 144) <= 1, "best window %d..%d", cy[0].first,
               cy[0].last);
        CHECK(cy[0].error < 1e-3);
        CHECK_NEAR(cy[0].move.dx, 1.1 * 1.2, 0.01);
    }
    for (int i = 1; i < n; i++) CHECK(cy[i].score >= cy[i - 1].score);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++) CHECK(abs(cy[i].first - cy[j].first) >= 30);
    /* standing still is not a cycle */
    rv_clip *st = walk(0, 2, 0, 3, RV_SYNTH_WALK);
    CHECK(rv_clip_cycles(st, &o, cy, 8, &n, &err) == RV_OK && n == 0);
    o.min_speed = 0;
    CHECK(rv_clip_cycles(st, &o, cy, 8, &n, &err) == RV_OK && n > 0);
    rv_clip_free(st);
    o.duration = -1;
    CHECK(rv_clip_cycles(w, &o, cy, 8, &n, &err) == RV_EINVAL);
    rv_cycle_opts_init(&o);
    o.first = 100, o.last = 50;
    CHECK(rv_clip_cycles(w, &o, cy, 8, &n, &err) == RV_EINVAL);
    rv_cycle_opts_init(&o);
    o.duration = 10; /* longer than the clip */
    CHECK(rv_clip_cycles(w, &o, cy, 8, &n, &err) == RV_OK && n == 0);
    rv_clip_free(w);

    const char *path = mocap_file("cmu_142_08_happy_walk.bvh");
    if (!path) {
        printf("SKIP test_clip cycles of a capture: RIVALS_MOCAP is empty or missing\n");
        return;
    }
    rv_clip *c = rv_clip_load(path, NULL, &err);
    CHECK(c != NULL);
    rv_cycle_opts_init(&o);
    o.min_speed = 1;
    CHECK(rv_clip_cycles(c, &o, cy, 3, &n, &err) == RV_OK && n == 3);
    double dur = (cy[0].last - cy[0].first) * rv_clip_frame_time(c);
    CHECK(dur >= 0.8 && dur <= 1.2);
    CHECKF(cy[0].error < 0.05, "loop error %g m", cy[0].error);
    CHECK(cy[0].move.dx / dur > 1.2 && fabs(cy[0].move.dth) < 10 * DEG);
    rv_clip_free(c);
}

static double max_root_step(const rv_clip *c)
{
    double m = 0;
    for (int f = 1; f < rv_clip_frames(c); f++) {
        rv_m3 a = rv_node_rotation(&c->nodes[0], rv_clip_frame(c, f - 1));
        rv_m3 b = rv_node_rotation(&c->nodes[0], rv_clip_frame(c, f));
        m = fmax(m, rv_quat_angle(rv_quat_from_m3(a), rv_quat_from_m3(b)));
    }
    return m;
}

static void check_turn(const rv_clip *src, double total, const char *what)
{
    rv_error err;
    rv_clip *t = rv_clip_turn(src, total, &err);
    CHECKF(t != NULL, "%s: %s", what, err.msg);
    if (!t) return;
    rv_move m = rv_clip_deltas(t);
    CHECKF(fabs(m.dth - total) < 0.5 * DEG, "%s: turned %g degrees, asked %g", what, m.dth / DEG,
           total / DEG);
    CHECK(rv_clip_frames(t) == rv_clip_frames(src));
    double worst = 0, len0 = 0, len1 = 0;
    int nc = rv_clip_channels(src);
    for (int f = 0; f < rv_clip_frames(src); f++) {
        worst = fmax(worst, rv_clip_pose_distance(src, f, t, f, NULL));
        /* every joint but the root as captured, bit for bit */
        CHECK(!memcmp(rv_clip_frame(src, f) + 6, rv_clip_frame(t, f) + 6, (size_t)(nc - 6) * 8));
        if (f) {
            rv_pose a = rv_clip_ground(src, f - 1), b = rv_clip_ground(src, f);
            rv_pose c = rv_clip_ground(t, f - 1), d = rv_clip_ground(t, f);
            len0 += hypot(b.x - a.x, b.y - a.y), len1 += hypot(d.x - c.x, d.y - c.y);
        }
    }
    CHECKF(worst < 1e-9, "%s: the body moved relative to its path (%g m)", what, worst);
    CHECK_NEAR(len0, len1, 1e-9 * (1 + len0));
    /* the root turns smoothly: no step larger than the capture's plus the added turn rate */
    double add = fabs(total - rv_clip_deltas(src).dth) / (rv_clip_frames(src) - 1);
    CHECK(max_root_step(t) <= max_root_step(src) + add + 1e-9);
    rv_clip_free(t);
}

static void test_turn(void)
{
    rv_clip *w = walk(1.3, 2, 0, 1, RV_SYNTH_WALK);
    if (!w) return;
    double turns[] = {-90, -60, -30, 0, 15, 45, 90, 180};
    for (size_t i = 0; i < sizeof turns / sizeof turns[0]; i++)
        check_turn(w, turns[i] * DEG, "walk");
    rv_clip *arc = walk(1.0, 2, 40 * DEG, 1, RV_SYNTH_MARCH);
    check_turn(arc, 0, "arc straightened");
    check_turn(arc, -40 * DEG, "arc reversed");
    rv_clip_free(arc);
    rv_error err;
    CHECK(rv_clip_turn(w, INFINITY, &err) == NULL && err.code == RV_EINVAL);
    rv_clip *one = rv_clip_cut(w, 0, 0, NULL);
    CHECK(rv_clip_turn(one, 1, &err) == NULL && err.code == RV_EINVAL);
    rv_clip_free(one);
    rv_clip_free(w);

    const char *path = mocap_file("cmu_69_26_walk_turn_left.bvh");
    if (!path) {
        printf("SKIP test_clip turns of a capture: RIVALS_MOCAP is empty or missing\n");
        return;
    }
    rv_clip *c = rv_clip_load(path, NULL, &err);
    CHECK(c != NULL);
    if (!c) return;
    rv_clip *seg = rv_clip_cut(c, 278, 414, &err); /* the walk after the turn */
    check_turn(seg, -30 * DEG, "69_26 straight to right");
    check_turn(seg, 60 * DEG, "69_26 straight to left");
    rv_clip *turning = rv_clip_cut(c, 106, 275, &err); /* the +92 degree turn itself */
    CHECK(rv_clip_deltas(turning).dth > 70 * DEG);
    check_turn(turning, 0, "69_26 turn straightened");
    rv_clip_free(turning), rv_clip_free(seg), rv_clip_free(c);
}

static void test_synth(void)
{
    static const char *names[31] = {
        "Hips",         "LHipJoint",      "LeftUpLeg",      "LeftLeg",         "LeftFoot",
        "LeftToeBase",  "RHipJoint",      "RightUpLeg",     "RightLeg",        "RightFoot",
        "RightToeBase", "LowerBack",      "Spine",          "Spine1",          "Neck",
        "Neck1",        "Head",           "LeftShoulder",   "LeftArm",         "LeftForeArm",
        "LeftHand",     "LeftFingerBase", "LeftHandIndex1", "LThumb",          "RightShoulder",
        "RightArm",     "RightForeArm",   "RightHand",      "RightFingerBase", "RightHandIndex1",
        "RThumb"};
    for (int style = 0; style < 3; style++) {
        for (int k = 0; k < 3; k++) {
            double turn = (k - 1) * 50 * DEG, v = 0.5 + 0.5 * k;
            rv_clip *c = walk(v, style == RV_SYNTH_HOP ? 1 : 2, turn, 1, style);
            CHECK(c != NULL);
            if (!c) continue;
            CHECK(rv_clip_joints(c) == 31 && rv_clip_points(c) == 38 && rv_clip_channels(c) == 96);
            for (int j = 0; j < 31 && j < rv_clip_joints(c); j++)
                CHECKF(!strcmp(rv_clip_joint_name(c, j), names[j]), "joint %d is %s", j,
                       rv_clip_joint_name(c, j));
            CHECK(rv_clip_frames(c) == 121);
            rv_move m = rv_clip_deltas(c), e = {v, 0, turn};
            if (turn != 0) e.dx = v / turn * sin(turn), e.dy = v / turn * (1 - cos(turn));
            CHECKF(fabs(m.dx - e.dx) < 1e-9 && fabs(m.dy - e.dy) < 1e-9 &&
                       fabs(m.dth - e.dth) < 1e-9,
                   "style %d: (%g %g %g) expected (%g %g %g)", style, m.dx, m.dy, m.dth, e.dx, e.dy,
                   e.dth);
            CHECKF(rv_clip_loop_error(c, NULL) < 1e-6, "style %d loops with error %g", style,
                   rv_clip_loop_error(c, NULL));
            /* the feet reach the ground and never go below it */
            double lo = INFINITY, hi = -INFINITY, xyz[38 * 3];
            for (int f = 0; f < rv_clip_frames(c); f++) {
                rv_clip_positions(c, f, xyz, NULL);
                double l = INFINITY;
                for (int i = 0; i < 38; i++) l = fmin(l, xyz[3 * i + 2]);
                lo = fmin(lo, l), hi = fmax(hi, l);
            }
            CHECKF(fabs(lo) < 1e-6, "style %d: lowest point %g m", style, lo);
            if (style == RV_SYNTH_HOP) CHECKF(hi > 0.2, "hop: feet rise only %g m", hi);
            /* what the writer writes, the reader reads back */
            size_t len;
            char *text = rv_clip_write(c, -1, &len, NULL);
            rv_clip *d = rv_clip_parse(text, len, "synth", NULL, NULL);
            CHECK(d && rv_clip_frames(d) == 121 && !rv_clip_skipped_tpose(d));
            CHECK(d && rv_clip_pose_distance(c, 60, d, 60, NULL) < 1e-9);
            free(text);
            rv_clip_free(d);
            rv_clip_free(c);
        }
    }
    rv_synth_opts so;
    rv_synth_opts_init(&so);
    so.speed = -1;
    rv_error err;
    CHECK(rv_clip_synth(&so, &err) == NULL && err.code == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "speed");
    rv_synth_opts_init(&so);
    so.style = (rv_synth_style)7;
    CHECK(rv_clip_synth(&so, &err) == NULL && err.code == RV_EINVAL);

    const char *path = mocap_file("cmu_02_01_walk.bvh");
    if (!path) {
        printf("SKIP test_clip CMU skeleton check: RIVALS_MOCAP is empty or missing\n");
        return;
    }
    rv_clip *cmu = rv_clip_load(path, NULL, &err), *s = walk(1, 2, 0, 1, 0);
    char why[160];
    CHECKF(cmu && s && rv_clip_same_skeleton(cmu, s, why, sizeof why), "%s", why);
    rv_clip_free(cmu), rv_clip_free(s);
}

static void test_distance(void)
{
    path_def p = {1.0, 0, 0, 0, 0, 1, 120, 0, 0.056444, 0};
    rv_clip *a = walk(1, 2, 0, 1, 0), *b = path_clip(&p, 0, NULL);
    rv_error err;
    CHECK(rv_clip_pose_distance(a, 5, a, 5, &err) == 0);
    double d1 = rv_clip_pose_distance(a, 5, a, 50, &err),
           d2 = rv_clip_pose_distance(a, 50, a, 5, &err);
    CHECK(d1 > 0.01 && d1 == d2);
    CHECK(rv_clip_pose_distance(a, 0, b, 0, &err) < 0); /* other joint count */
    CHECK_STR_HAS(err.msg, "different skeletons");
    CHECK(rv_clip_pose_distance(a, -1, a, 0, &err) < 0);
    rv_clip_free(a), rv_clip_free(b);
}

int main(void)
{
    test_euler();
    test_deltas();
    test_sway();
    test_smooth_path();
    test_full_rotation();
    test_cut_retime();
    test_cycles();
    test_turn();
    test_synth();
    test_distance();
    return rvt_finish();
}
