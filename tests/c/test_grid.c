/*
 * test_grid.c - poses, the exact transition and the grid's interpolation:
 * the identity action, transitions against simulating both characters in
 * world coordinates, the paper's eq. (9) as the special case it is, and the
 * interpolation's properties (exact at centres, weights summing to 1,
 * periodic in theta, clamped at the border).
 */
#include "rivals.h"
#include "rvtest.h"

#define PI 3.14159265358979323846

static double urand(rv_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rv_rng_uniform(r);
}

static double angle_diff(double a, double b)
{
    return fabs(rv_wrap_pi(a - b));
}

static void test_wrap(void)
{
    CHECK(rv_wrap_2pi(0) == 0);
    CHECK_NEAR(rv_wrap_2pi(-PI / 2), 1.5 * PI, 1e-15);
    CHECK_NEAR(rv_wrap_2pi(5 * PI), PI, 1e-14);
    CHECK(rv_wrap_2pi(-1e-300) < 2 * PI);
    CHECK(rv_wrap_2pi(-1e-18) >= 0 && rv_wrap_2pi(-1e-18) < 2 * PI);
    CHECK_NEAR(rv_wrap_pi(1.5 * PI), -0.5 * PI, 1e-15);
    CHECK_NEAR(rv_wrap_pi(PI), PI, 0);
    for (int i = -1000; i <= 1000; i++) {
        double w = rv_wrap_2pi(i * 0.37);
        CHECK(w >= 0 && w < 2 * PI);
    }
}

static void test_transition(void)
{
    rv_rng r;
    rv_rng_seed(&r, 7);
    rv_move still = {0, 0, 0};
    int bad_identity = 0, bad_world = 0, bad_inverse = 0;
    for (int n = 0; n < 20000; n++) {
        rv_pose A = {urand(&r, -50, 50), urand(&r, -50, 50), urand(&r, -PI, PI)};
        rv_pose B = {urand(&r, -50, 50), urand(&r, -50, 50), urand(&r, -PI, PI)};
        rv_move a = {urand(&r, -2, 2), urand(&r, -2, 2), urand(&r, -PI, PI)};
        rv_move b = {urand(&r, -2, 2), urand(&r, -2, 2), urand(&r, -PI, PI)};
        rv_pose s = rv_pair_state(A, B);
        /* identity: standing still changes nothing */
        rv_pose s1 = rv_transition(s, still, still);
        if (fabs(s1.x - s.x) > 1e-12 || fabs(s1.y - s.y) > 1e-12 || angle_diff(s1.th, s.th) > 1e-12)
            bad_identity++;
        /* the transition equals moving both characters in the world */
        rv_pose s2 = rv_transition(s, a, b);
        rv_pose w = rv_pair_state(rv_pose_compose(A, a), rv_pose_compose(B, b));
        if (fabs(s2.x - w.x) > 1e-9 || fabs(s2.y - w.y) > 1e-9 || angle_diff(s2.th, w.th) > 1e-12)
            bad_world++;
        CHECK(s2.th >= 0 && s2.th < 2 * PI);
        /* a pose composed with the move back to where it was is itself */
        rv_pose A2 = rv_pose_compose(A, a);
        rv_pose A3 = rv_pose_compose(A2, rv_pose_between(A2, A));
        if (fabs(A3.x - A.x) > 1e-9 || fabs(A3.y - A.y) > 1e-9 || angle_diff(A3.th, A.th) > 1e-12)
            bad_inverse++;
    }
    CHECKF(bad_identity == 0, "%d identity failures", bad_identity);
    CHECKF(bad_world == 0, "%d world-simulation failures", bad_world);
    CHECKF(bad_inverse == 0, "%d inverse failures", bad_inverse);

    /* a hand-checked case: A walks 1 m forward and turns left 90 deg; B,
     * 2 m ahead of A and facing it, stands still */
    rv_pose s = {2, 0, PI};
    rv_move a = {1, 0, PI / 2}, b = {0, 0, 0};
    rv_pose t = rv_transition(s, a, b);
    /* B is now 1 m ahead in A's old direction = on A's right */
    CHECK_NEAR(t.x, 0, 1e-12);
    CHECK_NEAR(t.y, -1, 1e-12);
    CHECK_NEAR(t.th, PI / 2, 1e-12);

    /* eq. (9) agrees with the exact formula only when theta = 0 and dthA = 0 */
    rv_pose s0 = {3, -1, 0};
    rv_move a0 = {1.2, 0.1, 0}, b0 = {0.7, -0.2, 0.4};
    rv_pose e = rv_transition(s0, a0, b0), p = rv_transition_paper(s0, a0, b0);
    CHECK_NEAR(e.x, p.x, 1e-12);
    CHECK_NEAR(e.y, p.y, 1e-12);
    CHECK_NEAR(e.th, p.th, 1e-12);
    rv_pose s9 = {3, -1, 1.0};
    e = rv_transition(s9, a0, b0), p = rv_transition_paper(s9, a0, b0);
    CHECK(fabs(e.x - p.x) + fabs(e.y - p.y) > 1e-3);
}

