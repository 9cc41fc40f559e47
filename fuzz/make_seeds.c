/* Writes small seed images for the PNG and EXR fuzz targets with coil's own
 * writers: fuzz_make_seeds OUTDIR writes OUTDIR/png/... and OUTDIR/exr/...
 * (the directories must exist). Every channel layout and bit depth the
 * sinks produce, at sizes of a few pixels. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image/image.h"

static int write_seed(const char *dir, const char *name, coil_display_format format, unsigned channels, int bits,
                      int zfile, int w, int h)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    coil_display d;
    memset(&d, 0, sizeof d);
    d.path = path;
    d.format = format;
    d.channels = channels;
    d.bits = bits;
    d.zfile = zfile;
    if (zfile) {
        /* an orthographic camera over the unit square, as the renderer stores it */
        for (int i = 0; i < 16; i++) d.shadow_camera[i] = i % 5 == 0 ? 1.0f : 0.0f;
        float rest[] = {0.0f, 1.0f, (float)w * 0.5f, (float)w * 0.5f, (float)h * -0.5f, (float)h * 0.5f,
                        (float)w, (float)h, 1e-4f, 1e30f};
        memcpy(d.shadow_camera + 16, rest, sizeof rest);
        d.shadow_camera_count = 26;
    }
    float *rgba = malloc((size_t)w * (size_t)h * 4 * sizeof(float));
    float *z = malloc((size_t)w * (size_t)h * sizeof(float));
    if (!rgba || !z) return 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = rgba + ((size_t)y * (size_t)w + (size_t)x) * 4;
            float a = (float)(x + y) / (float)(w + h);
            p[0] = a * (float)x / (float)w;
            p[1] = a * (float)y / (float)h;
            p[2] = a * 0.5f;
            p[3] = a;
            z[y * w + x] = x == 0 ? 1e30f : 1.0f + (float)y;
        }
    coil_context *ctx = coil_context_new();
    coil_image_sink *sink = NULL;
    int ok = ctx && coil_sink_open(ctx, &d, w, h, &sink) == COIL_OK;
    if (ok) {
        ok = coil_sink_write_rows(ctx, sink, h, rgba, z) == COIL_OK;
        if (ok) ok = coil_sink_finish(ctx, sink) == COIL_OK;
        else coil_sink_abort(sink);
    }
    if (!ok) fprintf(stderr, "%s\n", ctx ? coil_context_error(ctx) : "out of memory");
    coil_context_free(ctx);
    free(rgba);
    free(z);
    return ok;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fuzz_make_seeds OUTDIR\n");
        return 2;
    }
    char png[4096], exr[4096];
    snprintf(png, sizeof png, "%s/png", argv[1]);
    snprintf(exr, sizeof exr, "%s/exr", argv[1]);
    int ok = 1;
    ok &= write_seed(png, "rgb8.png", COIL_DISPLAY_PNG, COIL_CHANNEL_RGB, 8, 0, 5, 3);
    ok &= write_seed(png, "rgba8.png", COIL_DISPLAY_PNG, COIL_CHANNEL_RGB | COIL_CHANNEL_A, 8, 0, 4, 4);
    ok &= write_seed(png, "rgb16.png", COIL_DISPLAY_PNG, COIL_CHANNEL_RGB, 16, 0, 3, 5);
    ok &= write_seed(png, "a16.png", COIL_DISPLAY_PNG, COIL_CHANNEL_A, 16, 0, 2, 2);
    ok &= write_seed(png, "tall.png", COIL_DISPLAY_PNG, COIL_CHANNEL_RGB | COIL_CHANNEL_A, 8, 0, 1, 40);
    ok &= write_seed(exr, "rgba.exr", COIL_DISPLAY_EXR, COIL_CHANNEL_RGB | COIL_CHANNEL_A, 0, 0, 4, 3);
    ok &= write_seed(exr, "rgbaz.exr", COIL_DISPLAY_EXR, COIL_CHANNEL_RGB | COIL_CHANNEL_A | COIL_CHANNEL_Z, 0, 0,
                     3, 20);
    ok &= write_seed(exr, "rgb.exr", COIL_DISPLAY_EXR, COIL_CHANNEL_RGB, 0, 0, 2, 2);
    ok &= write_seed(exr, "zfile.exr", COIL_DISPLAY_EXR, COIL_CHANNEL_Z, 0, 1, 4, 4);
    return ok ? 0 : 1;
}
