/* fg_arkit_shapes — the ARKit 52 as capture-marker displacements
 * (fg_arkit_shapes.h). */
#include "fg_arkit_shapes.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <string.h>

/* Shape indices, in fg_arkit_names order. */
enum {
    EYE_BLINK_L,
    EYE_LOOK_DOWN_L,
    EYE_LOOK_IN_L,
    EYE_LOOK_OUT_L,
    EYE_LOOK_UP_L,
    EYE_SQUINT_L,
    EYE_WIDE_L,
    EYE_BLINK_R,
    EYE_LOOK_DOWN_R,
    EYE_LOOK_IN_R,
    EYE_LOOK_OUT_R,
    EYE_LOOK_UP_R,
    EYE_SQUINT_R,
    EYE_WIDE_R,
    JAW_FORWARD,
    JAW_LEFT,
    JAW_RIGHT,
    JAW_OPEN,
    MOUTH_CLOSE,
    MOUTH_FUNNEL,
    MOUTH_PUCKER,
    MOUTH_LEFT,
    MOUTH_RIGHT,
    SMILE_L,
    SMILE_R,
    FROWN_L,
    FROWN_R,
    DIMPLE_L,
    DIMPLE_R,
    STRETCH_L,
    STRETCH_R,
    ROLL_LOWER,
    ROLL_UPPER,
    SHRUG_LOWER,
    SHRUG_UPPER,
    PRESS_L,
    PRESS_R,
    LOWER_DOWN_L,
    LOWER_DOWN_R,
    UPPER_UP_L,
    UPPER_UP_R,
    BROW_DOWN_L,
    BROW_DOWN_R,
    BROW_INNER_UP,
    BROW_OUTER_UP_L,
    BROW_OUTER_UP_R,
    CHEEK_PUFF,
    CHEEK_SQUINT_L,
    CHEEK_SQUINT_R,
    NOSE_SNEER_L,
    NOSE_SNEER_R,
    TONGUE_OUT
};

#define G(g) (1u << (g))
#define BROWS (G(FG_MG_BROW) | G(FG_MG_FOREHEAD))
#define LIPS (G(FG_MG_UPPER_LIP) | G(FG_MG_LOWER_LIP) | G(FG_MG_MOUTH_CORNER))
#define LID G(FG_MG_EYELID)

/* One Gaussian source on the subject's left; its mirror (x -> -x) is the
 * right half.  `left` gets the left half and `right` the mirrored one (the
 * same index for a shape with no side).  `shift`: the x displacement is
 * not mirrored (the whole mouth moving to one side). */
typedef struct src {
    int left, right;
    float c[3], sigma, v[3];
    unsigned groups;
    int eyelid; /* eyelid markers: 1 upper only, -1 lower only */
    int shift;
} src;

