/* The bodies of fg_check.h's checks. */
#include "fg_check.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <unistd.h>

int fg_check_failures;

/* Runs at exit once a check has failed: a test whose main returns 0 after a
 * failed check still fails.  _exit because exit may not be called again
 * from an exit handler. */
static void fail_the_exit(void) {
    if (!fg_check_failures) return;
    fflush(stdout);
    fflush(stderr);
    _exit(1);
}

/* A failure's report is "file:line: check failed: " (begin), what failed,
 * a newline (end). */
static void begin(const char *file, int line) {
    fflush(stdout); /* the test's own output first */
    fprintf(stderr, "%s:%d: check failed: ", file, line);
}

static int end(void) {
    fputc('\n', stderr);
    if (fg_check_failures++ == 0) atexit(fail_the_exit);
    return 0;
}

/* Prints the index-th argument of a macro's argument text (split at the
 * commas outside brackets and literals). */
static void print_arg(const char *args, int index) {
    int depth = 0, arg = 0;
    char quote = 0;
    for (const char *c = args; *c; c++) {
        if (quote) {
            if (*c == '\\' && c[1]) {
                if (arg == index) fputc(*c, stderr);
                c++;
            } else if (*c == quote) quote = 0;
        } else if (*c == '"' || *c == '\'') quote = *c;
        else if (*c == '(' || *c == '[' || *c == '{') depth++;
        else if (*c == ')' || *c == ']' || *c == '}') depth--;
        else if (*c == ',' && depth == 0) {
            if (++arg > index) return;
            if (c[1] == ' ') c++;
            continue;
        }
        if (arg == index) fputc(*c, stderr);
    }
}

static void message(const char *fmt, va_list ap) {
    if (!fmt || !fmt[0]) return;
    fputs(": ", stderr);
    vfprintf(stderr, fmt, ap);
}

int fg_check_true(int ok, int stop, const char *file, int line, const char *args, const char *fmt, ...) {
    if (ok) return 1;
    begin(file, line);
    print_arg(args, 0);
    va_list ap;
    va_start(ap, fmt);
    message(fmt, ap);
    va_end(ap);
    end();
    if (stop) exit(1);
    return 0;
}

int fg_check_near(double got, double expected, double tol, const char *file, int line, const char *args,
                  const char *fmt, ...) {
    if (fabs(got - expected) <= tol) return 1;
    begin(file, line);
    print_arg(args, 0);
    fprintf(stderr, " = %.9g, ", got);
    print_arg(args, 1);
    fprintf(stderr, " = %.9g (tol %g)", expected, tol);
    va_list ap;
    va_start(ap, fmt);
    message(fmt, ap);
    va_end(ap);
    return end();
}

static const char *or_null(const char *s) { return s ? s : "(null)"; }

int fg_check_str(const char *got, const char *expected, const char *file, int line, const char *got_expr) {
    if (got && expected && strcmp(got, expected) == 0) return 1;
    begin(file, line);
    fprintf(stderr, "%s = \"%s\", expected \"%s\"", got_expr, or_null(got), or_null(expected));
    return end();
}

int fg_check_contains(const char *text, const char *part, const char *file, int line, const char *text_expr) {
    if (text && part && strstr(text, part)) return 1;
    begin(file, line);
    fprintf(stderr, "%s = \"%s\" does not contain \"%s\"", text_expr, or_null(text), or_null(part));
    return end();
}

int fg_check_exit_code(void) {
    if (!fg_check_failures) return 0;
    fprintf(stderr, "%d check(s) failed\n", fg_check_failures);
    return 1;
}
