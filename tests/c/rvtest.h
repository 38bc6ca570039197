/*
 * rvtest.h - a tiny harness for the C unit tests: checks count passes and
 * failures, print what failed with file:line, and main ends with the line
 * "N passed, N failed" (exit status 1 if anything failed).
 */
#ifndef RVTEST_H
#define RVTEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int rvt_passed, rvt_failed;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (cond)                                                                                  \
            rvt_passed++;                                                                          \
        else {                                                                                     \
            rvt_failed++;                                                                          \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
        }                                                                                          \
    } while (0)

#define CHECKF(cond, ...)                                                                          \
    do {                                                                                           \
        if (cond)                                                                                  \
            rvt_passed++;                                                                          \
        else {                                                                                     \
            rvt_failed++;                                                                          \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double rvt_a = (a), rvt_b = (b);                                                           \
        CHECKF(fabs(rvt_a - rvt_b) <= (tol), "%s = %.17g, %s = %.17g, tol %g", #a, rvt_a, #b,      \
               rvt_b, (double)(tol));                                                              \
    } while (0)

#define CHECK_STR_HAS(s, sub)                                                                      \
    CHECKF(strstr((s), (sub)) != NULL, "\"%s\" does not contain \"%s\"", (s), (sub))

static inline int rvt_finish(void)
{
    printf("%d passed, %d failed\n", rvt_passed, rvt_failed);
    return rvt_failed ? 1 : 0;
}

#endif
