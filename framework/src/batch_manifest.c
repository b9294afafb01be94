#define _GNU_SOURCE /* realpath, strcasecmp */
#include "fg_batch_manifest.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* A manifest bigger than this is not a list of dialogue lines. */
#define MANIFEST_MAX_BYTES (256u << 20)

const fg_batch_cell *fg_batch_row_cell(const fg_batch_row *row, const char *key) {
    for (size_t i = 0; i < row->cell_count; i++)
        if (strcmp(row->cells[i].key, key) == 0) return &row->cells[i];
    return NULL;
}

void fg_batch_row_fail(const fg_batch_manifest *m, fg_batch_row *row, const fg_batch_cell *cell, const char *fmt, ...) {
    if (row->error) return;
    va_list ap;
    va_start(ap, fmt);
    char *msg = fg_vstrfmt(fmt, ap);
    va_end(ap);
    int line = cell && cell->line ? cell->line : row->line, col = cell && cell->line ? cell->col : 0;
    char *where = line ? (col ? fg_strfmt("%s:%d:%d", m->path, line, col) : fg_strfmt("%s:%d", m->path, line))
                       : fg_strdup(m->path);
    char *who = row->id && !fg_batch_id_problem(row->id) ? fg_strfmt(" (id %s)", row->id) : fg_strdup("");
    char *col_s = cell ? fg_strfmt(", column %s", cell->key) : fg_strdup("");
    row->error = fg_strfmt("%s: row %zu%s%s: %s", where ? where : "?", row->index + 1, who ? who : "",
                           col_s ? col_s : "", msg ? msg : "out of memory");
    free(msg);
    free(where);
    free(who);
    free(col_s);
}

const char *fg_batch_id_problem(const char *id) {
    size_t n = strlen(id);
    if (n == 0) return "the id is empty";
    if (n > FG_BATCH_ID_MAX) return "the id is longer than 128 characters";
    if (id[0] == '.' || id[0] == '-') return "the id starts with '.' or '-'";
    if (strcasecmp(id, FG_BATCH_SHARED_DIR) == 0) return "the id is that of the folder of the files rows share";
    for (const char *c = id; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || *c == '.' ||
              *c == '_' || *c == '-'))
            return "the id names a folder: only letters, digits, '.', '_' and '-' are allowed";
    return NULL;
}

/* ---- reading -------------------------------------------------------- */

