/*
 * test_bvh.c - the BVH reader and writer: a small file in odd but legal
 * layouts (CRLF, tabs, extra blanks, any channel order), read -> write ->
 * read identity (hand-made, procedural and every shared capture), synthetic
 * T-pose detection, atomic saving, and every error path of the reader with
 * its file:line message (truncated files at every length, wrong channel
 * counts, non-numbers, bad keywords).
 */
#include "rivals.h"
#include "rvtest.h"

#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>

/* Root with position and rotation in an unusual order, a child with rotation
 * only, a child with no channels, end sites; CRLF and LF mixed, tabs and
 * trailing blanks. */
static const char *small =
    "HIERARCHY\r\n"
    "ROOT Hips\r\n"
    "{\r\n"
    "\tOFFSET 0.5 1 -2  \r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Xrotation Zrotation Yrotation \r\n"
    "\tJOINT Left Leg\n"
    "\t{\n"
    "\t\tOFFSET 1.25 -3.5 0\n"
    "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -4 0\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT Tail\r\n"
    "\t{\r\n"
    "\t\tOFFSET 0 0 -1e-1\r\n"
    "\t\tCHANNELS 0\r\n"
    "\t\tEnd Site\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 0 0 -1\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "}\r\n"
    "MOTION\r\n"
    "Frames: 3\r\n"
    "Frame Time: .0083333\r\n"
    "1 2 3 4 5 6 7 8 9\r\n"
    "  -1.5\t2.25 -0.000001 10 20 30 -40 -50 -60   \n"
    "0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9\r\n";

static rv_clip *parse(const char *text, rv_error *err)
{
    rv_clip_opts o;
    rv_clip_opts_init(&o);
    o.tpose = 0;
    o.smooth = 0;
    return rv_clip_parse(text, strlen(text), "small.bvh", &o, err);
}

/* Same skeleton, offsets, frame time and bit-identical frames. */
static int identical(const rv_clip *a, const rv_clip *b)
{
    if (rv_clip_frames(a) != rv_clip_frames(b) || rv_clip_channels(a) != rv_clip_channels(b) ||
        rv_clip_joints(a) != rv_clip_joints(b) || rv_clip_frame_time(a) != rv_clip_frame_time(b))
        return 0;
    for (int j = 0; j < rv_clip_joints(a); j++) {
        int fa, fb;
        if (strcmp(rv_clip_joint_name(a, j), rv_clip_joint_name(b, j)) ||
            rv_clip_joint_parent(a, j) != rv_clip_joint_parent(b, j) ||
            rv_clip_joint_channels(a, j, &fa) != rv_clip_joint_channels(b, j, &fb) || fa != fb)
            return 0;
    }
    for (int f = 0; f < rv_clip_frames(a); f++)
        if (memcmp(rv_clip_frame(a, f), rv_clip_frame(b, f),
                   (size_t)rv_clip_channels(a) * sizeof(double)))
            return 0;
    return 1;
}

static rv_clip *roundtrip(const rv_clip *c, int decimals)
{
    rv_error err;
    size_t len;
    char *text = rv_clip_write(c, decimals, &len, &err);
    if (!text) return NULL;
    rv_clip_opts o = *rv_clip_options(c);
    o.tpose = 0;
    rv_clip *d = rv_clip_parse(text, len, "roundtrip", &o, &err);
    if (!d) fprintf(stderr, "roundtrip: %s\n", err.msg);
    free(text);
    return d;
}

static void test_small(void)
{
    rv_error err;
    rv_clip *c = parse(small, &err);
    CHECKF(c != NULL, "%s", err.msg);
    if (!c) return;
    CHECK(rv_clip_frames(c) == 3);
    CHECK(rv_clip_joints(c) == 3);
    CHECK(rv_clip_channels(c) == 9);
    CHECK(!strcmp(rv_clip_joint_name(c, 1), "Left Leg")); /* names may hold spaces */
    CHECK(!strcmp(rv_clip_joint_name(c, 2), "Tail"));
    CHECK(rv_clip_joint_parent(c, 0) == -1 && rv_clip_joint_parent(c, 2) == 0);
    int first;
    CHECK(rv_clip_joint_channels(c, 1, &first) == 3 && first == 6);
    CHECK(rv_clip_joint_channels(c, 2, &first) == 0);
    CHECK(rv_clip_points(c) == 5); /* 3 joints + 2 end sites */
    CHECK_NEAR(rv_clip_frame_time(c), 0.0083333, 0);
    CHECK(rv_clip_frame(c, 1)[0] == -1.5 && rv_clip_frame(c, 1)[1] == 2.25);
    CHECK(rv_clip_frame(c, 1)[2] == -0.000001);
    CHECK(rv_clip_frame(c, 2)[8] == 0.9);
    CHECK(rv_clip_frame(c, 3) == NULL);

    rv_clip *d = roundtrip(c, -1);
    CHECK(d && identical(c, d));
    rv_clip *e = d ? roundtrip(d, -1) : NULL;
    CHECK(e && identical(d, e));
    rv_clip_free(e);
    rv_clip_free(d);
    rv_clip_free(c);
}

