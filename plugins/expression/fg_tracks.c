#define _POSIX_C_SOURCE 200809L /* getline, strcasecmp */
#include "fg_tracks.h"

#include <facegraph/plugin.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fg_c3d.h"

void fg_tracks_free(fg_tracks *t) {
    free(t->labels);
    free(t->xyz);
    memset(t, 0, sizeof *t);
}

int fg_tracks_check_timing(const char *path, size_t frames, double rate, char *err, size_t err_len) {
    if (frames < FG_TRACKS_MIN_FRAMES) {
        fg_eerr_set(err, err_len, "%s: %zu frame(s): a take needs at least %d", path, frames, FG_TRACKS_MIN_FRAMES);
        return FG_EINVAL;
    }
    if (!(rate >= FG_TRACKS_MIN_RATE && rate <= FG_TRACKS_MAX_RATE)) {
        fg_eerr_set(err, err_len, "%s: %.6g frames per second (expected %g..%g)", path, rate, FG_TRACKS_MIN_RATE,
                    FG_TRACKS_MAX_RATE);
        return FG_EINVAL;
    }
    double seconds = (double)(frames - 1) / rate;
    if (seconds > FG_TRACKS_MAX_SECONDS) {
        fg_eerr_set(err, err_len, "%s: a %.1f s take (%zu frames at %g fps): at most %g s", path, seconds, frames, rate,
                    FG_TRACKS_MAX_SECONDS);
        return FG_EINVAL;
    }
    return FG_OK;
}

FILE *fg_tracks_open(const char *path, char *err, size_t err_len) {
    /* O_NONBLOCK: opening a FIFO must not wait for a writer. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        fg_eerr_set(err, err_len, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        fg_eerr_set(err, err_len, "%s: not a regular file", path);
        close(fd);
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        fg_eerr_set(err, err_len, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
    }
    return f;
}

/* ---- CSV ---- */

/* A cell as quoted in a one-line message: at most 40 bytes, no control
 * bytes. */
static const char *shown(const char *cell, char out[44]) {
    size_t n = 0;
    for (; cell[n] && n < 40; n++) out[n] = (unsigned char)cell[n] < 0x20 || cell[n] == 0x7f ? '?' : cell[n];
    if (cell[n]) {
        memcpy(out + n, "...", 3);
        n += 3;
    }
    out[n] = 0;
    return out;
}

/* The next comma-separated cell of *p, trimmed; NULL after the last. */
static char *next_cell(char **p) {
    char *s = *p;
    if (!s) return NULL;
    char *c = strchr(s, ',');
    if (c) {
        *c = 0;
        *p = c + 1;
    } else *p = NULL;
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r' || s[n - 1] == '\n')) s[--n] = 0;
    return s;
}

/* What each column holds. */
typedef struct csv_cols {
    size_t count;
    int time;   /* column index of `time`                         */
    int *point; /* per column: the point index, or -1             */
    int *axis;  /* per column: 0 x, 1 y, 2 z                      */
} csv_cols;

/* A marker column of the header: <name>_<axis>. */
typedef struct marker_col {
    const char *name; /* into the header line */
    int axis;
    size_t col;
} marker_col;

static int marker_col_cmp(const void *a, const void *b) {
    const marker_col *x = a, *y = b;
    int c = strcmp(x->name, y->name);
    if (c) return c;
    if (x->axis != y->axis) return x->axis - y->axis;
    return x->col < y->col ? -1 : x->col > y->col;
}

/* Points from the marker columns, sorted by name so that a name's columns
 * are adjacent (n log n in the header's width): each name needs its x, y
 * and z once. */
static int header_points(marker_col *mc, size_t n, const char *path, csv_cols *h, fg_tracks *t, char *err,
                         size_t err_len) {
    qsort(mc, n, sizeof *mc, marker_col_cmp);
    size_t names = 0;
    for (size_t i = 0; i < n; i++) names += i == 0 || strcmp(mc[i].name, mc[i - 1].name) != 0;
    if (names > FG_TRACKS_MAX_POINTS) {
        fg_eerr_set(err, err_len, "%s:1: %zu markers (at most %d)", path, names, FG_TRACKS_MAX_POINTS);
        return FG_EINVAL;
    }
    t->labels = calloc(names ? names : 1, sizeof *t->labels);
    if (!t->labels) return FG_ENOMEM;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && strcmp(mc[j].name, mc[i].name) == 0) j++;
        for (size_t q = i + 1; q < j; q++)
            if (mc[q].axis == mc[q - 1].axis) {
                fg_eerr_set(err, err_len, "%s:1: column %zu: '%s_%c' repeats column %zu", path, mc[q].col + 1,
                            mc[q].name, 'x' + mc[q].axis, mc[q - 1].col + 1);
                return FG_EINVAL;
            }
        for (int ax = 0; ax < 3; ax++)
            if (i + (size_t)ax >= j || mc[i + (size_t)ax].axis != ax) {
                /* A missing axis would read as a gap in every frame, far
                 * from where the header went wrong. */
                fg_eerr_set(err, err_len, "%s:1: marker '%s' has no '%s_%c' column", path, mc[i].name, mc[i].name,
                            'x' + ax);
                return FG_EINVAL;
            }
        for (size_t q = i; q < j; q++) {
            h->point[mc[q].col] = (int)t->points;
            h->axis[mc[q].col] = mc[q].axis;
        }
        snprintf(t->labels[t->points++], sizeof t->labels[0], "%s", mc[i].name);
        i = j;
    }
    return FG_OK;
}

