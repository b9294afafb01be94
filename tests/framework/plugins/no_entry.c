/* A shared object with no facegraph entry at all. */
#include <facegraph/plugin.h>

FG_EXPORT int fg_not_a_plugin(void);
FG_EXPORT int fg_not_a_plugin(void) { return 42; }