/* Every prefix of a valid file either fails cleanly with a message naming the
 * file and a line, or (only the whole file) parses. */
static void test_truncated(void)
{
    size_t n = strlen(small);
    int fails = 0, ok = 0, named = 0;
    for (size_t k = 0; k < n; k++) {
        char *t = malloc(k + 1);
        memcpy(t, small, k);
        t[k] = 0;
        rv_error err = {0, ""};
        rv_clip_opts o;
        rv_clip_opts_init(&o);
        rv_clip *c = rv_clip_parse(t, k, "cut.bvh", &o, &err);
        if (c) {
            /* only a cut inside the last number or its line end goes unseen:
             * "0.9", "0." and "0" are all numbers */
            CHECKF(k >= n - 4, "a prefix of %zu of %zu bytes parsed", k, n);
            ok++;
            rv_clip_free(c);
        } else {
            fails++;
            if (err.code == RV_EFORMAT && strstr(err.msg, "cut.bvh:") &&
                strstr(err.msg, "expected"))
                named++;
        }
        free(t);
    }
    CHECKF(ok <= 4, "%d prefixes parsed", ok);
    CHECK(fails >= (int)n - 4);
    CHECKF(named == fails, "%d of %d failures named the file, line and what was expected", named,
           fails);
}

static void expect_error(const char *text, int code, const char *has, const char *has2)
{
    rv_error err = {0, ""};
    rv_clip *c = parse(text, &err);
    CHECKF(c == NULL, "parsed: %.60s", text);
    rv_clip_free(c);
    CHECKF(err.code == code, "code %d, message %s", err.code, err.msg);
    CHECK_STR_HAS(err.msg, has);
    if (has2) CHECK_STR_HAS(err.msg, has2);
}

/* small with its text from `from` replaced by `to` (first occurrence). */
static char *edit(const char *from, const char *to)
{
    const char *p = strstr(small, from);
    size_t a = (size_t)(p - small), lf = strlen(from), lt = strlen(to), n = strlen(small);
    char *t = malloc(n - lf + lt + 1);
    memcpy(t, small, a);
    memcpy(t + a, to, lt);
    memcpy(t + a + lt, p + lf, n - a - lf + 1);
    return t;
}