static void test_grid_basics(void)
{
    rv_error err;
    rv_grid g = {20, 40, 40, 36};
    CHECK(rv_grid_check(&g, &err) == RV_OK);
    CHECK(rv_grid_cells(&g) == 57600);
    rv_pose c0 = rv_grid_centre(&g, 0);
    CHECK_NEAR(c0.x, -19.5, 1e-12);
    CHECK_NEAR(c0.y, -19.5, 1e-12);
    CHECK(c0.th == 0);
    rv_pose c = rv_grid_centre(&g, rv_grid_index(&g, 39, 2, 35));
    CHECK_NEAR(c.x, 19.5, 1e-12);
    CHECK_NEAR(c.y, -17.5, 1e-12);
    CHECK_NEAR(c.th, 35 * 2 * PI / 36, 1e-12);
    rv_grid bad[] = {{0, 4, 4, 4},        {-1, 4, 4, 4},      {NAN, 4, 4, 4},
                     {INFINITY, 4, 4, 4}, {1, 1, 4, 4},       {1, 4, 0, 4},
                     {1, 4, 4, 0},        {1, 1 << 20, 4, 4}, {1, 60000, 60000, 60000}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err.msg[0] = 0;
        CHECKF(rv_grid_check(&bad[i], &err) != RV_OK, "grid %zu accepted", i);
        CHECK(err.msg[0] != 0);
    }
    rv_grid nx = {1, -3, 4, 4};
    rv_grid_check(&nx, &err);
    CHECK_STR_HAS(err.msg, "grid.nx");
    CHECK_STR_HAS(err.msg, "-3");
}

