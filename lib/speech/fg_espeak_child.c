/* fg_espeak_child: see fg_espeak_child.h. */
#include "fg_espeak_child.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>

static int number(const char *s, int *out) {
    char *end;
    long v = strtol(s, &end, 10);
    if (!*s || *end || v < -1000000 || v > 1000000) return -1;
    *out = (int)v;
    return 0;
}

int main(int argc, char **argv) {
    int rate, pitch;
    if (argc != 6 || number(argv[1], &rate) || number(argv[2], &pitch) ||
        fcntl(FG_ESPEAK_CHILD_REPLY_FD, F_GETFD) < 0 || fcntl(FG_ESPEAK_CHILD_AUDIO_FD, F_GETFD) < 0) {
        fprintf(stderr,
                "usage: " FG_ESPEAK_CHILD_PROGRAM " RATE PITCH VOICE FILE_ID TEXT, with descriptors %d and %d open\n"
                "(facegraph's espeak-ng nodes start it; it is not meant to be run by hand)\n",
                FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD);
        return 2;
    }
    fg_espeak_child_main(FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD, argv[5], argv[3], argv[4], rate, pitch);
}
