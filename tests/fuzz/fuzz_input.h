/* fuzz_input.h — the readers under fuzz take a path: each input is written
 * to one file, NAME in a folder of this process's own (a glTF's relative
 * buffer names then resolve inside it). */
#ifndef FG_FUZZ_INPUT_H
#define FG_FUZZ_INPUT_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *fg_fuzz_input_file(const char *name, const uint8_t *data, size_t size) {
    static char path[128];
    if (!path[0]) {
        char dir[64];
        snprintf(dir, sizeof dir, "/tmp/fg_fuzz_%d", (int)getpid());
        mkdir(dir, 0700);
        snprintf(path, sizeof path, "%s/%s", dir, name);
    }
    FILE *f = fopen(path, "wb");
    if (!f) abort();
    if (size && fwrite(data, 1, size, f) != size) abort();
    if (fclose(f)) abort();
    return path;
}

#endif
