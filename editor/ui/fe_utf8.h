/* fe_utf8: code point steps over UTF-8 text (invalid bytes count as one
 * code point each, shown as U+FFFD). */
#ifndef FE_UTF8_H
#define FE_UTF8_H

#include <stddef.h>
#include <stdint.h>

/* Decodes the code point at s[*i] (len bytes in s) and moves *i past it. */
uint32_t fe_utf8_next(const char *s, size_t len, size_t *i);
/* The offset of the code point boundary after / before i. */
size_t fe_utf8_next_boundary(const char *s, size_t len, size_t i);
size_t fe_utf8_prev_boundary(const char *s, size_t i);
/* The number of bytes of the longest run of whole code points of s that
 * fits in max bytes. */
size_t fe_utf8_fit(const char *s, size_t len, size_t max);

#endif
