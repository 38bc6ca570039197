/*
 * test_scene.c - the scene engine without trained models: policies here are
 * small deterministic functions of the pair state, so that the tests check
 * the scene's own behaviour (determinism by seed, segment composition, the
 * team rule, first contacts of bullets and captures, error paths), plus the
 * spatial grid against brute force, the root arc and the PNG writer.
 */
#include "rivals.h"
#include "rv_spatial.h"
#include "rvtest.h"

#include <dirent.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

/* ------------------------------------------------------------ policies */

typedef struct fake {
    int na, nb;
    long calls;
} fake;

/* a value that prefers B near and in front of A */
static double fake_value(void *ud, rv_pose s)
{
    (void)ud;
    return -hypot(s.x, s.y) + 0.5 * cos(atan2(s.y, s.x)) + 0.1 * sin(s.th);
}

static int fake_strategy(void *ud, rv_pose s, double *value, double *x, double *y, rv_error *err)
{
    (void)err;
    fake *f = ud;
    f->calls++;
    double sx = 0, sy = 0;
    for (int a = 0; a < f->na; a++) sx += x[a] = 1 + a * fabs(sin(3 * s.x + a * s.y + s.th));
    for (int b = 0; b < f->nb; b++) sy += y[b] = 1 + b * fabs(cos(2 * s.y - b * s.x));
    for (int a = 0; a < f->na; a++) x[a] /= sx;
    for (int b = 0; b < f->nb; b++) y[b] /= sy;
    *value = fake_value(ud, s);
    return RV_OK;
}

static int fail_strategy(void *ud, rv_pose s, double *value, double *x, double *y, rv_error *err)
{
    (void)ud, (void)s, (void)value, (void)x, (void)y;
    return rv_seterr(err, RV_ECALLBACK, "policy refused");
}

static const rv_move FIVE[5] = {
    {1.0, 0, 0}, {0.9, 0.25, 0.5}, {0.9, -0.25, -0.5}, {0.6, 0.4, 1.0}, {0.6, -0.4, -1.0}};
static const rv_move SLOW3[3] = {{0.45, 0, 0}, {0.4, 0.1, 0.5}, {0.4, -0.1, -0.5}};

static fake FA = {5, 3, 0};

static rv_scene *two_team_scene(uint64_t seed, int na, int nb, double spread, double radius)
{
    rv_scene_opts o;
    rv_scene_opts_init(&o);
    o.seed = seed;
    o.radius = radius;
    rv_error err;
    rv_scene *sc = rv_scene_new(&o, &err);
    int A = rv_scene_add_set(sc, "FIVE", 5, FIVE, 1, &err);
    int B = rv_scene_add_set(sc, "SLOW3", 3, SLOW3, 1, &err);
    rv_scene_policy p = {5, 3, fake_value, fake_strategy, NULL, &FA};
    rv_scene_add_pairing(sc, A, B, &p, &err);
    rv_rng r;
    rv_rng_seed(&r, 99);
    for (int i = 0; i < na + nb; i++) {
        rv_pose w = {spread * (rv_rng_uniform(&r) - 0.5), spread * (rv_rng_uniform(&r) - 0.5),
                     6.283 * rv_rng_uniform(&r)};
        rv_scene_add_character(sc, i < na ? RV_TEAM_A : RV_TEAM_B, i < na ? A : B, w, &err);
    }
    return sc;
}

static void test_arc(void)
{
    for (int k = 0; k < 5; k++) {
        rv_pose p0 = rv_move_arc(FIVE[k], 0), p1 = rv_move_arc(FIVE[k], 1);
        CHECK(p0.x == 0 && p0.y == 0 && p0.th == 0);
        CHECK(p1.x == FIVE[k].dx && p1.y == FIVE[k].dy && p1.th == FIVE[k].dth);
        /* smooth: no jump between close samples */
        double worst = 0;
        rv_pose prev = p0;
        for (int i = 1; i <= 100; i++) {
            rv_pose p = rv_move_arc(FIVE[k], i / 100.0);
            double d = hypot(p.x - prev.x, p.y - prev.y);
            if (d > worst) worst = d;
            prev = p;
        }
        CHECKF(worst < 0.03, "arc %d step %g", k, worst);
    }
    rv_move st = {1.5, 0, 0};
    for (int i = 0; i <= 10; i++) {
        rv_pose p = rv_move_arc(st, i / 10.0);
        CHECK_NEAR(p.x, 0.15 * i, 1e-12);
        CHECK(p.y == 0 && p.th == 0);
    }
    rv_move back = {-0.5, 0, 0};
    CHECK_NEAR(rv_move_arc(back, 0.5).x, -0.25, 1e-12);
}

