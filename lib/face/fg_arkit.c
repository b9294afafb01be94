/* fg_arkit — ARKit names and rig-name matching (fg_arkit.h). */
#include "fg_arkit.h"

#include <ctype.h>
#include <string.h>

const char *const fg_arkit_names[FG_ARKIT_COUNT] = {
    "eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",
    "eyeLookOutLeft",    "eyeLookUpLeft",      "eyeSquintLeft",
    "eyeWideLeft",       "eyeBlinkRight",      "eyeLookDownRight",
    "eyeLookInRight",    "eyeLookOutRight",    "eyeLookUpRight",
    "eyeSquintRight",    "eyeWideRight",       "jawForward",
    "jawLeft",           "jawRight",           "jawOpen",
    "mouthClose",        "mouthFunnel",        "mouthPucker",
    "mouthLeft",         "mouthRight",         "mouthSmileLeft",
    "mouthSmileRight",   "mouthFrownLeft",     "mouthFrownRight",
    "mouthDimpleLeft",   "mouthDimpleRight",   "mouthStretchLeft",
    "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",
    "mouthShrugLower",   "mouthShrugUpper",    "mouthPressLeft",
    "mouthPressRight",   "mouthLowerDownLeft", "mouthLowerDownRight",
    "mouthUpperUpLeft",  "mouthUpperUpRight",  "browDownLeft",
    "browDownRight",     "browInnerUp",        "browOuterUpLeft",
    "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",
    "cheekSquintRight",  "noseSneerLeft",      "noseSneerRight",
    "tongueOut",
};

/* Lower case without separators; a trailing side letter after a separator
 * ("_L", ".r") becomes "left"/"right".  0 if it does not fit. */
static int normalise(const char *name, char *out, size_t cap) {
    const char *start = name;
    for (const char *p = name; *p; p++)
        if (*p == '.' || *p == ':') start = p + 1;
    size_t n = strlen(start), k = 0;
    const char *side = NULL;
    if (n >= 2 && strchr("_.- ", start[n - 2]) && strchr("LlRr", start[n - 1])) {
        side = tolower((unsigned char)start[n - 1]) == 'l' ? "left" : "right";
        n -= 2;
    }
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)start[i];
        if (c == '_' || c == '-' || c == ' ') continue;
        if (k + 1 >= cap) return 0;
        out[k++] = (char)tolower(c);
    }
    for (; side && *side; side++) {
        if (k + 1 >= cap) return 0;
        out[k++] = *side;
    }
    out[k] = 0;
    return 1;
}

static int lookup(const char *norm) {
    char buf[64];
    for (int i = 0; i < FG_ARKIT_COUNT; i++)
        if (normalise(fg_arkit_names[i], buf, sizeof buf) && strcmp(buf, norm) == 0) return i;
    return -1;
}

int fg_arkit_index(const char *name, int *half) {
    char norm[64];
    *half = 0;
    if (!name || !normalise(name, norm, sizeof norm)) return -1;
    int i = lookup(norm);
    if (i >= 0) return i;
    size_t n = strlen(norm);
    for (const char *const *s = (const char *const[]){"left", "right", NULL}; *s; s++) {
        size_t m = strlen(*s);
        if (n > m && strcmp(norm + n - m, *s) == 0) {
            norm[n - m] = 0;
            i = lookup(norm);
            if (i >= 0 && !strstr(fg_arkit_names[i], "Left") && !strstr(fg_arkit_names[i], "Right")) {
                *half = 1;
                return i;
            }
            norm[n - m] = (*s)[0];
        }
    }
    return -1;
}

void fg_arkit_from_rig(const float *rig, size_t frames, size_t J, const char *const *names, float *arkit,
                       unsigned char *present) {
    int count[FG_ARKIT_COUNT] = {0}, map[4096];
    for (size_t j = 0; j < J && j < 4096; j++) {
        int half;
        map[j] = fg_arkit_index(names ? names[j] : NULL, &half);
        if (map[j] >= 0) count[map[j]]++;
    }
    memset(arkit, 0, frames * FG_ARKIT_COUNT * sizeof *arkit);
    for (size_t f = 0; f < frames; f++)
        for (size_t j = 0; j < J && j < 4096; j++)
            if (map[j] >= 0) arkit[f * FG_ARKIT_COUNT + map[j]] += rig[f * J + j] / (float)count[map[j]];
    if (present)
        for (int i = 0; i < FG_ARKIT_COUNT; i++) present[i] = count[i] > 0;
}