static char *read_text(const char *path, size_t *len, fg_diags *d) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot read the manifest: %s", strerror(errno));
        return NULL;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n + 65536 + 1 > cap) {
            cap = cap ? cap * 2 : 65536 * 2;
            char *nb = cap > MANIFEST_MAX_BYTES ? NULL : realloc(buf, cap);
            if (!nb) {
                fg_diags_add(d, path, 0, 0, NULL, "the manifest is larger than %u MiB", MANIFEST_MAX_BYTES >> 20);
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, 65536, f);
        n += got;
        if (got < 65536) break;
    }
    int err = ferror(f);
    fclose(f);
    if (err) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot read the manifest");
        free(buf);
        return NULL;
    }
    buf[n] = 0;
    if (memchr(buf, 0, n)) {
        fg_diags_add(d, path, 0, 0, NULL, "the manifest holds a NUL byte: not a text file");
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

static fg_batch_row *add_row(fg_batch_manifest *m, size_t *cap, int line) {
    if (m->count == *cap) {
        size_t nc = *cap ? *cap * 2 : 64;
        fg_batch_row *n = realloc(m->rows, nc * sizeof *n);
        if (!n) return NULL;
        m->rows = n;
        *cap = nc;
    }
    fg_batch_row *r = &m->rows[m->count];
    memset(r, 0, sizeof *r);
    r->index = m->count++;
    r->line = line;
    return r;
}

static int add_cell(fg_batch_row *r, const char *key, char *value /* taken */, int line, int col) {
    fg_batch_cell *n = realloc(r->cells, (r->cell_count + 1) * sizeof *n);
    char *k = fg_strdup(key);
    if (!n || !k || !value) {
        if (n) r->cells = n;
        free(k);
        free(value);
        return -1;
    }
    r->cells = n;
    r->cells[r->cell_count++] = (fg_batch_cell){k, value, line, col};
    return 0;
}

/* ---- CSV (RFC 4180: quoted fields may hold commas, quotes, newlines) -- */

typedef struct csv_field {
    char *text;
    int line, col;
} csv_field;

typedef struct csv_reader {
    const char *s, *end;
    int line, col;
} csv_reader;

static void csv_advance(csv_reader *c) {
    if (*c->s == '\n') {
        c->line++;
        c->col = 1;
    } else {
        c->col++;
    }
    c->s++;
}

/* One record into fields[] (grown); 0 at the end of the text.  -1 with *why
 * on a malformed quote. */
static int csv_record(csv_reader *c, csv_field **fields, size_t *count, size_t *cap, const char **why) {
    *count = 0;
    if (c->s >= c->end) return 0;
    for (;;) {
        if (*count == *cap) {
            size_t nc = *cap ? *cap * 2 : 16;
            csv_field *n = realloc(*fields, nc * sizeof *n);
            if (!n) return *why = "out of memory", -1;
            *fields = n;
            *cap = nc;
        }
        csv_field *f = &(*fields)[(*count)++];
        f->line = c->line;
        f->col = c->col;
        size_t cap_t = 32, n = 0;
        char *t = malloc(cap_t);
        if (!t) return *why = "out of memory", -1;
        int quoted = c->s < c->end && *c->s == '"';
        if (quoted) csv_advance(c);
        for (;;) {
            if (c->s >= c->end) {
                if (quoted) {
                    free(t);
                    (*count)--;
                    return *why = "a quoted field is not closed", -1;
                }
                break;
            }
            char ch = *c->s;
            if (quoted && ch == '"') {
                if (c->s + 1 < c->end && c->s[1] == '"') {
                    csv_advance(c);
                } else {
                    csv_advance(c);
                    if (c->s < c->end && *c->s != ',' && *c->s != '\n' && *c->s != '\r') {
                        free(t);
                        (*count)--;
                        return *why = "text after a closing quote (write a quote inside a quoted field as \"\")", -1;
                    }
                    quoted = 0;
                    continue;
                }
            } else if (!quoted && (ch == ',' || ch == '\n' || ch == '\r')) {
                break;
            }
            if (n + 2 > cap_t) {
                char *nt = realloc(t, cap_t *= 2);
                if (!nt) {
                    free(t);
                    return *why = "out of memory", -1;
                }
                t = nt;
            }
            t[n++] = *c->s;
            csv_advance(c);
        }
        t[n] = 0;
        f->text = t;
        if (c->s < c->end && *c->s == ',') {
            csv_advance(c);
            continue;
        }
        if (c->s < c->end && *c->s == '\r') csv_advance(c);
        if (c->s < c->end && *c->s == '\n') csv_advance(c);
        return 1;
    }
}

static void csv_fields_clear(csv_field *f, size_t n) {
    for (size_t i = 0; i < n; i++) free(f[i].text);
}

static int is_blank_record(const csv_field *f, size_t n) { return n == 1 && f[0].text[0] == 0; }

static int load_csv(fg_batch_manifest *m, const char *text, size_t len, fg_diags *d) {
    csv_reader c = {text, text + len, 1, 1};
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) c.s += 3; /* a BOM from a spreadsheet */
    csv_field *f = NULL, *head = NULL;
    size_t n = 0, cap = 0, head_n = 0, head_cap = 0, rows_cap = 0;
    const char *why = NULL;
    int rc = -1, got = csv_record(&c, &head, &head_n, &head_cap, &why);
    if (got <= 0) {
        fg_diags_add(d, m->path, c.line, c.col, NULL, "%s",
                     got < 0 ? why : "the manifest is empty (expected a header row)");
        goto done;
    }
    long id_col = -1;
    for (size_t i = 0; i < head_n; i++) {
        if (strcmp(head[i].text, "id") == 0) id_col = (long)i;
        for (size_t j = 0; j < i; j++)
            if (strcmp(head[i].text, head[j].text) == 0) {
                fg_diags_add(d, m->path, head[i].line, head[i].col, NULL,
                             "column \"%s\" appears twice (first at column %zu)", head[i].text, j + 1);
                goto done;
            }
        if (!head[i].text[0]) {
            fg_diags_add(d, m->path, head[i].line, head[i].col, NULL, "column %zu has no name", i + 1);
            goto done;
        }
    }
    if (id_col < 0) {
        fg_diags_add(d, m->path, 1, 1, NULL, "no \"id\" column in the header row");
        goto done;
    }
    m->columns = calloc(head_n, sizeof *m->columns);
    for (size_t i = 0; m->columns && i < head_n; i++)
        if ((long)i != id_col) m->columns[m->column_count++] = fg_strdup(head[i].text);
    while ((got = csv_record(&c, &f, &n, &cap, &why)) > 0) {
        if (is_blank_record(f, n)) {
            csv_fields_clear(f, n);
            continue;
        }
        fg_batch_row *r = add_row(m, &rows_cap, f[0].line);
        if (!r) goto done;
        for (size_t i = 0; i < n && i < head_n; i++) {
            if ((long)i == id_col) {
                r->id = f[i].text;
                f[i].text = NULL;
            } else if (f[i].text[0]) { /* an empty cell keeps the template's value */
                add_cell(r, head[i].text, f[i].text, f[i].line, f[i].col);
                f[i].text = NULL;
            }
        }
        if (n != head_n) fg_batch_row_fail(m, r, NULL, "%zu fields where the header has %zu", n, head_n);
        csv_fields_clear(f, n);
    }
    if (got < 0) {
        fg_diags_add(d, m->path, c.line, c.col, NULL, "%s", why);
        goto done;
    }
    rc = 0;
done:
    csv_fields_clear(head, head_n);
    free(head);
    free(f);
    return rc;
}

