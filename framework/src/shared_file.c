#define _GNU_SOURCE /* O_NOFOLLOW */
#include "fg_shared_file.h"
#include "fg_error.h"

#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fg_xxh3.h"

int fg_shared_used_add(fg_shared_used *u, const char *path) {
    for (size_t i = 0; i < u->count; i++)
        if (strcmp(u->paths[i], path) == 0) return 0;
    if (u->count == u->cap) {
        size_t cap = u->cap ? 2 * u->cap : 4;
        char **p = realloc(u->paths, cap * sizeof *p);
        if (!p) return -1;
        u->paths = p, u->cap = cap;
    }
    if (!(u->paths[u->count] = fg_strdup(path))) return -1;
    u->count++;
    return 0;
}

void fg_shared_used_clear(fg_shared_used *u) {
    for (size_t i = 0; i < u->count; i++) free(u->paths[i]);
    free(u->paths);
    memset(u, 0, sizeof *u);
}

size_t fg_file_parts_size(const fg_file_part *parts, size_t count) {
    size_t n = 0;
    for (size_t i = 0; i < count; i++) n += parts[i].size;
    return n;
}

char *fg_shared_file_name(const char *name, const fg_file_part *parts, size_t count) {
    if (!name || !*name || name[0] == '.' || strchr(name, '/')) return NULL;
    fg_xxh3_state st;
    fg_xxh3_128_reset(&st);
    for (size_t i = 0; i < count; i++) fg_xxh3_128_update(&st, parts[i].data, parts[i].size);
    uint64_t high, low;
    fg_xxh3_128_digest(&st, &high, &low);
    const char *dot = strrchr(name, '.');
    const int stem = (int)(dot ? (size_t)(dot - name) : strlen(name));
    return fg_strfmt("%.*s-%016llx%016llx%s", stem, name, (unsigned long long)high, (unsigned long long)low,
                     dot ? dot : "");
}

/* ---- what this process knows to hold the right bytes ------------------ */

typedef struct vouched {
    char *path;
    dev_t dev;
    ino_t ino;
    off_t size;
    struct timespec mtime;
} vouched;

static vouched *known;
static size_t known_count, known_cap;
static pthread_mutex_t known_lock = PTHREAD_MUTEX_INITIALIZER;

static int same_file(const vouched *v, const struct stat *st) {
    return v->dev == st->st_dev && v->ino == st->st_ino && v->size == st->st_size &&
           v->mtime.tv_sec == st->st_mtim.tv_sec && v->mtime.tv_nsec == st->st_mtim.tv_nsec;
}

static int is_known(const char *path, const struct stat *st) {
    pthread_mutex_lock(&known_lock);
    int yes = 0;
    for (size_t i = 0; i < known_count && !yes; i++) yes = strcmp(known[i].path, path) == 0 && same_file(&known[i], st);
    pthread_mutex_unlock(&known_lock);
    return yes;
}

void fg_shared_file_vouch(const char *path) {
    struct stat st;
    if (lstat(path, &st) || !S_ISREG(st.st_mode)) return;
    pthread_mutex_lock(&known_lock);
    size_t i = 0;
    while (i < known_count && strcmp(known[i].path, path) != 0) i++;
    if (i == known_count && known_count == known_cap) {
        const size_t cap = known_cap ? 2 * known_cap : 4;
        vouched *k = realloc(known, cap * sizeof *k);
        if (k) known = k, known_cap = cap;
    }
    /* Out of memory, the file is only checked again next time. */
    char *copy = i == known_count && known_count < known_cap ? fg_strdup(path) : NULL;
    if (copy) known[known_count++].path = copy;
    if (i < known_count) {
        vouched *v = &known[i];
        v->dev = st.st_dev, v->ino = st.st_ino, v->size = st.st_size, v->mtime = st.st_mtim;
    }
    pthread_mutex_unlock(&known_lock);
}

/* The file's bytes against ours, a block at a time. */
static int same_bytes(int fd, const fg_file_part *parts, size_t count) {
    unsigned char block[64 << 10];
    size_t part = 0, at = 0; /* where in parts the next byte is */
    for (;;) {
        ssize_t got = read(fd, block, sizeof block);
        if (got < 0) return 0;
        if (got == 0) break;
        for (size_t k = 0; k < (size_t)got;) {
            while (part < count && at == parts[part].size) part++, at = 0;
            if (part == count) return 0; /* the file is longer */
            size_t take = parts[part].size - at < (size_t)got - k ? parts[part].size - at : (size_t)got - k;
            if (memcmp(block + k, (const unsigned char *)parts[part].data + at, take) != 0) return 0;
            k += take, at += take;
        }
    }
    while (part < count && at == parts[part].size) part++, at = 0;
    return part == count;
}

int fg_shared_file_holds(const char *path, const fg_file_part *parts, size_t count) {
    struct stat st;
    const size_t n = fg_file_parts_size(parts, count);
    if (lstat(path, &st) || !S_ISREG(st.st_mode) || (uint64_t)st.st_size != (uint64_t)n) return 0;
    if (is_known(path, &st)) return 1;
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return 0;
    struct stat now;
    int same = fstat(fd, &now) == 0 && now.st_ino == st.st_ino && same_bytes(fd, parts, count);
    close(fd);
    if (same) fg_shared_file_vouch(path);
    return same;
}

char *fg_path_relative(const char *dir, const char *path) {
    /* The longest common run of whole components. */
    size_t common = 0;
    for (size_t i = 0;; i++) {
        const char a = dir[i], b = path[i];
        if ((a == 0 || a == '/') && (b == 0 || b == '/')) common = i;
        if (a == 0 || b == 0 || a != b) break;
    }
    size_t ups = 0;
    for (const char *s = dir + common; *s; s++)
        if (*s == '/' && s[1]) ups++;
    const char *rest = path + common;
    while (*rest == '/') rest++;
    char *out = malloc(3 * ups + strlen(rest) + 2);
    if (!out) return NULL;
    char *w = out;
    for (size_t i = 0; i < ups; i++) memcpy(w, "../", 3), w += 3;
    strcpy(w, rest);
    return out;
}
