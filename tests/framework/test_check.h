/* Minimal assertions for the framework's C tests: report file:line and
 * keep going, exit non-zero at the end if anything failed. */
#ifndef FG_TEST_CHECK_H
#define FG_TEST_CHECK_H
#include <stdio.h>
#include <string.h>

static int fg_test_failures;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            fg_test_failures++;                                                      \
        }                                                                            \
    } while (0)

#define CHECK_STR(a, b)                                                                                     \
    do {                                                                                                    \
        const char *a_ = (a), *b_ = (b);                                                                    \
        if (!a_ || !b_ || strcmp(a_, b_) != 0) {                                                            \
            fprintf(stderr, "%s:%d: expected \"%s\", got \"%s\"\n", __FILE__, __LINE__, b_ ? b_ : "(null)", \
                    a_ ? a_ : "(null)");                                                                    \
            fg_test_failures++;                                                                             \
        }                                                                                                   \
    } while (0)

#define TEST_DONE()                                                                      \
    do {                                                                                 \
        if (fg_test_failures) fprintf(stderr, "%d check(s) failed\n", fg_test_failures); \
        return fg_test_failures ? 1 : 0;                                                 \
    } while (0)
#endif