static void test_spatial(void)
{
    rv_rng r;
    rv_rng_seed(&r, 7);
    enum { N = 500 };
    int ids[N], out[N];
    double x[N], y[N];
    for (int round = 0; round < 4; round++) {
        int n = round == 0 ? 1 : (round == 1 ? 17 : N);
        double spread = round == 3 ? 1000 : 40;
        for (int i = 0; i < n; i++) {
            ids[i] = i * 2 + 1;
            x[i] = spread * (rv_rng_uniform(&r) - 0.5);
            y[i] = (round == 2 ? 0.01 : spread) * (rv_rng_uniform(&r) - 0.5);
        }
        if (round == 1) x[3] = x[4], y[3] = y[4]; /* a tie */
        rv_spatial sp;
        rv_spatial_init(&sp);
        rv_error err;
        CHECK(rv_spatial_build(&sp, n, ids, x, y, 3.0, &err) == RV_OK);
        int bad_within = 0, bad_near = 0;
        for (int q = 0; q < 300; q++) {
            double qx = 1.5 * spread * (rv_rng_uniform(&r) - 0.5);
            double qy = 1.5 * spread * (rv_rng_uniform(&r) - 0.5);
            if (q == 0 && n > 4) qx = x[3], qy = y[3];
            double rad = 10 * rv_rng_uniform(&r);
            int m = rv_spatial_within(&sp, qx, qy, rad, out), k = 0, sorted = 1;
            for (int i = 0; i < m - 1; i++) sorted &= out[i] < out[i + 1];
            for (int i = 0; i < n; i++) {
                if (hypot(x[i] - qx, y[i] - qy) > rad) continue;
                if (k >= m || out[k] != ids[i]) bad_within++;
                k++;
            }
            if (k != m || !sorted) bad_within++;
            int best = -1;
            double bd = INFINITY, d;
            for (int i = 0; i < n; i++) {
                double e = (x[i] - qx) * (x[i] - qx) + (y[i] - qy) * (y[i] - qy);
                if (e < bd) bd = e, best = ids[i];
            }
            int got = rv_spatial_nearest(&sp, qx, qy, &d);
            if (got != best || fabs(d - sqrt(bd)) > 1e-12) bad_near++;
        }
        CHECKF(bad_within == 0, "round %d: %d wrong disk queries", round, bad_within);
        CHECKF(bad_near == 0, "round %d: %d wrong nearest", round, bad_near);
        rv_spatial_clear(&sp);
    }
    rv_spatial sp;
    rv_spatial_init(&sp);
    rv_error err;
    CHECK(rv_spatial_build(&sp, 0, ids, x, y, 1, &err) == RV_OK);
    CHECK(rv_spatial_nearest(&sp, 0, 0, NULL) == -1);
    CHECK(rv_spatial_within(&sp, 0, 0, 5, out) == 0);
    rv_spatial_clear(&sp);
}

static int same_scene(const rv_scene *a, const rv_scene *b)
{
    if (rv_scene_count(a) != rv_scene_count(b) || rv_scene_time(a) != rv_scene_time(b)) return 0;
    for (int i = 0; i < rv_scene_count(a); i++) {
        long na, nb;
        const rv_scene_decision *da = rv_scene_decisions(a, i, &na);
        const rv_scene_decision *db = rv_scene_decisions(b, i, &nb);
        if (na != nb || memcmp(da, db, (size_t)na * sizeof *da) != 0) return 0;
    }
    long fa, fb;
    const rv_pose *pa = rv_scene_frames(a, &fa), *pb = rv_scene_frames(b, &fb);
    return fa == fb && memcmp(pa, pb, (size_t)fa * (size_t)rv_scene_count(a) * sizeof *pa) == 0;
}

