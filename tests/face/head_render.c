/* fg_head_render OUT.png [yaw pitch [detail [open_mm [zoom target_y [target_x]]]]]: render the default
 * head with the project's rasterizer, for looking at it.  open_mm > 0 moves
 * the lower lip/jaw region down to check the mouth opening. */
#include "fg_head.h"
#include "fg_raster.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <stb_image_write.h>

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s OUT.png [yaw pitch [detail [open_mm]]]\n", argv[0]);
        return 2;
    }
    float yaw = argc > 3 ? (float)atof(argv[2]) : 0, pitch = argc > 3 ? (float)atof(argv[3]) : 0;
    int detail = argc > 4 ? atoi(argv[4]) : FG_HEAD_DETAIL_DEFAULT;
    double open = argc > 5 ? atof(argv[5]) : 0;
    fg_head_mesh h;
    if (fg_head_build(detail, &h) != 0) {
        fprintf(stderr, "build failed\n");
        return 1;
    }
    fg_mesh m;
    memset(&m, 0, sizeof m);
    m.header.struct_size = sizeof m;
    m.header.type = FG_TYPE_MESH;
    m.header.version = 1;
    m.vertex_count = h.vertex_count;
    m.positions = h.positions;
    m.normals = h.normals;
    m.uvs = h.uvs;
    m.colors = h.colors;
    m.parts = h.parts;
    m.triangle_count = h.triangle_count;
    m.indices = h.indices;
    m.face_xy = h.face_xy;
    float *pos = malloc(h.vertex_count * 3 * sizeof(float));
    memcpy(pos, h.positions, h.vertex_count * 3 * sizeof(float));
    if (open > 0) {
        /* Crude jaw drop: lower-lip-side and chin vertices move down. */
        for (size_t v = 0; v < h.vertex_count; v++) {
            float *p = &pos[3 * v];
            int lower = h.lip_side[v] == 2 || (h.parts[v] != FG_PART_TEETH && h.lip_side[v] != 1 && p[1] < -43.0f &&
                                               p[2] > 0 && fabsf(p[0]) < 60);
            if (h.parts[v] == FG_PART_TEETH && p[1] < -46.5f) lower = 1;
            if (h.parts[v] == FG_PART_MOUTH_INSIDE && p[1] < -44) lower = 1;
            if (lower) {
                double fall = exp(-pow((p[1] + 43) / 60.0, 2)) * (1 - fabs(p[0]) / 70.0);
                if (h.lip_side[v] == 2 || h.parts[v] == FG_PART_TEETH || h.parts[v] == FG_PART_MOUTH_INSIDE) fall = 1;
                p[1] -= (float)(open * fall);
            }
        }
    }
    char err[FG_RASTER_ERR_LEN];
    int W = 800, H = 800;
    fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
    if (!r || fg_raster_set_mesh(r, &m) != FG_OK) {
        fprintf(stderr, "raster: %s\n", r ? fg_raster_error(r) : err);
        return 1;
    }
    fg_camera cam = fg_camera_default();
    cam.yaw_deg = yaw;
    cam.pitch_deg = pitch;
    fg_raster_frame_camera(r, &cam);
    if (argc > 7) { /* zoom and target height for close-ups */
        cam.distance /= (float)atof(argv[6]);
        cam.target[1] = (float)atof(argv[7]);
        cam.target[0] = argc > 8 ? (float)atof(argv[8]) : cam.target[0];
    }
    uint8_t *rgb = malloc((size_t)W * H * 3);
    if (fg_raster_draw(r, pos, &cam, rgb) != FG_OK) {
        fprintf(stderr, "draw: %s\n", fg_raster_error(r));
        return 1;
    }
    stbi_write_png(argv[1], W, H, 3, rgb, W * 3);
    printf("%zu vertices, %zu triangles\n", h.vertex_count, h.triangle_count);
    free(rgb);
    free(pos);
    fg_raster_destroy(r);
    fg_head_free(&h);
    return 0;
}
