/*
 * fg_check.h — the checks every C test uses (link fg_test_support).
 *
 *   CHECK(cond)                       fails when cond is false
 *   CHECK(cond, fmt, ...)             the same, with a printf message
 *   CHECK_STR(got, expected)          strings equal (NULL is never equal)
 *   CHECK_NEAR(got, expected, tol)    |got - expected| <= tol, optional
 *                                     message as for CHECK
 *   CHECK_CONTAINS(text, part)        text holds part (an error message)
 *   REQUIRE(cond [, fmt, ...])        a CHECK that ends the test (exit 1)
 *                                     when it fails: for steps whose
 *                                     results the rest of the test uses
 *   TEST_DONE()                       returns from main: 0, or 1 after
 *                                     printing how many checks failed
 *
 * Each check is an expression, 1 when it passed (if (!CHECK(p)) return;).
 * It evaluates its arguments once; when it fails it prints "file:line:
 * check failed: ..." to stderr and counts the failure in fg_check_failures
 * (one count per process, shared by every file of a test; a test that
 * prints its own report adds to it).  A test process with a failed check
 * exits non-zero even when main returns 0.
 *
 * A test whose every step uses what the one before made defines
 * FG_CHECK_STOP before including this header: its CHECKs then behave as
 * REQUIREs.
 */
#ifndef FG_CHECK_H
#define FG_CHECK_H

#include <stdio.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

extern int fg_check_failures;

#if defined(__GNUC__)
#define FG_CHECK_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define FG_CHECK_PRINTF_(f, a)
#endif

/* The checks' bodies: each returns ok (0 or 1), printing and counting a
 * failure; stop ends the process after a failure.  args is the text of
 * the macro's arguments, fmt may be NULL. */
int fg_check_true(int ok, int stop, const char *file, int line, const char *args, const char *fmt, ...)
    FG_CHECK_PRINTF_(6, 7);
int fg_check_near(double got, double expected, double tol, const char *file, int line, const char *args,
                  const char *fmt, ...) FG_CHECK_PRINTF_(7, 8);
int fg_check_str(const char *got, const char *expected, const char *file, int line, const char *got_expr);
int fg_check_contains(const char *text, const char *part, const char *file, int line, const char *text_expr);
/* main's return value: 0 when no check failed, else 1 after a summary. */
int fg_check_exit_code(void);

#ifdef __cplusplus
}
#endif

/* CHECK(cond) and CHECK(cond, fmt, ...) in standard C: the argument count
 * picks the variant (at most 19 message arguments). */
#define FG_CHECK_PICK_(a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, \
                       name, ...)                                                                                      \
    name
#define FG_CHECK_MSG_OR_BARE_(msg, bare, ...)                                                                        \
    FG_CHECK_PICK_(__VA_ARGS__, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, msg, \
                   msg, msg, msg, bare, unused)

#ifdef FG_CHECK_STOP
#define FG_CHECK_STOPS_ 1
#else
#define FG_CHECK_STOPS_ 0
#endif

/* args is the text of the check's arguments (#__VA_ARGS__ in the macro the
 * test calls, so that the condition is printed as written). */
#define FG_CHECK_1_(stop, args, cond) fg_check_true((cond) ? 1 : 0, stop, __FILE__, __LINE__, args, NULL)
#define FG_CHECK_N_(stop, args, cond, ...) fg_check_true((cond) ? 1 : 0, stop, __FILE__, __LINE__, args, __VA_ARGS__)

#define CHECK(...) \
    FG_CHECK_MSG_OR_BARE_(FG_CHECK_N_, FG_CHECK_1_, __VA_ARGS__)(FG_CHECK_STOPS_, #__VA_ARGS__, __VA_ARGS__)
#define REQUIRE(...) FG_CHECK_MSG_OR_BARE_(FG_CHECK_N_, FG_CHECK_1_, __VA_ARGS__)(1, #__VA_ARGS__, __VA_ARGS__)

#define FG_CHECK_NEAR_3_(args, got, expected, tol) \
    fg_check_near((double)(got), (double)(expected), (double)(tol), __FILE__, __LINE__, args, NULL)
#define FG_CHECK_NEAR_N_(args, got, expected, tol, ...) \
    fg_check_near((double)(got), (double)(expected), (double)(tol), __FILE__, __LINE__, args, __VA_ARGS__)
#define CHECK_NEAR(...)                                                                                              \
    FG_CHECK_PICK_(__VA_ARGS__, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_,              \
                   FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_,         \
                   FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_,         \
                   FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_N_, FG_CHECK_NEAR_3_, unused, \
                   unused, unused)                                                                                   \
    (#__VA_ARGS__, __VA_ARGS__)

#define CHECK_STR(got, expected) fg_check_str((got), (expected), __FILE__, __LINE__, #got)
#define CHECK_CONTAINS(text, part) fg_check_contains((text), (part), __FILE__, __LINE__, #text)

#define TEST_DONE() return fg_check_exit_code()

#endif
