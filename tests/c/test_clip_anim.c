/*
 * test_clip_anim.c - animation out.  Segments are chained the way a scene
 * plays them (each start pose is the previous start composed with the
 * previous segment's deltas), written as BVH and read back by an independent
 * reader written here (so the file is checked the way Blender's importer
 * reads it: the hierarchy's channel counts and every frame line's values).
 * Checked: the frame count; every joint's channel count; the root pose at
 * every segment start equals the scene's world pose within 1 cm and 0.5
 * degrees; the seams are continuous (no joint rotates more between two frames
 * than the captured motion does, while without a blend they jump); headings
 * stay continuous across +-pi; and every error path.
 */
#include "rivals.h"
#include "rvtest.h"

#include <unistd.h>

#define DEG (3.14159265358979323846 / 180)

/* ------------------------------------------------ an independent reader */

typedef struct ijoint {
    int nchan;
    char chan[6]; /* 'x','y','z' positions, 'X','Y','Z' rotations */
} ijoint;

typedef struct ibvh {
    int njoints, nchan, nframes;
    ijoint j[64];
    double ft;
    double *v; /* nframes * nchan */
} ibvh;

/* Returns 0 and a message on anything a strict importer would refuse. */
static int iread(const char *text, ibvh *b, char *why, size_t len)
{
    memset(b, 0, sizeof *b);
    const char *p = text;
    char word[64];
    int n, depth = 0;
    while (sscanf(p, " %63s%n", word, &n) == 1) {
        p += n;
        if (!strcmp(word, "ROOT") || !strcmp(word, "JOINT")) {
            if (b->njoints == 64) return snprintf(why, len, "too many joints"), 0;
            b->njoints++;
        } else if (!strcmp(word, "CHANNELS")) {
            ijoint *j = &b->j[b->njoints - 1];
            if (sscanf(p, " %d%n", &j->nchan, &n) != 1 || j->nchan < 0 || j->nchan > 6)
                return snprintf(why, len, "bad CHANNELS"), 0;
            p += n;
            for (int k = 0; k < j->nchan; k++) {
                if (sscanf(p, " %63s%n", word, &n) != 1) return snprintf(why, len, "channels"), 0;
                p += n;
                int axis = word[0] - 'X';
                if (axis < 0 || axis > 2) return snprintf(why, len, "channel %s", word), 0;
                j->chan[k] = (char)(strstr(word, "rotation") ? 'X' + axis : 'x' + axis);
            }
            b->nchan += j->nchan;
        } else if (!strcmp(word, "{"))
            depth++;
        else if (!strcmp(word, "}"))
            depth--;
        else if (!strcmp(word, "MOTION"))
            break;
    }
    if (depth != 0) return snprintf(why, len, "unbalanced braces"), 0;
    if (sscanf(p, " Frames: %d%n", &b->nframes, &n) != 1) return snprintf(why, len, "Frames"), 0;
    p += n;
    if (sscanf(p, " Frame Time: %lf%n", &b->ft, &n) != 1)
        return snprintf(why, len, "Frame Time"), 0;
    p += n;
    b->v = malloc((size_t)b->nframes * (size_t)b->nchan * sizeof *b->v);
    p = strchr(p, '\n');
    for (int f = 0; f < b->nframes; f++) {
        if (!p) return snprintf(why, len, "frame %d missing", f + 1), 0;
        p++;
        const char *e = strchr(p, '\n');
        int k = 0;
        char *end;
        for (;;) {
            double v = strtod(p, &end);
            if (end == p || (e && end > e)) break;
            if (k < b->nchan) b->v[(size_t)f * (size_t)b->nchan + (size_t)k] = v;
            k++;
            p = end;
        }
        if (k != b->nchan)
            return snprintf(why, len, "frame %d: %d values of %d", f + 1, k, b->nchan), 0;
        p = e;
    }
    if (p && strspn(p, " \r\n\t") != strlen(p))
        return snprintf(why, len, "data after the frames"), 0;
    return 1;
}

typedef struct m3 {
    double m[3][3];
} m3;

static m3 mul(m3 a, m3 b)
{
    m3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}

static m3 axis_rot(int axis, double deg)
{
    double c = cos(deg * DEG), s = sin(deg * DEG);
    m3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    r.m[i][i] = c, r.m[i][j] = -s, r.m[j][i] = s, r.m[j][j] = c;
    return r;
}

