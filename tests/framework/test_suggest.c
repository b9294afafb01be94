/* "Did you mean": the edit distance and which candidates count as slips. */
#include "fg_suggest.h"
#include "fg_check.h"

static const char *nearest(const char *word, const char *const *cands) {
    fg_nearest n;
    fg_nearest_init(&n, word);
    for (; *cands; cands++) fg_nearest_offer(&n, *cands);
    return fg_nearest_get(&n);
}

int main(void) {
    CHECK(fg_edit_distance("espek", "espeak", 3) == 1);
    CHECK(fg_edit_distance("Frames", "frames", 3) == 0); /* case ignored */
    CHECK(fg_edit_distance("kitten", "sitting", 5) == 3);
    CHECK(fg_edit_distance("a", "abcdefgh", 2) == 3); /* stops at limit + 1 */
    const char *params[] = {"frames", "channels", "value", "label", "noise", "mode", "file", NULL};
    CHECK_STR(nearest("frams", params), "frames");
    CHECK_STR(nearest("chanels", params), "channels");
    CHECK_STR(nearest("MODE", params), "mode");
    CHECK(nearest("qqqqqq", params) == NULL); /* nothing close */
    CHECK(nearest("xy", params) == NULL);     /* too short to guess */
    const char *ports[] = {"r0", "motion0", "motion1", "frame1", NULL};
    CHECK(nearest("r1", ports) == NULL); /* another of a series */
    CHECK(nearest("motion2", ports) == NULL);
    CHECK_STR(nearest("frames1", ports), "frame1");
    const char *types[] = {"fg.tts.flite/1", "fg.tts.espeak/1", NULL};
    CHECK_STR(nearest("fg.tts.espek/1", types), "fg.tts.espeak/1");
    TEST_DONE();
}
