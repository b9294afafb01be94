/* fg_raster — the software renderer of facegraph (no GPU needed).
 *
 * A single-threaded triangle rasterizer with a depth buffer, a perspective
 * camera, per-vertex (Gouraud) lighting recomputed from the deformed
 * positions every frame (key + fill light, a little specular), the mesh's
 * vertex colours, a dark mouth interior, a vertical-gradient background and
 * 2×2 supersampled edges.  Pixels depend only on the inputs: the same mesh,
 * positions, camera and options give the same bytes on every run.
 *
 * Typical use:
 *     fg_raster *r = fg_raster_create(1280, 720, NULL, err, sizeof err);
 *     fg_raster_set_mesh(r, mesh);
 *     fg_camera cam = fg_camera_default();         // front view, auto framed
 *     for each frame f:
 *         fg_raster_eval_motion(motion, mesh->positions, V, f, pos, err, n);
 *         fg_raster_draw(r, pos, &cam, rgb);       // rgb: w×h×3 bytes
 *     fg_raster_destroy(r);
 *
 * Coordinates: model space of the mesh (+y up, the face looks toward +z,
 * +x is the subject's left).  Errors: functions return FG_OK or a negative
 * FG_E* code (NULL for a constructor); one that has a renderer leaves its
 * message in fg_raster_error(r), the others write one line into the
 * caller's err (err_len bytes).
 */
#ifndef FG_RASTER_H
#define FG_RASTER_H

#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

/* A buffer this long holds any message of this library. */
#define FG_RASTER_ERR_LEN 256
/* Largest image side accepted (keeps every fixed-point product in range). */
#define FG_RASTER_MAX_SIDE 8192

typedef struct fg_raster fg_raster;

/* The camera orbits `target` at `distance`.  yaw_deg turns it about +y
 * (positive: toward the subject's left, +x), pitch_deg raises it (positive:
 * from above, looking down).  yaw = pitch = 0 is the front view. */
typedef struct fg_camera {
    float yaw_deg, pitch_deg;
    float distance;  /* model units from target; <= 0: auto (frame the head) */
    float fov_deg;   /* vertical field of view; <= 0: 25 degrees             */
    float target[3]; /* looked-at point, used when auto_frame is 0           */
    int auto_frame;  /* 1: target = centre of the mesh's rest bounds         */
} fg_camera;

/* Front view, auto-framed, 25° field of view. */
fg_camera fg_camera_default(void);

typedef struct fg_raster_opts {
    /* Background: a vertical gradient from top to bottom, sRGB in [0,1]
     * (set both equal for a solid colour). */
    float background_top[3];
    float background_bottom[3];
    /* Samples per pixel side: 1 = no anti-aliasing, 2 = 2×2 supersampling. */
    int antialias;
    /* Light directions in camera space (x right, y up, +z toward the viewer),
     * pointing from the surface toward the light; need not be unit. */
    float key_dir[3];
    float fill_dir[3];
    float key_intensity, fill_intensity, ambient; /* linear multipliers */
    float specular;                               /* strength of the key light's highlight on skin  */
    float shininess;                              /* Blinn-Phong exponent                           */
} fg_raster_opts;

/* The defaults: dark blue-grey gradient, 2×2 supersampling, key light from
 * the upper left of the camera, fill from the right. */
void fg_raster_opts_default(fg_raster_opts *o);

/* A renderer for width × height images (1..FG_RASTER_MAX_SIDE each).
 * opts NULL = defaults.  Returns NULL and writes err (if non-NULL) on bad
 * sizes, bad options or no memory.  Memory is allocated here and in
 * fg_raster_set_mesh; drawing allocates only when a frame's triangles need
 * more tile entries than any frame before (very large triangles). */
fg_raster *fg_raster_create(int width, int height, const fg_raster_opts *opts, char *err, size_t err_len);
void fg_raster_destroy(fg_raster *r); /* NULL ok */