/* Joint j's local rotation at frame f (channel order as listed). */
static m3 irot(const ibvh *b, int f, int j)
{
    int col = 0;
    for (int q = 0; q < j; q++) col += b->j[q].nchan;
    m3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    for (int k = 0; k < b->j[j].nchan; k++) {
        char c = b->j[j].chan[k];
        if (c >= 'X' && c <= 'Z')
            r = mul(r, axis_rot(c - 'X', b->v[(size_t)f * (size_t)b->nchan + (size_t)(col + k)]));
    }
    return r;
}

/* The root on the ground, CMU axes: (z, x) * scale, heading of R (0,0,1). */
static rv_pose iroot(const ibvh *b, int f, double scale)
{
    double pos[3] = {0, 0, 0};
    for (int k = 0; k < b->j[0].nchan; k++) {
        char c = b->j[0].chan[k];
        if (c >= 'x' && c <= 'z') pos[c - 'x'] = b->v[(size_t)f * (size_t)b->nchan + (size_t)k];
    }
    m3 R = irot(b, f, 0);
    rv_pose p = {pos[2] * scale, pos[0] * scale, atan2(R.m[0][2], R.m[2][2])};
    return p;
}

static double angle_between(m3 a, m3 b)
{
    double tr = 0; /* trace of a^T b */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) tr += a.m[k][i] * b.m[k][i];
    double c = (tr - 1) / 2;
    return acos(c > 1 ? 1 : (c < -1 ? -1 : c));
}

/* Largest rotation of each joint between consecutive frames. */
static void max_steps(const ibvh *b, int f0, int f1, double *step)
{
    for (int j = 0; j < b->njoints; j++) {
        for (int f = f0 + 1; f <= f1; f++) {
            double a = angle_between(irot(b, f - 1, j), irot(b, f, j));
            if (a > step[j]) step[j] = a;
        }
    }
}

static int to_ibvh(const rv_clip *c, ibvh *b)
{
    size_t len;
    rv_error err;
    char *t = rv_clip_write(c, 6, &len, &err), why[128];
    int ok = t && iread(t, b, why, sizeof why);
    if (!ok) fprintf(stderr, "independent reader: %s\n", t ? why : err.msg);
    free(t);
    return ok;
}

/* ------------------------------------------------------------ the test */

typedef struct chain {
    rv_anim_segment seg[16];
    int n;
} chain;

static void make_chain(chain *ch, rv_clip **clips, int nclips, int n, rv_pose start, unsigned seed)
{
    rv_rng rng;
    rv_rng_seed(&rng, seed);
    ch->n = n;
    rv_pose w = start;
    for (int i = 0; i < n; i++) {
        const rv_clip *c = clips[rv_rng_next(&rng) % (uint64_t)nclips];
        ch->seg[i].clip = c;
        ch->seg[i].start = w;
        w = rv_pose_compose(w, rv_clip_deltas(c));
    }
}

/* The root of the written file at every segment start, against the world
 * pose: expect = world pose composed with the root's offset from the track
 * (none for procedural clips and raw tracks). */
