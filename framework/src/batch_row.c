#define _POSIX_C_SOURCE 200809L
#include "fg_batch_row.h"
#include "fg_hash.h"
#include "fg_host.h"
#include "fg_suggest.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <facegraph/fg_file.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef FG_VERSION
#define FG_VERSION "0.0.0"
#endif

/* Derived seeds stay below 2^31: every seed param accepts them. */
#define SEED_MASK 0x7fffffffull
#define TEMPLATE_MAX_BYTES (64u << 20)

/* ---- the template ----------------------------------------------------- */

static const fg_param_desc *type_param(const fg_node_type *t, const char *id) {
    for (size_t i = 0; t && i < t->desc->param_count; i++)
        if (strcmp(fg_desc_param(t->desc, i)->id, id) == 0) return fg_desc_param(t->desc, i);
    return NULL;
}

static const fg_node_type *node_type(const fg_graph *g, const fg_registry *r, const char *node) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(g), "nodes");
    const cJSON *n = cJSON_IsObject(nodes) ? cJSON_GetObjectItemCaseSensitive(nodes, node) : NULL;
    const cJSON *type = n ? cJSON_GetObjectItemCaseSensitive(n, "type") : NULL;
    return cJSON_IsString(type) ? fg_registry_find(r, type->valuestring, NULL) : NULL;
}

static char *read_file(const char *path, size_t *len, fg_diags *d) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot open the template: %s", strerror(errno));
        return NULL;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int bad = 0;
    for (;;) {
        if (n == cap) {
            cap = cap ? cap * 2 : 16384;
            char *nb = cap > TEMPLATE_MAX_BYTES ? NULL : realloc(buf, cap + 1);
            if (!nb) {
                bad = 1;
                break;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    bad |= ferror(f);
    fclose(f);
    if (bad) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot read the template (larger than %u MiB?)", TEMPLATE_MAX_BYTES >> 20);
        free(buf);
        return NULL;
    }
    buf[n] = 0;
    *len = n;
    return buf;
}

int fg_batch_template_load(const char *path, const fg_registry *r, fg_batch_template *t, fg_diags *d) {
    memset(t, 0, sizeof *t);
    t->path = fg_strdup(path);
    const char *slash = strrchr(path, '/');
    t->dir = slash ? fg_strfmt("%.*s", (int)(slash - path + (slash == path)), path) : fg_strdup(".");
    t->text = read_file(path, &t->len, d);
    if (!t->path || !t->dir || !t->text) return -1;
    t->graph = fg_graph_load_text(path, t->dir, t->text, t->len, d);
    if (!t->graph) return -1;
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_bytes(&h, t->text, t->len);
    t->hash = fg_hash_final(&h);
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(t->graph), "nodes");
    const cJSON *n;
    if (cJSON_IsObject(nodes)) cJSON_ArrayForEach(n, nodes) {
            const fg_node_type *ty = node_type(t->graph, r, n->string);
            char **slot = type_param(ty, "audio") && type_param(ty, "alignment") ? &t->recorded_node
                          : type_param(ty, "text")                               ? &t->tts_node
                                                                                 : NULL;
            if (!slot) continue;
            if (*slot) {
                fg_diags_add(d, path, 0, 0, NULL,
                             "nodes \"%s\" and \"%s\" both take a %s: a template has one speech source of a kind",
                             *slot, n->string, slot == &t->tts_node ? "text" : "recording");
                return -1;
            }
            *slot = fg_strdup(n->string);
        }
    if (!t->tts_node && !t->recorded_node) {
        fg_diags_add(d, path, 0, 0, NULL,
                     "no speech source in the template: a node with a `text` param (fg.tts.espeak) or with `audio` "
                     "and `alignment` (fg.speech.recorded)");
        return -1;
    }
    return 0;
}

void fg_batch_template_free(fg_batch_template *t) {
    fg_graph_free(t->graph);
    free(t->path);
    free(t->dir);
    free(t->text);
    free(t->tts_node);
    free(t->recorded_node);
    memset(t, 0, sizeof *t);
}

/* ---- columns -------------------------------------------------------- */

static const char *const plain_columns[] = {"text", "audio", "alignment", "seed", NULL};

