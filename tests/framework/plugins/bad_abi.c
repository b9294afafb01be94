/* A plugin built for a future ABI major: must be refused, not called. */
#include <facegraph/plugin.h>

FG_EXPORT const fg_plugin_entry facegraph_plugin_v1 = {sizeof(fg_plugin_entry), 2, 0,    "fg.badabi", "1.0.0",
                                                       "wrong ABI major",       0, NULL, 0,           NULL};