static const src sources[] = {
    /* Eyes: the lids close, follow the gaze, squint, open wide (AU5, AU7). */
    {EYE_BLINK_L, EYE_BLINK_R, {31, 33, 41}, 9, {0, -11.0f, 1.0f}, LID, 1, 0},
    {EYE_BLINK_L, EYE_BLINK_R, {31, 19, 38}, 8, {0, 1.0f, 0}, LID, -1, 0},
    {EYE_LOOK_DOWN_L, EYE_LOOK_DOWN_R, {31, 33, 41}, 9, {0, -2.5f, 0}, LID, 1, 0},
    {EYE_LOOK_DOWN_L, EYE_LOOK_DOWN_R, {31, 19, 38}, 8, {0, -1.5f, 0}, LID, -1, 0},
    {EYE_LOOK_UP_L, EYE_LOOK_UP_R, {31, 33, 41}, 9, {0, 2.0f, 0.2f}, LID, 1, 0},
    {EYE_LOOK_UP_L, EYE_LOOK_UP_R, {31, 19, 38}, 8, {0, 1.0f, 0}, LID, -1, 0},
    {EYE_LOOK_IN_L, EYE_LOOK_IN_R, {31, 26, 40}, 10, {-0.8f, 0, 0}, LID, 0, 0},
    {EYE_LOOK_OUT_L, EYE_LOOK_OUT_R, {31, 26, 40}, 10, {0.8f, 0, 0}, LID, 0, 0},
    {EYE_SQUINT_L, EYE_SQUINT_R, {31, 19, 38}, 8, {0, 2.6f, 0}, LID, -1, 0},
    {EYE_SQUINT_L, EYE_SQUINT_R, {31, 33, 41}, 7, {0, -1.3f, 0}, LID, 1, 0},
    {EYE_WIDE_L, EYE_WIDE_R, {33, 33, 41}, 9, {0, 4.0f, 0.5f}, LID, 1, 0},
    /* Mouth. */
    {MOUTH_FUNNEL, MOUTH_FUNNEL, {12, -43, 52}, 14, {-2.5f, 0, 4.0f}, LIPS, 0, 0},
    {MOUTH_FUNNEL, MOUTH_FUNNEL, {8, -38, 56}, 12, {0, 1.5f, 0}, G(FG_MG_UPPER_LIP), 0, 0},
    {MOUTH_FUNNEL, MOUTH_FUNNEL, {8, -48, 55}, 12, {0, -1.5f, 0}, G(FG_MG_LOWER_LIP), 0, 0},
    {MOUTH_PUCKER, MOUTH_PUCKER, {14, -43, 50}, 14, {-5.0f, 0, 3.0f}, LIPS, 0, 0},
    {MOUTH_LEFT, MOUTH_LEFT, {12, -43, 50}, 16, {4.0f, 0, -0.5f}, LIPS, 0, 1},
    {MOUTH_RIGHT, MOUTH_RIGHT, {12, -43, 50}, 16, {-4.0f, 0, -0.5f}, LIPS, 0, 1},
    {SMILE_L, SMILE_R, {26, -43, 43}, 14, {7.0f, 6.5f, -2.0f}, LIPS | G(FG_MG_CHEEK), 0, 0},
    {SMILE_L, SMILE_R, {36, -25, 40}, 14, {2.0f, 3.0f, 1.0f}, G(FG_MG_CHEEK), 0, 0},
    {FROWN_L, FROWN_R, {26, -44, 43}, 12, {0.8f, -7.0f, 0}, LIPS | G(FG_MG_CHIN) | G(FG_MG_CHEEK), 0, 0},
    {DIMPLE_L, DIMPLE_R, {27, -43, 43}, 10, {1.5f, 0, -3.0f}, LIPS | G(FG_MG_CHEEK), 0, 0},
    {STRETCH_L, STRETCH_R, {27, -44, 42}, 14, {6.0f, -1.5f, -2.5f}, LIPS | G(FG_MG_CHEEK) | G(FG_MG_CHIN), 0, 0},
    {ROLL_LOWER, ROLL_LOWER, {10, -48, 54}, 12, {0, 1.5f, -3.5f}, G(FG_MG_LOWER_LIP), 0, 0},
    {ROLL_UPPER, ROLL_UPPER, {10, -38, 56}, 12, {0, -1.5f, -3.5f}, G(FG_MG_UPPER_LIP), 0, 0},
    {SHRUG_LOWER, SHRUG_LOWER, {8, -55, 52}, 13, {0, 3.5f, 1.0f}, G(FG_MG_LOWER_LIP) | G(FG_MG_CHIN), 0, 0},
    {SHRUG_UPPER, SHRUG_UPPER, {8, -38, 56}, 12, {0, 2.0f, 1.0f}, G(FG_MG_UPPER_LIP), 0, 0},
    {PRESS_L, PRESS_R, {14, -43, 52}, 10, {0, -1.2f, -0.8f}, G(FG_MG_UPPER_LIP), 0, 0},
    {PRESS_L, PRESS_R, {14, -43, 52}, 10, {0, 1.2f, -0.8f}, G(FG_MG_LOWER_LIP), 0, 0},
    {LOWER_DOWN_L,
     LOWER_DOWN_R,
     {10, -48, 54},
     11,
     {1.2f, -6.0f, 1.2f},
     G(FG_MG_LOWER_LIP) | G(FG_MG_MOUTH_CORNER) | G(FG_MG_CHIN),
     0,
     0},
    {UPPER_UP_L, UPPER_UP_R, {10, -38, 56}, 11, {0, 5.0f, 0.8f}, G(FG_MG_UPPER_LIP) | G(FG_MG_MOUTH_CORNER), 0, 0},
    /* Brows (AU4, AU1, AU2). */
    {BROW_DOWN_L, BROW_DOWN_R, {20, 51, 52}, 14, {-5.0f, -7.0f, 1.2f}, BROWS, 0, 0},
    {BROW_DOWN_L, BROW_DOWN_R, {31, 33, 41}, 7, {0, -1.8f, 0}, LID, 1, 0},
    {BROW_INNER_UP, BROW_INNER_UP, {14, 50, 53}, 13, {0.5f, 8.0f, 0.5f}, BROWS, 0, 0},
    {BROW_INNER_UP, BROW_INNER_UP, {31, 33, 41}, 6, {0, 1.8f, 0}, LID, 1, 0},
    {BROW_OUTER_UP_L, BROW_OUTER_UP_R, {46, 50, 40}, 14, {0.8f, 6.5f, 0}, BROWS, 0, 0},
    /* Cheeks (AU34, AU6) and nose (AU9). */
    {CHEEK_PUFF, CHEEK_PUFF, {40, -30, 38}, 16, {4.0f, 0, 3.0f}, G(FG_MG_CHEEK) | G(FG_MG_JAW), 0, 0},
    {CHEEK_SQUINT_L, CHEEK_SQUINT_R, {38, 5, 38}, 15, {1.0f, 5.0f, 1.5f}, G(FG_MG_CHEEK), 0, 0},
    {CHEEK_SQUINT_L, CHEEK_SQUINT_R, {31, 19, 38}, 8, {0, 2.8f, 0.3f}, LID, -1, 0},
    {NOSE_SNEER_L, NOSE_SNEER_R, {15, -12, 52}, 10, {0, 5.0f, 1.2f}, G(FG_MG_NOSE) | G(FG_MG_CHEEK), 0, 0},
    {NOSE_SNEER_L, NOSE_SNEER_R, {8, -38, 56}, 12, {0, 2.5f, 0.5f}, G(FG_MG_UPPER_LIP), 0, 0},
    {NOSE_SNEER_L, NOSE_SNEER_R, {14, 50, 53}, 9, {-1.0f, -2.5f, 0}, G(FG_MG_BROW), 0, 0},
};

