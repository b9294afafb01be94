/* Hashing a row's outputs: the SHA-256 is sha256sum's, in a forked child
 * too, and hashing right after a fork (a batch worker forks espeak-ng's
 * process for every text row) takes no page fault per block it reads. */
#define _GNU_SOURCE
#include "fg_batch_record.h"
#include "fg_check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* More than one block of the hashing read, not a multiple of it. */
#define FILE_BYTES ((4u << 20) + 12345u)

static char path[600], small[600];

static void write_file(void) {
    FILE *f = fopen(path, "wb");
    REQUIRE(f != NULL, "cannot write %s", path);
    uint32_t x = 12345;
    for (size_t i = 0; i < FILE_BYTES; i++) {
        x = x * 1664525u + 1013904223u;
        fputc((int)(x >> 24), f);
    }
    REQUIRE(fclose(f) == 0);
}

static void sha256sum(char hex[65]) {
    char cmd[700];
    snprintf(cmd, sizeof cmd, "sha256sum '%s'", path);
    FILE *p = popen(cmd, "r");
    REQUIRE(p != NULL && fscanf(p, "%64s", hex) == 1, "sha256sum failed");
    pclose(p);
}

static long minor_faults(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_minflt;
}

/* The page faults of hashing `file` right after a fork, checking its
 * digest against `expected` (when not NULL). */
static long faults_after_fork(const char *file, const char *expected) {
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) _exit(0);
    waitpid(pid, NULL, 0);
    long f0 = minor_faults();
    fg_batch_output o = {0};
    CHECK(fg_batch_sha256_file(file, &o) == 0);
    long faults = minor_faults() - f0;
    if (expected) CHECK_STR(o.sha256, expected);
    return faults;
}

/* The digest in this process, then in a forked child, after a fork. */
static void test_digest_and_fork(const char *expected) {
    fg_batch_output o = {0};
    CHECK(fg_batch_sha256_file(path, &o) == 0);
    CHECK_STR(o.sha256, expected);
    CHECK(o.bytes == FILE_BYTES, "bytes %llu", (unsigned long long)o.bytes);
    /* A child of the fork hashes too (a buffer left out of the fork must
     * not be used there). */
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        fg_batch_output c = {0};
        _exit(fg_batch_sha256_file(path, &c) == 0 && strcmp(c.sha256, expected) == 0 ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "the forked child's hash: status %d", status);
    /* Back in the parent after a fork: the read buffer was not
     * write-protected by it (before: 16 faults a file for a 64 KiB buffer,
     * 256 for 1 MiB, each several microseconds on a virtual machine).
     * Against a file of one byte: what hashing costs whatever the size. */
    long faults = faults_after_fork(path, expected) - faults_after_fork(small, NULL);
#if !defined(__SANITIZE_ADDRESS__) /* the sanitizer writes shadow pages of its own */
    CHECK(faults < 4, "hashing 4 MiB after a fork took %ld page faults more than 1 byte", faults);
#endif
    printf("hashing %u bytes after a fork: %ld page faults more than 1 byte\n", FILE_BYTES, faults);
}

int main(void) {
    char *cwd = getcwd(NULL, 0);
    snprintf(path, sizeof path, "%s/batch_hash.bin", cwd ? cwd : ".");
    snprintf(small, sizeof small, "%s/batch_hash_1.bin", cwd ? cwd : ".");
    free(cwd);
    REQUIRE(fg_batch_hash_load() == NULL, "%s", fg_batch_hash_load());
    write_file();
    FILE *f = fopen(small, "wb");
    REQUIRE(f && fputc('x', f) == 'x' && fclose(f) == 0);
    char expected[65];
    sha256sum(expected);
    test_digest_and_fork(expected);
    unlink(path);
    unlink(small);
    TEST_DONE();
}
