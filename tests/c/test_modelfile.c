/*
 * test_modelfile.c - model files: save/load round trips (with and without
 * the reward table), and every way a file can be bad: missing, a directory,
 * foreign, a newer version, truncated at every length, any byte flipped,
 * trailing garbage.  Bad files give an error, never a crash or a leak; a
 * failed save leaves neither a temporary file nor a damaged target.
 */
#include "rivals.h"
#include "rvtest.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256];

static const char *tmp(const char *name)
{
    static char buf[512];
    snprintf(buf, sizeof buf, "%s/%s", dir, name);
    return buf;
}

static int my_reward(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                     rv_error *err)
{
    (void)ud, (void)err;
    *r = s->x - s2->x + 0.1 * a - 0.2 * b;
    return RV_OK;
}

/* A small trained model: builtin spring reward, or a callback reward. */
static rv_model *make_model(int builtin)
{
    static rv_move A[3] = {{1.0, 0.2, 0.5}, {1.2, 0, 0}, {1.0, -0.2, -0.5}};
    static rv_move B[2] = {{0.5, 0.1, 0.8}, {0.6, -0.1, -0.3}};
    static const char *na[3] = {"left", "straight", "right"}, *nb[2] = {"l", "r"};
    rv_posegame_def d;
    memset(&d, 0, sizeof d);
    d.name = "chase";
    d.grid = (rv_grid){4, 6, 5, 4};
    d.a = (rv_actionset_def){"JOY", 3, A, na, 1};
    d.b = (rv_actionset_def){"SLOW", 2, B, nb, 1.5};
    d.discount = 0.85;
    d.transition = RV_TRANSITION_PAPER;
    d.builtin = builtin ? RV_REWARD_SPRING : RV_REWARD_NONE;
    d.builtin_param = builtin ? 2.5 : 0;
    rv_error err;
    rv_posegame *g = rv_posegame_new(&d, &err);
    CHECK(rv_posegame_compile(g, builtin ? NULL : my_reward, NULL, &err) == RV_OK);
    rv_model *m = rv_posegame_train(g, NULL, &err);
    rv_posegame_free(g);
    return m;
}

static long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static unsigned char *read_all(const char *p, long *n)
{
    FILE *f = fopen(p, "rb");
    *n = file_size(p);
    unsigned char *b = malloc((size_t)*n);
    if (fread(b, 1, (size_t)*n, f) != (size_t)*n) *n = -1;
    fclose(f);
    return b;
}

static void write_all(const char *p, const unsigned char *b, long n)
{
    FILE *f = fopen(p, "wb");
    if (n > 0) fwrite(b, 1, (size_t)n, f);
    fclose(f);
}

static int same_model(const rv_model *a, const rv_model *b)
{
    const rv_posegame_def *da = rv_model_def(a), *db = rv_model_def(b);
    int ok = strcmp(da->name, db->name) == 0 && da->grid.radius == db->grid.radius &&
             da->grid.nx == db->grid.nx && da->grid.ny == db->grid.ny &&
             da->grid.ntheta == db->grid.ntheta && da->discount == db->discount &&
             da->transition == db->transition && da->builtin == db->builtin &&
             da->builtin_param == db->builtin_param && da->a.n == db->a.n && da->b.n == db->b.n &&
             strcmp(da->a.name, db->a.name) == 0 && strcmp(da->b.name, db->b.name) == 0 &&
             da->a.duration == db->a.duration;
    for (int i = 0; ok && i < da->a.n; i++)
        ok = strcmp(da->a.names[i], db->a.names[i]) == 0 &&
             memcmp(&da->a.moves[i], &db->a.moves[i], sizeof(rv_move)) == 0;
    for (int i = 0; ok && i < da->b.n; i++)
        ok = strcmp(da->b.names[i], db->b.names[i]) == 0 &&
             memcmp(&da->b.moves[i], &db->b.moves[i], sizeof(rv_move)) == 0;
    long n = rv_model_cells(a);
    ok = ok && n == rv_model_cells(b) &&
         memcmp(rv_model_values(a), rv_model_values(b), (size_t)n * sizeof(double)) == 0;
    const rv_train_info *ia = rv_model_info(a), *ib = rv_model_info(b);
    ok = ok && ia->sweeps == ib->sweeps && ia->residual == ib->residual &&
         ia->converged == ib->converged && ia->eval_sweeps == ib->eval_sweeps &&
         ia->lp.solves == ib->lp.solves;
    return ok;
}

static int no_temporaries(void)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int ok = 1;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp-")) ok = 0;
    closedir(d);
    return ok;
}

