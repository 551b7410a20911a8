/* check.h - the test harness: CHECK macros that count, and a closing line
 * "N passed, N failed". A test program's exit status is non-zero when any
 * check failed. */
#ifndef DSP_CHECK_H
#define DSP_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_passed, check_failed;

#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        if (cond) check_passed++;                                             \
        else {                                                                \
            check_failed++;                                                   \
            fprintf(stderr, "%s:%d: FAILED: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
        }                                                                     \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                          \
    CHECK(fabs((double)(a) - (double)(b)) <= (tol), "%.9g vs %.9g (tolerance %g)", \
          (double)(a), (double)(b), (double)(tol))

static inline int check_report(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_passed, check_failed);
    return check_failed ? 1 : 0;
}

#endif