static void test_determinism(void)
{
    rv_error err;
    rv_scene *a = two_team_scene(5, 20, 30, 30, 8), *b = two_team_scene(5, 20, 30, 30, 8);
    rv_scene *c = two_team_scene(6, 20, 30, 30, 8);
    CHECK(rv_scene_run_until(a, 20, &err) == RV_OK);
    CHECK(rv_scene_run_until(b, 20, &err) == RV_OK);
    CHECK(rv_scene_run_until(c, 20, &err) == RV_OK);
    CHECK(rv_scene_time(a) == 20);
    CHECK(same_scene(a, b));
    CHECK(!same_scene(a, c));
    long nf;
    rv_scene_frames(a, &nf);
    CHECK(nf == 20 * 30 + 1);
    rv_scene_free(a), rv_scene_free(b), rv_scene_free(c);
}

/* decisions compose, states are pair states, strategies are the policy's,
 * and the team rule picks the max-V (A) or min-V (B) opponent in radius */
static void test_decisions(void)
{
    rv_error err;
    double radius = 6;
    rv_scene *sc = two_team_scene(11, 15, 25, 40, radius);
    CHECK(rv_scene_run_until(sc, 12, &err) == RV_OK);
    int n = rv_scene_count(sc), bad_compose = 0, bad_state = 0, bad_strat = 0, bad_rule = 0;
    int nearest_used = 0, solves_shared = 0;
    const double *strat = rv_scene_strategies(sc);
    long nd0;
    rv_scene_decisions(sc, 0, &nd0);
    CHECK(nd0 == 12);
    for (long k = 0; k < nd0; k++) {
        /* poses of everyone at decision k */
        for (int i = 0; i < n; i++) {
            rv_scene_char ci;
            rv_scene_character(sc, i, &ci);
            long nd;
            const rv_scene_decision *d = rv_scene_decisions(sc, i, &nd);
            if (k == 0 && memcmp(&d[0].pose, &ci.start, sizeof ci.start) != 0) bad_compose++;
            if (k + 1 < nd) {
                rv_move m = rv_scene_set_move(sc, ci.set, d[k].action);
                rv_pose w = rv_pose_compose(d[k].pose, m);
                if (memcmp(&w, &d[k + 1].pose, sizeof w) != 0) bad_compose++;
            }
            int j = d[k].opponent;
            long ndj;
            const rv_scene_decision *dj = rv_scene_decisions(sc, j, &ndj);
            rv_pose pA = ci.team == RV_TEAM_A ? d[k].pose : dj[k].pose;
            rv_pose pB = ci.team == RV_TEAM_A ? dj[k].pose : d[k].pose;
            rv_pose s = rv_pair_state(pA, pB);
            if (memcmp(&s, &d[k].state, sizeof s) != 0) bad_state++;
            double x[5], y[3], v;
            fake f = {5, 3, 0};
            fake_strategy(&f, s, &v, x, y, &err);
            const double *mine = ci.team == RV_TEAM_A ? x : y;
            for (int a = 0; a < (ci.team == RV_TEAM_A ? 5 : 3); a++)
                if (mine[a] != strat[d[k].strategy + a]) bad_strat++;
            if (v != d[k].value) bad_strat++;
            /* brute-force team rule */
            int best = -1, inrange = 0;
            double bv = 0, bd = 0;
            for (int q = 0; q < n; q++) {
                rv_scene_char cq;
                rv_scene_character(sc, q, &cq);
                if (cq.team == ci.team) continue;
                long ndq;
                const rv_scene_decision *dq = rv_scene_decisions(sc, q, &ndq);
                double dist = hypot(dq[k].pose.x - d[k].pose.x, dq[k].pose.y - d[k].pose.y);
                if (dist > radius) continue;
                inrange++;
                rv_pose ss = ci.team == RV_TEAM_A ? rv_pair_state(d[k].pose, dq[k].pose)
                                                  : rv_pair_state(dq[k].pose, d[k].pose);
                double val = fake_value(NULL, ss);
                int better = best < 0 || (ci.team == RV_TEAM_A ? val > bv : val < bv) ||
                             (val == bv && dist < bd);
                if (better) best = q, bv = val, bd = dist;
            }
            if (inrange == 0) {
                nearest_used++;
                double bdist = INFINITY;
                for (int q = 0; q < n; q++) {
                    rv_scene_char cq;
                    rv_scene_character(sc, q, &cq);
                    if (cq.team == ci.team) continue;
                    long ndq;
                    const rv_scene_decision *dq = rv_scene_decisions(sc, q, &ndq);
                    double dist = hypot(dq[k].pose.x - d[k].pose.x, dq[k].pose.y - d[k].pose.y);
                    if (dist < bdist) bdist = dist, best = q;
                }
            }
            if (best != j) bad_rule++;
            if (dj[k].opponent == i) solves_shared++;
        }
    }
    CHECKF(bad_compose == 0, "%d decision poses differ from the composed segments", bad_compose);
    CHECKF(bad_state == 0, "%d states differ from the pair state", bad_state);
    CHECKF(bad_strat == 0, "%d strategy entries differ from the policy's", bad_strat);
    CHECKF(bad_rule == 0, "%d opponents differ from the team rule", bad_rule);
    CHECKF(nearest_used > 0, "the scene never exercised the nearest-opponent fallback");
    const rv_scene_stats *st = rv_scene_get_stats(sc);
    CHECK(st->decisions == 12L * n);
    CHECK(st->solves == st->decisions - solves_shared / 2);
    rv_scene_free(sc);
}

