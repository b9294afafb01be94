#include "fg_test_image.h"
#include "fg_raster.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>

int fg_test_image_golden(const char *path, const uint8_t *rgb, int w, int h, char *msg, size_t msg_len) {
    const char *upd = getenv("FG_UPDATE_GOLDEN");
    if (upd && strcmp(upd, "1") == 0) {
        char err[256];
        if (fg_raster_write_png_atomic(path, w, h, rgb, err, sizeof err)) {
            snprintf(msg, msg_len, "%s", err);
            return 1;
        }
        fprintf(stderr, "updated golden %s\n", path);
        return 0;
    }
    int gw, gh, gc;
    uint8_t *g = stbi_load(path, &gw, &gh, &gc, 3);
    if (!g) {
        snprintf(msg, msg_len, "%s: cannot read golden (%s); run with FG_UPDATE_GOLDEN=1 to create it", path,
                 stbi_failure_reason());
        return 1;
    }
    int rc = 0;
    if (gw != w || gh != h) {
        snprintf(msg, msg_len, "%s: golden is %d×%d, image is %d×%d", path, gw, gh, w, h);
        rc = 1;
    } else {
        size_t n = (size_t)w * h, bad = 0;
        double sum = 0;
        for (size_t i = 0; i < n; i++) {
            int worst = 0;
            for (int c = 0; c < 3; c++) {
                int d = abs((int)g[3 * i + c] - (int)rgb[3 * i + c]);
                sum += d;
                if (d > worst) worst = d;
            }
            bad += worst > 8;
        }
        double mean = sum / (3.0 * n), frac = (double)bad / n;
        if (frac > 0.002 || mean > 0.5) {
            snprintf(msg, msg_len, "%s: %.3f%% of pixels differ by more than 8, mean difference %.3f", path, 100 * frac,
                     mean);
            rc = 1;
        }
    }
    if (rc) {
        const char *base = strrchr(path, '/');
        char out[512], err[256];
        snprintf(out, sizeof out, "%s.actual.png", base ? base + 1 : path);
        char *dot = strstr(out, ".png.actual");
        if (dot) memmove(dot, dot + 4, strlen(dot + 4) + 1);
        fg_raster_write_png_atomic(out, w, h, rgb, err, sizeof err);
    }
    stbi_image_free(g);
    return rc;
}