static void check_chain(const chain *ch, const char *what, int offsets, int mixed)
{
    rv_error err;
    int first[16];
    rv_anim_opts o;
    rv_anim_opts_init(&o);
    rv_clip *a = rv_anim_build(ch->seg, ch->n, &o, first, &err);
    CHECKF(a != NULL, "%s: %s", what, err.msg);
    if (!a) return;
    int total = 1;
    for (int i = 0; i < ch->n; i++) total += rv_clip_frames(ch->seg[i].clip) - 1;
    CHECK(rv_clip_frames(a) == total);
    ibvh b;
    if (!to_ibvh(a, &b)) {
        CHECK(0);
        rv_clip_free(a);
        return;
    }
    CHECK(b.nframes == total);
    CHECK(b.njoints == rv_clip_joints(a));
    for (int j = 0; j < b.njoints && j < 64; j++)
        CHECK(b.j[j].nchan == rv_clip_joint_channels(ch->seg[0].clip, j, NULL));
    CHECK_NEAR(b.ft, rv_clip_frame_time(ch->seg[0].clip), 1e-6);
    double scale = rv_clip_options(a)->scale, worst_d = 0, worst_a = 0, worst_t = 0;
    for (int i = 0; i < ch->n; i++) {
        rv_pose w = ch->seg[i].start, g = rv_clip_ground(a, first[i]);
        worst_t = fmax(worst_t, hypot(g.x - w.x, g.y - w.y) + fabs(rv_wrap_pi(g.th - w.th)));
        rv_pose e = w;
        if (offsets) {
            /* with a blend, the root at a seam is where the previous segment left it */
            const rv_clip *c = i ? ch->seg[i - 1].clip : ch->seg[0].clip;
            int f = i ? rv_clip_frames(c) - 1 : 0;
            rv_move off = rv_pose_between(rv_clip_ground(c, f), rv_clip_root_raw(c, f));
            e = rv_pose_compose(w, off);
        }
        rv_pose r = iroot(&b, first[i], scale);
        worst_d = fmax(worst_d, hypot(r.x - e.x, r.y - e.y));
        worst_a = fmax(worst_a, fabs(rv_wrap_pi(r.th - e.th)));
    }
    CHECKF(worst_t < 1e-9, "%s: track off the world pose by %g", what, worst_t);
    CHECKF(worst_d < 0.01 && worst_a < 0.5 * DEG, "%s: root off by %g m, %g degrees", what, worst_d,
           worst_a / DEG);
    /* continuity: no joint steps more than the captured motion does */
    double src[64] = {0}, out[64] = {0}, raw[64] = {0};
    for (int i = 0; i < ch->n; i++) {
        ibvh s;
        if (!to_ibvh(ch->seg[i].clip, &s)) continue;
        max_steps(&s, 0, s.nframes - 1, src);
        free(s.v);
    }
    max_steps(&b, 0, b.nframes - 1, out);
    /* per joint; segments of different styles may differ a lot in a joint that
     * barely moves, so there the bound is the fastest captured joint */
    double bound[64], fastest = 0;
    for (int j = 1; j < b.njoints; j++) fastest = fmax(fastest, src[j]);
    for (int j = 1; j < b.njoints; j++)
        bound[j] = fmax(1.25 * src[j] + 0.2 * DEG, mixed ? fastest : 0);
    int jumps = 0;
    for (int j = 1; j < b.njoints; j++) { /* the root turns with the path edits */
        CHECKF(out[j] <= bound[j], "%s: joint %d steps %g degrees, captured %g", what, j,
               out[j] / DEG, src[j] / DEG);
    }
    /* the same without a blend jumps at the seams */
    o.blend = 0;
    rv_clip *nb = rv_anim_build(ch->seg, ch->n, &o, NULL, &err);
    ibvh c;
    if (nb && to_ibvh(nb, &c)) {
        max_steps(&c, 0, c.nframes - 1, raw);
        for (int j = 1; j < c.njoints; j++) jumps += raw[j] > bound[j];
        free(c.v);
    }
    if (offsets)
        CHECKF(jumps > 0, "%s: no seam jumps without a blend: the test shows nothing", what);
    rv_clip_free(nb);
    free(b.v);
    rv_clip_free(a);
}

static rv_clip *synth(double v, double turn, int style)
{
    rv_synth_opts so;
    rv_synth_opts_init(&so);
    so.speed = v, so.turn = turn, so.style = (rv_synth_style)style;
    return rv_clip_synth(&so, NULL);
}

static void test_procedural(void)
{
    rv_clip *w[4] = {synth(1.2, 0, 0), synth(1.2, 40 * DEG, 0), synth(1.2, -60 * DEG, 0),
                     synth(1.0, 20 * DEG, 2)};
    chain ch;
    rv_pose s0 = {3, -2, 2.5};
    make_chain(&ch, w, 4, 12, s0, 1);
    check_chain(&ch, "procedural", 0, 1);
    /* the heading crosses +-pi many times: the track and root stay continuous */
    rv_clip *spin = synth(1.0, 170 * DEG, 0);
    rv_clip *sp[1] = {spin};
    make_chain(&ch, sp, 1, 8, s0, 2);
    rv_anim_opts o;
    rv_anim_opts_init(&o);
    rv_clip *a = rv_anim_build(ch.seg, ch.n, &o, NULL, NULL);
    double jump = 0, rot = 0;
    ibvh b;
    for (int f = 1; a && f < rv_clip_frames(a); f++)
        jump = fmax(jump, fabs(rv_clip_ground(a, f).th - rv_clip_ground(a, f - 1).th));
    if (a && to_ibvh(a, &b)) {
        double st[64] = {0};
        max_steps(&b, 0, b.nframes - 1, st);
        rot = st[0];
        free(b.v);
    }
    /* 170 deg/s is 1.4 degrees a frame, plus the pelvis sway */
    CHECKF(jump < 0.05 && rot < 3 * DEG, "heading jumps %g rad, the root rotates %g degrees", jump,
           rot / DEG);
    rv_clip_free(a);
    rv_clip_free(spin);
    for (int i = 0; i < 4; i++) rv_clip_free(w[i]);
}

