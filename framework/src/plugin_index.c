#define _POSIX_C_SOURCE 200809L
#include "fg_plugin_index.h"
#include "fg_fs.h"
#include "fg_error.h"
#include "fg_hash.h"

#include <cjson/cJSON.h>
#include <facegraph/fg_file.h>
#include <errno.h>
#include <inttypes.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* 2: file identities as decimal strings (format 1 had JSON numbers,
 * which round inodes and devices above 2^53, e.g. overlayfs xino ones). */
#define INDEX_FORMAT 2
#define INDEX_MAX_BYTES (4 << 20) /* far above any real index: a bigger file is not ours */

int fg_file_id_of(const char *path, fg_file_id *id) {
    struct stat st;
    if (stat(path, &st)) return -1;
    id->size = (uint64_t)st.st_size;
    id->ino = (uint64_t)st.st_ino;
    id->dev = (uint64_t)st.st_dev;
    id->mtime_s = (int64_t)st.st_mtim.tv_sec;
    id->mtime_ns = (int64_t)st.st_mtim.tv_nsec;
    id->ctime_s = (int64_t)st.st_ctim.tv_sec;
    id->ctime_ns = (int64_t)st.st_ctim.tv_nsec;
    return 0;
}

int fg_file_id_equal(const fg_file_id *a, const fg_file_id *b) {
    return a->size == b->size && a->ino == b->ino && a->dev == b->dev && a->mtime_s == b->mtime_s &&
           a->mtime_ns == b->mtime_ns && a->ctime_s == b->ctime_s && a->ctime_ns == b->ctime_ns;
}

/* The checksum an entry is stored with: a damaged entry that still parses
 * (a type id cut short, a digit changed) is dropped, not believed. */
static char *entry_sum(const fg_index_entry *e) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, e->file);
    const uint64_t nums[] = {e->id.size,
                             e->id.ino,
                             e->id.dev,
                             (uint64_t)e->id.mtime_s,
                             (uint64_t)e->id.mtime_ns,
                             (uint64_t)e->id.ctime_s,
                             (uint64_t)e->id.ctime_ns,
                             e->type_count,
                             e->command_count};
    for (size_t i = 0; i < sizeof nums / sizeof *nums; i++) fg_hash_u64(&h, nums[i]);
    fg_hash_str(&h, e->plugin ? e->plugin : "");
    fg_hash_str(&h, e->refused ? e->refused : "");
    for (size_t i = 0; i < e->type_count; i++) fg_hash_str(&h, e->types[i]);
    for (size_t i = 0; i < e->command_count; i++) fg_hash_str(&h, e->commands[i]);
    return fg_strfmt("%016llx", (unsigned long long)fg_hash_final(&h));
}

int fg_index_list_add(char ***list, size_t *count, const char *s) {
    char **n = realloc(*list, (*count + 1) * sizeof **list);
    if (!n) return -1;
    *list = n;
    if (!(n[*count] = fg_strdup(s))) return -1;
    (*count)++;
    return 0;
}

static void free_list(char **list, size_t n) {
    for (size_t i = 0; i < n; i++) free(list[i]);
    free(list);
}

void fg_index_entry_clear(fg_index_entry *e) {
    free(e->file);
    free(e->plugin);
    free_list(e->types, e->type_count);
    free_list(e->commands, e->command_count);
    free(e->refused);
    memset(e, 0, sizeof *e);
}

int fg_index_entry_copy(fg_index_entry *dst, const fg_index_entry *src) {
    memset(dst, 0, sizeof *dst);
    dst->id = src->id;
    int bad = (src->file && !(dst->file = fg_strdup(src->file))) ||
              (src->plugin && !(dst->plugin = fg_strdup(src->plugin))) ||
              (src->refused && !(dst->refused = fg_strdup(src->refused)));
    for (size_t i = 0; !bad && i < src->type_count; i++)
        bad = fg_index_list_add(&dst->types, &dst->type_count, src->types[i]);
    for (size_t i = 0; !bad && i < src->command_count; i++)
        bad = fg_index_list_add(&dst->commands, &dst->command_count, src->commands[i]);
    if (bad) fg_index_entry_clear(dst);
    return bad ? -1 : 0;
}

static int same_str(const char *a, const char *b) { return (!a && !b) || (a && b && strcmp(a, b) == 0); }

static int same_list(char **a, size_t na, char **b, size_t nb) {
    if (na != nb) return 0;
    for (size_t i = 0; i < na; i++)
        if (strcmp(a[i], b[i]) != 0) return 0;
    return 1;
}

