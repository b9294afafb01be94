/* Exports only the entry symbol of ABI 2: the host says "built for ABI 2". */
#include <facegraph/plugin.h>

FG_EXPORT const fg_plugin_entry facegraph_plugin_v2 = {sizeof(fg_plugin_entry), 2, 0,    "fg.v2only", "1.0.0",
                                                       "ABI 2 entry only",      0, NULL, 0,           NULL};
