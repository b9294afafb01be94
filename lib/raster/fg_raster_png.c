/* fg_raster_png.c — PNG files of rendered frames (fg_raster.h), through
 * stb.  A file of its own so that users of the renderer that write no PNG
 * (the export plugin) do not link stb. */
#define _POSIX_C_SOURCE 200809L /* fileno */
#include "fg_raster.h"

#include "fg_err.h"
#include "fg_files.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <stb_image_write.h>

/* stb's PNG writer hands its bytes to a callback and ignores failures:
 * this one keeps the first error, which the caller then reports. */
typedef struct png_sink {
    int fd;
    int err; /* errno of the first failed write, 0 if none */
} png_sink;

static void png_sink_write(void *ctx, void *data, int size) {
    png_sink *s = ctx;
    const uint8_t *p = data;
    size_t n = size > 0 ? (size_t)size : 0;
    while (n > 0 && !s->err) {
        ssize_t w = write(s->fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            s->err = w < 0 ? errno : EIO;
            break;
        }
        p += w;
        n -= (size_t)w;
    }
}

int fg_raster_write_png_fd(int fd, const char *name, int w, int h, const uint8_t *rgb, char *err, size_t err_len) {
    if (w < 1 || h < 1 || !rgb) {
        fg_err_set(err, err_len, "%s: cannot write an empty %d×%d image", name, w, h);
        return FG_EINVAL;
    }
    png_sink s = {fd, 0};
    if (!stbi_write_png_to_func(png_sink_write, &s, w, h, 3, rgb, w * 3)) {
        fg_err_set(err, err_len, "%s: cannot encode PNG (out of memory)", name);
        return FG_ENOMEM;
    }
    if (s.err) {
        fg_err_set(err, err_len, "%s: cannot write PNG: %s", name, strerror(s.err));
        return FG_EIO;
    }
    return FG_OK;
}

int fg_raster_write_png(const char *path, int w, int h, const uint8_t *rgb, char *err, size_t err_len) {
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        fg_err_set(err, err_len, "%s: cannot create PNG: %s", path, strerror(errno));
        return FG_EIO;
    }
    int rc = fg_raster_write_png_fd(fd, path, w, h, rgb, err, err_len);
    if (close(fd) != 0 && rc == FG_OK) {
        fg_err_set(err, err_len, "%s: cannot write PNG: %s", path, strerror(errno));
        rc = FG_EIO;
    }
    return rc;
}

int fg_raster_write_png_atomic(const char *path, int w, int h, const uint8_t *rgb, char *err, size_t err_len) {
    fg_files_out o;
    int rc = fg_files_begin(&o, path, 0666, err, err_len);
    if (rc != FG_OK) return rc;
    rc = fg_raster_write_png_fd(fileno(o.f), path, w, h, rgb, err, err_len);
    if (rc != FG_OK) {
        fg_files_abort(&o);
        return rc;
    }
    return fg_files_commit(&o, 0, err, err_len);
}
