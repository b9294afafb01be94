#include "fg_c3d.h"

#include "fg_tracks.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PROC_INTEL = 84, PROC_DEC = 85, PROC_MIPS = 86 };

typedef struct rd {
    const unsigned char *b;
    size_t n;
    int proc;
} rd;

static int in_range(const rd *r, size_t off, size_t len) { return off <= r->n && len <= r->n - off; }

static int16_t i16(const rd *r, size_t off) {
    const unsigned char *p = r->b + off;
    return (int16_t)(r->proc == PROC_MIPS ? (p[0] << 8) | p[1] : (p[1] << 8) | p[0]);
}

static float f32(const rd *r, size_t off) {
    const unsigned char *p = r->b + off;
    uint32_t u;
    if (r->proc == PROC_MIPS) {
        u = (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
    } else if (r->proc == PROC_DEC) {
        /* VAX F-floating: 16-bit words swapped, exponent bias 2 higher. */
        u = (uint32_t)p[1] << 24 | (uint32_t)p[0] << 16 | (uint32_t)p[3] << 8 | p[2];
        float f;
        memcpy(&f, &u, 4);
        return f / 4.0f;
    } else {
        u = (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
    }
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* One parameter as found in the file (data borrowed from the buffer). */
typedef struct param {
    int type; /* -1 char, 1 byte, 2 int16, 4 float */
    int ndims;
    size_t dims[7];
    size_t data;  /* offset of the data                */
    size_t count; /* elements                          */
} param;

/* Text from the file goes into one-line messages: no control bytes. */
static void printable(char *s) {
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f) *s = '?';
}

static void upper(char *s) {
    for (; *s; s++)
        if (*s >= 'a' && *s <= 'z') *s = (char)(*s - 'a' + 'A');
}

/* Find GROUP:NAME in the parameter section (starting at `start`). */
static int find_param(const rd *r, size_t start, const char *group, const char *name, param *out) {
    int gid = 0;
    for (int pass = 0; pass < 2; pass++) {
        size_t off = start + 4;
        while (in_range(r, off, 2)) {
            int nlen = abs((int8_t)r->b[off]); /* negative: locked; -128 is 128 characters */
            int id = (int8_t)r->b[off + 1];
            if (nlen == 0 || !in_range(r, off + 2, (size_t)nlen + 2)) break;
            char nm[128 + 1];
            memcpy(nm, r->b + off + 2, (size_t)nlen);
            nm[nlen] = 0;
            upper(nm);
            size_t noff = off + 2 + (size_t)nlen;
            int next = i16(r, noff);
            size_t body = noff + 2;
            if (pass == 0 && id < 0 && strcmp(nm, group) == 0) gid = -id;
            if (pass == 1 && id > 0 && id == gid && strcmp(nm, name) == 0) {
                if (!in_range(r, body, 2)) return -1;
                param p;
                memset(&p, 0, sizeof p);
                p.type = (int8_t)r->b[body];
                p.ndims = (int8_t)r->b[body + 1];
                if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) return -1;
                if (p.ndims < 0 || p.ndims > 7 || !in_range(r, body + 2, (size_t)p.ndims)) return -1;
                p.count = 1;
                for (int d = 0; d < p.ndims; d++) {
                    p.dims[d] = r->b[body + 2 + d];
                    p.count *= p.dims[d];
                }
                p.data = body + 2 + (size_t)p.ndims;
                if (!in_range(r, p.data, p.count * (size_t)abs(p.type))) return -1;
                *out = p;
                return 1;
            }
            if (next <= 0) break;
            off = noff + (size_t)next;
        }
        if (pass == 0 && gid == 0) return 0;
    }
    return 0;
}

static double param_num(const rd *r, const param *p, size_t i) {
    if (i >= p->count) return NAN;
    switch (p->type) {
    case 1: return r->b[p->data + i];
    case 2: return i16(r, p->data + 2 * i);
    case 4: return f32(r, p->data + 4 * i);
    default: return NAN;
    }
}

/* GROUP:NAME's first value, which must be a whole number in lo..hi:
 * 1 found (in *v), 0 absent, -1 bad (error set). */
static int param_int(const rd *r, size_t start, const char *path, const char *group, const char *name, long lo, long hi,
                     long *v, char *err, size_t err_len) {
    param p;
    int found = find_param(r, start, group, name, &p);
    if (found == 0) return 0;
    double x = found == 1 ? param_num(r, &p, 0) : NAN;
    if (!(x >= (double)lo && x <= (double)hi && x == floor(x))) {
        fg_eerr_set(err, err_len, "%s: parameter %s:%s is %g (expected a whole number in %ld..%ld)", path, group, name,
                    x, lo, hi);
        return -1;
    }
    *v = (long)x;
    return 1;
}

/* GROUP:NAME's first value as a finite number: 1 found, 0 absent, -1 bad. */
static int param_real(const rd *r, size_t start, const char *path, const char *group, const char *name, double *v,
                      char *err, size_t err_len) {
    param p;
    int found = find_param(r, start, group, name, &p);
    if (found == 0) return 0;
    double x = found == 1 ? param_num(r, &p, 0) : NAN;
    if (!isfinite(x)) {
        fg_eerr_set(err, err_len, "%s: parameter %s:%s is %g (expected a finite number)", path, group, name, x);
        return -1;
    }
    *v = x;
    return 1;
}

/* One point sample at `o` (x, y, z, residual words) into d[3] in mm,
 * scaled by `s`.  A negative residual is the C3D "invalid point" flag and
 * a NaN coordinate a gap: both give NaN.  A sample no capture makes (a
 * residual that is not a number, an infinite coordinate or one beyond
 * FG_TRACKS_MAX_MM) returns -1 with the reason in `why`. */
static int read_sample(const rd *r, size_t o, int is_float, double s, float d[3], char *why, size_t why_len) {
    double v[4];
    for (int c = 0; c < 4; c++) v[c] = is_float ? f32(r, o + (size_t)c * 4) : i16(r, o + (size_t)c * 2);
    if (isnan(v[3])) {
        snprintf(why, why_len, "the residual word is not a number");
        return -1;
    }
    int missing = v[3] < 0 || isnan(v[0]) || isnan(v[1]) || isnan(v[2]);
    for (int c = 0; c < 3 && !missing; c++)
        if (!(fabs(v[c] * s) <= FG_TRACKS_MAX_MM)) {
            snprintf(why, why_len, "%c = %g mm is outside +-%g mm", 'x' + c, v[c] * s, FG_TRACKS_MAX_MM);
            return -1;
        }
    for (int c = 0; c < 3; c++) d[c] = missing ? NAN : (float)(v[c] * s);
    return 0;
}

void fg_c3d_free(fg_c3d *c) {
    if (!c) return;
    free(c->labels);
    free(c->xyz);
    memset(c, 0, sizeof *c);
}

int fg_c3d_read(const char *path, fg_c3d *out, char *err, size_t err_len) {
    memset(out, 0, sizeof *out);
    FILE *f = fg_tracks_open(path, err, err_len);
    if (!f) return FG_EINVAL;
    unsigned char *buf = NULL;
    size_t n = 0, cap = 0;
    int rc = FG_OK;
    for (;;) {
        if (n == cap) {
            if (cap > ((size_t)1 << 31)) {
                fg_eerr_set(err, err_len, "%s: larger than 2 GB", path);
                rc = FG_EINVAL;
                break;
            }
            cap = cap ? 2 * cap : 65536;
            unsigned char *g = realloc(buf, cap);
            if (!g) {
                rc = FG_ENOMEM;
                break;
            }
            buf = g;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    fclose(f);
    if (rc) {
        free(buf);
        return rc;
    }
    rc = fg_c3d_parse(buf, n, path, out, err, err_len);
    free(buf);
    return rc;
}

int fg_c3d_parse(const unsigned char *buf, size_t n, const char *path, fg_c3d *out, char *err, size_t err_len) {
    memset(out, 0, sizeof *out);
    rd r = {buf, n, PROC_INTEL};
    if (n < 512 || buf[1] != 0x50) {
        fg_eerr_set(err, err_len, "%s: not a C3D file (no 0x50 key in the header)", path);
        return FG_EINVAL;
    }
    size_t pstart = ((size_t)buf[0] - 1) * 512;
    if (buf[0] < 1 || !in_range(&r, pstart, 4)) {
        fg_eerr_set(err, err_len, "%s: truncated C3D file (parameter block %u is past the end)", path, buf[0]);
        return FG_EINVAL;
    }
    r.proc = buf[pstart + 3];
    if (r.proc != PROC_INTEL && r.proc != PROC_DEC && r.proc != PROC_MIPS) {
        fg_eerr_set(err, err_len, "%s: unknown C3D processor type %d (84 Intel, 85 DEC, 86 MIPS)", path, r.proc);
        return FG_EINVAL;
    }
    long points = i16(&r, 2), analog = (uint16_t)i16(&r, 4), first = (uint16_t)i16(&r, 6), last = (uint16_t)i16(&r, 8),
         data_block = (uint16_t)i16(&r, 16);
    double scale = f32(&r, 12), rate = f32(&r, 20);
    param p;
    if (param_int(&r, pstart, path, "POINT", "USED", 1, FG_TRACKS_MAX_POINTS, &points, err, err_len) < 0 ||
        param_real(&r, pstart, path, "POINT", "SCALE", &scale, err, err_len) < 0 ||
        param_real(&r, pstart, path, "POINT", "RATE", &rate, err, err_len) < 0 ||
        param_int(&r, pstart, path, "POINT", "DATA_START", 1, 65535, &data_block, err, err_len) < 0)
        return FG_EINVAL;
    double unit = 1;
    if (find_param(&r, pstart, "POINT", "UNITS", &p) == 1 && p.type == -1) {
        char u[8] = {0};
        size_t len = p.count < 7 ? p.count : 7;
        memcpy(u, buf + p.data, len);
        for (int i = (int)len - 1; i >= 0 && (u[i] == ' ' || u[i] == 0); i--) u[i] = 0;
        printable(u);
        if (strcmp(u, "m") == 0) unit = 1000;
        else if (strcmp(u, "cm") == 0) unit = 10;
        else if (strcmp(u, "mm") != 0 && u[0]) {
            fg_eerr_set(err, err_len, "%s: POINT:UNITS '%s' (expected mm, cm or m)", path, u);
            return FG_EINVAL;
        }
    }
    if (points <= 0 || points > FG_TRACKS_MAX_POINTS) {
        fg_eerr_set(err, err_len, "%s: %ld 3-D points (POINT:USED)", path, points);
        return FG_EINVAL;
    }
    if (last < first || first < 1) {
        fg_eerr_set(err, err_len, "%s: frames %ld..%ld in the header", path, first, last);
        return FG_EINVAL;
    }
    if (fg_tracks_check_timing(path, (size_t)(last - first + 1), rate, err, err_len)) return FG_EINVAL;
    if (!(isfinite(scale) && scale != 0)) {
        fg_eerr_set(err, err_len, "%s: point scale %g", path, scale);
        return FG_EINVAL;
    }
    size_t frames = (size_t)(last - first + 1), P = (size_t)points;
    int is_float = scale < 0;
    size_t word = is_float ? 4 : 2, per_frame = (4 * P + (size_t)analog) * word;
    size_t dstart = data_block >= 1 ? ((size_t)data_block - 1) * 512 : 0;
    if (data_block < 1 || !in_range(&r, dstart, 0) || (r.n - dstart) / per_frame < frames) {
        fg_eerr_set(err, err_len,
                    "%s: truncated C3D file: %zu frames of %zu points need %zu bytes from block %ld, the file has %zu",
                    path, frames, P, frames * per_frame, data_block, r.n > dstart ? r.n - dstart : 0);
        return FG_EINVAL;
    }
    out->labels = calloc(P, sizeof *out->labels);
    out->xyz = malloc(frames * P * 3 * sizeof *out->xyz);
    if (!out->labels || !out->xyz) {
        fg_c3d_free(out);
        return FG_ENOMEM;
    }
    /* Labels: POINT:LABELS, then LABELS2, LABELS3... for more points. */
    size_t got = 0;
    for (int li = 1; got < P && li < 100; li++) {
        char nm[16];
        if (li == 1) snprintf(nm, sizeof nm, "LABELS");
        else snprintf(nm, sizeof nm, "LABELS%d", li);
        if (find_param(&r, pstart, "POINT", nm, &p) != 1 || p.type != -1 || p.ndims != 2) break;
        size_t len = p.dims[0];
        for (size_t k = 0; k < p.dims[1] && got < P; k++, got++) {
            size_t L = len < 31 ? len : 31;
            memcpy(out->labels[got], buf + p.data + k * len, L);
            out->labels[got][L] = 0;
            for (int i = (int)L - 1; i >= 0 && (out->labels[got][i] == ' ' || out->labels[got][i] == 0); i--)
                out->labels[got][i] = 0;
            printable(out->labels[got]);
        }
    }
    for (; got < P; got++) snprintf(out->labels[got], sizeof out->labels[got], "unlabelled_%zu", got + 1);
    double s = is_float ? unit : fabs(scale) * unit;
    for (size_t fr = 0; fr < frames; fr++) {
        size_t base = dstart + fr * per_frame;
        for (size_t k = 0; k < P; k++) {
            char why[96];
            if (read_sample(&r, base + 4 * k * word, is_float, s, out->xyz + (fr * P + k) * 3, why, sizeof why)) {
                fg_eerr_set(err, err_len, "%s: frame %zu, marker '%s': %s", path, fr + 1, out->labels[k], why);
                fg_c3d_free(out);
                return FG_EINVAL;
            }
        }
    }
    out->points = P;
    out->frames = frames;
    out->rate = rate;
    return FG_OK;
}
