/* The render plugin: fg.render.frames/1 (PNG frames, headless).  The work
 * is in fg_raster; this file maps params and ports onto it.  fg.playback/1
 * (the SDL2 window) is fg_playback_plugin.c, a plugin file of its own. */
#include <facegraph/plugin.h>

#include "fg_pose.h"
#include "fg_raster.h"
#include "fg_render_args.h"
#include "fg_render_node.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* fg.render.frames/1                                                      */

static const fg_param_desc frames_params[] = {
    FG_PARAM_OUTPUT_REQUIRED(
        "out", "Output path prefix: frames are written as <out>_00000.png, <out>_00001.png, ... (frame numbers of the "
               "clip), or as <out>.png when `frame` is given."),
    FG_PARAM_INT("width", "640", 1, FG_RASTER_MAX_SIDE, "px", "Image width."),
    FG_PARAM_INT("height", "480", 1, FG_RASTER_MAX_SIDE, "px", "Image height."),
    FG_RENDER_CAMERA_PARAMS,
    FG_PARAM_STRING(
        "frames", "all",
        "Which frames: \"all\", \"N\", \"A:B\" (B excluded), \"A:B:S\" (every S-th), or a comma-separated list."),
    FG_PARAM_INT("frame", "-1", -1, 1e9, "frames",
                 "Render only this frame, to <out>.png (overrides `frames`); -1 = use `frames`."),
};

static const fg_port_desc frames_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head (rest positions, colours, parts)."),
    FG_INPUT_OPTIONAL("motion", FG_TYPE_MOTION,
                      "Vertex-space motion (the deformer's output); unconnected = the rest pose, one frame."),
    FG_INPUT_OPTIONAL("paint", FG_TYPE_FIELD,
                      "Per-vertex field (e.g. the mixer's region weights) painted as colours instead of the skin."),
    FG_INPUT_OPTIONAL(
        "pose", FG_TYPE_TRACK,
        "Rigid head pose per frame (fg.life.head's `pose`: qx qy qz qw tx ty tz), applied after the motion."),
};

static int frames_validate(const fg_params *ps, const fg_host *h) {
    char err[256];
    if (fg_render_parse_frames(fg_param(ps, "frames")->s, 0, NULL, NULL, err, sizeof err)) {
        h->error(h, "params.frames", "%s", err);
        return FG_EINVAL;
    }
    float t[3], b[3];
    if (fg_render_parse_background(fg_param(ps, "background")->s, t, b, err, sizeof err)) {
        h->error(h, "params.background", "%s", err);
        return FG_EINVAL;
    }
    const char *out = fg_param(ps, "out")->s;
    if (!out || !*out) {
        h->error(h, "params.out", "an output path prefix is required");
        return FG_EINVAL;
    }
    return FG_OK;
}

/* <out>.png for a single frame, <out>_NNNNN.png otherwise. */
static char *frame_path(const fg_host *h, const char *out, long long frame) {
    size_t n = strlen(out);
    int has_png = n > 4 && strcmp(out + n - 4, ".png") == 0;
    char *s = h->alloc(h, n + 32);
    if (!s) return NULL;
    if (frame < 0) snprintf(s, n + 32, "%s%s", out, has_png ? "" : ".png");
    else snprintf(s, n + 32, "%.*s_%05lld.png", (int)(has_png ? n - 4 : n), out, frame);
    return s;
}

