#define _GNU_SOURCE
#include "ck_report.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

void ck_say(ck_report *r, const char *level, const char *subject, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    printf("%-4s %s: ", level, subject);
    vprintf(fmt, ap);
    putchar('\n');
    fflush(stdout);
    va_end(ap);
    if (level[0] == 'P') r->pass++;
    else if (level[0] == 'F') r->fail++;
    else r->warn++;
}

void ck_phase(ck_report *r, const char *fmt, ...) {
    if (r->phase_fd < 0) return;
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line - 1, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n > sizeof line - 2) n = (int)sizeof line - 2;
    line[n++] = '\n';
    ssize_t w = write(r->phase_fd, line, (size_t)n);
    (void)w;
}

void ck_fatal_finding(int fd, const char *message) {
    if (fd < 0) return;
    /* "!" marks a finding among the phase lines; one write keeps it whole. */
    char line[600];
    size_t n = strlen(message);
    if (n > sizeof line - 3) n = sizeof line - 3;
    line[0] = '!';
    memcpy(line + 1, message, n);
    line[n + 1] = '\n';
    ssize_t w = write(fd, line, n + 2);
    (void)w;
}
