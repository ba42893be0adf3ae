/* check.h -- a minimal test harness for the C core (no dependencies).
 * Each test file is its own program; it prints "N passed, M failed" and exits
 * non-zero on any failure.  Build and run: make ctest (ASan + UBSan). */
#ifndef DR_CHECK_H
#define DR_CHECK_H
#include <math.h>
#include <stdio.h>

static int check_passed = 0, check_failed = 0;

#define CHECK(cond) do { \
    if (cond) check_passed++; \
    else { check_failed++; fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); } \
} while (0)

/* |a - b| <= tol * max(|b|, floor) */
#define CHECK_CLOSE(a, b, tol, floor) do { \
    double a_ = (a), b_ = (b), s_ = fabs(b_) > (floor) ? fabs(b_) : (floor); \
    if (fabs(a_ - b_) <= (tol) * s_) check_passed++; \
    else { check_failed++; fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g (tol %g)\n", \
                                    __FILE__, __LINE__, #a, a_, b_, (double)(tol)); } \
} while (0)

#define CHECK_STATUS(expr, want) do { \
    int st_ = (expr); \
    if (st_ == (want)) check_passed++; \
    else { check_failed++; fprintf(stderr, "%s:%d: %s returned %d, expected %d\n", \
                                    __FILE__, __LINE__, #expr, st_, (int)(want)); } \
} while (0)

static int check_report(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_passed, check_failed);
    return check_failed ? 1 : 0;
}
#endif
