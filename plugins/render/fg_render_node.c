#define _POSIX_C_SOURCE 200809L
#include "fg_render_node.h"
#include "fg_render_args.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int fg_render_write_png_output(const fg_host *h, const char *path, int w, int ht, const uint8_t *rgb) {
    char err[512];
    int rc;
    if (FG_HOST_HAS(h, output_open)) {
        int fd = h->output_open(h, path);
        if (fd < 0) return FG_EIO;
        rc = fg_raster_write_png_fd(fd, path, w, ht, rgb, err, sizeof err);
        if (close(fd) != 0 && rc == FG_OK) {
            snprintf(err, sizeof err, "%s: cannot write PNG: %s", path, strerror(errno));
            rc = FG_EIO;
        }
    } else {
        const char *tmp = h->output_begin(h, path);
        if (!tmp) return FG_EIO;
        rc = fg_raster_write_png(tmp, w, ht, rgb, err, sizeof err);
    }
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        h->output_abort(h, path);
    }
    return rc;
}

/* Read the shared camera and look params.  Returns FG_OK or FG_EINVAL with
 * the error reported. */
int fg_render_read_look(const fg_params *ps, fg_camera *cam, fg_raster_opts *o, const fg_host *h) {
    fg_render_read_camera(ps, cam);
    fg_raster_opts_default(o);
    o->antialias = fg_param(ps, "antialias")->b ? 2 : 1;
    char err[256];
    if (fg_render_parse_background(fg_param(ps, "background")->s, o->background_top, o->background_bottom, err,
                                   sizeof err)) {
        h->error(h, "params.background", "%s", err);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* Where a rasterizer error points: its camera messages (they start with
 * "camera", see fg_raster_draw) are about the camera params. */
const char *fg_render_error_path(const char *msg) {
    if (strncmp(msg, "camera fov", 10) == 0) return "params.fov";
    if (strncmp(msg, "camera pitch", 12) == 0) return "params.pitch";
    if (strncmp(msg, "camera", 6) == 0) return "params.distance";
    return NULL;
}

/* Inputs the host hands over are typed, but check what the renderer
 * depends on so a wrong wire is a message, not a crash. */
int fg_render_check_inputs(const fg_mesh *mesh, const fg_motion *mo, const fg_host *h) {
    if (!mesh || mesh->vertex_count == 0 || mesh->triangle_count == 0) {
        h->error(h, NULL, "input mesh: the mesh has no %s", mesh && mesh->vertex_count ? "triangles" : "vertices");
        return FG_EINVAL;
    }
    if (mo) {
        if (mo->space != FG_SPACE_VERTICES) {
            h->error(h, NULL,
                     "input motion: it is in marker space; connect a vertex-space motion (the deformer's "
                     "`motion` output)");
            return FG_EINVAL;
        }
        if (mo->dim != 3 * mesh->vertex_count) {
            h->error(h, NULL, "input motion: dimension %zu does not match the mesh (%zu vertices need %zu)", mo->dim,
                     mesh->vertex_count, 3 * mesh->vertex_count);
            return FG_EINVAL;
        }
        if (mo->frames == 0) {
            h->error(h, NULL, "input motion: it has no frames (zero-length clip)");
            return FG_EINVAL;
        }
    }
    return FG_OK;
}

int fg_render_no_create(const fg_params *ps, void **inst, const fg_host *h) {
    (void)ps;
    (void)h;
    *inst = NULL;
    return FG_OK;
}

void fg_render_no_destroy(void *inst, const fg_host *h) {
    (void)inst;
    (void)h;
}
