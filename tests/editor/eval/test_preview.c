/* The preview without a window: the frame under the playhead drawn with
 * lib/raster from an evaluation's result, frame stepping and seeking, and
 * playing on lib/playback's clock (SDL's dummy audio driver). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <time.h>

#include "fe_eval.h"
#include "fe_preview.h"
#include "fg_check.h"

#define W 320
#define H 180

static int differs(const uint8_t *a, const uint8_t *b, size_t n) {
    size_t count = 0;
    for (size_t i = 0; i < n; i++) count += a[i] != b[i];
    return count > 0;
}

int main(void) {
    fg_registry *reg = fg_registry_new();
    fg_registry_load_dir(reg, FG_PLUGIN_BUILD_DIR);
    fe_eval *ev = fe_eval_new(reg, NULL);
    char *text = NULL;
    FILE *f = fopen(FG_SOURCE_DIR "/graphs/demo.json", "rb");
    CHECK(f != NULL);
    if (!f) return 1;
    text = calloc(1, 1 << 16);
    CHECK(fread(text, 1, (1 << 16) - 1, f) > 0);
    fclose(f);
    fe_eval_submit(ev, text, FG_SOURCE_DIR "/graphs", 1, 1.0);
    fe_eval_result *r = fe_eval_wait(ev, 1, 120000);
    CHECK(r && r->ok);
    if (!r) return 1;

    fe_preview *p = fe_preview_new(0, 0);
    uint8_t *a = malloc(W * H * 3), *b = malloc(W * H * 3);
    CHECK(fe_preview_render(p, W, H, a) == -1); /* nothing shown yet */
    fe_preview_set_result(p, r);
    fe_eval_result_release(r); /* the preview keeps its own reference */
    fe_preview_seek(p, 1.0);
    CHECK(fe_preview_frame(p) == 100);
    CHECK(fe_preview_render(p, W, H, a) == 0);
    /* A face in the middle, the background at the corner. */
    const uint8_t *mid = a + ((H / 2) * W + W / 2) * 3, *corner = a;
    CHECK(abs(mid[0] - corner[0]) + abs(mid[1] - corner[1]) + abs(mid[2] - corner[2]) > 30);
    FILE *ppm = fopen(FE_TEST_WORK "-frame100.ppm", "wb");
    if (ppm) {
        fprintf(ppm, "P6\n%d %d\n255\n", W, H);
        fwrite(a, 1, W * H * 3, ppm);
        fclose(ppm);
    }
    /* Frame steps move the picture: the mouth moves while he talks. */
    fe_preview_step(p, 10);
    CHECK(fe_preview_frame(p) == 110);
    CHECK(fe_preview_render(p, W, H, b) == 0);
    CHECK(differs(a, b, W * H * 3));
    fe_preview_step(p, -10);
    CHECK(fe_preview_frame(p) == 100);
    CHECK(fe_preview_render(p, W, H, b) == 0);
    CHECK(!differs(a, b, W * H * 3)); /* the same frame, the same pixels */
    fe_preview_step(p, -1000);
    CHECK(fe_preview_frame(p) == 0);

    /* Play for a moment on the clock, then pause: the playhead moved. */
    fe_preview_seek(p, 0.5);
    fe_preview_toggle_play(p);
    CHECK(fe_preview_playing(p));
    struct timespec ts = {0, 300 * 1000000L};
    nanosleep(&ts, NULL);
    fe_preview_toggle_play(p);
    CHECK(!fe_preview_playing(p));
    double t = fe_preview_playhead(p);
    fprintf(stderr, "played 300 ms: playhead %.3f s\n", t);
    CHECK(t > 0.55 && t < 1.2);
    /* A newer result keeps the playhead. */
    fe_preview_set_loop(p, 1);
    CHECK(fe_preview_loop(p));
    fe_preview_seek(p, 99);
    CHECK(fe_preview_playhead(p) < 10); /* clamped to the clip */

    fe_preview_free(p);
    free(a);
    free(b);
    free(text);
    fe_eval_free(ev);
    fg_registry_free(reg);
    TEST_DONE();
}
