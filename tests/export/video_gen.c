#define _POSIX_C_SOURCE 200809L /* setenv */
/* Drives fg_video_encode with the software renderer on the test sphere.
 *   video_gen ok DIR          DIR/clip.mp4 (120 frames, 100 fps, 160×120,
 *                             1.2 s of audio) + DIR/frame60.rgb (reference)
 *   video_gen noffmpeg DIR    PATH without ffmpeg → a clear error
 *   video_gen errors DIR      unwritable dir, zero-length clip, odd size,
 *                             a failing frame: errors, no file, no hang */
/* Each step uses what the one before made: the first failed CHECK ends the
 * test. */
#define FG_CHECK_STOP
#include "fg_check.h"
#include "fg_test_scene.h"

#include "fg_video.h"
#include <fg_raster.h>

#include <unistd.h>

typedef struct ctx {
    fg_raster *r;
    test_scene *s;
    fg_camera cam;
    float *pos;
    long fail_at;
} ctx;

static int frame(void *c_, size_t f, uint8_t *rgb, char *err, size_t n) {
    ctx *c = c_;
    if ((long)f == c->fail_at) {
        snprintf(err, n, "frame %zu: injected failure", f);
        return -1;
    }
    if (fg_raster_eval_motion(&c->s->motion, c->s->mesh.positions, c->s->mesh.vertex_count, f, c->pos, err, n) != FG_OK)
        return -1;
    if (fg_raster_draw(c->r, c->pos, &c->cam, rgb) != FG_OK) {
        snprintf(err, n, "%s", fg_raster_error(c->r));
        return -1;
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s ok|noffmpeg|errors DIR\n", argv[0]);
        return 2;
    }
    const char *mode = argv[1], *dir = argv[2];
    test_scene s;
    test_scene_make(&s, 24, 32, 4, 120, 100.0);
    ctx c = {.s = &s, .fail_at = -1};
    char err[1024], path[1024];
    c.r = fg_raster_create(160, 120, NULL, err, sizeof err);
    CHECK(c.r);
    CHECK(fg_raster_set_mesh(c.r, &s.mesh) == FG_OK);
    c.cam = fg_camera_default();
    c.pos = malloc(s.motion.dim * sizeof(float));
    float *audio = malloc(26460 * sizeof(float));
    for (int i = 0; i < 26460; i++) audio[i] = (float)(0.3 * sin(i * 0.0628));
    fg_video_opts o = {.width = 160,
                       .height = 120,
                       .fps = 100,
                       .frames = 120,
                       .crf = 12,
                       .preset = "ultrafast",
                       .audio = audio,
                       .audio_count = 26460,
                       .audio_rate = 22050};
    snprintf(path, sizeof path, "%s/clip.mp4", dir);
    unlink(path);
    if (!strcmp(mode, "ok")) {
        int rc = fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err);
        if (rc) fprintf(stderr, "%s\n", err);
        CHECK(rc == FG_VIDEO_OK);
        uint8_t *rgb = malloc(160 * 120 * 3);
        CHECK(frame(&c, 60, rgb, err, sizeof err) == 0);
        snprintf(path, sizeof path, "%s/frame60.rgb", dir);
        FILE *f = fopen(path, "wb");
        CHECK(f && fwrite(rgb, 1, 160 * 120 * 3, f) == 160 * 120 * 3);
        fclose(f);
        free(rgb);
        /* The temporaries are gone. */
        snprintf(path, sizeof path, "%s/clip.mp4.wav", dir);
        CHECK(access(path, F_OK) != 0);
        snprintf(path, sizeof path, "%s/clip.mp4.log", dir);
        CHECK(access(path, F_OK) != 0);
    } else if (!strcmp(mode, "noffmpeg")) {
        setenv("PATH", "/nonexistent:/usr/local/nothing", 1);
        CHECK(fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_ENOFFMPEG);
        printf("%s\n", err);
        CHECK(strstr(err, "ffmpeg not found on PATH") != NULL && strstr(err, path) == err);
        CHECK(access(path, F_OK) != 0);
    } else if (!strcmp(mode, "errors")) {
        char bad[1100];
        snprintf(bad, sizeof bad, "%s/no/such/dir/clip.mp4", dir);
        CHECK(fg_video_encode(bad, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_EIO);
        printf("%s\n", err);
        CHECK(strstr(err, bad) == err && strstr(err, "cannot create the file: No such file") != NULL);
        /* ffmpeg itself failing is reported with its own last message. */
        o.preset = "no-such-preset";
        CHECK(fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_EIO);
        printf("%s\n", err);
        CHECK(strstr(err, "ffmpeg failed (exit") != NULL && strstr(err, path) == err);
        o.preset = "ultrafast";
        o.frames = 0;
        CHECK(fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_EINVAL);
        CHECK(strstr(err, "zero-length clip") != NULL);
        o.frames = 120;
        o.width = 161;
        CHECK(fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_EINVAL);
        CHECK(strstr(err, "even") != NULL);
        o.width = 160;
        c.fail_at = 10;
        CHECK(fg_video_encode(path, &o, frame, &c, NULL, NULL, err, sizeof err) == FG_VIDEO_EFRAME);
        CHECK(strstr(err, "injected failure") != NULL);
        /* A camera inside the head is refused by the renderer. */
        c.fail_at = -1;
        fg_camera cam = c.cam;
        CHECK(fg_raster_frame_camera(c.r, &cam) == FG_OK);
        cam.distance = 10; /* radius is 80 */
        uint8_t *rgb = malloc(160 * 120 * 3);
        CHECK(fg_raster_draw(c.r, s.mesh.positions, &cam, rgb) != FG_OK);
        printf("camera inside: %s\n", fg_raster_error(c.r));
        free(rgb);
    } else {
        return 2;
    }
    fg_raster_destroy(c.r);
    free(c.pos);
    free(audio);
    test_scene_free(&s);
    printf("ok video_gen %s\n", mode);
    return 0;
}