char *fg_batch_column_problem(const fg_batch_template *t, const fg_registry *r, const char *key) {
    if (strcmp(key, "text") == 0)
        return t->tts_node || t->recorded_node ? NULL : fg_strdup("the template has no node that takes a text");
    if (strcmp(key, "audio") == 0 || strcmp(key, "alignment") == 0)
        return t->recorded_node ? NULL
                                : fg_strfmt("the template has no recorded-line node (fg.speech.recorded) for %s", key);
    if (strcmp(key, "seed") == 0 || strcmp(key, "id") == 0) return NULL;
    const char *dot = strchr(key, '.');
    if (!dot || dot == key || !dot[1]) {
        fg_nearest near;
        fg_nearest_init(&near, key);
        for (const char *const *c = plain_columns; *c; c++) fg_nearest_offer(&near, *c);
        const char *best = fg_nearest_get(&near);
        return fg_strfmt("unknown column \"%s\" (%s%s%sexpected id, text, audio, alignment, seed or NODE.PARAM)", key,
                         best ? "did you mean \"" : "", best ? best : "", best ? "\"? " : "");
    }
    char *node = fg_strfmt("%.*s", (int)(dot - key), key);
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(t->graph), "nodes");
    char *why = NULL;
    if (node && !cJSON_GetObjectItemCaseSensitive(nodes, node)) {
        fg_nearest near;
        fg_nearest_init(&near, node);
        const cJSON *n;
        cJSON_ArrayForEach(n, nodes) fg_nearest_offer(&near, n->string);
        const char *best = fg_nearest_get(&near);
        why = best ? fg_strfmt("unknown column: no node \"%s\" in the template (did you mean \"%s\"?)", node, best)
                   : fg_strfmt("unknown column: no node \"%s\" in the template", node);
    } else if (node) {
        const fg_node_type *ty = node_type(t->graph, r, node);
        if (ty && !type_param(ty, dot + 1)) {
            fg_nearest near;
            fg_nearest_init(&near, dot + 1);
            for (size_t i = 0; i < ty->desc->param_count; i++) fg_nearest_offer(&near, fg_desc_param(ty->desc, i)->id);
            const char *best = fg_nearest_get(&near);
            why = best ? fg_strfmt("unknown column: %s has no param \"%s\" (did you mean \"%s\"?)", ty->full_id,
                                   dot + 1, best)
                       : fg_strfmt("unknown column: %s has no param \"%s\"", ty->full_id, dot + 1);
        }
    }
    free(node);
    return why;
}

/* ---- seeds ---------------------------------------------------------- */

static uint64_t id_seed(const char *id) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, "facegraph batch row");
    fg_hash_str(&h, id);
    return fg_hash_final(&h) & SEED_MASK;
}

/* "seed" cell: an integer in [0, 2^53]; -1 with *why otherwise. */
static int parse_seed(const char *s, uint64_t *out) {
    char *end;
    errno = 0;
    if (!(*s >= '0' && *s <= '9')) return -1;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end || v > 9007199254740992ull) return -1;
    *out = v;
    return 0;
}

/* Skip a JSON string starting at s[i] == '"'; the index after it. */
static size_t skip_string(const char *s, size_t i, size_t n) {
    for (i++; i < n && s[i] != '"'; i++)
        if (s[i] == '\\') i++;
    return i + 1;
}

/* The template's text with the top-level "seed" set to `seed`: its value
 * replaced in place, or the key added after the opening brace, so every
 * other line keeps its position for messages. */
