#include "fg_motion_eval.h"

#include <cblas.h>
#include <string.h>

int fg_motion_eval(const fg_motion *m, const float *base, size_t f0, size_t n, float *out) {
    if (!m || !out || f0 > m->frames || n > m->frames - f0) return FG_EINVAL;
    size_t D = m->dim, J = m->shape_count;
    if (n == 0 || D == 0) return FG_OK;
    /* Seed every row with the base so sgemm accumulates on top (beta = 1). */
    for (size_t f = 0; f < n; f++) {
        if (base) memcpy(out + f * D, base, D * sizeof(float));
        else memset(out + f * D, 0, D * sizeof(float));
    }
    if (J == 0) return FG_OK;
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)D, (int)J, 1.0f,
                m->weights + f0 * J, (int)J, m->shapes, (int)D, 1.0f, out, (int)D);
    return FG_OK;
}