static void test_errors(void)
{
    char *t;
    t = edit("4 5 6 7 8 9\r\n", "4 5 6 7 8\r\n");
    expect_error(t, RV_EFORMAT, "small.bvh:28: frame 1 has 8 values, expected 9", NULL);
    free(t);
    t = edit("4 5 6 7 8 9\r\n", "4 5 6 7 8 9 10\r\n");
    expect_error(t, RV_EFORMAT, "frame 1 has 10 values, expected 9", NULL);
    free(t);
    t = edit("20 30", "20 abc");
    expect_error(t, RV_EFORMAT, "small.bvh:29: frame 2, value 6: expected a number, found 'abc'",
                 NULL);
    free(t);
    t = edit("20 30", "20 1.2.3");
    expect_error(t, RV_EFORMAT, "expected a number, found '1.2.3'", NULL);
    free(t);
    t = edit("20 30", "20 nan");
    expect_error(t, RV_EFORMAT, "expected a number, found 'nan'", NULL);
    free(t);
    t = edit("20 30", "20 1e999");
    expect_error(t, RV_EFORMAT, "expected a number", NULL);
    free(t);
    t = edit("Frames: 3", "Frames: 4");
    expect_error(t, RV_EFORMAT, "expected 4 frames, found 3", "truncated");
    free(t);
    t = edit("Frames: 3", "Frames: 2");
    expect_error(t, RV_EFORMAT, "expected the end of the file after 2 frames", NULL);
    free(t);
    t = edit("Frames: 3", "Frames: -1");
    expect_error(t, RV_EFORMAT, "expected a frame count >= 1", NULL);
    free(t);
    t = edit("Frames: 3", "Frames: 2.5");
    expect_error(t, RV_EFORMAT, "expected a frame count >= 1", NULL);
    free(t);
    t = edit("Frames: 3", "Frames: 100000000");
    expect_error(t, RV_EFORMAT, "file is too short", NULL);
    free(t);
    t = edit("Frame Time: .0083333", "Frame Time: 0");
    expect_error(t, RV_EFORMAT, "expected a frame time > 0", NULL);
    free(t);
    t = edit("Frame Time: .0083333", "Frame Time: x");
    expect_error(t, RV_EFORMAT, "expected the frame time in seconds, found 'x'", NULL);
    free(t);
    t = edit("CHANNELS 3 Yrotation", "CHANNELS 3 Wrotation");
    expect_error(t, RV_EFORMAT, "small.bvh:9: expected a channel name", "'Wrotation'");
    free(t);
    t = edit("CHANNELS 3 Yrotation", "CHANNELS 7 Yrotation");
    expect_error(t, RV_EFORMAT, "expected a channel count from 0 to 6, found 7", NULL);
    free(t);
    t = edit("OFFSET 1.25 -3.5 0", "OFFSET 1.25 -3.5");
    expect_error(t, RV_EFORMAT, "small.bvh:9: expected a number (OFFSET x y z), found 'CHANNELS'",
                 NULL);
    free(t);
    t = edit("MOTION", "MOTON");
    expect_error(t, RV_EFORMAT, "expected MOTION, found 'MOTON'", NULL);
    free(t);
    t = edit("HIERARCHY", "HIERARCH");
    expect_error(t, RV_EFORMAT, "small.bvh:1: expected 'HIERARCHY'", NULL);
    free(t);
    t = edit("\t\t\tOFFSET 0 -4 0\n", "\t\t\tOFFSET 0 -4 0\nCHANNELS 1 Xrotation\n");
    expect_error(t, RV_EFORMAT, "in an End Site", NULL);
    free(t);
    t = edit("\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n",
             "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n\t\tCHANNELS 0\n");
    expect_error(t, RV_EFORMAT, "one CHANNELS line per joint", NULL);
    free(t);
    t = edit("\t\tOFFSET 1.25 -3.5 0\n", "");
    expect_error(t, RV_EFORMAT, "expected OFFSET", NULL);
    free(t);
    t = edit("\tJOINT Tail", "\tBONE Tail");
    expect_error(t, RV_EFORMAT, "expected OFFSET, CHANNELS, JOINT, End Site or }", "'BONE'");
    free(t);
    t = edit("MOTION", "ROOT Other\r\n{\r\nOFFSET 0 0 0\r\n}\r\nMOTION");
    expect_error(t, RV_EFORMAT, "a second ROOT", NULL);
    free(t);
    expect_error("", RV_EFORMAT, "expected 'HIERARCHY', found the end of the file", NULL);

    rv_error err;
    rv_clip *c = rv_clip_load("/nonexistent/dir/x.bvh", NULL, &err);
    CHECK(c == NULL && err.code == RV_EIO);
    CHECK_STR_HAS(err.msg, "/nonexistent/dir/x.bvh: cannot open");
}

static void test_save(void)
{
    rv_error err;
    rv_clip *c = parse(small, &err);
    if (!c) return;
    char dir[] = "/tmp/rvtest_bvh_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char path[256], bad[300];
    snprintf(path, sizeof path, "%s/out.bvh", dir);
    CHECK(rv_clip_save(c, path, -1, &err) == RV_OK);
    rv_clip_opts o;
    rv_clip_opts_init(&o);
    o.tpose = 0;
    rv_clip *d = rv_clip_load(path, &o, &err);
    CHECK(d && identical(c, d));
    rv_clip_free(d);
    struct stat st;
    CHECK(stat(path, &st) == 0 && (st.st_mode & 0444) == 0444);
    /* fixed decimals */
    CHECK(rv_clip_save(c, path, 2, &err) == RV_OK);
    d = rv_clip_load(path, &o, &err);
    CHECK(d && fabs(rv_clip_frame(d, 1)[2]) == 0 && rv_clip_frame(d, 1)[1] == 2.25);
    rv_clip_free(d);
    /* a folder that does not exist: RV_EIO, nothing left behind */
    snprintf(bad, sizeof bad, "%s/missing/out.bvh", dir);
    CHECK(rv_clip_save(c, bad, -1, &err) == RV_EIO);
    CHECK_STR_HAS(err.msg, "missing/out.bvh");
    int n = 0;
    DIR *dp = opendir(dir);
    for (struct dirent *e; dp && (e = readdir(dp));)
        if (e->d_name[0] != '.') n++;
    if (dp) closedir(dp);
    CHECKF(n == 1, "%d files in the folder (temporary files left?)", n);
    unlink(path);
    rmdir(dir);
    rv_clip_free(c);
}

