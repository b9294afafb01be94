/* The render plugin: fg.render.frames/1 (PNG frames, headless) and
 * fg.playback/1 (the SDL2 window with sound).  The work is in fg_raster and
 * fg_playback; this file maps params and ports onto them. */
#include <facegraph/plugin.h>

#include "fg_playback.h"
#include "fg_raster.h"
#include "fg_render_args.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* Shared params                                                           */

#define P(id, type, def, lo, hi, unit, doc) {sizeof(fg_param_desc), id, type, 0, def, lo, hi, unit, doc, NULL}

#define CAMERA_PARAMS                                                                                     \
    P("yaw", FG_PARAM_FLOAT, "0", -180, 180, "deg",                                                        \
      "Camera turn about the vertical axis; positive looks from the subject's left. 0 = front view."),     \
    P("pitch", FG_PARAM_FLOAT, "0", -89, 89, "deg", "Camera elevation; positive looks down from above."),   \
    P("distance", FG_PARAM_FLOAT, "0", 0, 1e9, "model units",                                              \
      "Camera distance from the head's centre; 0 frames the head automatically."),                        \
    P("fov", FG_PARAM_FLOAT, "25", 1, 120, "deg", "Vertical field of view."),                             \
    P("background", FG_PARAM_STRING, "\"gradient\"", 1, 0, NULL,                                           \
      "\"gradient\", a solid \"#rrggbb\" or a vertical gradient \"#rrggbb,#rrggbb\" (top, bottom)."),      \
    P("antialias", FG_PARAM_BOOL, "true", 1, 0, NULL, "2×2 supersampled edges (off: one sample per pixel).")

/* Read the shared camera and look params.  Returns FG_OK or FG_EINVAL with
 * the error reported. */