/* The message of the last failed call ("" if none). */
const char *fg_raster_error(const fg_raster *r);

int fg_raster_width(const fg_raster *r);
int fg_raster_height(const fg_raster *r);

/* Copies what drawing needs from the mesh: triangles (checked: indices in
 * range), parts, linear vertex colours (or per-part defaults when the mesh
 * has none), and the rest positions (for auto framing).  Normals are not
 * taken from the mesh: they are recomputed from the positions every frame.
 * Returns FG_EINVAL for an empty or inconsistent mesh, FG_ENOMEM. */
int fg_raster_set_mesh(fg_raster *r, const fg_mesh *mesh);

/* Replace the albedo (linear RGB in [0,1], V × 3) — e.g. region weights
 * painted as colours; NULL restores the mesh's own colours. */
int fg_raster_set_albedo(fg_raster *r, const float *colors);

/* Fill cam->target and cam->distance so the mesh's rest bounds fill the
 * frame (front view of a head: about 85% of the image height).  Keeps
 * yaw, pitch and fov; sets auto_frame to 0. */
int fg_raster_frame_camera(const fg_raster *r, fg_camera *cam);

/* Render one frame: positions = V × 3 deformed vertex positions (model
 * units), rgb_out = width × height × 3 bytes, row-major, top row first.
 * Errors: non-finite positions (names the vertex), a camera inside or too
 * close to the mesh, a bad camera (non-finite values, fov outside (0,170)). */
int fg_raster_draw(fg_raster *r, const float *positions, const fg_camera *cam, uint8_t *rgb_out);

/* Where the last fg_raster_draw spent its time (seconds, monotonic clock),
 * for benchmarks and profiling; the sum is the whole call. */
typedef struct fg_raster_timing {
    double transform; /* checks and camera-space positions           */
    double normals;   /* smooth normals from the deformed positions  */
    double shade;     /* per-vertex lighting and projection          */
    double bin;       /* triangles sorted into screen tiles          */
    double raster;    /* per tile: background and triangles into samples */
    double resolve;   /* per tile: samples -> output pixels          */
} fg_raster_timing;
void fg_raster_last_timing(const fg_raster *r, fg_raster_timing *t);

/* Vertex positions of a vertex-space motion at one frame:
 *     out = base + sum_j weights[frame][j] * shapes[j]
 * Checks the motion's space, dimension (3 × vertex_count) and frame range;
 * motion NULL copies base.  err may be NULL. */
int fg_raster_eval_motion(const fg_motion *motion, const float *base, size_t vertex_count, size_t frame, float *out,
                          char *err, size_t err_len);

/* Colours for a region-weight field (vertices × regions): each region gets a
 * fixed palette colour and a vertex the weighted mix, so joints show as
 * blends.  out = count × 3 linear RGB.  Returns FG_EINVAL on a bad field. */
int fg_raster_paint_field(const fg_field *field, size_t vertex_count, float *out, char *err, size_t err_len);
/* The palette colour of region i (linear RGB), cycling after 8. */
void fg_raster_palette(size_t i, float rgb[3]);

/* Write an 8-bit RGB PNG to the open descriptor fd (not closed); every
 * write is checked (a full disk is FG_EIO).  `name` is for messages. */
int fg_raster_write_png_fd(int fd, const char *name, int width, int height, const uint8_t *rgb, char *err,
                           size_t err_len);
/* Write an 8-bit RGB PNG to `path` exactly (callers that need atomicity pass
 * the temporary path of host->output_begin, or use the _atomic variant). */
int fg_raster_write_png(const char *path, int width, int height, const uint8_t *rgb, char *err, size_t err_len);
/* Write through a new temporary file beside path, renamed into place
 * (fg_files_begin); no partial file is left. */
int fg_raster_write_png_atomic(const char *path, int width, int height, const uint8_t *rgb, char *err, size_t err_len);

#endif
