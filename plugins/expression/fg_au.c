#include "fg_au.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <string.h>

#include "fg_eutil.h"

const int fg_au_numbers[FG_AU_COUNT] = {1, 2, 4, 5, 6, 7, 9, 12, 15, 16, 20, 23, 26};
enum { AU1, AU2, AU4, AU5, AU6, AU7, AU9, AU12, AU15, AU16, AU20, AU23, AU26 };

#define G(g) (1u << (g))
#define BROWS (G(FG_MG_BROW) | G(FG_MG_FOREHEAD))
#define LIPS (G(FG_MG_UPPER_LIP) | G(FG_MG_LOWER_LIP) | G(FG_MG_MOUTH_CORNER))

/* One Gaussian source of a left AU half (the right half is its mirror). */
typedef struct au_src {
    int au;
    float c[3];      /* centre (left side)                             */
    float sigma;     /* mm                                             */
    float v[3];      /* displacement at the centre (left side), mm     */
    unsigned groups; /* bit mask of fg_marker_group it moves           */
    int eyelid;      /* eyelid markers: 1 upper only, -1 lower only    */
} au_src;

static const au_src sources[] = {
    /* AU1 inner brow raiser: frontalis medial part. */
    {AU1, {14, 50, 53}, 13, {0.3f, 8.0f, 0.5f}, BROWS, 0},
    {AU1, {31, 33, 41}, 6, {0, 1.5f, 0}, G(FG_MG_EYELID), 1},
    /* AU2 outer brow raiser: frontalis lateral part. */
    {AU2, {46, 50, 40}, 14, {0.5f, 7.0f, 0.3f}, BROWS, 0},
    /* AU4 brow lowerer: corrugator, brows down and together. */
    {AU4, {20, 51, 52}, 14, {-3.6f, -5.6f, 0.8f}, BROWS, 0},
    {AU4, {31, 33, 41}, 7, {0, -1.2f, 0}, G(FG_MG_EYELID), 1},
    /* AU5 upper lid raiser. */
    {AU5, {33, 33, 41}, 9, {0, 2.5f, 0.3f}, G(FG_MG_EYELID), 1},
    /* AU6 cheek raiser: orbicularis oculi, cheeks up, lower lid bunched. */
    {AU6, {38, 5, 38}, 15, {0.6f, 4.0f, 1.2f}, G(FG_MG_CHEEK), 0},
    {AU6, {31, 19, 38}, 8, {0, 1.8f, 0.2f}, G(FG_MG_EYELID), -1},
    {AU6, {40, 48, 42}, 10, {0, -0.8f, 0}, G(FG_MG_BROW), 0},
    /* AU7 lid tightener. */
    {AU7, {31, 19, 38}, 8, {0, 2.2f, 0}, G(FG_MG_EYELID), -1},
    {AU7, {31, 33, 41}, 7, {0, -0.8f, 0}, G(FG_MG_EYELID), 1},
    /* AU9 nose wrinkler: nose sides up, upper lip up (AU10 rides along in
     * posed disgust), inner brows down. */
    {AU9, {15, -12, 52}, 10, {0, 5.0f, 1.0f}, G(FG_MG_NOSE) | G(FG_MG_CHEEK), 0},
    {AU9, {8, -38, 56}, 12, {0, 5.0f, 0.8f}, G(FG_MG_UPPER_LIP), 0},
    {AU9, {14, 50, 53}, 9, {-0.8f, -2.2f, 0}, G(FG_MG_BROW), 0},
    /* AU12 lip corner puller: zygomaticus major, corners up and out. */
    {AU12, {26, -43, 43}, 14, {6.0f, 5.2f, -1.5f}, LIPS | G(FG_MG_CHEEK), 0},
    {AU12, {36, -25, 40}, 14, {1.2f, 1.8f, 0.6f}, G(FG_MG_CHEEK), 0},
    /* AU15 lip corner depressor: corners down. */
    {AU15, {26, -44, 43}, 12, {0.5f, -4.6f, 0}, LIPS | G(FG_MG_CHIN) | G(FG_MG_CHEEK), 0},
    /* AU16 lower lip depressor: lower lip down and a little out. */
    {AU16, {10, -48, 54}, 11, {0.8f, -3.6f, 0.8f}, G(FG_MG_LOWER_LIP) | G(FG_MG_MOUTH_CORNER) | G(FG_MG_CHIN), 0},
    /* AU20 lip stretcher: risorius, corners sideways and back. */
    {AU20, {27, -44, 42}, 14, {4.0f, -0.9f, -1.6f}, LIPS | G(FG_MG_CHEEK) | G(FG_MG_CHIN), 0},
};

/* AU23 lip tightener: lips narrowed toward the mouth centre, thinned. */
static const float mouth_centre[3] = {0, -43, 50};
/* AU26 jaw drop: rotation about the hinge axis (x) through this point. */
static const float jaw_hinge[3] = {0, -10, -35};
static const float jaw_drop_rad = 0.10f;

/* The forehead and the bony upper nose (bridge, dorsum, the nasal bones'
 * sides): far apart in y and z, so the fit has long lever arms. */
