/* Image files: writing the rendered image (PNG, OpenEXR) and reading images
 * back (for tests now, textures later).
 *
 * Writers are streaming sinks: the renderer hands them complete rows from top
 * to bottom, so a 4096x4096 render never holds the whole float image. Every
 * sink writes to a temporary file beside the target and renames it into place
 * in finish(); abort() removes the temporary file, so no half-written image
 * is ever left under the target's name. */
#ifndef COIL_IMAGE_IMAGE_H
#define COIL_IMAGE_IMAGE_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "image/display.h"

typedef struct coil_image_sink coil_image_sink;

/* Output file names (image/target.c). The format an extension names, in any
 * case (".png", ".exr"): 1 and *format set, or 0 for an unknown extension. */
int coil_display_format_for_path(const char *path, coil_display_format *format);

/* Where an output file name leads: symbolic links followed to the file they
 * name (path, malloc'ed); direct for a character device (written into, never
 * renamed onto); dev/ino of what is there now, if exists. Fails (COIL_ERROR_IO)
 * for a directory, FIFO, socket or block device, and when the directory the
 * temporary file goes in is missing or not writable. */
typedef struct coil_output_target {
    char *path;
    int direct, exists;
    uint64_t dev, ino;
} coil_output_target;
coil_status coil_output_resolve(coil_context *ctx, const char *path, coil_output_target *out);
void coil_output_target_free(coil_output_target *target);

/* Every function that can fail returns a coil_status with the message in
 * the context (core/error.h); sinks fail with COIL_ERROR_IO. */

/* Opens a sink for `display` (format, channels, bits) of width x height
 * pixels into *out (NULL on failure). */
coil_status coil_sink_open(coil_context *ctx, const coil_display *display, int width, int height,
                           coil_image_sink **out);
/* Appends nrows complete rows. rgba: nrows*width*4 floats, premultiplied,
 * linear; z: nrows*width floats (may be NULL if the display has no Z). */
coil_status coil_sink_write_rows(coil_context *ctx, coil_image_sink *sink, int nrows, const float *rgba,
                                 const float *z);
/* Writes the rest of the file, closes it and renames it into place. Must be
 * called after exactly `height` rows. Frees the sink, also on failure. */
coil_status coil_sink_finish(coil_context *ctx, coil_image_sink *sink);
/* Discards the temporary file and frees the sink. */
void coil_sink_abort(coil_image_sink *sink);

/* Reading whole images into a coil_image (rgba float, premultiplied; PNG is
 * decoded from sRGB to linear; z is NULL unless the EXR has a Z channel). */
coil_status coil_image_read_png(coil_context *ctx, const char *path, coil_image *out);
coil_status coil_image_read_exr(coil_context *ctx, const char *path, coil_image *out);

/* The EXR attribute holding a zfile's shadow camera (a float vector), and
 * reading such an attribute: up to max values into values, *count set. */
#define COIL_EXR_SHADOW_CAMERA "coilShadowCamera"
coil_status coil_image_read_exr_floats(coil_context *ctx, const char *path, const char *attribute, float *values,
                                       int max, int *count);

/* sRGB transfer, used by PNG write/read. */
float coil_linear_to_srgb(float v);
float coil_srgb_to_linear(float v);

#endif