static int read_look(const fg_params *ps, fg_camera *cam, fg_raster_opts *o, const fg_host *h) {
    *cam = fg_camera_default();
    cam->yaw_deg = (float)fg_param(ps, "yaw")->f;
    cam->pitch_deg = (float)fg_param(ps, "pitch")->f;
    cam->distance = (float)fg_param(ps, "distance")->f;
    cam->fov_deg = (float)fg_param(ps, "fov")->f;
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
static const char *raster_error_path(const char *msg) {
    if (strncmp(msg, "camera fov", 10) == 0) return "params.fov";
    if (strncmp(msg, "camera pitch", 12) == 0) return "params.pitch";
    if (strncmp(msg, "camera", 6) == 0) return "params.distance";
    return NULL;
}

/* Inputs the host hands over are typed, but check what the renderer
 * depends on so a wrong wire is a message, not a crash. */
static int check_inputs(const fg_mesh *mesh, const fg_motion *mo, const fg_host *h) {
    if (!mesh || mesh->vertex_count == 0 || mesh->triangle_count == 0) {
        h->error(h, NULL, "input mesh: the mesh has no %s", mesh && mesh->vertex_count ? "triangles" : "vertices");
        return FG_EINVAL;
    }
    if (mo) {
        if (mo->space != FG_SPACE_VERTICES) {
            h->error(h, NULL, "input motion: it is in marker space; connect a vertex-space motion (the deformer's "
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

/* ---------------------------------------------------------------------- */
/* fg.render.frames/1                                                      */

static const fg_param_desc frames_params[] = {
    {sizeof(fg_param_desc), "out", FG_PARAM_OUTPUT, 1, NULL, 1, 0, NULL,
     "Output path prefix: frames are written as <out>_00000.png, <out>_00001.png, ... (frame numbers of the "
     "clip), or as <out>.png when `frame` is given.", NULL},
    P("width", FG_PARAM_INT, "640", 1, FG_RASTER_MAX_SIDE, "px", "Image width."),
    P("height", FG_PARAM_INT, "480", 1, FG_RASTER_MAX_SIDE, "px", "Image height."),
    CAMERA_PARAMS,
    P("frames", FG_PARAM_STRING, "\"all\"", 1, 0, NULL,
      "Which frames: \"all\", \"N\", \"A:B\" (B excluded), \"A:B:S\" (every S-th), or a comma-separated list."),
    P("frame", FG_PARAM_INT, "-1", -1, 1e9, "frames",
      "Render only this frame, to <out>.png (overrides `frames`); -1 = use `frames`."),
};

static const fg_port_desc frames_inputs[] = {
    {sizeof(fg_port_desc), "mesh", FG_TYPE_MESH, 0, "The head (rest positions, colours, parts)."},
    {sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 1,
     "Vertex-space motion (the deformer's output); unconnected = the rest pose, one frame."},
    {sizeof(fg_port_desc), "paint", FG_TYPE_FIELD, 1,
     "Per-vertex field (e.g. the mixer's region weights) painted as colours instead of the skin."},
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

static int frames_create(const fg_params *ps, void **inst, const fg_host *h) {
    (void)ps;
    (void)h;
    *inst = NULL;
    return FG_OK;
}

static void frames_destroy(void *inst, const fg_host *h) {
    (void)inst;
    (void)h;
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
    int rc = check_inputs(mesh, mo, h);
    if (rc) return rc;
    fg_camera cam;
    fg_raster_opts o;
    if ((rc = read_look(ps, &cam, &o, h))) return rc;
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
    fg_raster *r = fg_raster_create(w, hh, &o, err);
    float *pos = NULL, *colors = NULL;
    uint8_t *rgb = NULL;
    char **paths = NULL;
    size_t opened = 0, count = single >= 0 ? 1 : nsel;
    if (!r) { h->error(h, NULL, "%s", err); rc = FG_EINVAL; goto done; }
    if (fg_raster_set_mesh(r, mesh)) { h->error(h, NULL, "input mesh: %s", fg_raster_error(r)); rc = FG_EINVAL; goto done; }
    if (paint) {
        colors = h->alloc(h, mesh->vertex_count * 3 * sizeof(float));
        if (!colors) { rc = FG_ENOMEM; h->error(h, NULL, "out of memory"); goto done; }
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
    if (!pos || !rgb || !paths) { rc = FG_ENOMEM; h->error(h, NULL, "out of memory for %d×%d frames", w, hh); goto done; }
    /* Every frame goes to its temporary file first; all are renamed into
     * place only when all rendered, so a failure leaves none half-done. */
    for (size_t i = 0; i < count; i++) {
        const size_t f = single >= 0 ? (size_t)single : sel[i];
        if (fg_raster_eval_motion(mo, mesh->positions, mesh->vertex_count, f, pos, err, sizeof err)) {
            h->error(h, NULL, "input motion: %s", err);
            rc = FG_EINVAL;
            goto done;
        }
        if (fg_raster_draw(r, pos, &cam, rgb)) {
            h->error(h, raster_error_path(fg_raster_error(r)), "frame %zu: %s", f, fg_raster_error(r));
            rc = FG_EINVAL;
            goto done;
        }
        paths[i] = frame_path(h, out, single >= 0 ? -1 : (long long)f);
        if (!paths[i]) { rc = FG_ENOMEM; h->error(h, NULL, "out of memory"); goto done; }
        const char *tmp = h->output_begin(h, paths[i]);
        if (!tmp) { rc = FG_EIO; goto done; }
        opened = i + 1;
        if ((rc = fg_raster_write_png(tmp, w, hh, rgb, err, sizeof err))) {
            h->error(h, NULL, "%s", err);
            goto done;
        }
        if (h->progress(h, (double)(i + 1) / (double)count)) { rc = FG_ECANCELED; goto done; }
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

static const fg_node_desc frames_node = {
    sizeof(fg_node_desc), "fg.render.frames", 1, 0, "Render frames", "output",
    "Renders the head, moved by a vertex-space motion, to PNG frames with the software rasterizer "
    "(no GPU): smooth shading, a key and a fill light, 2×2 anti-aliasing, a dark mouth interior; "
    "the camera frames the head by default.  Same inputs give the same bytes.",
    sizeof frames_params / sizeof frames_params[0], frames_params,
    sizeof frames_inputs / sizeof frames_inputs[0], frames_inputs, 0, NULL,
    NULL, frames_validate, frames_create, frames_process, frames_destroy};

/* ---------------------------------------------------------------------- */
/* fg.playback/1                                                           */

static const fg_param_desc playback_params[] = {
    P("width", FG_PARAM_INT, "800", 16, 4096, "px", "Picture width (the window adds a timeline bar below)."),
    P("height", FG_PARAM_INT, "600", 16, 4096, "px", "Picture height."),
    CAMERA_PARAMS,
    P("autoplay", FG_PARAM_BOOL, "true", 1, 0, NULL, "Start playing when the window opens."),
    P("loop", FG_PARAM_BOOL, "false", 1, 0, NULL, "Start over at the end (key L toggles)."),
    P("screenshot", FG_PARAM_OUTPUT, "\"\"", 1, 0, NULL,
      "Save the window's pixels to this PNG when it closes (\"\" = no screenshot)."),
    P("max_seconds", FG_PARAM_FLOAT, "0", 0, 86400, "s", "Close the window after this long; 0 = when the user quits."),
};

static const fg_port_desc playback_inputs[] = {
    {sizeof(fg_port_desc), "mesh", FG_TYPE_MESH, 0, "The head."},
    {sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 1, "Vertex-space motion (the deformer's output)."},
    {sizeof(fg_port_desc), "audio", FG_TYPE_AUDIO, 1, "The speech audio; its clock drives the picture."},
};

static int playback_validate(const fg_params *ps, const fg_host *h) {
    char err[256];
    float t[3], b[3];
    if (fg_render_parse_background(fg_param(ps, "background")->s, t, b, err, sizeof err)) {
        h->error(h, "params.background", "%s", err);
        return FG_EINVAL;
    }
    return FG_OK;
}

typedef struct playback_log { const fg_host *h; } playback_log;

static void playback_say(void *user, const char *line) {
    const playback_log *l = user;
    l->h->log(l->h, FG_LOG_INFO, "%s", line);
}

static int playback_process(void *inst, const fg_params *ps, const fg_buffer *const *in, fg_buffer **outputs,
                            const fg_host *h) {
    (void)inst;
    (void)outputs;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_motion *mo = (const fg_motion *)in[1];
    const fg_audio *au = (const fg_audio *)in[2];
    int rc = check_inputs(mesh, mo, h);
    if (rc) return rc;
    fg_playback_config c;
    memset(&c, 0, sizeof c);
    if ((rc = read_look(ps, &c.camera, &c.opts, h))) return rc;
    c.mesh = mesh;
    c.motion = mo;
    c.audio = au;
    c.width = (int)fg_param(ps, "width")->i;
    c.height = (int)fg_param(ps, "height")->i;
    c.autoplay = fg_param(ps, "autoplay")->b;
    c.loop = fg_param(ps, "loop")->b;
    c.max_seconds = fg_param(ps, "max_seconds")->f;
    c.title = mesh->name && *mesh->name ? mesh->name : "facegraph";
    playback_log l = {h};
    c.log = playback_say;
    c.user = &l;
    const char *shot = fg_param(ps, "screenshot")->s;
    const char *tmp = NULL;
    if (shot && *shot) {
        if (!(tmp = h->output_begin(h, shot))) return FG_EIO;
        c.screenshot_path = tmp;
    }
    char err[256];
    fg_playback_state st;
    rc = fg_playback_run(&c, &st, err, sizeof err);
    if (rc) {
        h->error(h, raster_error_path(err), "%s", err);
        if (tmp) h->output_abort(h, shot);
        return rc;
    }
    if (tmp && (rc = h->output_commit(h, shot))) return rc;
    return FG_OK;
}

static const fg_node_desc playback_node = {
    sizeof(fg_node_desc), "fg.playback", 1, 0, "Playback window", "output",
    "An SDL2 window that shows the head talking with its speech audio, in sync (the audio clock is the master). "
    "Space plays/pauses, left/right step a frame, Home goes to the start, L toggles looping, a click or drag on "
    "the timeline scrubs, Esc closes.  Without a display it runs on SDL's offscreen driver.",
    sizeof playback_params / sizeof playback_params[0], playback_params,
    sizeof playback_inputs / sizeof playback_inputs[0], playback_inputs, 0, NULL,
    NULL, playback_validate, frames_create, playback_process, frames_destroy};

static const fg_node_desc *const nodes[] = {&frames_node, &playback_node};
FG_PLUGIN("fg.render", "0.1.0", "Software renderer: PNG frames and the playback window", nodes, 2, NULL, 0);
