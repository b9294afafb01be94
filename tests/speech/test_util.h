/* Minimal assertions for the speech tests: print file:line and the values,
 * count failures, exit non-zero at the end. */
#ifndef FG_SPEECH_TEST_UTIL_H
#define FG_SPEECH_TEST_UTIL_H
#include <math.h>
#include <stdio.h>
#include <string.h>

static int test_failures = 0;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            test_failures++;                                                         \
        }                                                                            \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                                        \
    do {                                                                                                             \
        double a_ = (a), b_ = (b);                                                                                   \
        if (!(fabs(a_ - b_) <= (tol))) {                                                                             \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.9g, %s = %.9g (tol %g)\n", __FILE__, __LINE__, #a, a_, \
                    #b, b_, (double)(tol));                                                                          \
            test_failures++;                                                                                         \
        }                                                                                                            \
    } while (0)

#define CHECK_STR(a, b)                                                                                        \
    do {                                                                                                       \
        const char *a_ = (a), *b_ = (b);                                                                       \
        if (!a_ || !b_ || strcmp(a_, b_) != 0) {                                                               \
            fprintf(stderr, "%s:%d: CHECK_STR failed: %s = \"%s\", expected \"%s\"\n", __FILE__, __LINE__, #a, \
                    a_ ? a_ : "(null)", b_ ? b_ : "(null)");                                                   \
            test_failures++;                                                                                   \
        }                                                                                                      \
    } while (0)

#define CHECK_CONTAINS(hay, needle)                                                                                    \
    do {                                                                                                               \
        const char *h_ = (hay), *n_ = (needle);                                                                        \
        if (!h_ || !strstr(h_, n_)) {                                                                                  \
            fprintf(stderr, "%s:%d: message \"%s\" does not contain \"%s\"\n", __FILE__, __LINE__, h_ ? h_ : "(null)", \
                    n_);                                                                                               \
            test_failures++;                                                                                           \
        }                                                                                                              \
    } while (0)

static int test_finish(const char *name) {
    if (test_failures) fprintf(stderr, "%s: %d check(s) failed\n", name, test_failures);
    else printf("%s: all checks passed\n", name);
    return test_failures ? 1 : 0;
}
#endif