/* The jaw turns about its hinge; how much of it a marker follows. */
static const float jaw_hinge[3] = {0, -10, -35};
static const float jaw_open_rad = 0.30f;

static float jaw_follow(int group, const float *p) {
    return group == FG_MG_CHIN || group == FG_MG_JAW ? 1.0f
           : group == FG_MG_LOWER_LIP                ? 0.9f
           : group == FG_MG_MOUTH_CORNER             ? 0.45f
           : group == FG_MG_CHEEK && p[1] < -25      ? 0.3f
                                                     : 0.0f;
}

static float *at(float *shapes, size_t count, int shape, size_t i) { return shapes + ((size_t)shape * count + i) * 3; }

static void add_sources(const float *p, int g, size_t count, size_t i, float *shapes) {
    for (int side = 0; side < 2; side++) {
        float sx = side == 0 ? 1.0f : -1.0f;
        if (sx * p[0] < -2) continue; /* a half acts on its side and the midline */
        for (size_t s = 0; s < sizeof sources / sizeof sources[0]; s++) {
            const src *a = &sources[s];
            if (!(a->groups & G(g))) continue;
            if (g == FG_MG_EYELID && a->eyelid && (a->eyelid > 0) != (p[1] > 26)) continue;
            float dx = p[0] - sx * a->c[0], dy = p[1] - a->c[1], dz = p[2] - a->c[2];
            float w = expf(-(dx * dx + dy * dy + dz * dz) / (2 * a->sigma * a->sigma));
            float *f = at(shapes, count, side == 0 ? a->left : a->right, i);
            f[0] += w * (a->shift ? 1.0f : sx) * a->v[0];
            f[1] += w * a->v[1];
            f[2] += w * a->v[2];
        }
    }
}

static void add_jaw(const float *p, int g, size_t count, size_t i, float *shapes) {
    float jw = jaw_follow(g, p);
    if (jw <= 0) return;
    float y = p[1] - jaw_hinge[1], z = p[2] - jaw_hinge[2];
    float c = cosf(jaw_open_rad), s = sinf(jaw_open_rad);
    float open[3] = {0, jw * (c * y - s * z - y), jw * (s * y + c * z - z)}; /* chin down and back */
    memcpy(at(shapes, count, JAW_OPEN, i), open, sizeof open);
    at(shapes, count, JAW_FORWARD, i)[2] = jw * 5.0f;
    at(shapes, count, JAW_LEFT, i)[0] = jw * 5.0f;
    at(shapes, count, JAW_RIGHT, i)[0] = -jw * 5.0f;
    /* mouthClose, on top of jawOpen, brings the lower lip back up. */
    if (g == FG_MG_LOWER_LIP || g == FG_MG_MOUTH_CORNER) {
        float k = g == FG_MG_LOWER_LIP ? 1.0f : 0.5f;
        float *mc = at(shapes, count, MOUTH_CLOSE, i);
        for (int d = 0; d < 3; d++) mc[d] -= k * open[d];
    }
}

void fg_arkit_marker_shapes(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, float *shapes) {
    memset(shapes, 0, (size_t)FG_ARKIT_COUNT * count * 3 * sizeof *shapes);
    for (size_t i = 0; i < count; i++) {
        if (lost[i]) continue;
        const float *p = pos + 3 * i;
        add_sources(p, groups[i], count, i, shapes);
        add_jaw(p, groups[i], count, i, shapes);
        if (groups[i] == FG_MG_UPPER_LIP) at(shapes, count, MOUTH_CLOSE, i)[1] -= 2.0f;
    }
}