/* mixed durations: a set of 0.5 s segments decides twice per 1 s segment */
static void test_durations(void)
{
    rv_error err;
    rv_scene *sc = rv_scene_new(NULL, &err);
    int A = rv_scene_add_set(sc, "FIVE", 5, FIVE, 0.5, &err);
    int B = rv_scene_add_set(sc, "SLOW3", 3, SLOW3, 1, &err);
    fake f = {5, 3, 0};
    rv_scene_policy p = {5, 3, fake_value, fake_strategy, NULL, &f};
    CHECK(rv_scene_add_pairing(sc, A, B, &p, &err) == RV_OK);
    rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, 0, 0}, &err);
    rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){4, 1, 2}, &err);
    CHECK(rv_scene_run_until(sc, 3, &err) == RV_OK);
    long na, nb;
    const rv_scene_decision *da = rv_scene_decisions(sc, 0, &na);
    rv_scene_decisions(sc, 1, &nb);
    CHECK(na == 6 && nb == 3);
    CHECK(da[1].time == 0.5 && da[2].time == 1.0);
    long nf;
    const rv_pose *fr = rv_scene_frames(sc, &nf);
    CHECK(nf == 91);
    /* frame 15 (t = 0.5) is A's second decision pose */
    CHECK_NEAR(fr[15 * 2].x, da[1].pose.x, 1e-12);
    CHECK_NEAR(fr[15 * 2].y, da[1].pose.y, 1e-12);
    rv_scene_free(sc);
}

static void test_chooser_cb(void)
{
    rv_error err;
    rv_scene *sc = two_team_scene(3, 3, 4, 10, 100);
    rv_scene_set_chooser(sc, NULL, NULL);
    CHECK(rv_scene_step(sc, &err) == RV_OK);
    rv_scene_free(sc);
}

static int pick_last(void *ud, const rv_scene *sc, int who, const rv_scene_candidate *cand, int n,
                     int *choice, rv_error *err)
{
    (void)err, (void)cand, (void)n;
    int *mode = ud;
    rv_scene_char c;
    rv_scene_character(sc, who, &c);
    if (*mode == 1) {
        *choice = c.team == RV_TEAM_A ? rv_scene_count(sc) - 1 : 0;
    } else if (*mode == 2) {
        *choice = who; /* not an opponent */
    } else if (*mode == 3) {
        return rv_seterr(err, RV_ECALLBACK, "chooser failed on purpose");
    } else {
        *choice = -1;
    }
    return RV_OK;
}

