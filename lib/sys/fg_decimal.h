/* fg_decimal — numbers as printf's %.*g and %.*f write them, byte for
 * byte, without printf.
 *
 * A CSV of animation curves formats thousands of numbers a line of
 * dialogue, and glibc's printf takes arbitrary-precision arithmetic for
 * each.  These take the exact value of the double (a 53-bit integer times
 * a power of two) times a power of ten as a 128-bit fraction, round it
 * half to even as printf does under the default rounding mode, and fall
 * back to snprintf for what does not fit (very large or very small
 * magnitudes, infinities, NaNs).  The result is always what snprintf
 * writes. */
#ifndef FG_DECIMAL_H
#define FG_DECIMAL_H
#include <stddef.h>

/* Enough for any result of these with a precision up to 17. */
#define FG_DECIMAL_MAX 40

/* v as "%.*g" (precision 1..17) into buf: its length, buf NUL-ended. */
size_t fg_decimal_g(char buf[FG_DECIMAL_MAX], double v, int precision);

/* v as "%.*f" (decimals 0..9) into buf: its length, buf NUL-ended; the
 * snprintf fallback beyond |v| >= 1e15. */
size_t fg_decimal_f(char buf[FG_DECIMAL_MAX], double v, int decimals);

#endif
