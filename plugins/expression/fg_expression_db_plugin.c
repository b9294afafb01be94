/* The expression database plugin file: `facegraph db` (simulate, import,
 * build, info, check) and the maker of the default database.  It links the
 * TTS and LAPACK; fg_expression.so (the sampler and the intensity curve)
 * does not, and loads this file only when the default database must be
 * made. */
#include <facegraph/plugin.h>
#include <stdio.h>

#include "fg_dbcmd.h"
#include "fg_default_db.h"

/* Looked up by name (FG_DEFAULT_DB_MAKER_SYMBOL) from fg_expression.so. */
FG_EXPORT int fg_expression_make_default_db(const fg_host *h, const char *path, char *errbuf, size_t errlen);
FG_EXPORT int fg_expression_make_default_db(const fg_host *h, const char *path, char *errbuf, size_t errlen) {
    fg_default_db_maker self = fg_expression_make_default_db; /* the type must match the sampler's */
    (void)self;
    char err[FG_EMSG_LEN] = "";
    int rc = fg_dbcmd_make_default(h, path, err, sizeof err);
    if (rc && errbuf && errlen) snprintf(errbuf, errlen, "%s", err[0] ? err : "failed");
    return rc;
}

static const fg_command_desc db_command = {
    sizeof(fg_command_desc), "db", "expression capture database: simulate, import, build, info, check", fg_dbcmd_main};
static const fg_command_desc *const commands[] = {&db_command};

FG_PLUGIN("fg.expression.db", "0.1.0", "Expression capture database: simulate, import, build, info, check", NULL, 0,
          commands, 1);
