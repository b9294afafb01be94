#include "fg_eimport.h"

int fg_eimport_main(int argc, char **argv, const fg_host *h, fg_eerr *err) {
    (void)argc; (void)argv; (void)h;
    fg_eerr_set(err, "db import: not implemented in this build");
    return FG_EINVAL;
}
