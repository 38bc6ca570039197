/*
 * rng.c - the seeded generator used for sampling actions: xoshiro256**,
 * seeded through splitmix64, so a seed gives the same stream everywhere.
 */
#include "rv_internal.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void rv_rng_seed(rv_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++) r->s[i] = splitmix64(&x);
}

uint64_t rv_rng_next(rv_rng *r)
{
    uint64_t *s = r->s;
    uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double rv_rng_uniform(rv_rng *r)
{
    return (double)(rv_rng_next(r) >> 11) * 0x1.0p-53;
}

int rv_rng_pick(rv_rng *r, const double *p, int n)
{
    double total = 0;
    int last = -1;
    for (int i = 0; i < n; i++)
        if (p[i] > 0) total += p[i], last = i;
    if (last < 0) return 0; /* no mass anywhere: the first action */
    double u = rv_rng_uniform(r) * total, acc = 0;
    for (int i = 0; i < n; i++) {
        if (p[i] <= 0) continue;
        acc += p[i];
        if (u < acc) return i;
    }
    return last; /* rounding left u at the very top */
}
