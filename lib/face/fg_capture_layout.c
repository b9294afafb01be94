/* fg_capture_layout — the 103 marker sites (see fg_capture_layout.h).
 *
 * The site table is generated (tests/face/regen_layout.sh): each site is
 * designed as a point of the front view and projected onto the default
 * head's skin, so the positions here are constants and the head test checks
 * that they still lie on the skin.  Do not edit the numbers by hand. */
#include "fg_capture_layout.h"

#include <string.h>

/* BEGIN GENERATED SITES */
static const fg_capture_marker sites[FG_CAPTURE_MARKER_COUNT] = {
    {"forehead_c_1", FG_MG_FOREHEAD, 0, {0.00f, 60.00f, 51.851f}},
    {"forehead_c_2", FG_MG_FOREHEAD, 0, {0.00f, 70.00f, 49.012f}},
    {"forehead_c_3", FG_MG_FOREHEAD, 0, {0.00f, 79.00f, 46.282f}},
    {"brow_c_1", FG_MG_BROW, 0, {0.00f, 45.00f, 54.724f}},
    {"nose_c_1", FG_MG_NOSE, 0, {0.00f, 30.00f, 53.300f}},
    {"nose_c_2", FG_MG_NOSE, 0, {0.00f, 12.00f, 65.136f}},
    {"nose_c_3", FG_MG_NOSE, 0, {0.00f, -3.00f, 73.978f}},
    {"nose_c_4", FG_MG_NOSE, 0, {0.00f, -18.00f, 65.529f}},
    {"upper_lip_c", FG_MG_UPPER_LIP, 0, {0.00f, -38.00f, 58.718f}},
    {"lower_lip_c", FG_MG_LOWER_LIP, 0, {0.00f, -48.00f, 57.137f}},
    {"chin_c_1", FG_MG_CHIN, 0, {0.00f, -60.00f, 48.116f}},
    {"chin_c_2", FG_MG_CHIN, 0, {0.00f, -72.00f, 51.305f}},
    {"chin_c_3", FG_MG_CHIN, 0, {0.00f, -84.00f, 51.799f}},
    {"forehead_l_1", FG_MG_FOREHEAD, 0, {18.00f, 62.00f, 48.637f}},
    {"forehead_r_1", FG_MG_FOREHEAD, 0, {-18.00f, 62.00f, 48.637f}},
    {"forehead_l_2", FG_MG_FOREHEAD, 0, {18.00f, 75.00f, 45.038f}},
    {"forehead_r_2", FG_MG_FOREHEAD, 0, {-18.00f, 75.00f, 45.038f}},
    {"forehead_l_3", FG_MG_FOREHEAD, 0, {36.00f, 63.00f, 40.177f}},
    {"forehead_r_3", FG_MG_FOREHEAD, 0, {-36.00f, 63.00f, 40.177f}},
    {"forehead_l_4", FG_MG_FOREHEAD, 0, {35.00f, 74.00f, 37.697f}},
    {"forehead_r_4", FG_MG_FOREHEAD, 0, {-35.00f, 74.00f, 37.697f}},
    {"forehead_l_5", FG_MG_FOREHEAD, 1, {52.00f, 66.00f, 25.658f}},
    {"forehead_r_5", FG_MG_FOREHEAD, 1, {-52.00f, 66.00f, 25.658f}},
    {"brow_l_1", FG_MG_BROW, 0, {14.00f, 50.00f, 53.138f}},
    {"brow_r_1", FG_MG_BROW, 0, {-14.00f, 50.00f, 53.138f}},
    {"brow_l_2", FG_MG_BROW, 0, {24.00f, 53.00f, 49.371f}},
    {"brow_r_2", FG_MG_BROW, 0, {-24.00f, 53.00f, 49.371f}},
    {"brow_l_3", FG_MG_BROW, 0, {34.00f, 54.00f, 44.071f}},
    {"brow_r_3", FG_MG_BROW, 0, {-34.00f, 54.00f, 44.071f}},
    {"brow_l_4", FG_MG_BROW, 0, {44.00f, 51.00f, 37.437f}},
    {"brow_r_4", FG_MG_BROW, 0, {-44.00f, 51.00f, 37.437f}},
    {"brow_l_5", FG_MG_BROW, 0, {54.00f, 45.00f, 26.465f}},
    {"brow_r_5", FG_MG_BROW, 0, {-54.00f, 45.00f, 26.465f}},
    {"eyelid_upper_l_1", FG_MG_EYELID, 0, {31.00f, 33.00f, 40.389f}},
    {"eyelid_upper_r_1", FG_MG_EYELID, 0, {-31.00f, 33.00f, 40.389f}},
    {"eyelid_upper_l_2", FG_MG_EYELID, 1, {39.00f, 32.00f, 37.724f}},
    {"eyelid_upper_r_2", FG_MG_EYELID, 1, {-39.00f, 32.00f, 37.724f}},
    {"eyelid_lower_l_1", FG_MG_EYELID, 0, {31.00f, 19.00f, 40.942f}},
    {"eyelid_lower_r_1", FG_MG_EYELID, 0, {-31.00f, 19.00f, 40.942f}},
    {"eyelid_lower_l_2", FG_MG_EYELID, 1, {40.00f, 20.00f, 37.720f}},
    {"eyelid_lower_r_2", FG_MG_EYELID, 1, {-40.00f, 20.00f, 37.720f}},
    {"cheek_l_1", FG_MG_CHEEK, 0, {30.00f, 11.00f, 45.790f}},
    {"cheek_r_1", FG_MG_CHEEK, 0, {-30.00f, 11.00f, 45.790f}},
    {"cheek_l_2", FG_MG_CHEEK, 0, {44.00f, 11.00f, 39.102f}},
    {"cheek_r_2", FG_MG_CHEEK, 0, {-44.00f, 11.00f, 39.102f}},
    {"cheek_l_3", FG_MG_CHEEK, 0, {58.00f, 13.00f, 21.792f}},
    {"cheek_r_3", FG_MG_CHEEK, 0, {-58.00f, 13.00f, 21.792f}},
    {"cheek_l_4", FG_MG_CHEEK, 0, {28.00f, -3.00f, 49.377f}},
    {"cheek_r_4", FG_MG_CHEEK, 0, {-28.00f, -3.00f, 49.377f}},
    {"cheek_l_5", FG_MG_CHEEK, 0, {42.00f, -3.00f, 42.519f}},
    {"cheek_r_5", FG_MG_CHEEK, 0, {-42.00f, -3.00f, 42.519f}},
    {"cheek_l_6", FG_MG_CHEEK, 0, {56.00f, -1.00f, 26.908f}},
    {"cheek_r_6", FG_MG_CHEEK, 0, {-56.00f, -1.00f, 26.908f}},
    {"cheek_l_7", FG_MG_CHEEK, 0, {27.00f, -19.00f, 52.303f}},
    {"cheek_r_7", FG_MG_CHEEK, 0, {-27.00f, -19.00f, 52.303f}},
    {"cheek_l_8", FG_MG_CHEEK, 0, {40.00f, -19.00f, 43.633f}},
    {"cheek_r_8", FG_MG_CHEEK, 0, {-40.00f, -19.00f, 43.633f}},
    {"cheek_l_9", FG_MG_CHEEK, 0, {54.00f, -19.00f, 28.301f}},
    {"cheek_r_9", FG_MG_CHEEK, 0, {-54.00f, -19.00f, 28.301f}},
    {"cheek_l_10", FG_MG_CHEEK, 0, {37.00f, -33.00f, 44.469f}},
    {"cheek_r_10", FG_MG_CHEEK, 0, {-37.00f, -33.00f, 44.469f}},
    {"cheek_l_11", FG_MG_CHEEK, 0, {51.00f, -35.00f, 29.554f}},
    {"cheek_r_11", FG_MG_CHEEK, 1, {-51.00f, -35.00f, 29.554f}},
    {"nose_l_1", FG_MG_NOSE, 0, {9.00f, 10.00f, 53.570f}},
    {"nose_r_1", FG_MG_NOSE, 0, {-9.00f, 10.00f, 53.570f}},
    {"nose_l_2", FG_MG_NOSE, 0, {15.00f, -14.00f, 59.300f}},
    {"nose_r_2", FG_MG_NOSE, 0, {-15.00f, -14.00f, 59.300f}},
    {"nose_l_3", FG_MG_NOSE, 0, {20.00f, -21.00f, 55.806f}},
    {"nose_r_3", FG_MG_NOSE, 0, {-20.00f, -21.00f, 55.806f}},
    {"upper_lip_l_1", FG_MG_UPPER_LIP, 0, {8.00f, -37.50f, 58.410f}},
    {"upper_lip_r_1", FG_MG_UPPER_LIP, 0, {-8.00f, -37.50f, 58.410f}},
    {"upper_lip_l_2", FG_MG_UPPER_LIP, 0, {15.00f, -39.00f, 56.212f}},
    {"upper_lip_r_2", FG_MG_UPPER_LIP, 0, {-15.00f, -39.00f, 56.212f}},
    {"upper_lip_l_3", FG_MG_UPPER_LIP, 0, {20.00f, -40.60f, 51.222f}},
    {"upper_lip_r_3", FG_MG_UPPER_LIP, 0, {-20.00f, -40.60f, 51.222f}},
    {"lower_lip_l_1", FG_MG_LOWER_LIP, 0, {8.00f, -47.50f, 56.444f}},
    {"lower_lip_r_1", FG_MG_LOWER_LIP, 0, {-8.00f, -47.50f, 56.444f}},
    {"lower_lip_l_2", FG_MG_LOWER_LIP, 0, {15.00f, -46.50f, 54.574f}},
    {"lower_lip_r_2", FG_MG_LOWER_LIP, 0, {-15.00f, -46.50f, 54.574f}},
    {"lower_lip_l_3", FG_MG_LOWER_LIP, 0, {20.00f, -44.80f, 50.562f}},
    {"lower_lip_r_3", FG_MG_LOWER_LIP, 0, {-20.00f, -44.80f, 50.562f}},
    {"mouth_corner_l", FG_MG_MOUTH_CORNER, 0, {25.00f, -43.00f, 45.454f}},
    {"mouth_corner_r", FG_MG_MOUTH_CORNER, 0, {-25.00f, -43.00f, 45.454f}},
    {"mouth_corner_l_2", FG_MG_MOUTH_CORNER, 0, {31.00f, -44.00f, 44.325f}},
    {"mouth_corner_r_2", FG_MG_MOUTH_CORNER, 0, {-31.00f, -44.00f, 44.325f}},
    {"chin_l_1", FG_MG_CHIN, 0, {14.00f, -66.00f, 47.608f}},
    {"chin_r_1", FG_MG_CHIN, 0, {-14.00f, -66.00f, 47.608f}},
    {"chin_l_2", FG_MG_CHIN, 0, {16.00f, -80.00f, 48.497f}},
    {"chin_r_2", FG_MG_CHIN, 0, {-16.00f, -80.00f, 48.497f}},
    {"jaw_l_1", FG_MG_JAW, 0, {26.00f, -86.00f, 39.935f}},
    {"jaw_r_1", FG_MG_JAW, 0, {-26.00f, -86.00f, 39.935f}},
    {"jaw_l_2", FG_MG_JAW, 0, {40.00f, -78.00f, 30.340f}},
    {"jaw_r_2", FG_MG_JAW, 0, {-40.00f, -78.00f, 30.340f}},
    {"jaw_l_3", FG_MG_JAW, 0, {50.00f, -68.00f, 17.620f}},
    {"jaw_r_3", FG_MG_JAW, 0, {-50.00f, -68.00f, 17.620f}},
    {"jaw_l_4", FG_MG_JAW, 0, {46.00f, -52.00f, 28.134f}},
    {"jaw_r_4", FG_MG_JAW, 0, {-46.00f, -52.00f, 28.134f}},
    {"jaw_l_5", FG_MG_JAW, 0, {60.00f, -55.00f, 1.953f}},
    {"jaw_r_5", FG_MG_JAW, 0, {-60.00f, -55.00f, 1.953f}},
    {"jaw_l_6", FG_MG_JAW, 1, {66.00f, -40.00f, -0.806f}},
    {"jaw_r_6", FG_MG_JAW, 1, {-66.00f, -40.00f, -0.806f}},
    {"jaw_l_7", FG_MG_JAW, 1, {70.00f, -22.00f, -4.699f}},
    {"jaw_r_7", FG_MG_JAW, 1, {-70.00f, -22.00f, -4.699f}},
};
/* END GENERATED SITES */

