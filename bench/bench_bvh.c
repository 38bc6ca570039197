/*
 * bench_bvh.c - BVH parse and write times for a 20 s, 120 fps, 31-joint
 * capture (targets: <= 50 ms each).  The capture is the longest shared CMU
 * take (01_01, 22.9 s) cut to 20 s when RIVALS_MOCAP has it, else a
 * procedural 20 s walk; either way it is written to a temporary file first.
 * Prints the best and the median of 9 runs of: parsing from memory, loading
 * the file (read + parse + ground track), writing the text exactly, and
 * saving the file atomically.
 *
 *   build/bench_bvh [capture.bvh]
 */
#include "rivals.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define RUNS 9

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void report(const char *what, double *t)
{
    qsort(t, RUNS, sizeof *t, cmp);
    printf("  %-34s best %7.2f ms   median %7.2f ms   %s\n", what, 1e3 * t[0], 1e3 * t[RUNS / 2],
           t[RUNS / 2] <= 0.050 ? "(target <= 50 ms: met)" : "(target <= 50 ms: MISSED)");
}

int main(int argc, char **argv)
{
    rv_error err;
    rv_clip *src = NULL;
    char from[1100] = "";
    const char *dir = getenv("RIVALS_MOCAP");
    if (argc > 1)
        snprintf(from, sizeof from, "%s", argv[1]);
    else if (dir && *dir)
        snprintf(from, sizeof from, "%s/cmu_01_01_forward_jumps_turn_around.bvh", dir);
    if (*from && access(from, R_OK) == 0) {
        rv_clip *c = rv_clip_load(from, NULL, &err);
        if (!c) {
            fprintf(stderr, "bench_bvh: %s\n", err.msg);
            return 1;
        }
        int n = (int)(20.0 / rv_clip_frame_time(c) + 0.5) + 1;
        if (n > rv_clip_frames(c)) n = rv_clip_frames(c);
        src = rv_clip_cut(c, 0, n - 1, &err);
        rv_clip_free(c);
    } else {
        rv_synth_opts so;
        rv_synth_opts_init(&so);
        so.duration = 20;
        so.turn = 2.0;
        src = rv_clip_synth(&so, &err);
        snprintf(from, sizeof from, "procedural walk (no capture found)");
        if (src) { /* round to 4 decimals as captures are, so the file reads like one */
            size_t len;
            char *t = rv_clip_write(src, 4, &len, &err);
            rv_clip_free(src);
            src = t ? rv_clip_parse(t, len, "procedural", NULL, &err) : NULL;
            free(t);
        }
    }
    if (!src) {
        fprintf(stderr, "bench_bvh: %s\n", err.msg);
        return 1;
    }
    char path[] = "/tmp/rivals_bench_XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return 1;
    close(fd);
    if (rv_clip_save(src, path, -1, &err)) {
        fprintf(stderr, "bench_bvh: %s\n", err.msg);
        return 1;
    }
    size_t len;
    char *text = rv_clip_write(src, -1, &len, &err);
    printf("bench_bvh: %s\n  %d frames at %.0f fps (%.2f s), %d joints, %d channels, %.2f MB of "
           "text\n",
           from, rv_clip_frames(src), 1 / rv_clip_frame_time(src), rv_clip_duration(src),
           rv_clip_joints(src), rv_clip_channels(src), len / 1e6);
    double tp[RUNS], tl[RUNS], tw[RUNS], ts[RUNS];
    for (int r = 0; r < RUNS; r++) {
        double t0 = now();
        rv_clip *c = rv_clip_parse(text, len, "bench", NULL, &err);
        tp[r] = now() - t0;
        rv_clip_free(c);
        t0 = now();
        c = rv_clip_load(path, NULL, &err);
        tl[r] = now() - t0;
        if (!c) {
            fprintf(stderr, "bench_bvh: %s\n", err.msg);
            return 1;
        }
        size_t n;
        t0 = now();
        char *t = rv_clip_write(c, -1, &n, &err);
        tw[r] = now() - t0;
        free(t);
        t0 = now();
        rv_clip_save(c, path, -1, &err);
        ts[r] = now() - t0;
        rv_clip_free(c);
    }
    report("parse (text in memory)", tp);
    report("load (read file, parse, track)", tl);
    report("write (exact text in memory)", tw);
    report("save (write file, atomic rename)", ts);
    free(text);
    unlink(path);
    rv_clip_free(src);
    return 0;
}