static void test_chooser(void)
{
    rv_error err;
    int mode = 1;
    rv_scene *sc = two_team_scene(3, 3, 4, 10, 100);
    rv_scene_set_chooser(sc, pick_last, &mode);
    CHECK(rv_scene_run_until(sc, 3, &err) == RV_OK);
    for (int i = 0; i < 7; i++) {
        long nd;
        const rv_scene_decision *d = rv_scene_decisions(sc, i, &nd);
        for (long k = 0; k < nd; k++) CHECK(d[k].opponent == (i < 3 ? 6 : 0));
    }
    rv_scene_free(sc);
    for (mode = 2; mode <= 3; mode++) {
        sc = two_team_scene(3, 3, 4, 10, 100);
        rv_scene_set_chooser(sc, pick_last, &mode);
        int rc = rv_scene_step(sc, &err);
        CHECK(rc == RV_ECALLBACK);
        CHECK_STR_HAS(err.msg, mode == 2 ? "not an active opponent" : "on purpose");
        long nd;
        rv_scene_decisions(sc, 0, &nd);
        CHECK(nd == 0 && rv_scene_time(sc) == 0);
        rv_scene_free(sc);
    }
    /* mode 0: default rule, same as no chooser */
    mode = 0;
    rv_scene *a = two_team_scene(3, 5, 6, 20, 5), *b = two_team_scene(3, 5, 6, 20, 5);
    rv_scene_set_chooser(a, pick_last, &mode);
    rv_scene_run_until(a, 5, &err);
    rv_scene_run_until(b, 5, &err);
    CHECK(same_scene(a, b));
    rv_scene_free(a), rv_scene_free(b);
}

/* ------------------------------------------------- bullets and captures */

static const rv_move STILL[1] = {{0, 0, 0}};
static const rv_move WALK[1] = {{1, 0, 0}};

static double still_value(void *ud, rv_pose s)
{
    (void)ud;
    return s.x;
}

static int still_strategy(void *ud, rv_pose s, double *value, double *x, double *y, rv_error *err)
{
    (void)ud, (void)err;
    *value = s.x;
    x[0] = y[0] = 1;
    return RV_OK;
}

/* shooter A at the origin facing +x, target B at (tx, ty) facing away and
 * moving along move (1 action); returns the scene after 3 s */
static rv_scene *duel(double tx, double ty, double tphi, const rv_move *bmove, double range)
{
    rv_scene_opts o;
    rv_scene_opts_init(&o);
    o.fire_interval = 1;
    o.bullet_speed = 10;
    o.bullet_range = range;
    o.hit_radius = 0.4;
    rv_error err;
    rv_scene *sc = rv_scene_new(&o, &err);
    int A = rv_scene_add_set(sc, "STILL", 1, STILL, 1, &err);
    int B = rv_scene_add_set(sc, "B", 1, bmove, 1, &err);
    rv_scene_policy p = {1, 1, still_value, still_strategy, NULL, NULL};
    rv_scene_add_pairing(sc, A, B, &p, &err);
    rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, 0, 0}, &err);
    rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){tx, ty, tphi}, &err);
    CHECK(rv_scene_run_until(sc, 3, &err) == RV_OK);
    return sc;
}

static int count_events(const rv_scene *sc, rv_scene_event_kind k, const rv_scene_event **first)
{
    long n;
    const rv_scene_event *e = rv_scene_events(sc, &n);
    int c = 0;
    *first = NULL;
    for (long i = 0; i < n; i++)
        if (e[i].kind == k) {
            if (!*first) *first = &e[i];
            c++;
        }
    return c;
}

