/* fg_decimal writes what snprintf writes, byte for byte: %.9g of floats
 * over every exponent a float has, %.*g of doubles of any bit pattern
 * (most of them through the fallback), %.6f of frame times at the usual
 * frame rates, %.*f of doubles large and small, and the ties, zeros,
 * signs and specials where a formatter goes wrong. */
#include "fg_decimal.h"
#include "fg_check.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static uint64_t state = 0x9e3779b97f4a7c15ull;
static uint64_t next(void) { /* xorshift64*: the same numbers on every run */
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 2685821657736338717ull;
}

static long mismatches;

static void same_g(double v, int p) {
    char want[400], got[FG_DECIMAL_MAX];
    snprintf(want, sizeof want, "%.*g", p, v);
    size_t n = fg_decimal_g(got, v, p);
    if ((n != strlen(want) || strcmp(got, want) != 0) && mismatches++ < 10)
        CHECK(0, "%%.%dg of %a: \"%s\", snprintf \"%s\"", p, v, got, want);
}

static void same_f(double v, int d) {
    char want[400], got[FG_DECIMAL_MAX];
    snprintf(want, sizeof want, "%.*f", d, v);
    size_t n = fg_decimal_f(got, v, d);
    if (n == 0 && fabs(v) < 1e15 && isfinite(v) && mismatches++ < 10) CHECK(0, "%%.%df of %a refused", d, v);
    if (n && (n != strlen(want) || strcmp(got, want) != 0) && mismatches++ < 10)
        CHECK(0, "%%.%df of %a: \"%s\", snprintf \"%s\"", d, v, got, want);
}

int main(void) {
    const double specials[] = {0.0,
                               -0.0,
                               1,
                               -1,
                               0.5,
                               1.5,
                               2.5,
                               -2.5,
                               0.125,
                               9.5,
                               10,
                               100,
                               1e-5,
                               1e-4,
                               9.9999999995e-5,
                               0.00099999999,
                               999999999.5,
                               999999999.4,
                               1e9,
                               1e15,
                               1e16,
                               1e21,
                               1e22,
                               1e23,
                               123456789,
                               1234567890123,
                               0.1,
                               0.2,
                               0.3,
                               1.0 / 3,
                               2.0 / 3,
                               5e-324,
                               2.2250738585072014e-308,
                               1.7976931348623157e308,
                               INFINITY,
                               -INFINITY,
                               NAN,
                               28.2819653,
                               -0.0715500638};
    for (size_t i = 0; i < sizeof specials / sizeof specials[0]; i++) {
        for (int p = 1; p <= 17; p++) same_g(specials[i], p);
        for (int d = 0; d <= 9; d++) same_f(specials[i], d);
    }
    /* Every float exponent, random mantissas and signs. */
    for (int i = 0; i < 1500000; i++) {
        uint32_t bits = (uint32_t)next();
        float f;
        memcpy(&f, &bits, sizeof f);
        same_g((double)f, 9);
        if (i % 8 == 0) same_g((double)f, 6);
    }
    /* Floats of the magnitudes curves have, denser. */
    for (int i = 0; i < 500000; i++) {
        float f = (float)ldexp((double)(next() % (1u << 24)), (int)(next() % 40) - 44);
        same_g(next() & 1 ? f : -f, 9);
    }
    /* Doubles of any bit pattern, every precision. */
    for (int i = 0; i < 300000; i++) {
        uint64_t bits = next();
        double v;
        memcpy(&v, &bits, sizeof v);
        same_g(v, (int)(next() % 17) + 1);
    }
    /* Frame times and other fixed-point numbers. */
    const double rates[] = {100, 24, 25, 30, 60, 120, 29.97, 23.976, 59.94, 48000.0 / 1001};
    for (size_t r = 0; r < sizeof rates / sizeof rates[0]; r++)
        for (long fr = 0; fr < 200000; fr += fr < 2000 ? 1 : 37) same_f((double)fr / rates[r], 6);
    for (int i = 0; i < 400000; i++) {
        double v = ldexp((double)(next() >> 11), (int)(next() % 110) - 100);
        same_f(next() & 1 ? v : -v, (int)(next() % 10));
    }
    /* Exact ties at every number of decimals. */
    for (int d = 0; d <= 9; d++)
        for (int k = 0; k < 2000; k++) same_f(ldexp((double)(2 * k + 1), -(d + 1)), d);
    CHECK(mismatches == 0, "%ld results differed from snprintf", mismatches);
    TEST_DONE();
}
