/*
 * ck_report.h — check-plugin's report: one PASS / FAIL / WARN line per
 * check on stdout, counted; and the "phase" lines a node's child process
 * sends its parent, so a crash can be named by what was running.
 */
#ifndef CK_REPORT_H
#define CK_REPORT_H

typedef struct ck_report {
    int pass, fail, warn;
    int phase_fd; /* child → parent: "phase" lines, -1 in the parent */
} ck_report;

void ck_say(ck_report *r, const char *level, const char *subject, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#define PASS(r, s, ...) ck_say(r, "PASS", s, __VA_ARGS__)
#define FAIL(r, s, ...) ck_say(r, "FAIL", s, __VA_ARGS__)
#define WARN(r, s, ...) ck_say(r, "WARN", s, __VA_ARGS__)

/* Tell the parent what the child is about to do. */
void ck_phase(ck_report *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Tell the parent a finding that ends the child (from a signal handler:
 * async-signal-safe).  The parent reports it as a FAIL line. */
void ck_fatal_finding(int fd, const char *message);

static inline const char *ck_str_or(const char *s, const char *alt) { return s ? s : alt; }

#endif
