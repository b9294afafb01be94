/* Tiny assertion helpers for the expression tests. */
#ifndef FG_ETEST_H
#define FG_ETEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int fg_test_failures;
#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        if (!(cond)) {                                                        \
            fprintf(stdout, "%s:%d: FAILED %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stdout, __VA_ARGS__);                                     \
            fputc('\n', stdout);                                              \
            fflush(stdout);                                                   \
            fg_test_failures++;                                               \
        }                                                                     \
    } while (0)
/* Evaluates cond once (it often has side effects). */
#define REQUIRE(cond, ...)           \
    do {                             \
        int fg_ok_ = (cond) ? 1 : 0; \
        CHECK(fg_ok_, __VA_ARGS__);  \
        if (!fg_ok_) exit(1);        \
    } while (0)
#define TEST_DONE()                                                                      \
    do {                                                                                 \
        if (fg_test_failures) fprintf(stdout, "%d check(s) failed\n", fg_test_failures); \
        else printf("ok\n");                                                             \
        return fg_test_failures ? 1 : 0;                                                 \
    } while (0)
#endif
