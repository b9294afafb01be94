#define _GNU_SOURCE /* getrandom, fstatat flags */
#include "fg_etmp.h"
#include "fg_files.h"

#include <dirent.h>
#include <errno.h>
#include <facegraph/plugin.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

int fg_etmp_name(const char *dest, char *tmp, size_t len, char *err, size_t err_len) {
    if (fg_files_temp_path(dest, tmp, len) != FG_OK) {
        fg_eerr_set(err, err_len, "%s: path too long", dest);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* The pid of a temporary file's name whose destination starts with
 * `prefix`, with an optional SQLite suffix; 0 if the name is not one. */
static long temp_pid(const char *name, const char *prefix) {
    static const char *const journals[] = {"-journal", "-wal", "-shm"};
    char base[512], target[512];
    snprintf(base, sizeof base, "%s", name);
    for (size_t i = 0; i < sizeof journals / sizeof *journals; i++) {
        size_t n = strlen(base), j = strlen(journals[i]);
        if (n > j && strcmp(base + n - j, journals[i]) == 0) {
            base[n - j] = 0;
            break;
        }
    }
    long pid;
    if (!fg_files_temp_pid(base, &pid, target, sizeof target)) return 0;
    return strncmp(target, prefix, strlen(prefix)) == 0 ? pid : 0;
}

static int process_is_dead(long pid) { return pid != (long)getpid() && kill((pid_t)pid, 0) == -1 && errno == ESRCH; }

size_t fg_etmp_sweep(const char *dir, const char *prefix) {
    int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) return 0;
    DIR *d = fdopendir(dfd);
    if (!d) {
        close(dfd);
        return 0;
    }
    size_t removed = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        long pid = temp_pid(e->d_name, prefix);
        struct stat sb;
        /* Only regular files: a symlink or a directory at such a name was
         * not made by us. */
        if (!pid || fstatat(dfd, e->d_name, &sb, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(sb.st_mode)) continue;
        if (process_is_dead(pid) && unlinkat(dfd, e->d_name, 0) == 0) removed++;
    }
    closedir(d);
    return removed;
}

/* ---- signals ---- */

static pthread_mutex_t sig_lock = PTHREAD_MUTEX_INITIALIZER;
static int sig_depth;
static struct sigaction sig_old[2];
static const int sig_nums[2] = {SIGINT, SIGTERM};
static volatile sig_atomic_t sig_caught;

/* Only a flag: the work in progress sees it, cancels and removes its
 * files.  The handler replaced (the runner's, which exits at once on
 * SIGTERM) is called only after that, from fg_etmp_signals_end. */
static void on_signal(int sig) { sig_caught = sig; }

/* 1 if `a` is a handler function (not the default action, not ignore). */
static int is_function(const struct sigaction *a) {
    if (a->sa_flags & SA_SIGINFO) return a->sa_sigaction != NULL;
    return a->sa_handler != SIG_DFL && a->sa_handler != SIG_IGN;
}

static int is_ours(const struct sigaction *a) { return !(a->sa_flags & SA_SIGINFO) && a->sa_handler == on_signal; }

void fg_etmp_signals_begin(void) {
    pthread_mutex_lock(&sig_lock);
    if (sig_depth++ == 0) {
        sig_caught = 0;
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        for (int i = 0; i < 2; i++) {
            sigaction(sig_nums[i], NULL, &sig_old[i]);
            /* An ignored signal (nohup) stays ignored. */
            if (!(sig_old[i].sa_flags & SA_SIGINFO) && sig_old[i].sa_handler == SIG_IGN) continue;
            sigaction(sig_nums[i], &sa, NULL);
        }
    }
    pthread_mutex_unlock(&sig_lock);
}

int fg_etmp_signal_caught(void) { return sig_caught; }

int fg_etmp_signals_end(void) {
    pthread_mutex_lock(&sig_lock);
    int forward = 0;
    if (sig_depth > 0 && --sig_depth == 0) {
        for (int i = 0; i < 2; i++) {
            struct sigaction cur;
            /* Not ours any more: the replaced handler changed it (e.g. a
             * first ^C that makes the second one stop at once). */
            if (sigaction(sig_nums[i], NULL, &cur) != 0 || !is_ours(&cur)) continue;
            sigaction(sig_nums[i], &sig_old[i], NULL);
            if (sig_caught == sig_nums[i] && is_function(&sig_old[i])) forward = 1;
        }
    }
    int caught = sig_caught;
    pthread_mutex_unlock(&sig_lock);
    /* Our files are gone: now the replaced handler does what it does. */
    if (forward) raise(caught);
    return caught;
}

int fg_etmp_signal_was_default(int sig) {
    for (int i = 0; i < 2; i++)
        if (sig_nums[i] == sig) return !(sig_old[i].sa_flags & SA_SIGINFO) && sig_old[i].sa_handler == SIG_DFL;
    return 0;
}
