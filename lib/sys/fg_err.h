/* fg_err — the one-line message of the "char *err, size_t err_len"
 * error convention every library and plugin core follows. */
#ifndef FG_ERR_H
#define FG_ERR_H

#include <stddef.h>

/* Format the message into err (err_len bytes; nothing when err is NULL
 * or err_len is 0), replacing what was there. */
__attribute__((format(printf, 3, 4))) void fg_err_set(char *err, size_t err_len, const char *fmt, ...);

#endif