int fg_index_entry_same_facts(const fg_index_entry *a, const fg_index_entry *b) {
    return same_str(a->plugin, b->plugin) && same_str(a->refused, b->refused) &&
           same_list(a->types, a->type_count, b->types, b->type_count) &&
           same_list(a->commands, a->command_count, b->commands, b->command_count);
}

const fg_index_entry *fg_plugin_index_find(const fg_plugin_index *ix, const char *file) {
    for (size_t i = 0; i < ix->count; i++)
        if (strcmp(ix->entries[i].file, file) == 0) return &ix->entries[i];
    return NULL;
}

int fg_plugin_index_add(fg_plugin_index *ix, const fg_index_entry *e) {
    if (ix->count == ix->cap) {
        size_t nc = ix->cap ? ix->cap * 2 : 16;
        fg_index_entry *n = realloc(ix->entries, nc * sizeof *n);
        if (!n) return -1;
        ix->entries = n;
        ix->cap = nc;
    }
    if (fg_index_entry_copy(&ix->entries[ix->count], e)) return -1;
    ix->count++;
    return 0;
}

void fg_plugin_index_free(fg_plugin_index *ix) {
    for (size_t i = 0; i < ix->count; i++) fg_index_entry_clear(&ix->entries[i]);
    free(ix->entries);
    memset(ix, 0, sizeof *ix);
}

/* ---- reading -------------------------------------------------------- */

static char *slurp(const char *path, size_t *len) {
    FILE *f = fg_file_fopen_read(path, NULL);
    if (!f) return NULL;
    char *buf = NULL;
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 && st.st_size < INDEX_MAX_BYTES &&
        (buf = malloc((size_t)st.st_size + 1))) {
        *len = fread(buf, 1, (size_t)st.st_size, f);
        buf[*len] = 0;
    }
    fclose(f);
    return buf;
}

/* A decimal string of a whole number in [0, 2^64): digits only, no sign,
 * no leading zeros (one spelling per value, as written). */
static int get_u64(const cJSON *o, const char *key, uint64_t *v) {
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!cJSON_IsString(n)) return -1;
    const char *s = n->valuestring;
    size_t len = strlen(s);
    if (len == 0 || len > 20 || (s[0] == '0' && len > 1) || strspn(s, "0123456789") != len) return -1;
    errno = 0;
    unsigned long long x = strtoull(s, NULL, 10);
    if (errno == ERANGE) return -1;
    *v = (uint64_t)x;
    return 0;
}

static int get_strings(const cJSON *o, const char *key, char ***list, size_t *count) {
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!a) return 0;
    if (!cJSON_IsArray(a)) return -1;
    const cJSON *it;
    cJSON_ArrayForEach(it, a) {
        if (!cJSON_IsString(it) || !*it->valuestring || fg_index_list_add(list, count, it->valuestring)) return -1;
    }
    return 0;
}

static int get_opt_string(const cJSON *o, const char *key, char **out) {
    const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!s) return 0;
    if (!cJSON_IsString(s) || !(*out = fg_strdup(s->valuestring))) return -1;
    return 0;
}

static int read_entry(const cJSON *o, fg_index_entry *e) {
    memset(e, 0, sizeof *e);
    const cJSON *file = cJSON_GetObjectItemCaseSensitive(o, "file");
    const cJSON *sum = cJSON_GetObjectItemCaseSensitive(o, "sum");
    uint64_t ms, mns, cs, cns;
    char *want = NULL;
    if (!cJSON_IsObject(o) || !cJSON_IsString(file) || file->valuestring[0] != '/' || !cJSON_IsString(sum) ||
        get_u64(o, "size", &e->id.size) || get_u64(o, "ino", &e->id.ino) || get_u64(o, "dev", &e->id.dev) ||
        get_u64(o, "mtime", &ms) || get_u64(o, "mtime_ns", &mns) || mns >= 1000000000u || get_u64(o, "ctime", &cs) ||
        get_u64(o, "ctime_ns", &cns) || cns >= 1000000000u || !(e->file = fg_strdup(file->valuestring)) ||
        get_opt_string(o, "plugin", &e->plugin) || get_opt_string(o, "refused", &e->refused) ||
        get_strings(o, "types", &e->types, &e->type_count) ||
        get_strings(o, "commands", &e->commands, &e->command_count))
        goto bad;
    e->id.mtime_s = (int64_t)ms;
    e->id.mtime_ns = (int64_t)mns;
    e->id.ctime_s = (int64_t)cs;
    e->id.ctime_ns = (int64_t)cns;
    if (!(want = entry_sum(e)) || strcmp(want, sum->valuestring) != 0) goto bad;
    free(want);
    return 0;
bad:
    free(want);
    fg_index_entry_clear(e);
    return -1;
}