static char *text_with_seed(const char *s, size_t n, uint64_t seed, size_t *out_len) {
    size_t start = 0, end = 0, i = 0, brace = (size_t)-1;
    int depth = 0, found = 0;
    while (i < n && !found) {
        char c = s[i];
        if (c == '"') {
            size_t after = skip_string(s, i, n);
            size_t k = after;
            while (k < n && (s[k] == ' ' || s[k] == '\t' || s[k] == '\r' || s[k] == '\n')) k++;
            if (depth == 1 && k < n && s[k] == ':' && after - i == 6 && memcmp(s + i, "\"seed\"", 6) == 0) {
                start = k + 1;
                while (start < n && (s[start] == ' ' || s[start] == '\t')) start++;
                end = start;
                int d = 0;
                while (end < n) {
                    if (s[end] == '"') {
                        end = skip_string(s, end, n);
                        continue;
                    }
                    if (s[end] == '{' || s[end] == '[') d++;
                    else if (s[end] == '}' || s[end] == ']') {
                        if (d == 0) break;
                        d--;
                    } else if (s[end] == ',' && d == 0) break;
                    end++;
                }
                while (end > start &&
                       (s[end - 1] == ' ' || s[end - 1] == '\t' || s[end - 1] == '\r' || s[end - 1] == '\n'))
                    end--;
                found = 1;
            }
            i = after;
            continue;
        }
        if (c == '{' || c == '[') {
            if (depth == 0 && brace == (size_t)-1) brace = i;
            depth++;
        } else if (c == '}' || c == ']') {
            depth--;
        }
        i++;
    }
    char num[32];
    snprintf(num, sizeof num, "%llu", (unsigned long long)seed);
    char *out;
    if (found) {
        out = fg_strfmt("%.*s%s%.*s", (int)start, s, num, (int)(n - end), s + end);
    } else if (brace != (size_t)-1) {
        size_t k = brace + 1;
        while (k < n && (s[k] == ' ' || s[k] == '\t' || s[k] == '\r' || s[k] == '\n')) k++;
        int empty = k < n && s[k] == '}';
        out = fg_strfmt("%.*s\"seed\": %s%s%.*s", (int)(brace + 1), s, num, empty ? "" : ", ", (int)(n - brace - 1),
                        s + brace + 1);
    } else {
        out = fg_strdup(s); /* not an object: the graph loader says so */
    }
    *out_len = out ? strlen(out) : 0;
    return out;
}

/* Each integer `seed` param the row does not set: from the row's seed. */
static void derive_node_seeds(fg_graph *g, const fg_registry *r, const fg_batch_row *row, uint64_t seed, fg_diags *d) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(g), "nodes");
    if (!cJSON_IsObject(nodes)) return;
    size_t count = (size_t)cJSON_GetArraySize(nodes);
    for (size_t k = 0; k < count; k++) {
        const cJSON *n = cJSON_GetArrayItem(nodes, (int)k);
        const fg_param_desc *pd = type_param(node_type(g, r, n->string), "seed");
        if (!pd || pd->type != FG_PARAM_INT) continue;
        char *key = fg_strfmt("%s.seed", n->string);
        int given = key && fg_batch_row_cell(row, key);
        free(key);
        if (given) continue;
        double lo = pd->min <= pd->max && pd->min > 0 ? pd->min : 0;
        double hi = pd->min <= pd->max && pd->max < (double)SEED_MASK ? pd->max : (double)SEED_MASK;
        if (hi < lo) continue;
        fg_hasher h;
        fg_hash_init(&h);
        fg_hash_u64(&h, seed);
        fg_hash_str(&h, n->string);
        uint64_t span = (uint64_t)(hi - lo) + 1;
        double v = lo + (double)(fg_hash_final(&h) % span);
        fg_graph_set_param(g, n->string, "seed", cJSON_CreateNumber(v), "the seed derived from the row", d);
    }
}

/* ---- the recorded line's file ----------------------------------------- */