/* BEGIN GENERATED FEATURES */
static const float features[FG_FP_COUNT][3] = {
    {-45.0774f, 26.8434f, 33.4496f},  /* right eye outer */
    {-19.0362f, 25.5762f, 40.3774f},  /* right eye inner */
    {19.0362f, 25.5762f, 40.3774f},   /* left eye inner */
    {45.0774f, 26.8434f, 33.4496f},   /* left eye outer */
    {0.0000f, -3.2355f, 73.9922f},    /* nose tip */
    {-24.9011f, -42.6000f, 45.3843f}, /* right mouth corner */
    {24.9011f, -42.6000f, 45.3843f},  /* left mouth corner */
    {0.0000f, -42.6000f, 54.1354f},   /* upper lip inner */
    {0.0000f, -42.6000f, 54.1354f},   /* lower lip inner */
    {0.0000f, -93.9555f, 40.3925f},   /* chin */
    {0.0000f, 81.0963f, 45.5433f},    /* forehead */
};
/* END GENERATED FEATURES */

const fg_capture_marker *fg_capture_layout(void) { return sites; }

void fg_capture_feature_points(float fp[FG_FP_COUNT][3]) { memcpy(fp, features, sizeof features); }

int fg_capture_find(const char *name) {
    if (!name) return -1;
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++)
        if (strcmp(sites[i].name, name) == 0) return i;
    return -1;
}