static int frames_process(void *inst, const fg_params *ps, const fg_buffer *const *in, fg_buffer **outputs,
                          const fg_host *h) {
    (void)inst;
    (void)outputs;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_motion *mo = (const fg_motion *)in[1];
    const fg_field *paint = (const fg_field *)in[2];
    const fg_track *pose = (const fg_track *)in[3];
    int rc = fg_render_check_inputs(mesh, mo, h);
    if (rc) return rc;
    fg_pose_channels pch;
    char perr[FG_RASTER_ERR_LEN];
    if (pose && fg_pose_check(pose, mo ? mo->fps : 0, &pch, perr, sizeof perr)) {
        h->error(h, NULL, "%s", perr);
        return FG_EINVAL;
    }
    fg_camera cam;
    fg_raster_opts o;
    if ((rc = fg_render_read_look(ps, &cam, &o, h))) return rc;
    const int w = (int)fg_param(ps, "width")->i, hh = (int)fg_param(ps, "height")->i;
    const char *out = fg_param(ps, "out")->s;
    const long long single = (long long)fg_param(ps, "frame")->i;
    const size_t total = mo ? mo->frames : 1;
    char err[FG_RASTER_ERR_LEN];
    size_t *sel = NULL, nsel = 0;
    if (single >= 0) {
        if ((size_t)single >= total) {
            h->error(h, "params.frame", "frame %lld is past the clip's %zu frames (0..%zu)", single, total, total - 1);
            return FG_EINVAL;
        }
    } else if (fg_render_parse_frames(fg_param(ps, "frames")->s, total, &sel, &nsel, err, sizeof err)) {
        h->error(h, "params.frames", "%s", err);
        return FG_EINVAL;
    }
    fg_raster *r = fg_raster_create(w, hh, &o, err, sizeof err);
    float *pos = NULL, *colors = NULL;
    uint8_t *rgb = NULL;
    char **paths = NULL;
    size_t opened = 0, count = single >= 0 ? 1 : nsel;
    if (!r) {
        h->error(h, NULL, "%s", err);
        rc = FG_EINVAL;
        goto done;
    }
    if (fg_raster_set_mesh(r, mesh)) {
        h->error(h, NULL, "input mesh: %s", fg_raster_error(r));
        rc = FG_EINVAL;
        goto done;
    }
    if (cam.distance <= 0) fg_render_frame_face(mesh, w, hh, &cam); /* else the head's centre, at that distance */
    if (paint) {
        colors = h->alloc(h, mesh->vertex_count * 3 * sizeof(float));
        if (!colors) {
            rc = FG_ENOMEM;
            h->error(h, NULL, "out of memory");
            goto done;
        }
        if (fg_raster_paint_field(paint, mesh->vertex_count, colors, err, sizeof err) ||
            fg_raster_set_albedo(r, colors)) {
            h->error(h, NULL, "input paint: %s", err);
            rc = FG_EINVAL;
            goto done;
        }
    }
    pos = h->alloc(h, mesh->vertex_count * 3 * sizeof(float));
    rgb = h->alloc(h, (size_t)w * hh * 3);
    paths = h->alloc(h, count * sizeof *paths);
    if (!pos || !rgb || !paths) {
        rc = FG_ENOMEM;
        h->error(h, NULL, "out of memory for %d×%d frames", w, hh);
        goto done;
    }
    /* Every frame goes to its temporary file first; all are renamed into
     * place only when all rendered, so a failure leaves none half-done. */
    for (size_t i = 0; i < count; i++) {
        const size_t f = single >= 0 ? (size_t)single : sel[i];
        if (fg_raster_eval_motion(mo, mesh->positions, mesh->vertex_count, f, pos, err, sizeof err)) {
            h->error(h, NULL, "input motion: %s", err);
            rc = FG_EINVAL;
            goto done;
        }
        if (pose) fg_pose_apply(pose, &pch, f, pos, mesh->vertex_count);
        if (fg_raster_draw(r, pos, &cam, rgb)) {
            h->error(h, fg_render_error_path(fg_raster_error(r)), "frame %zu: %s", f, fg_raster_error(r));
            rc = FG_EINVAL;
            goto done;
        }
        paths[i] = frame_path(h, out, single >= 0 ? -1 : (long long)f);
        if (!paths[i]) {
            rc = FG_ENOMEM;
            h->error(h, NULL, "out of memory");
            goto done;
        }
        if ((rc = fg_render_write_png_output(h, paths[i], w, hh, rgb))) goto done;
        opened = i + 1;
        if (h->progress(h, (double)(i + 1) / (double)count)) {
            rc = FG_ECANCELED;
            goto done;
        }
    }
    for (size_t i = 0; i < count; i++)
        if ((rc = h->output_commit(h, paths[i]))) goto done;
    opened = 0;
    h->log(h, FG_LOG_INFO, "wrote %zu frame%s of %d×%d to %s", count, count == 1 ? "" : "s", w, hh,
           single >= 0 ? paths[0] : out);
done:
    for (size_t i = 0; i < opened; i++) h->output_abort(h, paths[i]);
    if (paths)
        for (size_t i = 0; i < count; i++) h->free(h, paths[i]);
    h->free(h, paths);
    h->free(h, pos);
    h->free(h, rgb);
    h->free(h, colors);
    free(sel);
    fg_raster_destroy(r);
    return rc;
}

static const fg_node_desc frames_node =
    FG_NODE("fg.render.frames", 1, 0, "Render frames", "output",
            "Renders the head, moved by a vertex-space motion, to PNG frames with the software rasterizer "
            "(no GPU): smooth shading, a key and a fill light, 2×2 anti-aliasing, a dark mouth interior; "
            "the camera frames the head by default.  Same inputs give the same bytes.",
            FG_NODE_PARAMS(frames_params), FG_NODE_INPUTS(frames_inputs), .validate = frames_validate,
            .create = fg_render_no_create, .process = frames_process, .destroy = fg_render_no_destroy);

static const fg_node_desc *const nodes[] = {&frames_node};
FG_PLUGIN("fg.render", "0.1.0", "Software renderer: PNG frames", nodes, 1, NULL, 0);