static int read_header(char *line, const char *path, csv_cols *h, fg_tracks *t, char *err, size_t err_len) {
    char *p = line, *cell;
    size_t cap = 0, nmc = 0;
    marker_col *mc = NULL;
    int rc = FG_EINVAL;
    h->time = -1;
    while ((cell = next_cell(&p)) != NULL) {
        size_t col = h->count + 1, n = strlen(cell);
        for (char *q = cell; *q; q++) /* names go into one-line messages */
            if ((unsigned char)*q < 0x20 || *q == 0x7f) *q = '?';
        if (h->count == cap) {
            cap = cap ? 2 * cap : 64;
            int *a = realloc(h->point, cap * sizeof *a);
            if (!a) {
                rc = FG_ENOMEM;
                goto done;
            }
            h->point = a;
            int *b = realloc(h->axis, cap * sizeof *b);
            if (!b) {
                rc = FG_ENOMEM;
                goto done;
            }
            h->axis = b;
            marker_col *m = realloc(mc, cap * sizeof *m);
            if (!m) {
                rc = FG_ENOMEM;
                goto done;
            }
            mc = m;
        }
        h->point[h->count] = h->axis[h->count] = -1;
        if (strcasecmp(cell, "time") == 0) {
            if (h->time >= 0) {
                fg_eerr_set(err, err_len, "%s:1: column %zu: a second 'time' column (the first is column %d)", path,
                            col, h->time + 1);
                goto done;
            }
            h->time = (int)h->count;
        } else if (n > 2 && cell[n - 2] == '_' && strchr("xyzXYZ", cell[n - 1])) {
            int ax = (cell[n - 1] | 0x20) - 'x';
            cell[n - 2] = 0;
            if (n - 2 > 31) {
                fg_eerr_set(err, err_len, "%s:1: column %zu: marker name '%.40s...' is longer than 31 characters", path,
                            col, cell);
                goto done;
            }
            mc[nmc++] = (marker_col){cell, ax, h->count};
        }
        h->count++;
    }
    if (h->time < 0) {
        fg_eerr_set(err, err_len, "%s:1: no 'time' column (seconds) in the header", path);
        goto done;
    }
    if (nmc == 0) {
        fg_eerr_set(err, err_len, "%s:1: no marker columns (<name>_x, <name>_y, <name>_z)", path);
        goto done;
    }
    rc = header_points(mc, nmc, path, h, t, err, err_len);
done:
    free(mc);
    return rc;
}

/* One number cell: NAN when empty or `nan` (a missing sample); an error
 * for anything else that is not a finite number. */
static int read_number(const char *cell, const char *path, size_t row, size_t col, double *v, char *err,
                       size_t err_len) {
    *v = NAN;
    if (!cell[0] || strcasecmp(cell, "nan") == 0) return FG_OK;
    char *end;
    errno = 0;
    double x = strtod(cell, &end);
    if (*end || end == cell) {
        char buf[44];
        fg_eerr_set(err, err_len, "%s:%zu: column %zu: expected a number, got '%s'", path, row, col, shown(cell, buf));
        return FG_EINVAL;
    }
    if (errno == ERANGE || !isfinite(x)) {
        char buf[44];
        fg_eerr_set(err, err_len, "%s:%zu: column %zu: '%s' is not a finite number", path, row, col, shown(cell, buf));
        return FG_EINVAL;
    }
    *v = x;
    return FG_OK;
}

/* One data row into `xyz` (points × 3) and `*time`. */
static int read_row(char *line, const char *path, size_t row, const csv_cols *h, size_t points, float *xyz,
                    double *time, char *err, size_t err_len) {
    for (size_t i = 0; i < points * 3; i++) xyz[i] = NAN;
    char *p = line, *cell;
    size_t c = 0;
    while ((cell = next_cell(&p)) != NULL) {
        if (c == h->count) {
            char buf[44];
            fg_eerr_set(err, err_len, "%s:%zu: column %zu: an extra cell '%s' (the header has %zu columns)", path, row,
                        c + 1, shown(cell, buf), h->count);
            return FG_EINVAL;
        }
        if (c == (size_t)h->time || h->point[c] >= 0) {
            double v;
            if (read_number(cell, path, row, c + 1, &v, err, err_len)) return FG_EINVAL;
            if (c == (size_t)h->time) {
                if (isnan(v)) {
                    fg_eerr_set(err, err_len, "%s:%zu: column %zu: no time", path, row, c + 1);
                    return FG_EINVAL;
                }
                *time = v;
            } else {
                if (fabs(v) > FG_TRACKS_MAX_MM) {
                    fg_eerr_set(err, err_len, "%s:%zu: column %zu: coordinate %g mm is outside +-%g mm", path, row,
                                c + 1, v, FG_TRACKS_MAX_MM);
                    return FG_EINVAL;
                }
                xyz[3 * h->point[c] + h->axis[c]] = (float)v;
            }
        }
        c++;
    }
    if (c != h->count) {
        fg_eerr_set(err, err_len, "%s:%zu: column %zu: missing (the row has %zu cells, the header %zu)", path, row,
                    c + 1, c, h->count);
        return FG_EINVAL;
    }
    return FG_OK;
}

