/* coil-hairtex: writes a generated hair texture to a PNG or OpenEXR file, to
 * look at or to paint over (docs/hair-braids.md).
 *
 *   coil-hairtex OUT.png|OUT.exr strands|parting [params ...]
 *
 * The params are HairTexture's (docs/scene-format.md), written as in a
 * scene file, e.g.  coil-hairtex s.png strands '"strands" 120 "seed" 4'.
 * OUT gets RGBA (colour, opacity); a strand texture's height channel goes
 * to OUT with "-height" before the extension, as grey. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "image/image.h"
#include "scene/scene.h"

static int write_image(coil_context *ctx, const char *path, int width, int height, const float *rgba)
{
    size_t n = strlen(path);
    coil_display d;
    memset(&d, 0, sizeof d);
    d.path = path;
    d.format = n > 4 && strcmp(path + n - 4, ".exr") == 0 ? COIL_DISPLAY_EXR : COIL_DISPLAY_PNG;
    d.channels = COIL_CHANNEL_RGB | COIL_CHANNEL_A;
    d.bits = 8;
    coil_image_sink *sink = NULL;
    coil_status st = coil_sink_open(ctx, &d, width, height, &sink);
    if (st == COIL_OK) {
        st = coil_sink_write_rows(ctx, sink, height, rgba, NULL);
        if (st == COIL_OK) st = coil_sink_finish(ctx, sink);
        else coil_sink_abort(sink);
    }
    if (st != COIL_OK) fprintf(stderr, "coil-hairtex: %s: %s\n", path, coil_context_error(ctx));
    return st == COIL_OK;
}

int main(int argc, char **argv)
{
    if (argc < 3 || (strcmp(argv[2], "strands") != 0 && strcmp(argv[2], "parting") != 0)) {
        fprintf(stderr, "usage: coil-hairtex OUT.png|OUT.exr strands|parting [HairTexture params ...]\n");
        return 2;
    }
    size_t len = 256;
    for (int i = 3; i < argc; i++) len += strlen(argv[i]) + 1;
    char *text = malloc(len);
    if (!text) return 1;
    int off = snprintf(text, len, "WorldBegin\nHairTexture \"%s\" \"out\"", argv[2]);
    for (int i = 3; i < argc; i++) off += snprintf(text + off, len - (size_t)off, " %s", argv[i]);
    snprintf(text + off, len - (size_t)off, "\nWorldEnd\n");
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "coil-hairtex", NULL, &scene) != COIL_OK) {
        fprintf(stderr, "%s\n", coil_context_error(ctx));
        return 2;
    }
    free(text);
    const coil_texture *tex = NULL;
    if (coil_texture_open(ctx, "out", &tex) != COIL_OK) {
        fprintf(stderr, "coil-hairtex: %s\n", coil_context_error(ctx));
        return 1;
    }
    int w, h, channels;
    coil_texture_info(tex, &w, &h, &channels, NULL);
    /* Point lookups at texel centres read the finest level as it is. */
    size_t n = (size_t)w * (size_t)h;
    float *s = malloc(n * sizeof *s), *t = malloc(n * sizeof *t), *px = malloc(n * (size_t)channels * sizeof *px);
    float *rgba = malloc(n * 4 * sizeof *rgba);
    if (!s || !t || !px || !rgba) return 1;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            s[(size_t)y * w + x] = ((float)x + 0.5f) / (float)w;
            t[(size_t)y * w + x] = ((float)y + 0.5f) / (float)h;
        }
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    opt.channels = channels;
    coil_texture_lookup(tex, &opt, (int)n, s, t, NULL, NULL, NULL, NULL, px);
    for (size_t i = 0; i < n; i++) {
        float a = px[i * channels + 3];
        for (int c = 0; c < 3; c++) rgba[i * 4 + c] = px[i * channels + c] * a; /* the sinks take premultiplied */
        rgba[i * 4 + 3] = a;
    }
    int ok = write_image(ctx, argv[1], w, h, rgba);
    if (ok && channels > 4) {
        const char *dot = strrchr(argv[1], '.');
        size_t stem = dot ? (size_t)(dot - argv[1]) : strlen(argv[1]);
        char path[4096];
        snprintf(path, sizeof path, "%.*s-height%s", (int)stem, argv[1], dot ? dot : "");
        for (size_t i = 0; i < n; i++) {
            float v = px[i * channels + 4];
            rgba[i * 4] = rgba[i * 4 + 1] = rgba[i * 4 + 2] = v;
            rgba[i * 4 + 3] = 1.0f;
        }
        ok = write_image(ctx, path, w, h, rgba);
    }
    free(s), free(t), free(px), free(rgba);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return ok ? 0 : 1;
}