static void test_round_trip(void)
{
    rv_error err;
    for (int builtin = 0; builtin < 2; builtin++) {
        rv_model *m = make_model(builtin);
        CHECK(m != NULL);
        for (int with_r = 0; with_r < 2; with_r++) {
            const char *p = tmp("m.rvm");
            CHECK(rv_model_save(m, p, with_r, &err) == RV_OK);
            rv_model *l = rv_model_load(p, &err);
            CHECKF(l != NULL, "load: %s", err.msg);
            if (!l) continue;
            CHECK(same_model(m, l));
            CHECK((rv_model_rewards(l) != NULL) == with_r);
            if (with_r) {
                size_t n = (size_t)rv_model_cells(m) * 6;
                CHECK(memcmp(rv_model_rewards(l), rv_model_rewards(m), n * sizeof(double)) == 0);
            }
            /* the loaded model answers as the original */
            rv_pose s = {1.3, -0.7, 2.2};
            CHECK(rv_model_value(l, s) == rv_model_value(m, s));
            double v1, v2, x1[3], x2[3], y1[2], y2[2];
            int r1 = rv_model_strategy(m, s, NULL, NULL, NULL, NULL, &v1, x1, y1, &err);
            int r2 = rv_model_strategy(l, s, NULL, NULL, NULL, NULL, &v2, x2, y2, &err);
            CHECK(r1 == RV_OK);
            if (builtin || with_r) {
                CHECK(r2 == RV_OK);
                if (r1 == RV_OK && r2 == RV_OK) CHECK_NEAR(v1, v2, 1e-12);
            } else {
                /* saved without its rewards and not builtin: nothing to play with */
                CHECK(r2 == RV_EINVAL);
                CHECK_STR_HAS(err.msg, "no reward");
            }
            /* saving the loaded model gives the same bytes */
            if (with_r || builtin) {
                long n1, n2;
                unsigned char *b1 = read_all(p, &n1);
                CHECK(rv_model_save(l, tmp("m2.rvm"), with_r, &err) == RV_OK);
                unsigned char *b2 = read_all(tmp("m2.rvm"), &n2);
                CHECK(n1 == n2 && memcmp(b1, b2, (size_t)n1) == 0);
                free(b1);
                free(b2);
            }
            rv_model_free(l);
        }
        rv_model_free(m);
    }
    CHECK(no_temporaries());
}

static void test_bad_files(void)
{
    rv_error err;
    rv_model *m = make_model(1);
    const char *p = tmp("good.rvm");
    CHECK(rv_model_save(m, p, 1, &err) == RV_OK);
    long n;
    unsigned char *good = read_all(p, &n);
    CHECK(n > 48);

    CHECK(rv_model_load(tmp("missing.rvm"), &err) == NULL);
    CHECK(err.code == RV_EIO);
    CHECK_STR_HAS(err.msg, "missing.rvm");
    CHECK(rv_model_load(dir, &err) == NULL);
    CHECK(err.code == RV_EIO);
    CHECK(rv_model_load("", &err) == NULL);
    CHECK(rv_model_load(NULL, &err) == NULL);

    const char *q = tmp("bad.rvm");
    write_all(q, (const unsigned char *)"HIERARCHY\nROOT Hips\n", 20);
    CHECK(rv_model_load(q, &err) == NULL);
    CHECK(err.code == RV_EFORMAT);
    CHECK_STR_HAS(err.msg, "not a rivals model file");
    write_all(q, good, 0);
    CHECK(rv_model_load(q, &err) == NULL);

    /* a newer format version, with a consistent header checksum */
    unsigned char *b = malloc((size_t)n);
    memcpy(b, good, (size_t)n);
    b[8] = 2;
    write_all(q, b, n);
    CHECK(rv_model_load(q, &err) == NULL);
    CHECK(err.code == RV_EFORMAT);

    /* truncated at every length */
    int crashed_or_accepted = 0;
    for (long k = 0; k < n; k++) {
        write_all(q, good, k);
        rv_model *l = rv_model_load(q, &err);
        if (l || err.code != RV_EFORMAT) crashed_or_accepted++;
        rv_model_free(l);
    }
    CHECKF(crashed_or_accepted == 0, "%d truncations accepted", crashed_or_accepted);
    /* every byte flipped */
    int accepted = 0;
    for (long k = 0; k < n; k++) {
        memcpy(b, good, (size_t)n);
        b[k] ^= (unsigned char)(1u << (k % 8));
        write_all(q, b, n);
        rv_model *l = rv_model_load(q, &err);
        if (l) accepted++;
        rv_model_free(l);
    }
    CHECKF(accepted == 0, "%d corrupted files accepted", accepted);
    /* trailing garbage */
    unsigned char *c = malloc((size_t)n + 5);
    memcpy(c, good, (size_t)n);
    memcpy(c + n, "extra", 5);
    write_all(q, c, n + 5);
    CHECK(rv_model_load(q, &err) == NULL);
    free(c);
    free(b);
    free(good);

    /* a failed save leaves the target as it was and no temporary behind */
    CHECK(rv_model_save(m, tmp("nodir/x.rvm"), 0, &err) == RV_EIO);
    CHECK_STR_HAS(err.msg, "nodir");
    long before = file_size(p);
    CHECK(rv_model_save(m, "", 0, &err) == RV_EINVAL);
    CHECK(file_size(p) == before);
    CHECK(no_temporaries());
    rv_model_free(m);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/rivals-test-modelfile-XXXXXX");
    if (!mkdtemp(dir)) return 1;
    test_round_trip();
    test_bad_files();
    /* clean up */
    DIR *d = opendir(dir);
    struct dirent *e;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') unlink(tmp(e->d_name));
    closedir(d);
    rmdir(dir);
    return rvt_finish();
}
