#include "fg_render_args.h"
#include "fg_raster.h"

#include <facegraph/plugin.h>

#include <ctype.h>
#include <math.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void fg_render_read_camera(const fg_params *ps, fg_camera *cam) {
    *cam = fg_camera_default();
    cam->yaw_deg = (float)fg_param(ps, "yaw")->f;
    cam->pitch_deg = (float)fg_param(ps, "pitch")->f;
    cam->distance = (float)fg_param(ps, "distance")->f;
    cam->fov_deg = (float)fg_param(ps, "fov")->f;
}

/* A non-negative decimal at *p (advances it); -1 if none. */
static long long read_index(const char **p) {
    const char *s = *p;
    if (!isdigit((unsigned char)*s)) return -1;
    long long v = 0;
    while (isdigit((unsigned char)*s)) {
        if (v > 100000000000LL) return -2; /* absurdly large */
        v = v * 10 + (*s++ - '0');
    }
    *p = s;
    return v;
}

static int push(size_t **out, size_t *count, size_t *cap, size_t v) {
    if (*count == *cap) {
        size_t nc = *cap ? 2 * *cap : 64;
        size_t *n = realloc(*out, nc * sizeof *n);
        if (!n) return -1;
        *out = n;
        *cap = nc;
    }
    (*out)[(*count)++] = v;
    return 0;
}

int fg_render_parse_frames(const char *spec, size_t total, size_t **out, size_t *count, char *err, size_t err_len) {
    size_t cap = 0;
    if (out) *out = NULL;
    if (count) *count = 0;
    if (!spec) spec = "all";
    while (*spec == ' ') spec++;
    if (strcmp(spec, "all") == 0) {
        if (total == 0 || !out) return 0;
        for (size_t f = 0; f < total; f++)
            if (push(out, count, &cap, f)) goto nomem;
        return 0;
    }
    const char *p = spec;
    if (!*p) {
        snprintf(err, err_len, "empty frame selection (use \"all\", \"N\", \"A:B\" or \"A:B:S\")");
        return -1;
    }
    for (;;) {
        const char *item = p;
        long long a, b = -1, s = 1;
        int colons = 0;
        a = read_index(&p);
        if (a == -2) goto bad;
        if (*p == ':') {
            colons = 1;
            p++;
            b = read_index(&p);
            if (b == -2) goto bad;
            if (*p == ':') {
                colons = 2;
                p++;
                s = read_index(&p);
                if (s <= 0) {
                    snprintf(err, err_len,
                             "frame selection \"%s\": the step after the second ':' must be a positive integer", spec);
                    goto fail;
                }
            }
        } else if (a < 0) {
            goto bad;
        }
        if (*p != ',' && *p != 0) goto bad;
        if (colons && a < 0) a = 0;
        if (total && out) {
            if (!colons) {
                if ((unsigned long long)a >= total) {
                    snprintf(err, err_len, "frame selection \"%s\": frame %lld is past the clip's %zu frames (0..%zu)",
                             spec, a, total, total - 1);
                    goto fail;
                }
                if (push(out, count, &cap, (size_t)a)) goto nomem;
            } else {
                long long end = b < 0 ? (long long)total : b;
                if (end > (long long)total) {
                    snprintf(err, err_len, "frame selection \"%s\": range end %lld is past the clip's %zu frames", spec,
                             end, total);
                    goto fail;
                }
                if (a >= end) {
                    snprintf(err, err_len, "frame selection \"%s\": range %.*s selects no frames", spec,
                             (int)(p - item), item);
                    goto fail;
                }
                for (long long f = a; f < end; f += s)
                    if (push(out, count, &cap, (size_t)f)) goto nomem;
            }
        }
        if (*p == 0) break;
        p++; /* ',' */
    }
    return 0;
bad:
    snprintf(err, err_len,
             "frame selection \"%s\" is not understood at \"%s\" (use \"all\", \"N\", \"A:B\", \"A:B:S\", "
             "comma-separated)",
             spec, p);
    goto fail;
nomem:
    snprintf(err, err_len, "out of memory for the frame selection");
fail:
    if (out) {
        free(*out);
        *out = NULL;
    }
    if (count) *count = 0;
    return -1;
}

static int read_hex_colour(const char **p, float c[3]) {
    const char *s = *p;
    if (*s != '#') return -1;
    s++;
    for (int k = 0; k < 6; k++)
        if (!isxdigit((unsigned char)s[k])) return -1;
    for (int k = 0; k < 3; k++) {
        char h[3] = {s[2 * k], s[2 * k + 1], 0};
        c[k] = (float)strtol(h, NULL, 16) / 255.0f;
    }
    *p = s + 6;
    return 0;
}

int fg_render_parse_background(const char *spec, float top[3], float bottom[3], char *err, size_t err_len) {
    if (!spec || strcmp(spec, "gradient") == 0 || !*spec) {
        fg_raster_opts o;
        fg_raster_opts_default(&o);
        memcpy(top, o.background_top, 3 * sizeof(float));
        memcpy(bottom, o.background_bottom, 3 * sizeof(float));
        return 0;
    }
    const char *p = spec;
    if (read_hex_colour(&p, top)) goto bad;
    if (*p == 0) {
        memcpy(bottom, top, 3 * sizeof(float));
        return 0;
    }
    if (*p != ',') goto bad;
    p++;
    if (read_hex_colour(&p, bottom) || *p) goto bad;
    return 0;
bad:
    snprintf(err, err_len,
             "background \"%s\" is not understood: use \"gradient\", \"#rrggbb\" or \"#rrggbb,#rrggbb\" "
             "(top, bottom)",
             spec);
    return -1;
}

int fg_render_frame_face(const fg_mesh *mesh, int width, int height, fg_camera *cam) {
    if (!mesh || width <= 0 || height <= 0) return -1;
    const float *chin = mesh->feature_pos[FG_FP_CHIN], *brow = mesh->feature_pos[FG_FP_FOREHEAD];
    const float *eo_r = mesh->feature_pos[FG_FP_RIGHT_EYE_OUTER], *eo_l = mesh->feature_pos[FG_FP_LEFT_EYE_OUTER];
    double up[3], span = 0, eyes = 0;
    for (int k = 0; k < 3; k++) {
        up[k] = brow[k] - chin[k];
        span += up[k] * up[k];
        eyes += (eo_l[k] - eo_r[k]) * (eo_l[k] - eo_r[k]);
    }
    span = sqrt(span);
    eyes = sqrt(eyes);
    if (!isfinite(span) || !isfinite(eyes) || !(span > 0) || !(eyes > 0)) return -1;
    float fov = cam->fov_deg > 0 ? cam->fov_deg : 25.0f;
    if (!(fov < 170.0f)) return -1;
    /* Half the frame's height and width in the target's plane: chin to
     * forehead is 0.69 of the height; the face is about 1.9 times as wide
     * as the outer eye corners are apart. */
    double half_h = 0.725 * span, half_w = 0.5 * 1.9 * eyes * 1.15;
    double t = tan(0.5 * fov * 3.14159265358979323846 / 180.0), aspect = (double)width / height;
    double dist = fmax(half_h / t, half_w / (t * aspect));
    /* Chin and forehead lie on the face's front, so the target between
     * them is in the plane the frame is measured in. */
    for (int k = 0; k < 3; k++) cam->target[k] = (float)(0.5 * (chin[k] + brow[k]) + 0.06 * up[k]);
    cam->distance = (float)dist;
    cam->fov_deg = fov;
    cam->auto_frame = 0;
    return 0;
}
