/* fe_help.h — the F1 overlay listing every shortcut (fe_keys' table). */
#ifndef FE_HELP_H
#define FE_HELP_H

#include "fe_app.h"

void fe_help_draw(fe_app *app);

#endif
