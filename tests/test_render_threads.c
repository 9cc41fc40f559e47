/* What the render's threads share out must not change the result: the
 * image and its PNG file are the same for any thread count, and the PNG
 * writer's samples (one dither hash a pixel) equal Quantize as RISpec
 * defines it, channel by channel. */
#include "test_common.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "image/image.h"
#include "image/pixels.h"
#include "render/buckets.h"
#include "reyes/camera.h"
#include "reyes/dice.h"
#include "util/random.h"
#include "ctx_fixture.h"
#include "test_dir.h"

/* A hairstyle-like scene: n linear curves of 6 vertices over a small
 * frame, with `depths` > 0 each at one of that many depths (some share
 * one) in front of and behind z = 0, else all starting at z = 0. */
static char *curves_scene_at(int n, int bucket, int depths)
{
    size_t cap = (size_t)n * 6 * 3 * 16 + 4096;
    char *text = malloc(cap);
    assert_non_null(text);
    size_t len = (size_t)snprintf(text, cap,
                                  "Format 96 64 1\nPixelSamples 2 2\nOption \"limits\" \"bucketsize\" [%d %d]\n"
                                  "Projection \"perspective\" \"fov\" 40\nTranslate 0 0 3\nWorldBegin\n"
                                  "LightSource \"distantlight\" 1 \"intensity\" 1\nSurface \"plastic\"\n"
                                  "Curves \"linear\" [",
                                  bucket, bucket);
    for (int i = 0; i < n; i++) len += (size_t)snprintf(text + len, cap - len, "6 ");
    len += (size_t)snprintf(text + len, cap - len, "] \"nonperiodic\" \"P\" [");
    for (int i = 0; i < n; i++) {
        float x = -1.0f + 2.0f * coil_random4(3, 1, (uint64_t)i, 0, 0), y = -0.7f + 1.4f * coil_random4(3, 1, (uint64_t)i, 0, 1);
        float z = depths > 0 ? 0.002f * (float)(i % depths) - 0.4f : 0.0f;
        for (int k = 0; k < 6; k++)
            len += (size_t)snprintf(text + len, cap - len, "%.4f %.4f %.4f ", (double)(x + 0.03f * (float)k),
                                    (double)(y - 0.05f * (float)k), (double)(z + 0.1f * (float)k));
    }
    snprintf(text + len, cap - len, "] \"constantwidth\" 0.01\nWorldEnd\n");
    return text;
}

static char *curves_scene(int n, int bucket) { return curves_scene_at(n, bucket, 0); }

static coil_scene *load(coil_context *ctx, const char *text)
{
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "threads.rib", NULL, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    return scene;
}

