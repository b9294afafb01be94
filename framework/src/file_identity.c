#define _POSIX_C_SOURCE 200809L /* strdup */
#include "fg_file_identity.h"
#include "fg_clock.h"
#include "fg_hash.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* Open addressing on the path's hash; cleared when full rather than grown
 * without end in a long-lived process. */
#define SLOTS 1024

typedef struct slot {
    char *path; /* NULL: empty */
    uint64_t hash, identity;
    double at; /* fg_clock_mono when taken */
} slot;

static slot memo[SLOTS];
static size_t used;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

static uint64_t path_hash(const char *path) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, path);
    return fg_hash_final(&h);
}

/* The slot of path, or the empty one where it would go. */
static slot *find(const char *path, uint64_t hash) {
    size_t i = hash % SLOTS;
    while (memo[i].path && (memo[i].hash != hash || strcmp(memo[i].path, path) != 0)) i = (i + 1) % SLOTS;
    return &memo[i];
}

static void forget_all(void) {
    for (size_t i = 0; i < SLOTS; i++) free(memo[i].path), memo[i].path = NULL;
    used = 0;
}

/* Remember a settled identity; an unsettled one is forgotten. */
static void remember(const char *path, uint64_t hash, uint64_t identity, int unsettled, double at) {
    pthread_mutex_lock(&lock);
    slot *s = find(path, hash);
    if (!s->path && !unsettled) {
        if (2 * (used + 1) > SLOTS) {
            forget_all();
            s = find(path, hash);
        }
        if ((s->path = strdup(path))) s->hash = hash, used++;
    }
    if (s->path && unsettled) { /* kept as taken long ago: the next ask stats */
        s->at = -1e300;
    } else if (s->path) {
        s->identity = identity;
        s->at = at;
    }
    pthread_mutex_unlock(&lock);
}

uint64_t fg_file_identity(const char *path, int *unsettled) {
    fg_hasher h;
    fg_hash_init(&h);
    const double at = fg_clock_mono();
    int u = fg_hash_file_identity(&h, path);
    const uint64_t id = fg_hash_final(&h);
    if (path) remember(path, path_hash(path), id, u, at);
    if (unsettled) *unsettled = u;
    return id;
}

uint64_t fg_file_identity_recent(const char *path, int *unsettled) {
    if (!path) return fg_file_identity(path, unsettled);
    const uint64_t hash = path_hash(path);
    pthread_mutex_lock(&lock);
    const slot *s = find(path, hash);
    int known = s->path && fg_clock_mono() - s->at < FG_FILE_IDENTITY_RECENT_SECONDS;
    const uint64_t id = known ? s->identity : 0;
    pthread_mutex_unlock(&lock);
    if (!known) return fg_file_identity(path, unsettled);
    if (unsettled) *unsettled = 0;
    return id;
}
