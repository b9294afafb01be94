# fg.head.default/1: the generated default head and the capture layout.
facegraph_add_plugin(fg_head SOURCES fg_head_plugin.c LIBRARIES fg_face)
