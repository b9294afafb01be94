/* fg_transcript — a recording's transcript: read from a file, split into
 * words (part of fg_speech_align, apart so that it fuzzes alone). */
#define _POSIX_C_SOURCE 200809L
#include "fg_aligner.h"

#include <facegraph/fg_file.h>
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

size_t fg_align_words(const char *text, char *buf, size_t cap, char **words, size_t max_words) {
    size_t n = 0, w = 0;
    const unsigned char *p = (const unsigned char *)text;
    while (*p && n < max_words && w + 1 < cap) {
        /* A word: letters, digits, bytes of UTF-8 letters, and an
         * apostrophe or hyphen between two of them. */
        while (*p && !(isalnum(*p) || *p >= 0x80)) p++;
        if (!*p) break;
        words[n] = buf + w;
        while (*p && w + 1 < cap) {
            if (isalnum(*p) || *p >= 0x80) buf[w++] = (char)tolower(*p++);
            else if ((*p == '\'' || *p == '-') && (isalnum(p[1]) || p[1] >= 0x80)) buf[w++] = (char)*p++;
            else break;
        }
        buf[w++] = 0;
        n++;
    }
    return n;
}

int fg_align_read_transcript(const char *path, char **text, char *err, size_t errlen) {
    *text = NULL;
    const char *why = NULL;
    FILE *f = fg_file_fopen_read(path, &why);
    if (!f) return fail(err, errlen, FG_EIO, "%s: cannot read the transcript: %s", path, why);
    char *buf = malloc(FG_SPEECH_MAX_TEXT + 2);
    if (!buf) {
        fclose(f);
        return fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
    }
    size_t n = fread(buf, 1, FG_SPEECH_MAX_TEXT + 1, f);
    int bad = ferror(f);
    fclose(f);
    int rc = 0;
    if (bad) rc = fail(err, errlen, FG_EIO, "%s: read error", path);
    else if (n > FG_SPEECH_MAX_TEXT)
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: the transcript is longer than %d bytes (about 12 minutes of speech): "
                  "split the line",
                  path, FG_SPEECH_MAX_TEXT);
    else if (memchr(buf, 0, n)) rc = fail(err, errlen, FG_EINVAL, "%s: binary data (NUL bytes) in a transcript", path);
    if (rc) {
        free(buf);
        return rc;
    }
    buf[n] = 0;
    *text = buf;
    return 0;
}