static void test_bullets(void)
{
    const rv_scene_event *e;
    /* stationary target: hits iff the line passes within hit_radius */
    double d_hit[] = {0, 0.2, 0.39, -0.399}, d_miss[] = {0.41, -0.45, 1};
    for (int k = 0; k < 4; k++) {
        rv_scene *sc = duel(5, d_hit[k], 0, STILL, 15);
        CHECKF(count_events(sc, RV_EVENT_HIT, &e) == 1, "offset %g", d_hit[k]);
        double t = 1 + (5 - sqrt(0.16 - d_hit[k] * d_hit[k])) / 10;
        CHECK(e && fabs(e->time - t) < 1e-9 && e->who == 1 && e->other == 0);
        CHECK(rv_scene_over(sc) && fabs(rv_scene_time(sc) - t) < 1e-9);
        rv_scene_char c;
        rv_scene_character(sc, 1, &c);
        CHECK(c.status == RV_HIT && fabs(c.stop_time - t) < 1e-9);
        long nb;
        const rv_scene_bullet *b = rv_scene_bullets(sc, &nb);
        CHECK(nb >= 1 && b[0].target == 1 && b[0].shooter == 0 && b[0].t0 == 1.0);
        rv_scene_free(sc);
    }
    for (int k = 0; k < 3; k++) {
        rv_scene *sc = duel(5, d_miss[k], 0, STILL, 15);
        CHECKF(count_events(sc, RV_EVENT_HIT, &e) == 0, "offset %g", d_miss[k]);
        CHECK(count_events(sc, RV_EVENT_FIRED, &e) == 6); /* both, at t = 1, 2 and 3 */
        CHECK(!rv_scene_over(sc));
        rv_scene_free(sc);
    }
    /* range: the bullet stops after 15 m */
    rv_scene *sc = duel(15.35, 0, 0, STILL, 15);
    CHECK(count_events(sc, RV_EVENT_HIT, &e) == 1);
    rv_scene_free(sc);
    sc = duel(15.45, 0, 0, STILL, 15);
    CHECK(count_events(sc, RV_EVENT_HIT, &e) == 0);
    rv_scene_free(sc);
    /* behind the shooter: never */
    sc = duel(-3, 0, RV_PI, STILL, 15);
    CHECK(count_events(sc, RV_EVENT_HIT, &e) == 0);
    rv_scene_free(sc);
    /* a target walking across the line at 1 m/s: from (5, -2) heading +y it
     * is at y = -2 + t; the bullet (fired at t = 1) is at x = 10 (t - 1) */
    sc = duel(5, -1.3, RV_PI / 2, WALK, 15);
    CHECK(count_events(sc, RV_EVENT_HIT, &e) == 1);
    if (e) {
        /* solve |(5 - 10(t-1), -1.3 + t)| = 0.4 for the first t >= 1 */
        double lo = 1, hi = 2;
        for (int it = 0; it < 200; it++) {
            double t = 0.5 * (lo + hi);
            /* distance decreases until the first contact */
            if (hypot(5 - 10 * (t - 1), -1.3 + t) > 0.4 && 5 - 10 * (t - 1) > 0)
                lo = t;
            else
                hi = t;
        }
        CHECK_NEAR(e->time, lo, 1e-9);
    }
    rv_scene_free(sc);
    /* too late: the target passes the line before the bullet arrives */
    sc = duel(5, -0.2, RV_PI / 2, WALK, 15);
    CHECK(count_events(sc, RV_EVENT_HIT, &e) == 0);
    rv_scene_free(sc);
}

static void test_capture(void)
{
    rv_scene_opts o;
    rv_scene_opts_init(&o);
    o.capture_radius = 0.5;
    rv_error err;
    rv_scene *sc = rv_scene_new(&o, &err);
    const rv_move RUN[1] = {{1.5, 0, 0}};
    int A = rv_scene_add_set(sc, "RUN", 1, RUN, 1, &err);
    int B = rv_scene_add_set(sc, "STILL", 1, STILL, 1, &err);
    rv_scene_policy p = {1, 1, still_value, still_strategy, NULL, NULL};
    rv_scene_add_pairing(sc, A, B, &p, &err);
    rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, 0, 0}, &err);
    rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){10, 0.3, 1}, &err);
    rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){30, 0, 1}, &err);
    CHECK(rv_scene_run_until(sc, 30, &err) == RV_OK);
    const rv_scene_event *e;
    CHECK(count_events(sc, RV_EVENT_CAUGHT, &e) == 2);
    double t = (10 - sqrt(0.25 - 0.09)) / 1.5;
    CHECK(e && fabs(e->time - t) < 1e-9 && e->who == 1 && e->other == 0);
    CHECK(rv_scene_over(sc));
    CHECK_NEAR(rv_scene_time(sc), (30 - 0.5) / 1.5, 1e-9);
    rv_scene_char c;
    rv_scene_character(sc, 0, &c);
    CHECK(c.opponent == 2 && c.switches == 1);
    /* after the first capture the chaser only targets the second evader */
    long nd;
    const rv_scene_decision *d = rv_scene_decisions(sc, 0, &nd);
    for (long k = 0; k < nd; k++) CHECK(d[k].opponent == (d[k].time < t ? 1 : 2));
    /* stepping an ended scene changes nothing */
    double tend = rv_scene_time(sc);
    CHECK(rv_scene_step(sc, &err) == RV_OK && rv_scene_time(sc) == tend);
    rv_scene_free(sc);
}