/* ---- JSON Lines ----------------------------------------------------- */

static void load_jsonl_line(fg_batch_manifest *m, fg_batch_row *r, const char *s, size_t n) {
    cJSON *o = cJSON_ParseWithLength(s, n);
    if (!cJSON_IsObject(o)) {
        fg_batch_row_fail(m, r, NULL, "expected a JSON object on the line%s", o ? "" : " (it does not parse as JSON)");
        cJSON_Delete(o);
        return;
    }
    const cJSON *it;
    cJSON_ArrayForEach(it, o) {
        /* Where the key is: its first occurrence on the line, quoted. */
        char *quoted = fg_strfmt("\"%s\"", it->string);
        const char *at = quoted ? strstr(s, quoted) : NULL;
        int col = at && at < s + n ? (int)(at - s) + 1 : 1;
        free(quoted);
        if (strcmp(it->string, "id") == 0) {
            if (cJSON_IsString(it)) r->id = fg_strdup(it->valuestring);
            else fg_batch_row_fail(m, r, NULL, "\"id\" must be a string");
            continue;
        }
        if (cJSON_IsNull(it)) continue; /* keeps the template's value */
        char *v = cJSON_IsString(it) ? fg_strdup(it->valuestring) : cJSON_PrintUnformatted(it);
        for (size_t i = 0; i < r->cell_count; i++)
            if (strcmp(r->cells[i].key, it->string) == 0)
                fg_batch_row_fail(m, r, &r->cells[i], "the key appears twice");
        add_cell(r, it->string, v, r->line, col);
    }
    cJSON_Delete(o);
}

static int load_jsonl(fg_batch_manifest *m, const char *text, size_t len) {
    size_t cap = 0;
    int line = 1;
    for (const char *s = text, *end = text + len; s < end; line++) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *e = nl ? nl : end;
        const char *t = s;
        while (t < e && (*t == ' ' || *t == '\t' || *t == '\r')) t++;
        if (t < e) {
            fg_batch_row *r = add_row(m, &cap, line);
            if (!r) return -1;
            load_jsonl_line(m, r, s, (size_t)(e - s));
        }
        s = nl ? nl + 1 : end;
    }
    return 0;
}

/* ---- a folder of recorded lines -------------------------------------- */

static int has_suffix_ci(const char *s, const char *suffix) {
    size_t n = strlen(s), k = strlen(suffix);
    return n > k && strcasecmp(s + n - k, suffix) == 0;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The alignment beside NAME.wav, in the order aligners write them. */
static char *find_alignment(const char *dir, const char *stem) {
    static const char *const exts[] = {".TextGrid", ".textgrid", ".json", ".tsv", NULL};
    for (const char *const *e = exts; *e; e++) {
        char *p = fg_strfmt("%s/%s%s", dir, stem, *e);
        struct stat st;
        if (p && stat(p, &st) == 0 && S_ISREG(st.st_mode)) return p;
        free(p);
    }
    return NULL;
}

static int load_folder(fg_batch_manifest *m, fg_diags *d) {
    DIR *dir = opendir(m->path);
    if (!dir) {
        fg_diags_add(d, m->path, 0, 0, NULL, "cannot list the folder: %s", strerror(errno));
        return -1;
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(dir))) {
        if (e->d_name[0] == '.' || !has_suffix_ci(e->d_name, ".wav")) continue;
        if (n == cap) {
            char **nn = realloc(names, (cap = cap ? cap * 2 : 64) * sizeof *nn);
            if (!nn) break;
            names = nn;
        }
        if (!(names[n] = fg_strdup(e->d_name))) break;
        n++;
    }
    closedir(dir);
    qsort(names, n, sizeof *names, cmp_str);
    size_t rows_cap = 0;
    for (size_t i = 0; i < n; i++) {
        fg_batch_row *r = add_row(m, &rows_cap, 0);
        if (!r) break;
        r->id = fg_strfmt("%.*s", (int)(strlen(names[i]) - 4), names[i]);
        char *wav = fg_strfmt("%s/%s", m->dir, names[i]);
        char *align = r->id ? find_alignment(m->dir, r->id) : NULL;
        add_cell(r, "audio", wav, 0, 0);
        if (align) add_cell(r, "alignment", align, 0, 0);
        else
            fg_batch_row_fail(m, r, NULL, "no %s.TextGrid, %s.json or %s.tsv beside %s", r->id, r->id, r->id, names[i]);
        free(names[i]);
    }
    free(names);
    if (m->count == 0) {
        fg_diags_add(d, m->path, 0, 0, NULL, "no .wav files in the folder");
        return -1;
    }
    return 0;
}

