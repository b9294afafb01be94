/* Needs a symbol nothing provides, so dlopen(RTLD_NOW) fails. */
#include <facegraph/plugin.h>

extern int fg_symbol_that_does_not_exist(void);
FG_EXPORT int fg_call_missing(void);
FG_EXPORT int fg_call_missing(void) { return fg_symbol_that_does_not_exist(); }
