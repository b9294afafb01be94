/* Meshes for the render tests and benchmarks: the MediaPipe canonical face
 * read from its OBJ (never copied into the repo), and generated shapes. */
#ifndef FG_TEST_MESH_H
#define FG_TEST_MESH_H
#include <facegraph/plugin.h>

/* Read a triangle OBJ ("v x y z", "f a/b c/d e/f"), scaling positions by
 * `scale` (10: MediaPipe's centimetres to millimetres).  Returns NULL and
 * prints "path:line: message" on error.  Free with fg_test_mesh_free. */
fg_mesh *fg_test_mesh_obj(const char *path, float scale);
/* A UV sphere of `radius` centred at c, `rings` × `segments`, CCW outside. */
fg_mesh *fg_test_mesh_sphere(float radius, const float c[3], int rings, int segments);
/* An axis-aligned quad (two triangles) at depth z facing +z, one colour. */
fg_mesh *fg_test_mesh_quad(float x0, float y0, float x1, float y1, float z, const float rgb[3]);
void fg_test_mesh_free(fg_mesh *m);

/* A vertex-space shape that opens the mouth of a head mesh: the jaw turns
 * down by `angle_deg` about a pivot behind and above the mouth, carrying the
 * lower lip side (lip_side 2), the lower teeth and the chin; the upper lip
 * side (lip_side 1) stays; skin between blends smoothly.  Needs parts,
 * lip_side and the lip feature points.  shape = V × 3 (caller's). */
void fg_test_jaw_shape(const fg_mesh *m, float angle_deg, float *shape);
#endif