int fg_capture_group(int group, int used_only, int *idx) {
    int n = 0;
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++)
        if (sites[i].group == group && !(used_only && sites[i].lost)) idx[n++] = i;
    return n;
}

int fg_capture_used(int *idx) {
    int n = 0;
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++)
        if (!sites[i].lost) idx[n++] = i;
    return n;
}

int fg_capture_mirror(int i) {
    if (i < 0 || i >= FG_CAPTURE_MARKER_COUNT) return -1;
    /* Partner: same name with the side letter swapped ("_l_" <-> "_r_",
     * or a trailing "_l" <-> "_r"). */
    char buf[64];
    size_t len = strlen(sites[i].name);
    if (len >= sizeof buf) return -1;
    memcpy(buf, sites[i].name, len + 1);
    for (size_t k = 0; k + 1 < len; k++) {
        if (buf[k] != '_' || (buf[k + 1] != 'l' && buf[k + 1] != 'r')) continue;
        if (k + 2 != len && buf[k + 2] != '_') continue;
        buf[k + 1] = buf[k + 1] == 'l' ? 'r' : 'l';
        return fg_capture_find(buf);
    }
    return i; /* midline site */
}

int fg_capture_fill_markers(fg_markers *m, const fg_host *h) {
    fg_buffer *b = &m->header;
    size_t n = FG_CAPTURE_MARKER_COUNT;
    m->count = n;
    m->positions = h->buffer_alloc(h, b, n * 3 * sizeof(float));
    const char **names = h->buffer_alloc(h, b, n * sizeof(char *));
    m->groups = h->buffer_alloc(h, b, n);
    m->lost = h->buffer_alloc(h, b, n);
    if (!m->positions || !names || !m->groups || !m->lost) return FG_ENOMEM;
    for (size_t i = 0; i < n; i++) {
        memcpy(&m->positions[3 * i], sites[i].pos, sizeof sites[i].pos);
        /* Copied: the buffer may outlive this plugin's mapping. */
        if (!(names[i] = h->buffer_strdup(h, b, sites[i].name))) return FG_ENOMEM;
        m->groups[i] = (uint8_t)sites[i].group;
        m->lost[i] = (uint8_t)sites[i].lost;
    }
    m->names = names;
    return FG_OK;
}