static unsigned char *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *bytes = malloc((size_t)n);
    assert_non_null(bytes);
    assert_int_equal(fread(bytes, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return bytes;
}

/* Many small buckets, more threads than a row has buckets: every worker sets
 * up its own buffers and strips reach the writer in order; the image and the
 * file are those of one thread. */
static void image_and_file_do_not_depend_on_threads(void **state)
{
    test_dir *dir = *state;
    char *text = curves_scene(400, 8);
    int threads[3] = {1, 3, 9};
    coil_image *img[3] = {NULL, NULL, NULL};
    unsigned char *file[3];
    size_t size[3];
    for (int k = 0; k < 3; k++) {
        coil_context *ctx = coil_context_new();
        coil_scene *scene = load(ctx, text);
        char path[512];
        char name[32];
        snprintf(name, sizeof name, "t%d.png", threads[k]);
        dir_file(dir, name, path, sizeof path);
        coil_render_settings s;
        coil_render_settings_init(&s);
        s.threads = threads[k];
        s.output = path;
        s.image_out = &img[k];
        coil_render_stats st;
        if (coil_render(ctx, scene, &s, &st) != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
        assert_int_equal(st.threads, threads[k]);
        file[k] = read_file(path, &size[k]);
        coil_scene_free(scene);
        coil_context_free(ctx);
    }
    assert_int_equal(count_entries(dir, NULL, 0), 3); /* no temporary file left */
    double alpha = 0;
    for (int i = 0; i < 96 * 64; i++) alpha += img[0]->rgba[4 * i + 3];
    assert_true(alpha > 200.0); /* the curves cover part of the frame */
    for (int k = 1; k < 3; k++) {
        assert_memory_equal(img[k]->rgba, img[0]->rgba, (size_t)96 * 64 * 4 * sizeof(float));
        assert_int_equal(size[k], size[0]);
        assert_memory_equal(file[k], file[0], size[0]);
    }
    for (int k = 0; k < 3; k++) {
        coil_image_free(img[k]);
        free(file[k]);
    }
    free(text);
}

/* RISpec's Quantize with the dither drawn for (pixel, channel) from coil's
 * own stream ("DITH", image/pixels.c), written out here independently. */
static unsigned quantize_by_hand(float x, int px, int py, int channel, uint64_t seed)
{
    double u = (double)coil_random4(seed, 0x44495448ull, (uint64_t)px, (uint64_t)py, (unsigned)channel);
    double q = floor(255.0 * (double)x + 0.5 * (2.0 * u - 1.0) + 0.5);
    return q < 0.0 ? 0u : q > 255.0 ? 255u : (unsigned)q;
}

typedef struct raw_png {
    png_structp png;
    png_infop info;
    FILE *f;
} raw_png;

/* The file's samples as stored: no libpng transformation. */
static unsigned char *read_raw_samples(const char *path, int width, int height)
{
    raw_png r = {0};
    r.f = fopen(path, "rb");
    assert_non_null(r.f);
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    r.info = png_create_info_struct(r.png);
    unsigned char *samples = malloc((size_t)width * (size_t)height * 4);
    assert_non_null(samples);
    if (setjmp(png_jmpbuf(r.png))) fail_msg("%s: libpng could not read it", path);
    png_init_io(r.png, r.f);
    png_read_info(r.png, r.info);
    assert_int_equal(png_get_image_width(r.png, r.info), (png_uint_32)width);
    assert_int_equal(png_get_bit_depth(r.png, r.info), 8);
    assert_int_equal(png_get_color_type(r.png, r.info), PNG_COLOR_TYPE_RGB_ALPHA);
    for (int y = 0; y < height; y++) png_read_row(r.png, samples + (size_t)y * (size_t)width * 4, NULL);
    png_destroy_read_struct(&r.png, &r.info, NULL);
    fclose(r.f);
    return samples;
}

static void png_samples_are_quantize_of_each_channel(void **state)
{
    test_dir *dir = *state;
    char path[512];
    dir_file(dir, "dither.png", path, sizeof path);
    int width = 29, height = 7;
    uint64_t seed = 12345;
    float *rgba = malloc((size_t)width * (size_t)height * 4 * sizeof(float));
    assert_non_null(rgba);
    for (int i = 0; i < width * height; i++)
        for (int c = 0; c < 4; c++)
            rgba[4 * i + c] = c == 3 ? 1.0f : coil_random4(9, 2, (uint64_t)i, 0, (unsigned)c); /* opaque: colour as it is */
    coil_display display = {.path = path, .format = COIL_DISPLAY_PNG, .channels = COIL_CHANNEL_RGB | COIL_CHANNEL_A,
                            .bits = 8,
                            .values = {.given = 1, .gain = 1.0f, .gamma = 1.0f, .transfer = COIL_TRANSFER_LINEAR,
                                       .one = 255.0f, .qmax = 255.0f, .dither = 0.5f, .seed = seed}};
    coil_image_sink *sink = open_sink(&display, width, height);
    assert_non_null(sink);
    /* in two calls, as strips arrive: the dither's row numbers run on */
    assert_int_equal(coil_sink_write_rows(test_ctx(), sink, 3, rgba, NULL), COIL_OK);
    assert_int_equal(coil_sink_write_rows(test_ctx(), sink, height - 3, rgba + (size_t)3 * width * 4, NULL), COIL_OK);
    assert_int_equal(coil_sink_finish(test_ctx(), sink), COIL_OK);
    unsigned char *samples = read_raw_samples(path, width, height);
    int dithered = 0;
    for (int y = 0; y < height; y++)
        for (int x = 0; x < width; x++)
            for (int c = 0; c < 4; c++) {
                size_t i = ((size_t)y * (size_t)width + (size_t)x) * 4 + (size_t)c;
                unsigned want = quantize_by_hand(rgba[i], x, y, c, seed);
                if (samples[i] != want) fail_msg("pixel %d,%d channel %d: %u, want %u", x, y, c, samples[i], want);
                dithered += want != (unsigned)floor(255.0 * (double)rgba[i] + 0.5);
            }
    assert_true(dithered > 50); /* the dither moved many samples */
    free(samples);
    free(rgba);
}

/* The writer's floor without libm is floor: halves, negatives, the edges
 * of exact integers, infinities and NaN. */
static void pixel_floor_is_floor(void **state)
{
    (void)state;
    const double edge = 4503599627370496.0; /* 2^52 */
    const double cases[] = {0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 254.5, 255.49999999, -1e-300, 1e-300,
                            65535.5, -65535.5, edge - 0.5, -(edge - 0.5), edge, -edge, 2.0 * edge + 2.0,
                            1e300, -1e300, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double f = coil_pixel_floor(cases[i]);
        if (!(f == floor(cases[i]))) fail_msg("floor(%.17g): %.17g, want %.17g", cases[i], f, floor(cases[i]));
    }
    for (int i = 0; i < 100000; i++) {
        double y = ((double)coil_random4(4, 5, (uint64_t)i, 0, 0) - 0.5) * 140000.0;
        assert_true(coil_pixel_floor(y) == floor(y));
    }
    assert_true(isnan(coil_pixel_floor(NAN)));
}

/* Two builds' lists are the same: the grid, every bucket's patches in
 * order, and the patches' kept bounds. */
static void assert_same_lists(const coil_buckets *a, const coil_buckets *b)
{
    assert_int_equal(b->npatches, a->npatches);
    assert_int_equal(b->count, a->count);
    assert_int_equal(b->bx, a->bx);
    assert_memory_equal(b->start, a->start, ((size_t)a->count + 1) * sizeof *a->start);
    assert_memory_equal(b->items, a->items, a->start[a->count] * sizeof *a->items);
    for (size_t i = 0; i < a->npatches; i++) {
        assert_int_equal(b->patches[i].has_bound, 1);
        assert_int_equal(b->patches[i].element, a->patches[i].element);
        assert_memory_equal(&b->patches[i].bound_lo, &a->patches[i].bound_lo, sizeof(coil_vec3));
        assert_memory_equal(&b->patches[i].bound_hi, &a->patches[i].bound_hi, sizeof(coil_vec3));
    }
}

/* The bucket lists' set-up shares its bounding out over the threads:
 * enough patches to share, and the lists, each bucket's order (nearest
 * first, then scene order) and the patches' kept bounds are the same as on
 * one thread. */
static void bucket_lists_do_not_depend_on_threads(void **state)
{
    (void)state;
    char *text = curves_scene_at(5000, 8, 401);
    coil_context *ctx = coil_context_new();
    coil_scene *scene = load(ctx, text);
    coil_camera cam;
    assert_int_equal(coil_camera_init(ctx, &cam, &scene->options, scene->options.crop), COIL_OK);
    coil_buckets one = {0}, three = {0};
    assert_int_equal(coil_buckets_build(ctx, scene, COIL_PRIMS_ALL, v3(0, 0, 0), 0, &cam, 8, 2, 2, 1, 1, &one), COIL_OK);
    assert_int_equal(coil_buckets_build(ctx, scene, COIL_PRIMS_ALL, v3(0, 0, 0), 0, &cam, 8, 2, 2, 1, 3, &three),
                     COIL_OK);
    assert_int_equal(one.npatches, 5000);
    assert_true(one.start[one.count] > 5000); /* curves reach several buckets */
    assert_same_lists(&one, &three);
    /* nearest first, then scene order, within each bucket */
    int reordered = 0;
    for (int b = 0; b < three.count; b++)
        for (size_t k = three.start[b] + 1; k < three.start[b + 1]; k++) {
            const coil_patch *p = &three.patches[three.items[k - 1]], *q = &three.patches[three.items[k]];
            float zp = coil_box_near_depth(&cam, p->bound_lo, p->bound_hi);
            float zq = coil_box_near_depth(&cam, q->bound_lo, q->bound_hi);
            assert_true(zp < zq || (zp == zq && three.items[k - 1] < three.items[k]));
            reordered |= three.items[k - 1] > three.items[k];
        }
    assert_true(reordered); /* depth, not scene order, decided somewhere */
    coil_buckets_free(&one);
    coil_buckets_free(&three);
    coil_scene_free(scene);
    coil_context_free(ctx);
    free(text);
}

/* A render builds each pass's lists in the memory of the last pass's:
 * lists built over bigger ones (more patches, finer buckets: nothing of
 * theirs may show) and over smaller ones (the arrays grow) are the lists
 * built afresh. */
static void bucket_lists_built_over_others_are_fresh(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    int sizes[3] = {3000, 200, 6000}, bucket[3] = {4, 16, 8};
    coil_scene *scene[3];
    coil_camera cam[3];
    for (int k = 0; k < 3; k++) {
        char *text = curves_scene_at(sizes[k], bucket[k], 97 + k);
        scene[k] = load(ctx, text);
        free(text);
        assert_int_equal(coil_camera_init(ctx, &cam[k], &scene[k]->options, scene[k]->options.crop), COIL_OK);
    }
    coil_buckets reused = {0};
    for (int k = 0; k < 3; k++) {
        coil_buckets fresh = {0};
        int b = bucket[k];
        assert_int_equal(coil_buckets_build(ctx, scene[k], COIL_PRIMS_ALL, v3(0, 0, 0), 0, &cam[k], b, 1, 1, 1, 2, &fresh),
                         COIL_OK);
        assert_int_equal(coil_buckets_build(ctx, scene[k], COIL_PRIMS_ALL, v3(0, 0, 0), 0, &cam[k], b, 1, 1, 1, 2, &reused),
                         COIL_OK);
        assert_int_equal(fresh.npatches, (size_t)sizes[k]);
        assert_same_lists(&fresh, &reused);
        coil_buckets_free(&fresh);
    }
    coil_buckets_free(&reused);
    for (int k = 0; k < 3; k++) coil_scene_free(scene[k]);
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(image_and_file_do_not_depend_on_threads, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(png_samples_are_quantize_of_each_channel, make_dir, remove_dir),
        cmocka_unit_test(bucket_lists_do_not_depend_on_threads),
        cmocka_unit_test(bucket_lists_built_over_others_are_fresh),
        cmocka_unit_test(pixel_floor_is_floor),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
