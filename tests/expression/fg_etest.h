/* Tiny assertion helpers for the expression tests. */
#ifndef FG_ETEST_H
#define FG_ETEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int fg_test_failures;
#define CHECK(cond, ...)                                                       \
    do {                                                                       \
        if (!(cond)) {                                                         \
            fprintf(stderr, "%s:%d: FAILED %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
            fg_test_failures++;                                                \
        }                                                                      \
    } while (0)
#define REQUIRE(cond, ...)                                                     \
    do {                                                                       \
        CHECK(cond, __VA_ARGS__);                                              \
        if (!(cond)) exit(1);                                                  \
    } while (0)
#define TEST_DONE()                                                            \
    do {                                                                       \
        if (fg_test_failures) fprintf(stderr, "%d check(s) failed\n", fg_test_failures); \
        else printf("ok\n");                                                   \
        return fg_test_failures ? 1 : 0;                                       \
    } while (0)
#endif
