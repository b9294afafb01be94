#include "fg_err.h"

#include <stdarg.h>
#include <stdio.h>

void fg_err_set(char *err, size_t err_len, const char *fmt, ...) {
    if (!err || !err_len) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, err_len, fmt, ap);
    va_end(ap);
}
