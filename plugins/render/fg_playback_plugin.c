/* The playback plugin: fg.playback/1, the SDL2 window with sound.  A plugin
 * file of its own so that fg_render.so (PNG frames) does not load SDL2.
 * The work is in fg_playback; this file maps params and ports onto it. */
#include <facegraph/plugin.h>

#include "fg_playback.h"
#include "fg_render_args.h"
#include "fg_render_node.h"

#include <string.h>

static const fg_param_desc playback_params[] = {
    FG_PARAM_INT("width", "800", 16, 4096, "px", "Picture width (the window adds a timeline bar below)."),
    FG_PARAM_INT("height", "600", 16, 4096, "px", "Picture height."),
    FG_RENDER_CAMERA_PARAMS,
    FG_PARAM_BOOL("autoplay", "true", "Start playing when the window opens."),
    FG_PARAM_BOOL("loop", "false", "Start over at the end (key L toggles)."),
    FG_PARAM_OUTPUT("screenshot", "", "Save the window's pixels to this PNG when it closes (\"\" = no screenshot)."),
    FG_PARAM_FLOAT("max_seconds", "0", 0, 86400, "s", "Close the window after this long; 0 = when the user quits."),
};

static const fg_port_desc playback_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head."),
    FG_INPUT_OPTIONAL("motion", FG_TYPE_MOTION, "Vertex-space motion (the deformer's output)."),
    FG_INPUT_OPTIONAL("audio", FG_TYPE_AUDIO, "The speech audio; its clock drives the picture."),
    FG_INPUT_OPTIONAL(
        "pose", FG_TYPE_TRACK,
        "Rigid head pose per frame (fg.life.head's `pose`: qx qy qz qw tx ty tz), applied after the motion."),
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

typedef struct playback_log {
    const fg_host *h;
} playback_log;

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
    int rc = fg_render_check_inputs(mesh, mo, h);
    if (rc) return rc;
    fg_playback_config c;
    memset(&c, 0, sizeof c);
    if ((rc = fg_render_read_look(ps, &c.camera, &c.opts, h))) return rc;
    c.mesh = mesh;
    c.motion = mo;
    c.audio = au;
    c.pose = (const fg_track *)in[3];
    if (c.pose) {
        char perr[256];
        if (fg_pose_check(c.pose, mo ? mo->fps : 0, &c.pose_ch, perr, sizeof perr)) {
            h->error(h, NULL, "%s", perr);
            return FG_EINVAL;
        }
    }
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
        h->error(h, fg_render_error_path(err), "%s", err);
        if (tmp) h->output_abort(h, shot);
        return rc;
    }
    if (tmp && (rc = h->output_commit(h, shot))) return rc;
    return FG_OK;
}

static const fg_node_desc playback_node = FG_NODE(
    "fg.playback", 1, 0, "Playback window", "output",
    "An SDL2 window that shows the head talking with its speech audio, in sync (the audio clock is the master). "
    "Space plays/pauses, left/right step a frame, Home goes to the start, L toggles looping, a click or drag on "
    "the timeline scrubs, Esc closes.  Without a display it runs on SDL's offscreen driver.",
    FG_NODE_PARAMS(playback_params), FG_NODE_INPUTS(playback_inputs), .validate = playback_validate,
    .create = fg_render_no_create, .process = playback_process, .destroy = fg_render_no_destroy);

static const fg_node_desc *const nodes[] = {&playback_node};
FG_PLUGIN("fg.playback", "0.1.0", "Playback window: the head talking with its sound (SDL2)", nodes, 1, NULL, 0);