static uint32_t le32(const unsigned char *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A recording that cannot be opened as a regular file (a FIFO must not
 * hang the batch: fg_file_open_read), or a RIFF WAVE whose data chunk
 * runs past the end of the file: cut short (a copy that stopped), which
 * decoders read as far as it goes and say nothing.  NULL, or why
 * (malloc'ed).  Other formats: the node's check. */
static char *audio_problem(const char *path) {
    const char *cannot = NULL;
    off_t bytes = 0;
    int fd = fg_file_open_read(path, &cannot, &bytes);
    if (fd < 0) return fg_strfmt("cannot read %s: %s", path, cannot);
    unsigned char h[12];
    char *why = NULL;
    /* pread, not stdio: a buffered read of 4 KiB, then again after each
     * seek, for the 20 bytes this needs. */
    if (pread(fd, h, 12, 0) != 12 || memcmp(h, "RIFF", 4) || memcmp(h + 8, "WAVE", 4)) {
        close(fd);
        return NULL;
    }
    long long pos = 12, size = (long long)bytes;
    for (;;) {
        unsigned char c[8];
        if (pos > size - 8 || pread(fd, c, 8, (off_t)pos) != 8) {
            why = fg_strfmt("%s is truncated: it ends after %lld bytes, before its data chunk", path, size);
            break;
        }
        uint32_t len = le32(c + 4);
        if (memcmp(c, "data", 4) == 0) {
            if (len != 0xffffffffu && pos + 8 + (long long)len > size)
                why = fg_strfmt("%s is truncated: its data chunk says %u bytes, the file holds %lld", path, len,
                                size - pos - 8);
            break;
        }
        pos += 8 + (long long)len + (len & 1);
    }
    close(fd);
    return why;
}

/* ---- building a row ------------------------------------------------- */

/* The --set assignment a cell stands for, or NULL (row->error set). */
static char *cell_assignment(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m,
                             fg_batch_row *row, const fg_batch_cell *c) {
    char *problem = fg_batch_column_problem(t, r, c->key);
    if (problem) {
        fg_batch_row_fail(m, row, c, "%s", problem);
        free(problem);
        return NULL;
    }
    int recorded = fg_batch_row_cell(row, "audio") != NULL;
    if (strcmp(c->key, "text") == 0) {
        const char *node = recorded ? t->recorded_node : t->tts_node;
        if (!node) {
            fg_batch_row_fail(m, row, c, "the template has no %s node for this row",
                              recorded ? "recorded-line" : "text-to-speech");
            return NULL;
        }
        return fg_strfmt("%s.text=%s", node, c->value);
    }
    int is_file = strcmp(c->key, "audio") == 0 || strcmp(c->key, "alignment") == 0;
    const char *dot = strchr(c->key, '.');
    if (!is_file) {
        char *node = fg_strfmt("%.*s", (int)(dot - c->key), c->key);
        const fg_param_desc *pd = node ? type_param(node_type(t->graph, r, node), dot + 1) : NULL;
        free(node);
        is_file = pd && pd->type == FG_PARAM_PATH;
    }
    char *value =
        is_file && c->value[0] && c->value[0] != '/' ? fg_path_join_normalize(m->dir, c->value) : fg_strdup(c->value);
    if (!value) return NULL;
    if (strcmp(c->key, "audio") == 0) {
        char *why = audio_problem(value);
        if (why) {
            fg_batch_row_fail(m, row, c, "%s", why);
            free(why);
            free(value);
            return NULL;
        }
    }
    char *a =
        is_file && !dot ? fg_strfmt("%s.%s=%s", t->recorded_node, c->key, value) : fg_strfmt("%s=%s", c->key, value);
    free(value);
    return a;
}

/* A diagnostic of the row's graph as the row's error: at the column whose
 * --set it came from, else as the template's. */
static void fail_from_diag(const fg_batch_manifest *m, fg_batch_row *row, char **origins, const fg_diag *dg) {
    for (size_t i = 0; i < row->cell_count; i++)
        if (origins[i] && dg->file && strcmp(origins[i], dg->file) == 0) {
            fg_batch_row_fail(m, row, &row->cells[i], "%s%s%s", dg->path ? dg->path : "", dg->path ? ": " : "",
                              dg->msg);
            return;
        }
    char *line = fg_diag_format(dg);
    fg_batch_row_fail(m, row, NULL, "%s", line ? line : dg->msg);
    free(line);
}

/* Size and mtime, not the inode or device: the same file seen from
 * another node of a cluster (NFS) keeps its key. */
static void hash_file_stamp(fg_hasher *h, const char *path) {
    struct stat st;
    if (stat(path, &st)) {
        fg_hash_u64(h, 0);
        return;
    }
    fg_hash_u64(h, (uint64_t)st.st_size);
    fg_hash_u64(h, (uint64_t)st.st_mtim.tv_sec);
    fg_hash_u64(h, (uint64_t)st.st_mtim.tv_nsec);
}

uint64_t fg_batch_row_key(const fg_batch_template *t, const fg_batch_manifest *m, const fg_batch_row *row) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, "facegraph batch " FG_VERSION);
    fg_hash_u64(&h, t->hash);
    fg_hash_str(&h, row->id ? row->id : "");
    for (size_t i = 0; i < row->cell_count; i++) {
        const fg_batch_cell *c = &row->cells[i];
        fg_hash_str(&h, c->key);
        fg_hash_str(&h, c->value);
        /* A recording re-exported under the same name is a new row. */
        if (strcmp(c->key, "audio") == 0 || strcmp(c->key, "alignment") == 0) {
            char *p = c->value[0] == '/' ? fg_strdup(c->value) : fg_path_join_normalize(m->dir, c->value);
            if (p) hash_file_stamp(&h, p);
            free(p);
        }
    }
    return fg_hash_final(&h);
}

/* The row's graph: the template with its seeds derived and its cells
 * applied, every check that needs no plugin to run (columns, override
 * values against their descriptors, the recording's file).  0, or -1 with
 * row->error set and rp freed. */