/* A procedural walk with a synthetic T-pose put in front: detected, skipped. */
static void test_tpose(void)
{
    rv_error err;
    rv_synth_opts so;
    rv_synth_opts_init(&so);
    so.duration = 2;
    rv_clip *w = rv_clip_synth(&so, &err);
    CHECK(w != NULL);
    if (!w) return;
    size_t len;
    char *text = rv_clip_write(w, -1, &len, &err);
    /* frame count + 1 and a zero-rotation frame at the root's first position */
    char *motion = strstr(text, "Frames: ");
    char *data = strstr(motion, "\n") + 1;
    data = strstr(data, "\n") + 1; /* after "Frame Time:" */
    size_t cap = len + 4096;
    char *t = malloc(cap);
    size_t o = (size_t)(motion - text);
    memcpy(t, text, o);
    o += (size_t)snprintf(t + o, cap - o, "Frames: %d\nFrame Time: 0.0083333333333333332\n",
                          rv_clip_frames(w) + 1);
    const double *f0 = rv_clip_frame(w, 0);
    o += (size_t)snprintf(t + o, cap - o, "%.17g %.17g %.17g", f0[0], f0[1], f0[2]);
    for (int k = 3; k < rv_clip_channels(w); k++) o += (size_t)snprintf(t + o, cap - o, " 0");
    t[o++] = '\n';
    memcpy(t + o, data, len - (size_t)(data - text) + 1);
    rv_clip_opts opt;
    rv_clip_opts_init(&opt);
    rv_clip *c = rv_clip_parse(t, strlen(t), "tpose.bvh", &opt, &err);
    CHECKF(c != NULL, "%s", err.msg);
    if (c) {
        CHECK(rv_clip_skipped_tpose(c) == 1);
        CHECK(rv_clip_frames(c) == rv_clip_frames(w));
        CHECK(!memcmp(rv_clip_frame(c, 0), rv_clip_frame(w, 0),
                      (size_t)rv_clip_channels(w) * sizeof(double)));
    }
    rv_clip_free(c);
    opt.tpose = 0; /* keep it */
    c = rv_clip_parse(t, strlen(t), "tpose.bvh", &opt, &err);
    CHECK(c && rv_clip_skipped_tpose(c) == 0 && rv_clip_frames(c) == rv_clip_frames(w) + 1);
    rv_clip_free(c);
    /* the walk itself has no T-pose */
    rv_clip_opts_init(&opt);
    c = rv_clip_parse(text, len, "walk.bvh", &opt, &err);
    CHECK(c && rv_clip_skipped_tpose(c) == 0 && rv_clip_frames(c) == rv_clip_frames(w));
    rv_clip *d = c ? roundtrip(c, -1) : NULL;
    CHECK(d && identical(c, d));
    rv_clip_free(d);
    rv_clip_free(c);
    free(t);
    free(text);
    rv_clip_free(w);
}

static void test_captures(void)
{
    const char *dir = getenv("RIVALS_MOCAP");
    DIR *dp = dir && *dir ? opendir(dir) : NULL;
    if (!dp) {
        printf("SKIP test_bvh captures: RIVALS_MOCAP is empty or missing\n");
        return;
    }
    int files = 0;
    for (struct dirent *e; (e = readdir(dp));) {
        size_t n = strlen(e->d_name);
        if (n < 5 || strcmp(e->d_name + n - 4, ".bvh")) continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        rv_error err;
        rv_clip *c = rv_clip_load(path, NULL, &err);
        CHECKF(c != NULL, "%s", err.msg);
        if (!c) continue;
        files++;
        CHECKF(rv_clip_joints(c) == 31, "%s: %d joints", e->d_name, rv_clip_joints(c));
        CHECK(fabs(1 / rv_clip_frame_time(c) - 120) < 0.01);
        int tpose = strstr(e->d_name, "01_01") || strstr(e->d_name, "02_01");
        CHECKF(rv_clip_skipped_tpose(c) == tpose, "%s: T-pose %d", e->d_name,
               rv_clip_skipped_tpose(c));
        rv_clip *d = roundtrip(c, -1);
        CHECKF(d && identical(c, d), "%s: read -> write -> read differs", e->d_name);
        rv_clip_free(d);
        rv_clip_free(c);
    }
    closedir(dp);
    CHECKF(files >= 13, "%d captures read", files);
}

int main(void)
{
    test_small();
    test_truncated();
    test_errors();
    test_save();
    test_tpose();
    test_captures();
    return rvt_finish();
}