int fg_plugin_index_read(fg_plugin_index *ix, const char *path, const char *host_key) {
    size_t len = 0;
    char *text = slurp(path, &len);
    if (!text) return -1;
    cJSON *root = cJSON_ParseWithLength(text, len);
    free(text);
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(root, "facegraph_plugin_index");
    const cJSON *host = cJSON_GetObjectItemCaseSensitive(root, "host");
    const cJSON *files = cJSON_GetObjectItemCaseSensitive(root, "files");
    int rc = -1;
    if (cJSON_IsNumber(fmt) && fmt->valuedouble == INDEX_FORMAT && cJSON_IsString(host) &&
        strcmp(host->valuestring, host_key) == 0 && cJSON_IsArray(files)) {
        const cJSON *it;
        cJSON_ArrayForEach(it, files) {
            fg_index_entry e;
            if (read_entry(it, &e)) continue;
            if (!fg_plugin_index_find(ix, e.file)) fg_plugin_index_add(ix, &e);
            fg_index_entry_clear(&e);
        }
        rc = 0;
    }
    cJSON_Delete(root);
    return rc;
}

/* ---- writing -------------------------------------------------------- */

static cJSON *strings_json(char **list, size_t n) {
    cJSON *a = cJSON_CreateArray();
    for (size_t i = 0; a && i < n; i++) cJSON_AddItemToArray(a, cJSON_CreateString(list[i]));
    return a;
}

/* As a decimal string: exact for every 64-bit value. */
static void add_u64(cJSON *o, const char *key, uint64_t v) {
    char buf[24];
    snprintf(buf, sizeof buf, "%" PRIu64, v);
    cJSON_AddStringToObject(o, key, buf);
}

static char *index_text(const fg_plugin_index *ix, const char *host_key) {
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "facegraph_plugin_index", INDEX_FORMAT);
    cJSON_AddStringToObject(root, "host", host_key);
    cJSON *files = cJSON_AddArrayToObject(root, "files");
    for (size_t i = 0; files && i < ix->count; i++) {
        const fg_index_entry *e = &ix->entries[i];
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", e->file);
        add_u64(o, "size", e->id.size);
        add_u64(o, "mtime", (uint64_t)e->id.mtime_s);
        add_u64(o, "mtime_ns", (uint64_t)e->id.mtime_ns);
        add_u64(o, "ctime", (uint64_t)e->id.ctime_s);
        add_u64(o, "ctime_ns", (uint64_t)e->id.ctime_ns);
        add_u64(o, "ino", e->id.ino);
        add_u64(o, "dev", e->id.dev);
        if (e->plugin) cJSON_AddStringToObject(o, "plugin", e->plugin);
        cJSON_AddItemToObject(o, "types", strings_json(e->types, e->type_count));
        cJSON_AddItemToObject(o, "commands", strings_json(e->commands, e->command_count));
        if (e->refused) cJSON_AddStringToObject(o, "refused", e->refused);
        char *sum = entry_sum(e);
        if (sum) cJSON_AddStringToObject(o, "sum", sum);
        free(sum);
        cJSON_AddItemToArray(files, o);
    }
    char *s = files ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    return s;
}

int fg_plugin_index_write(const fg_plugin_index *ix, const char *path, const char *host_key) {
    char *text = index_text(ix, host_key);
    if (!text) return -1;
    /* Runners started together each write their own temporary file; the
     * last rename wins, and any complete index is a good one. */
    fg_files_out o;
    int rc = fg_files_begin(&o, path, 0644, NULL, 0) ? -1 : 0;
    if (rc == 0) {
        void *tracked = fg_fs_track_temp(o.tmp_path); /* removed by the runner's SIGTERM handler */
        if (fputs(text, o.f) < 0 || fputc('\n', o.f) == EOF) {
            fg_files_abort(&o);
            rc = -1;
        } else if (fg_files_commit(&o, 0, NULL, 0)) {
            rc = -1;
        }
        fg_fs_forget_temp(tracked);
    }
    cJSON_free(text);
    return rc;
}