static void test_captures(void)
{
    const char *dir = getenv("RIVALS_MOCAP");
    char path[1024];
    snprintf(path, sizeof path, "%s/cmu_142_08_happy_walk.bvh", dir ? dir : "");
    if (!dir || !*dir || access(path, R_OK) != 0) {
        printf("SKIP test_clip_anim captures: RIVALS_MOCAP is empty or missing\n");
        return;
    }
    for (int raw = 0; raw < 2; raw++) {
        rv_clip_opts o;
        rv_clip_opts_init(&o);
        if (raw) o.smooth = 0;
        rv_error err;
        rv_clip *take = rv_clip_load(path, &o, &err);
        CHECK(take != NULL);
        if (!take) return;
        rv_clip *base = rv_clip_cut(take, 456, 589, &err);
        rv_clip *v[3] = {rv_clip_turn(base, -60 * DEG, NULL), rv_clip_turn(base, 0, NULL),
                         rv_clip_turn(base, 30 * DEG, NULL)};
        chain ch;
        rv_pose s0 = {-1, 4, -3.0};
        make_chain(&ch, v, 3, 10, s0, 3);
        check_chain(&ch, raw ? "142_08 raw heading" : "142_08", 1, 0);
        for (int i = 0; i < 3; i++) rv_clip_free(v[i]);
        rv_clip_free(base);
        rv_clip_free(take);
    }
}

static void test_errors(void)
{
    rv_error err;
    rv_anim_opts o;
    rv_anim_opts_init(&o);
    rv_clip *w = synth(1, 0, 0);
    rv_anim_segment s[2] = {{w, {0, 0, 0}}, {w, {1, 0, 0}}};
    CHECK(rv_anim_build(s, 0, &o, NULL, &err) == NULL && err.code == RV_EINVAL);
    s[1].clip = NULL;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "segment 2 has no clip");
    rv_clip *h = rv_clip_resample(w, 1.0 / 60, NULL);
    s[1].clip = h;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "segment 2 plays at 60 fps, segment 1 at 120 fps");
    const char *t = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition "
                    "Zrotation Yrotation Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\n"
                    "Frames: 2\nFrame Time: 0.0083333333333333332\n0 0 0 0 0 0\n0 0 1 0 0 0\n";
    rv_clip *other = rv_clip_parse(t, strlen(t), "other", NULL, NULL);
    s[1].clip = other;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "segment 2's skeleton differs");
    const char *t2 = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition "
                     "Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\n"
                     "Frame Time: 0.1\n0 0 0\n0 0 1\n";
    rv_clip *norot = rv_clip_parse(t2, strlen(t2), "norot", NULL, NULL);
    rv_anim_segment s1 = {norot, {0, 0, 0}};
    CHECK(rv_anim_build(&s1, 1, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "three different rotation channels");
    s[1].clip = w;
    s[1].start.x = NAN;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "non-finite");
    s[1].start.x = 1;
    o.blend = -1;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "blend");
    rv_anim_opts_init(&o);
    rv_clip *one = rv_clip_cut(w, 0, 0, NULL);
    s[1].clip = one;
    CHECK(rv_anim_build(s, 2, &o, NULL, &err) == NULL);
    CHECK_STR_HAS(err.msg, "segment 2 has 1 frame");
    s[1].clip = w;
    CHECK(rv_anim_write("/nonexistent/dir/a.bvh", s, 2, &o, &err) == RV_EIO);
    char p[] = "/tmp/rvtest_anim_XXXXXX";
    int fd = mkstemp(p);
    if (fd >= 0) close(fd);
    CHECK(rv_anim_write(p, s, 2, &o, &err) == RV_OK);
    rv_clip *back = rv_clip_load(p, NULL, &err);
    CHECK(back && rv_clip_frames(back) == 2 * 121 - 1);
    rv_clip_free(back);
    unlink(p);
    rv_clip_free(one), rv_clip_free(norot), rv_clip_free(other), rv_clip_free(h), rv_clip_free(w);
}

int main(void)
{
    test_procedural();
    test_captures();
    test_errors();
    return rvt_finish();
}
