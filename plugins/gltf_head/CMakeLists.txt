# fg.head.gltf/1: a head from a glTF file plus a binding file.  The reading
# (lib/gltf) and binding (fg_bind, lib/face) code is shared and tested
# directly.
facegraph_add_plugin(fg_gltf_head SOURCES fg_gltf_head.c fg_bind_propose.c LIBRARIES fg_face fg_gltf fg_linalg fg_sys)