static int row_graph(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m, fg_batch_row *row,
                     const char *out_root, fg_batch_row_plan *rp) {
    memset(rp, 0, sizeof *rp);
    if (row->error) return -1;
    if (!fg_batch_row_cell(row, "text") && !fg_batch_row_cell(row, "audio")) {
        fg_batch_row_fail(m, row, NULL, "the row has neither text nor audio");
        return -1;
    }
    if (fg_batch_row_cell(row, "audio") && !fg_batch_row_cell(row, "alignment")) {
        fg_batch_row_fail(m, row, fg_batch_row_cell(row, "audio"), "a recorded line needs its alignment too");
        return -1;
    }
    const fg_batch_cell *sc = fg_batch_row_cell(row, "seed");
    rp->seed = id_seed(row->id);
    if (sc && parse_seed(sc->value, &rp->seed)) {
        fg_batch_row_fail(m, row, sc, "expected an integer in [0, 9007199254740992], got \"%s\"", sc->value);
        return -1;
    }
    rp->key = fg_batch_row_key(t, m, row);
    fg_diags d = {0};
    size_t len = 0;
    /* The graph seed is in every node's cache key: kept as the template's
     * unless the row gives one, a node that does not depend on the row
     * (the head, ~1.5 s) is computed once per worker, not once per row. */
    char *text = sc ? text_with_seed(t->text, t->len, rp->seed, &len) : fg_strdup(t->text);
    if (!sc) len = t->len;
    char **origins = calloc(row->cell_count + 1, sizeof *origins);
    rp->out_dir = fg_strfmt("%s/%s", out_root, row->id);
    if (!text || !origins || !rp->out_dir) goto fail;
    rp->graph = fg_graph_load_text(t->path, t->dir, text, len, &d);
    if (!rp->graph) goto fail;
    derive_node_seeds(rp->graph, r, row, rp->seed, &d);
    for (size_t i = 0; i < row->cell_count && !row->error; i++) {
        const fg_batch_cell *c = &row->cells[i];
        if (strcmp(c->key, "seed") == 0) continue;
        char *a = cell_assignment(t, r, m, row, c);
        if (!a) break;
        origins[i] = fg_strfmt("--set %s", a);
        fg_graph_apply_set(rp->graph, r, a, &d);
        free(a);
    }
    if (row->error || d.count) goto fail;
    rp->origins = origins;
    free(text);
    fg_diags_free(&d);
    return 0;
fail:
    if (d.count) fail_from_diag(m, row, origins, &d.items[0]);
    else if (!row->error) fg_batch_row_fail(m, row, NULL, "out of memory");
    for (size_t i = 0; origins && i < row->cell_count; i++) free(origins[i]);
    free(origins);
    free(text);
    fg_diags_free(&d);
    fg_batch_row_plan_free(rp);
    return -1;
}

static void free_origins(const fg_batch_row *row, fg_batch_row_plan *rp) {
    for (size_t i = 0; rp->origins && i < row->cell_count; i++) free(rp->origins[i]);
    free(rp->origins);
    rp->origins = NULL;
}

int fg_batch_row_check(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m, fg_batch_row *row,
                       const char *out_root) {
    fg_batch_row_plan rp;
    if (row_graph(t, r, m, row, out_root, &rp)) return -1;
    free_origins(row, &rp);
    fg_batch_row_plan_free(&rp);
    return 0;
}

int fg_batch_row_build(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m, fg_batch_row *row,
                       const char *out_root, fg_batch_row_plan *rp) {
    if (row_graph(t, r, m, row, out_root, rp)) return -1;
    fg_diags d = {0};
    char *shared = fg_strfmt("%s/" FG_BATCH_SHARED_DIR, out_root);
    fg_plan_opts po = {.out_dir = rp->out_dir, .shared_dir = shared};
    rp->plan = shared ? fg_plan_build(rp->graph, r, &po, &d) : NULL;
    free(shared);
    if (!rp->plan) {
        if (d.count) fail_from_diag(m, row, rp->origins, &d.items[0]);
        else fg_batch_row_fail(m, row, NULL, "out of memory");
    }
    fg_diags_free(&d);
    free_origins(row, rp);
    if (rp->plan) return 0;
    fg_batch_row_plan_free(rp);
    return -1;
}

void fg_batch_row_plan_free(fg_batch_row_plan *rp) {
    fg_plan_free(rp->plan);
    fg_graph_free(rp->graph);
    free(rp->out_dir);
    memset(rp, 0, sizeof *rp);
}