/* ------------------------------------------------------------ errors */

static int freed;
static void count_free(void *ud)
{
    (void)ud;
    freed++;
}

static void test_errors(void)
{
    rv_error err;
    rv_scene_opts o;
    struct {
        double *field, bad;
        const char *msg;
    } cases[] = {
        {&o.radius, -1, "radius"},
        {&o.capture_radius, NAN, "capture_radius"},
        {&o.fire_interval, -2, "fire"},
        {&o.bullet_speed, 0, "bullet_speed"},
        {&o.bullet_range, INFINITY, "range"},
        {&o.hit_radius, -0.1, "hit_radius"},
        {&o.fps, 5000, "fps"},
        {&o.substep, 0, "substep"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        rv_scene_opts_init(&o);
        *cases[k].field = cases[k].bad;
        CHECK(rv_scene_new(&o, &err) == NULL);
        CHECK(err.code == RV_EINVAL);
        CHECK_STR_HAS(err.msg, cases[k].msg);
    }
    rv_scene *sc = rv_scene_new(NULL, &err);
    CHECK(rv_scene_add_set(sc, "", 5, FIVE, 1, &err) < 0);
    CHECK(rv_scene_add_set(sc, "X", 0, FIVE, 1, &err) < 0);
    CHECK(rv_scene_add_set(sc, "X", 5, FIVE, 0, &err) < 0);
    CHECK_STR_HAS(err.msg, "duration");
    rv_move nanm[1] = {{NAN, 0, 0}};
    CHECK(rv_scene_add_set(sc, "X", 1, nanm, 1, &err) < 0);
    CHECK_STR_HAS(err.msg, "non-finite");
    int A = rv_scene_add_set(sc, "FIVE", 5, FIVE, 1, &err);
    CHECK(A == 0);
    CHECK(rv_scene_add_set(sc, "FIVE", 5, FIVE, 1, &err) < 0);
    CHECK_STR_HAS(err.msg, "already");
    int B = rv_scene_add_set(sc, "SLOW3", 3, SLOW3, 1, &err);
    int C = rv_scene_add_set(sc, "STILL", 1, STILL, 1, &err);
    CHECK(B == 1 && C == 2);
    freed = 0;
    rv_scene_policy bad = {5, 5, fake_value, fake_strategy, count_free, NULL};
    CHECK(rv_scene_add_pairing(sc, A, B, &bad, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "5 x 5 actions, the sets 5 x 3");
    CHECK(freed == 1);
    rv_scene_policy ok = {5, 3, fake_value, fake_strategy, count_free, &FA};
    CHECK(rv_scene_add_pairing(sc, A, 9, &ok, &err) == RV_EINVAL && freed == 2);
    CHECK(rv_scene_add_pairing(sc, A, B, &ok, &err) == RV_OK);
    CHECK(rv_scene_add_pairing(sc, A, B, &ok, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "already");
    CHECK(freed == 3);
    CHECK(rv_scene_add_character(sc, 2, A, (rv_pose){0, 0, 0}, &err) < 0);
    CHECK(rv_scene_add_character(sc, RV_TEAM_A, 7, (rv_pose){0, 0, 0}, &err) < 0);
    CHECK(rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, INFINITY, 0}, &err) < 0);
    CHECK(rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, 0, 0}, &err) == 0);
    CHECK(rv_scene_step(sc, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "both teams");
    CHECK(rv_scene_add_character(sc, RV_TEAM_B, C, (rv_pose){3, 0, 0}, &err) == 1);
    CHECK(rv_scene_step(sc, &err) == RV_EINVAL);
    CHECK_STR_HAS(err.msg, "no model for team A's set 'FIVE' against team B's set 'STILL'");
    CHECK(rv_scene_time(sc) == 0);
    rv_scene_free(sc);
    CHECK(freed == 4);

    /* a failing policy leaves the scene unchanged */
    sc = rv_scene_new(NULL, &err);
    A = rv_scene_add_set(sc, "FIVE", 5, FIVE, 1, &err);
    B = rv_scene_add_set(sc, "SLOW3", 3, SLOW3, 1, &err);
    rv_scene_policy f = {5, 3, fake_value, fail_strategy, NULL, NULL};
    rv_scene_add_pairing(sc, A, B, &f, &err);
    rv_scene_add_character(sc, RV_TEAM_A, A, (rv_pose){0, 0, 0}, &err);
    rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){3, 0, 0}, &err);
    CHECK(rv_scene_step(sc, &err) == RV_ECALLBACK);
    CHECK_STR_HAS(err.msg, "refused");
    CHECK(rv_scene_time(sc) == 0);
    CHECK(rv_scene_add_character(sc, RV_TEAM_B, B, (rv_pose){3, 0, 0}, &err) < 0);
    CHECK_STR_HAS(err.msg, "after the first step");
    CHECK(rv_scene_run_until(sc, NAN, &err) == RV_EINVAL);
    rv_scene_free(sc);
    rv_scene_free(NULL);
}