int fg_tracks_read_csv(FILE *f, const char *path, fg_tracks *t, char *err, size_t err_len) {
    memset(t, 0, sizeof *t);
    char *line = NULL;
    size_t lcap = 0, row = 1, fcap = 0;
    ssize_t len;
    csv_cols h = {0};
    double *times = NULL;
    int rc = FG_EINVAL;
    if ((len = getline(&line, &lcap, f)) <= 0) {
        fg_eerr_set(err, err_len, "%s:1: empty file (expected a header)", path);
        goto done;
    }
    if (strlen(line) != (size_t)len) {
        fg_eerr_set(err, err_len, "%s:1: a NUL byte (not a text file)", path);
        goto done;
    }
    if ((rc = read_header(line, path, &h, t, err, err_len))) goto done;
    rc = FG_EINVAL;
    while ((len = getline(&line, &lcap, f)) > 0) {
        row++;
        if (strlen(line) != (size_t)len) {
            fg_eerr_set(err, err_len, "%s:%zu: a NUL byte (not a text file)", path, row);
            goto done;
        }
        if (strspn(line, " \t\r\n") == (size_t)len) continue;
        if (t->frames == FG_TRACKS_MAX_FRAMES) {
            fg_eerr_set(err, err_len, "%s:%zu: more than %zu data rows", path, row, FG_TRACKS_MAX_FRAMES);
            goto done;
        }
        if (t->frames == fcap) {
            fcap = fcap ? 2 * fcap : 64;
            float *g = realloc(t->xyz, fcap * t->points * 3 * sizeof *g);
            if (!g) {
                rc = FG_ENOMEM;
                goto done;
            }
            t->xyz = g;
            double *tg = realloc(times, fcap * sizeof *tg);
            if (!tg) {
                rc = FG_ENOMEM;
                goto done;
            }
            times = tg;
        }
        if (read_row(line, path, row, &h, t->points, t->xyz + t->frames * t->points * 3, &times[t->frames], err,
                     err_len))
            goto done;
        if (t->frames && times[t->frames] <= times[t->frames - 1]) {
            fg_eerr_set(err, err_len, "%s:%zu: column %d: time %g is not after the previous row's %g", path, row,
                        h.time + 1, times[t->frames], times[t->frames - 1]);
            goto done;
        }
        t->frames++;
    }
    if (ferror(f)) {
        fg_eerr_set(err, err_len, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    if (t->frames < FG_TRACKS_MIN_FRAMES) {
        fg_eerr_set(err, err_len, "%s: %zu data row(s) (a take needs at least %d)", path, t->frames,
                    FG_TRACKS_MIN_FRAMES);
        goto done;
    }
    t->rate = (double)(t->frames - 1) / (times[t->frames - 1] - times[0]);
    if (fg_tracks_check_timing(path, t->frames, t->rate, err, err_len)) goto done;
    /* Capture systems sample uniformly: a row off its slot by more than a
     * quarter frame means dropped or duplicated frames. */
    for (size_t i = 0; i < t->frames; i++) {
        double slot = (times[i] - times[0]) * t->rate;
        if (fabs(slot - (double)i) > 0.25) {
            fg_eerr_set(err, err_len, "%s: row %zu (time %g): not uniformly sampled at %.4g fps (dropped frames?)",
                        path, i + 2, times[i], t->rate);
            goto done;
        }
    }
    rc = FG_OK;
done:
    if (rc) fg_tracks_free(t);
    free(line);
    free(h.point);
    free(h.axis);
    free(times);
    return rc;
}

/* ---- either format ---- */

static int ends_with(const char *s, const char *suf) {
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcasecmp(s + a - b, suf) == 0;
}

int fg_tracks_read(const char *path, fg_tracks *t, char *err, size_t err_len) {
    memset(t, 0, sizeof *t);
    if (ends_with(path, ".c3d")) {
        fg_c3d c;
        int rc = fg_c3d_read(path, &c, err, err_len);
        if (rc) return rc;
        t->points = c.points;
        t->frames = c.frames;
        t->rate = c.rate;
        t->labels = c.labels;
        t->xyz = c.xyz;
        return FG_OK;
    }
    if (ends_with(path, ".csv")) {
        FILE *f = fg_tracks_open(path, err, err_len);
        if (!f) return FG_EINVAL;
        int rc = fg_tracks_read_csv(f, path, t, err, err_len);
        fclose(f);
        return rc;
    }
    fg_eerr_set(err, err_len, "%s: unknown marker file type (expected .c3d or .csv)", path);
    return FG_EINVAL;
}
