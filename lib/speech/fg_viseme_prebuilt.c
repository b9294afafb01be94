/* fg_viseme_prebuilt — the default viseme model from the table the build
 * generated (gen_viseme_table.c). */
#include "fg_speech.h"

#include "fg_viseme_table.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fg_viseme_model_prebuilt(fg_viseme_model *m, char *err, size_t errlen) {
    memset(m, 0, sizeof *m);
    m->mean = malloc(sizeof fg_viseme_table_mean);
    m->basis = malloc(sizeof fg_viseme_table_basis);
    if (!m->mean || !m->basis) {
        fg_viseme_model_free(m);
        snprintf(err, errlen, "viseme model: out of memory");
        return -1;
    }
    memcpy(m->mean, fg_viseme_table_mean, sizeof fg_viseme_table_mean);
    memcpy(m->basis, fg_viseme_table_basis, sizeof fg_viseme_table_basis);
    memcpy(m->alpha, fg_viseme_table_alpha, sizeof m->alpha);
    memcpy(m->variance, fg_viseme_table_variance, sizeof m->variance);
    m->marker_count = FG_VISEME_TABLE_MARKERS;
    m->dim = FG_VISEME_TABLE_DIM;
    m->samples = FG_VISEME_TABLE_SAMPLES;
    m->total_variance = fg_viseme_table_total;
    double cov = 0;
    for (int i = 0; i < FG_VISEME_PARAMS; i++) cov += m->variance[i];
    m->covered = m->total_variance > 0 ? cov / m->total_variance : 0;
    return 0;
}