static void test_interpolation(void)
{
    rv_grid grids[] = {{20, 40, 40, 36}, {5, 7, 3, 5}, {1, 2, 2, 1}, {3, 2, 9, 2}};
    rv_rng r;
    rv_rng_seed(&r, 11);
    for (size_t gi = 0; gi < sizeof grids / sizeof grids[0]; gi++) {
        rv_grid *g = &grids[gi];
        long n = rv_grid_cells(g);
        double *V = malloc((size_t)n * sizeof(double));
        for (long i = 0; i < n; i++) V[i] = urand(&r, -10, 10);
        /* exact at every centre */
        int bad_centre = 0;
        for (long i = 0; i < n; i++) {
            rv_pose c = rv_grid_centre(g, i);
            if (fabs(rv_grid_interp(g, V, c) - V[i]) > 1e-12) bad_centre++;
        }
        CHECKF(bad_centre == 0, "grid %zu: %d centres not exact", gi, bad_centre);
        int bad_sum = 0, bad_neg = 0, bad_period = 0, bad_clamp = 0, bad_range = 0;
        double R = g->radius;
        double hx = 2 * R / g->nx, hy = 2 * R / g->ny;
        for (int t = 0; t < 5000; t++) {
            rv_pose s = {urand(&r, -2 * R, 2 * R), urand(&r, -2 * R, 2 * R), urand(&r, -20, 20)};
            long idx[8];
            double w[8], sum = 0;
            rv_grid_weights(g, s, idx, w);
            for (int c = 0; c < 8; c++) {
                sum += w[c];
                if (w[c] < 0) bad_neg++;
                if (idx[c] < 0 || idx[c] >= n) bad_range++;
            }
            if (fabs(sum - 1) > 1e-12) bad_sum++;
            /* periodic in theta */
            rv_pose s2 = s;
            s2.th += 2 * PI * (1 + (t % 3));
            if (fabs(rv_grid_interp(g, V, s) - rv_grid_interp(g, V, s2)) > 1e-9) bad_period++;
            /* clamped: beyond the outermost centres the border's value */
            rv_pose in = s;
            double xlo = -R + hx / 2, xhi = R - hx / 2, ylo = -R + hy / 2, yhi = R - hy / 2;
            in.x = s.x < xlo ? xlo : (s.x > xhi ? xhi : s.x);
            in.y = s.y < ylo ? ylo : (s.y > yhi ? yhi : s.y);
            if (fabs(rv_grid_interp(g, V, s) - rv_grid_interp(g, V, in)) > 1e-12) bad_clamp++;
        }
        CHECKF(bad_sum == 0, "grid %zu: %d weight sums != 1", gi, bad_sum);
        CHECKF(bad_neg == 0, "grid %zu: %d negative weights", gi, bad_neg);
        CHECKF(bad_range == 0, "grid %zu: %d cell indices out of range", gi, bad_range);
        CHECKF(bad_period == 0, "grid %zu: %d not periodic", gi, bad_period);
        CHECKF(bad_clamp == 0, "grid %zu: %d not clamped", gi, bad_clamp);
        /* linear functions of x and y are reproduced exactly inside */
        for (long i = 0; i < n; i++) {
            rv_pose c = rv_grid_centre(g, i);
            V[i] = 2 * c.x - 3 * c.y + 1;
        }
        int bad_lin = 0;
        for (int t = 0; t < 2000; t++) {
            rv_pose s = {urand(&r, -R + hx / 2, R - hx / 2), urand(&r, -R + hy / 2, R - hy / 2),
                         urand(&r, 0, 2 * PI)};
            if (fabs(rv_grid_interp(g, V, s) - (2 * s.x - 3 * s.y + 1)) > 1e-9) bad_lin++;
        }
        CHECKF(bad_lin == 0, "grid %zu: %d linear values not reproduced", gi, bad_lin);
        free(V);
    }
    /* midway between two theta centres across the wrap: the average */
    rv_grid g = {1, 2, 2, 4};
    double V[16];
    for (int i = 0; i < 16; i++) V[i] = 0;
    for (int i = 0; i < 4; i++) V[3 * 4 + i] = 8; /* slice k = 3 */
    rv_pose s = {0, 0, 2 * PI - PI / 4};          /* between k = 3 and k = 0 */
    CHECK_NEAR(rv_grid_interp(&g, V, s), 4, 1e-12);
}

static void test_rng(void)
{
    rv_rng a, b;
    rv_rng_seed(&a, 42);
    rv_rng_seed(&b, 42);
    int same = 1;
    for (int i = 0; i < 1000; i++) same &= rv_rng_next(&a) == rv_rng_next(&b);
    CHECK(same);
    rv_rng_seed(&b, 43);
    CHECK(rv_rng_next(&a) != rv_rng_next(&b));
    double p[3] = {0.2, 0.0, 0.8};
    int count[3] = {0};
    for (int i = 0; i < 100000; i++) count[rv_rng_pick(&a, p, 3)]++;
    CHECK(count[1] == 0);
    CHECK(abs(count[0] - 20000) < 1000);
    double u = rv_rng_uniform(&a);
    CHECK(u >= 0 && u < 1);
    double zero[2] = {0, 0};
    CHECK(rv_rng_pick(&a, zero, 2) == 0);
}

int main(void)
{
    test_wrap();
    test_transition();
    test_grid_basics();
    test_interpolation();
    test_rng();
    return rvt_finish();
}