/* ------------------------------------------------------------ PNG */

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int leftovers(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0 && strchr(e->d_name, '.') &&
            strstr(e->d_name, ".png."))
            n++;
    if (d) closedir(d);
    return n;
}

static void test_png(void)
{
    char dir[] = "/tmp/rv_png_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char path[256];
    snprintf(path, sizeof path, "%s/img.png", dir);
    enum { W = 7, H = 5 };
    uint8_t px[W * H * 3];
    for (int i = 0; i < W * H * 3; i++) px[i] = (uint8_t)(i * 37);
    rv_error err;
    CHECK(rv_png_write(path, W, H, 3, px, &err) == RV_OK);
    FILE *f = fopen(path, "rb");
    uint8_t buf[4096];
    size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f) fclose(f);
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    CHECK(n > 8 && memcmp(buf, sig, 8) == 0);
    size_t at = 8;
    int chunks = 0, crc_ok = 1, saw_end = 0;
    uint8_t idat[4096];
    size_t nidat = 0;
    while (at + 12 <= n) {
        uint32_t len = rd32(buf + at);
        if (at + 12 + len > n) break;
        uLong crc = crc32(crc32(0L, Z_NULL, 0), buf + at + 4, 4 + len);
        if (crc != rd32(buf + at + 8 + len)) crc_ok = 0;
        if (chunks == 0) {
            CHECK(memcmp(buf + at + 4, "IHDR", 4) == 0 && len == 13);
            CHECK(rd32(buf + at + 8) == W && rd32(buf + at + 12) == H);
            CHECK(buf[at + 16] == 8 && buf[at + 17] == 2);
        }
        if (memcmp(buf + at + 4, "IDAT", 4) == 0)
            memcpy(idat + nidat, buf + at + 8, len), nidat += len;
        if (memcmp(buf + at + 4, "IEND", 4) == 0) saw_end = 1;
        at += 12 + len;
        chunks++;
    }
    CHECK(crc_ok && saw_end && at == n && chunks == 3);
    uint8_t raw[(W * 3 + 1) * H + 16];
    uLongf rlen = sizeof raw;
    CHECK(uncompress(raw, &rlen, idat, nidat) == Z_OK);
    CHECK(rlen == (W * 3 + 1) * H);
    int same = 1;
    for (int y = 0; y < H; y++) {
        same &= raw[y * (W * 3 + 1)] == 0;
        same &= memcmp(raw + y * (W * 3 + 1) + 1, px + y * W * 3, W * 3) == 0;
    }
    CHECK(same);
    struct stat st;
    CHECK(stat(path, &st) == 0 && (st.st_mode & 0444) == 0444);
    /* failures: bad arguments, a missing folder; no temporary file is left */
    CHECK(rv_png_write(path, 0, 5, 3, px, &err) == RV_EINVAL);
    CHECK(rv_png_write(path, 5, 5, 2, px, &err) == RV_EINVAL);
    char bad[300];
    snprintf(bad, sizeof bad, "%s/no/such/dir.png", dir);
    CHECK(rv_png_write(bad, W, H, 3, px, &err) == RV_EIO);
    CHECK_STR_HAS(err.msg, "cannot write");
    CHECK(leftovers(dir, "img") == 0);
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    test_arc();
    test_spatial();
    test_determinism();
    test_decisions();
    test_durations();
    test_chooser_cb();
    test_chooser();
    test_bullets();
    test_capture();
    test_errors();
    test_png();
    return rvt_finish();
}
