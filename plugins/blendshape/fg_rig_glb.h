/* fg_rig_glb — a user's own .glb with one weight animation added, and
 * nothing else changed: the JSON chunk keeps its text byte for byte except
 * for three insertions (two bufferViews, two accessors and the animation,
 * each at the end of its array, the array added when absent) and the new
 * value of buffers[0].byteLength; the BIN chunk keeps its bytes, with the
 * keyframes appended after them.  Chunks after BIN (none are defined by
 * glTF 2.0) are not copied. */
#ifndef FG_RIG_GLB_H
#define FG_RIG_GLB_H
#include <stddef.h>

typedef struct fg_rig_animation {
    int node;             /* the node whose mesh's morph weights move    */
    size_t target_count;  /* J: must be that mesh's target count         */
    size_t frames;        /* F >= 1                                      */
    double fps;           /* > 0; key f at f / fps                       */
    const float *weights; /* F × J, each finite                          */
    const char *name;     /* animation name                              */
} fg_rig_animation;

/* From the .glb bytes src[n], make *out (malloc'd, *out_size bytes) with
 * `anim` added.  Returns 0, or -1 with a message in err naming what is
 * wrong ("nodes[3] has no mesh", "not a .glb: ..."). */
int fg_rig_glb_add_animation(const unsigned char *src, size_t n, const fg_rig_animation *anim, unsigned char **out,
                             size_t *out_size, char *err, size_t err_size);

#endif
