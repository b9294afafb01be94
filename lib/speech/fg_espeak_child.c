#define _POSIX_C_SOURCE 200809L /* F_DUPFD_CLOEXEC in fg_espeak_child.h */
/* fg_espeak_child: see fg_espeak_child.h. */
#include "fg_espeak_child.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int number(const char *s, int *out) {
    char *end;
    long v = strtol(s, &end, 10);
    if (!*s || *end || v < -1000000 || v > 1000000) return -1;
    *out = (int)v;
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 2 && strcmp(argv[1], FG_ESPEAK_CHILD_READY_ARG) == 0 && fcntl(FG_ESPEAK_CHILD_REPLY_FD, F_GETFD) >= 0 &&
        fcntl(FG_ESPEAK_CHILD_AUDIO_FD, F_GETFD) >= 0 && fcntl(FG_ESPEAK_CHILD_REQUEST_FD, F_GETFD) >= 0)
        fg_espeak_child_ready_main(FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD, FG_ESPEAK_CHILD_REQUEST_FD);
    int rate, pitch;
    if (argc != 6 || number(argv[1], &rate) || number(argv[2], &pitch) ||
        fcntl(FG_ESPEAK_CHILD_REPLY_FD, F_GETFD) < 0 || fcntl(FG_ESPEAK_CHILD_AUDIO_FD, F_GETFD) < 0) {
        fprintf(stderr,
                "usage: " FG_ESPEAK_CHILD_PROGRAM " RATE PITCH VOICE FILE_ID TEXT, with descriptors %d and %d open,\n"
                "   or: " FG_ESPEAK_CHILD_PROGRAM " " FG_ESPEAK_CHILD_READY_ARG ", with %d, %d and %d open\n"
                "(facegraph's espeak-ng nodes and `facegraph run` start it; it is not meant to be run by hand)\n",
                FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD, FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD,
                FG_ESPEAK_CHILD_REQUEST_FD);
        return 2;
    }
    fg_espeak_child_main(FG_ESPEAK_CHILD_REPLY_FD, FG_ESPEAK_CHILD_AUDIO_FD, argv[5], argv[3], argv[4], rate, pitch);
}
