/* Golden-image comparison for the render tests. */
#ifndef FG_TEST_IMAGE_H
#define FG_TEST_IMAGE_H
#include <stddef.h>
#include <stdint.h>

/* Compare an RGB image with the golden PNG at `path`.  Passes when no more
 * than 0.2% of the pixels differ by more than 8 in a channel and the mean
 * absolute difference is at most 0.5 (room for libm differences, not for
 * a changed picture).  With FG_UPDATE_GOLDEN=1 in the environment the
 * golden is (re)written instead.  On failure writes <basename>.actual.png in
 * the working directory.  Returns 0 on pass; msg gets the reason. */
int fg_test_image_golden(const char *path, const uint8_t *rgb, int w, int h, char *msg, size_t msg_len);
#endif