static int is_stable(const float *p, int group) {
    if (group == FG_MG_FOREHEAD) return 1;
    if (group == FG_MG_NOSE) return p[1] >= 8;
    return 0;
}

void fg_au_stable_markers(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, uint8_t *stable) {
    for (size_t i = 0; i < count; i++) stable[i] = !lost[i] && is_stable(pos + 3 * i, groups[i]);
}

int fg_au_fields(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, float *fields) {
    memset(fields, 0, (size_t)FG_AU_CHANNELS * count * 3 * sizeof *fields);
    for (size_t i = 0; i < count; i++) {
        if (lost[i]) continue;
        const float *p = pos + 3 * i;
        int g = groups[i];
        float damp = is_stable(p, g) ? 0.05f : 1.0f;
        for (int side = 0; side < 2; side++) {
            float sx = side == 0 ? 1.0f : -1.0f; /* mirror for the right half */
            /* Gaussian sources. */
            for (size_t s = 0; s < sizeof sources / sizeof sources[0]; s++) {
                const au_src *a = &sources[s];
                if (!(a->groups & G(g))) continue;
                if (g == FG_MG_EYELID && a->eyelid) {
                    int upper = p[1] > 26;
                    if ((a->eyelid > 0) != upper) continue;
                }
                float dx = p[0] - sx * a->c[0], dy = p[1] - a->c[1], dz = p[2] - a->c[2];
                float w = expf(-(dx * dx + dy * dy + dz * dz) / (2 * a->sigma * a->sigma));
                /* A midline marker feels both halves; a half only acts on
                 * its own side and the midline, never across it. */
                if (sx * p[0] < -2) w = 0;
                float *f = fields + ((size_t)(2 * a->au + side) * count + i) * 3;
                f[0] += damp * w * sx * a->v[0];
                f[1] += damp * w * a->v[1];
                f[2] += damp * w * a->v[2];
            }
            if (sx * p[0] < -2) continue;
            float half = fabsf(p[0]) <= 2 ? 0.5f : 1.0f; /* midline: shared */
            /* AU23: contraction of the lips toward the centre. */
            if (LIPS & G(g)) {
                float *f = fields + ((size_t)(2 * AU23 + side) * count + i) * 3;
                f[0] += half * -0.10f * (p[0] - mouth_centre[0]);
                f[1] += half * -0.12f * (p[1] - mouth_centre[1]);
                f[2] += half * -0.8f;
            }
            /* AU26: the jaw rotates; lips and corners follow partly. */
            float jw = g == FG_MG_CHIN || g == FG_MG_JAW  ? 1.0f
                       : g == FG_MG_LOWER_LIP             ? 0.9f
                       : g == FG_MG_MOUTH_CORNER          ? 0.45f
                       : (g == FG_MG_CHEEK && p[1] < -25) ? 0.3f
                                                          : 0.0f;
            if (jw > 0) {
                float y = p[1] - jaw_hinge[1], z = p[2] - jaw_hinge[2];
                float c = cosf(jaw_drop_rad), s = sinf(jaw_drop_rad);
                /* Opening turns the chin down and back. */
                float ny = c * y - s * z, nz = s * y + c * z;
                float *f = fields + ((size_t)(2 * AU26 + side) * count + i) * 3;
                f[1] += half * jw * (ny - y);
                f[2] += half * jw * (nz - z);
            }
        }
    }
    /* The table is in units of a moderate expression; a posed apex (a full
     * smile moves the lip corners about 8 mm) is 1.6 times that. */
    for (size_t i = 0; i < (size_t)FG_AU_CHANNELS * count * 3; i++) fields[i] *= 1.6f;
    return 0;
}

void fg_au_prototype(int emotion, float w[FG_AU_COUNT]) {
    memset(w, 0, FG_AU_COUNT * sizeof *w);
    switch (emotion) {
    case 1: /* happy 6+12 */
        w[AU6] = 0.8f;
        w[AU12] = 1.0f;
        break;
    case 2: /* sad 1+4+15: AU4 only draws the raised inner brows together */
        w[AU1] = 0.75f;
        w[AU4] = 0.2f;
        w[AU15] = 1.0f;
        break;
    case 3: /* angry 4+5+7+23 */
        w[AU4] = 1.0f;
        w[AU5] = 0.6f;
        w[AU7] = 0.8f;
        w[AU23] = 1.0f;
        break;
    case 4: /* fear 1+2+4+5+7+20+26 */
        w[AU1] = 1.0f;
        w[AU2] = 0.6f;
        w[AU4] = 0.3f;
        w[AU5] = 1.0f;
        w[AU7] = 0.3f;
        w[AU20] = 1.0f;
        w[AU26] = 0.5f;
        break;
    case 5: /* surprised 1+2+5+26 */
        w[AU1] = 1.0f;
        w[AU2] = 1.0f;
        w[AU5] = 0.9f;
        w[AU26] = 0.8f;
        break;
    case 6: /* disgusted 9+15+16 */
        w[AU9] = 1.0f;
        w[AU15] = 0.6f;
        w[AU16] = 0.8f;
        break;
    default: break;
    }
}
