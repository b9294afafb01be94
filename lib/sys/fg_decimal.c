/* fg_decimal — printf's %.*g and %.*f without printf (fg_decimal.h). */
#include "fg_decimal.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef unsigned __int128 u128;

static u128 pow10_of(int k) {
    u128 p = 1;
    while (k-- > 0) p *= 10;
    return p;
}

static int bits_of(u128 x) {
    const uint64_t hi = (uint64_t)(x >> 64), lo = (uint64_t)x;
    return hi ? 128 - __builtin_clzll(hi) : lo ? 64 - __builtin_clzll(lo) : 0;
}

/* a (> 0, finite) times 10^k, its integer part into *q and whether it
 * rounds up (half to even) into *up: 0, or -1 when the exact fraction
 * does not fit 127 bits. */
static int scaled(double a, int k, u128 *q, int *up) {
    int ex;
    const double f = frexp(a, &ex); /* a = f * 2^ex, 0.5 <= f < 1 */
    const u128 m = (u128)(uint64_t)ldexp(f, 53);
    const int e = ex - 53; /* a = m * 2^e exactly */
    if (k > 38 || k < -38) return -1;
    u128 num = m, den = 1;
    if (k >= 0) {
        const u128 p = pow10_of(k);
        if (bits_of(num) + bits_of(p) > 127) return -1;
        num *= p;
    } else {
        den = pow10_of(-k);
    }
    if (e >= 0) {
        if (bits_of(num) + e > 127) return -1;
        num <<= e;
    } else if (den == 1) { /* the usual case, a power of two: no division */
        if (-e > 126) return -1;
        const u128 r = num & (((u128)1 << -e) - 1), half = (u128)1 << (-e - 1);
        *q = num >> -e;
        *up = r > half || (r == half && (*q & 1));
        return 0;
    } else {
        if (bits_of(den) - e > 127) return -1;
        den <<= -e;
    }
    const u128 r = num % den;
    *q = num / den;
    *up = r > den - r || (r == den - r && (*q & 1));
    return 0;
}

/* The digits of x (< 10^39), at least `width` of them, into s: how many. */
static int digits_of(u128 x, int width, char *s) {
    char tmp[48];
    int n = 0;
    for (; x > UINT64_MAX; x /= 10) tmp[n++] = (char)('0' + (int)(x % 10));
    uint64_t y = (uint64_t)x; /* most often all of it: 64-bit division by 10 is a multiply */
    do {
        tmp[n++] = (char)('0' + (int)(y % 10));
        y /= 10;
    } while (y);
    while (n < width) tmp[n++] = '0';
    for (int i = 0; i < n; i++) s[i] = tmp[n - 1 - i];
    return n;
}

static size_t fallback_g(char *buf, double v, int p) {
    int n = snprintf(buf, FG_DECIMAL_MAX, "%.*g", p, v);
    return n > 0 ? (size_t)n : 0;
}

size_t fg_decimal_g(char buf[FG_DECIMAL_MAX], double v, int p) {
    if (p < 1 || p > 17 || !isfinite(v)) return fallback_g(buf, v, p);
    char *o = buf;
    if (signbit(v)) *o++ = '-';
    const double a = fabs(v);
    if (a == 0) {
        *o++ = '0';
        *o = 0;
        return (size_t)(o - buf);
    }
    /* The decimal exponent of a (log10's guess, put right by the digits
     * themselves), then that of a rounded to p digits. */
    int x = (int)floor(log10(a)), up = 0;
    const u128 lo = pow10_of(p - 1), hi = lo * 10;
    u128 q = 0;
    for (int tries = 0;; tries++) {
        if (tries == 4 || scaled(a, p - 1 - x, &q, &up)) return fallback_g(buf, v, p);
        if (q >= hi) x++;
        else if (q < lo) x--;
        else break;
    }
    q += (u128)up;
    if (q == hi) {
        q = lo;
        x++;
    }
    char d[24];
    digits_of(q, p, d);
    if (x < -4 || x >= p) { /* d.ddde+XX */
        *o++ = d[0];
        int last = p - 1;
        while (last > 0 && d[last] == '0') last--;
        if (last > 0) {
            *o++ = '.';
            memcpy(o, d + 1, (size_t)last);
            o += last;
        }
        *o++ = 'e';
        *o++ = x < 0 ? '-' : '+';
        const int ax = x < 0 ? -x : x;
        if (ax >= 100) *o++ = (char)('0' + ax / 100);
        *o++ = (char)('0' + ax / 10 % 10);
        *o++ = (char)('0' + ax % 10);
    } else if (x >= 0) { /* ddd.ddd */
        memcpy(o, d, (size_t)x + 1);
        o += x + 1;
        int last = p - 1;
        while (last > x && d[last] == '0') last--;
        if (last > x) {
            *o++ = '.';
            memcpy(o, d + x + 1, (size_t)(last - x));
            o += last - x;
        }
    } else { /* 0.000ddd */
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -x - 1; i++) *o++ = '0';
        int last = p - 1;
        while (last > 0 && d[last] == '0') last--;
        memcpy(o, d, (size_t)last + 1);
        o += last + 1;
    }
    *o = 0;
    return (size_t)(o - buf);
}

size_t fg_decimal_f(char buf[FG_DECIMAL_MAX], double v, int decimals) {
    const double a = fabs(v);
    if (decimals < 0 || decimals > 9 || !isfinite(v) || a >= 1e15) return 0;
    u128 q = 0;
    int up = 0;
    /* Only a tiny magnitude can need more bits than there are: it rounds
     * to zero at nine decimals. */
    if (a != 0 && scaled(a, decimals, &q, &up)) {
        if (a > 1e-20) return 0;
        q = 0;
        up = 0;
    }
    q += (u128)up;
    char *o = buf;
    if (signbit(v)) *o++ = '-';
    const u128 unit = pow10_of(decimals);
    o += digits_of(q / unit, 1, o);
    if (decimals > 0) {
        *o++ = '.';
        o += digits_of(q % unit, decimals, o);
    }
    *o = 0;
    return (size_t)(o - buf);
}