/* ---- ids ------------------------------------------------------------- */

static int cmp_row_id(const void *a, const void *b) {
    const fg_batch_row *x = *(fg_batch_row *const *)a, *y = *(fg_batch_row *const *)b;
    int c = strcasecmp(x->id, y->id);
    return c ? c : x->index < y->index ? -1 : 1;
}

/* Unsafe and duplicate ids (also those that differ only in case: they
 * are the same folder on some file systems); the first of a kind stays. */
static void check_ids(fg_batch_manifest *m) {
    fg_batch_row **by_id = malloc((m->count ? m->count : 1) * sizeof *by_id);
    size_t n = 0;
    for (size_t i = 0; i < m->count; i++) {
        fg_batch_row *r = &m->rows[i];
        const char *why = r->id ? fg_batch_id_problem(r->id) : "no id";
        if (why)
            fg_batch_row_fail(m, r, NULL, "%s%s%s%s", why, r->id ? " (\"" : "", r->id ? r->id : "", r->id ? "\")" : "");
        else if (by_id) by_id[n++] = r;
    }
    if (!by_id) return;
    for (size_t i = 0; i < n; i++) by_id[i]->id_taken = 1;
    qsort(by_id, n, sizeof *by_id, cmp_row_id);
    for (size_t i = 1; i < n; i++) {
        const fg_batch_row *first = by_id[i - 1];
        while (i < n && strcasecmp(by_id[i]->id, first->id) == 0) {
            by_id[i]->id_taken = 0;
            fg_batch_row_fail(m, by_id[i], NULL, "duplicate id \"%s\" (%s row %zu%s%d)", by_id[i]->id,
                              strcmp(by_id[i]->id, first->id) ? "differs only in case from" : "the same as",
                              first->index + 1, first->line ? ", line " : "", first->line);
            i++;
        }
    }
    free(by_id);
}

/* ---- loading ---------------------------------------------------------- */

static int looks_jsonl(const char *path, const char *text) {
    if (has_suffix_ci(path, ".jsonl") || has_suffix_ci(path, ".ndjson")) return 1;
    if (has_suffix_ci(path, ".csv")) return 0;
    while (*text == ' ' || *text == '\t' || *text == '\r' || *text == '\n') text++;
    return *text == '{';
}

int fg_batch_manifest_load(const char *path, fg_batch_manifest *m, fg_diags *d) {
    memset(m, 0, sizeof *m);
    m->path = fg_strdup(path);
    struct stat st;
    if (!m->path || stat(path, &st)) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot read the manifest: %s", strerror(errno));
        return -1;
    }
    m->is_folder = S_ISDIR(st.st_mode);
    char *abs = realpath(path, NULL);
    if (!abs) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot resolve the manifest's path: %s", strerror(errno));
        return -1;
    }
    if (m->is_folder) {
        m->dir = abs;
    } else {
        char *slash = strrchr(abs, '/');
        m->dir = slash == abs ? fg_strdup("/") : fg_strfmt("%.*s", (int)(slash - abs), abs);
        free(abs);
    }
    int rc;
    if (m->is_folder) {
        rc = load_folder(m, d);
    } else {
        size_t len = 0;
        char *text = read_text(path, &len, d);
        if (!text) return -1;
        rc = looks_jsonl(path, text) ? load_jsonl(m, text, len) : load_csv(m, text, len, d);
        free(text);
        if (rc == 0 && m->count == 0) {
            fg_diags_add(d, path, 0, 0, NULL, "the manifest has no rows");
            rc = -1;
        }
    }
    if (rc == 0) check_ids(m);
    return rc;
}

void fg_batch_manifest_free(fg_batch_manifest *m) {
    for (size_t i = 0; i < m->count; i++) {
        fg_batch_row *r = &m->rows[i];
        for (size_t k = 0; k < r->cell_count; k++) {
            free(r->cells[k].key);
            free(r->cells[k].value);
        }
        free(r->cells);
        free(r->id);
        free(r->error);
    }
    free(m->rows);
    for (size_t i = 0; i < m->column_count; i++) free(m->columns[i]);
    free(m->columns);
    free(m->path);
    free(m->dir);
    memset(m, 0, sizeof *m);
}
