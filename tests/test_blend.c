/* LeBlanc pixel blending (Hider "blend"): exact coverage, the blend
 * formula and its order, depth against the background, and whole renders
 * against the REYES hider. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "hide/blend.h"
#include "scene/scene.h"

/* ---- coverage ------------------------------------------------------------ */

static void axis_aligned_segment_covers_its_area(void **state)
{
    (void)state;
    double cx, cy;
    /* 0.6 long, 0.2 wide, inside pixel (3, 5) */
    float x[4] = {3.2f, 3.8f, 3.8f, 3.2f}, y[4] = {5.3f, 5.3f, 5.5f, 5.5f};
    assert_near(coil_blend_pixel_coverage(x, y, 4, 3, 5, &cx, &cy), 0.12, 1e-6);
    assert_near(cx, 3.5, 1e-5);
    assert_near(cy, 5.4, 1e-5);
    /* the same ribbon from x = 3.5 to 4.5 puts half its length in each pixel */
    float x2[4] = {3.5f, 4.5f, 4.5f, 3.5f};
    assert_near(coil_blend_pixel_coverage(x2, y, 4, 3, 5, &cx, &cy), 0.1, 1e-6);
    assert_near(coil_blend_pixel_coverage(x2, y, 4, 4, 5, &cx, &cy), 0.1, 1e-6);
    assert_near(coil_blend_pixel_coverage(x2, y, 4, 4, 6, &cx, &cy), 0.0, 0.0);
}

static void diagonal_segment_covers_its_area(void **state)
{
    (void)state;
    /* A ribbon of width w along the pixel's diagonal, reaching past both
     * corners: the band |x - y| <= w / sqrt 2 of the unit square, whose area
     * is 1 - (1 - w / sqrt 2)^2. */
    const double w = 0.3, s = 0.5 * w / sqrt(2.0);
    float x[4] = {(float)(-1 + s), (float)(2 + s), (float)(2 - s), (float)(-1 - s)};
    float y[4] = {(float)(-1 - s), (float)(2 - s), (float)(2 + s), (float)(-1 + s)};
    double h = w / sqrt(2.0), cx, cy;
    assert_near(coil_blend_pixel_coverage(x, y, 4, 0, 0, &cx, &cy), 1.0 - (1.0 - h) * (1.0 - h), 1e-6);
    assert_near(cx, 0.5, 1e-5);
    assert_near(cy, 0.5, 1e-5);
    /* its neighbour across the corner (1, 0) sees only the band's tip */
    double tip = coil_blend_pixel_coverage(x, y, 4, 1, 0, &cx, &cy);
    assert_near(tip, 0.5 * h * h, 1e-6);
}

static void segment_narrower_than_a_pixel(void **state)
{
    (void)state;
    double cx, cy;
    /* 0.01 wide (a hair at a hundredth of a pixel), crossing the pixel */
    float x[4] = {-2.0f, 3.0f, 3.0f, -2.0f}, y[4] = {0.495f, 0.495f, 0.505f, 0.505f};
    assert_near(coil_blend_pixel_coverage(x, y, 4, 0, 0, &cx, &cy), 0.01, 1e-6);
    assert_near(cy, 0.5, 1e-5);
    /* and slanted: length in the pixel 1 / cos a, width 0.01 */
    float xs[4] = {0.0f, 1.0f, 1.0f, 0.0f}, ys[4] = {0.2f, 0.7f, 0.71f, 0.21f};
    assert_near(coil_blend_pixel_coverage(xs, ys, 4, 0, 0, &cx, &cy), 0.01, 1e-6);
}

/* ---- the blend formula ---------------------------------------------------- */

/* A one-quad curve grid: a ribbon from (xa, ya) to (xb, yb), `width` wide,
 * at depth z, flat colour c, opaque. */
static void ribbon(coil_grid *g, float xa, float ya, float xb, float yb, float width, float z, coil_color c)
{
    float dx = xb - xa, dy = yb - ya, len = sqrtf(dx * dx + dy * dy);
    float nx = -dy / len * 0.5f * width, ny = dx / len * 0.5f * width;
    g->nu = g->nv = 1;
    g->count = 4;
    float px[4] = {xa - nx, xa + nx, xb - nx, xb + nx}, py[4] = {ya - ny, ya + ny, yb - ny, yb + ny};
    for (int k = 0; k < 4; k++) {
        g->rx[k] = px[k];
        g->ry[k] = py[k];
        g->rz[k] = z;
        g->Ci[k] = c;
        g->Oi[k] = (coil_color){1, 1, 1};
    }
    g->v[0] = 0.0f; /* once a row, as a shaded ribbon has it */
    g->v[1] = 1.0f;
}

typedef struct fixture {
    coil_grid grid;
    coil_blend_buffer blend;
    float rgba[4 * 4 * 4], z[4 * 4];
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    assert_non_null(f);
    assert_int_equal(coil_grid_init(&f->grid, 64), 1);
    assert_int_equal(coil_blend_init(&f->blend, 4, 4, COIL_BLEND_ORDER_SEGMENT, 1 << 20), 1);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    coil_grid_free(&f->grid);
    coil_blend_free(&f->blend);
    free(f);
    return 0;
}

/* A blue opaque background over the 4x4 bucket, at infinity. */
static void background(fixture *f)
{
    for (int i = 0; i < 16; i++) {
        f->rgba[4 * i + 0] = 0.0f;
        f->rgba[4 * i + 1] = 0.0f;
        f->rgba[4 * i + 2] = 1.0f;
        f->rgba[4 * i + 3] = 1.0f;
        f->z[i] = INFINITY;
    }
}

static void add(fixture *f, float xa, float ya, float xb, float yb, float width, float z, coil_color c)
{
    ribbon(&f->grid, xa, ya, xb, yb, width, z, c);
    assert_int_equal(coil_blend_add_grid(&f->blend, &f->grid, 1, 0, 1e-3f, 1e6f), 1);
}

static void two_overlapping_segments_blend_back_to_front(void **state)
{
    fixture *f = *state;
    coil_blend_begin(&f->blend, 0, 0, 4, 4);
    background(f);
    /* Near green, vertical, 0.2 of pixel (1, 1); added first. */
    add(f, 1.5f, 0.5f, 1.5f, 2.5f, 0.2f, 1.0f, (coil_color){0, 1, 0});
    /* Far red, horizontal, half of pixel (1, 1). */
    add(f, 0.5f, 1.5f, 2.5f, 1.5f, 0.5f, 2.0f, (coil_color){1, 0, 0});
    coil_blend_resolve(&f->blend, NULL, f->rgba, f->z, 4);
    /* I1 = 0.5 B + 0.5 red; I2 = 0.8 I1 + 0.2 green */
    const float *p = f->rgba + 4 * (1 * 4 + 1);
    assert_near(p[0], 0.8 * 0.5, 1e-5);
    assert_near(p[1], 0.2, 1e-5);
    assert_near(p[2], 0.8 * 0.5, 1e-5);
    assert_near(p[3], 1.0, 1e-6);
    assert_near(f->z[1 * 4 + 1], 1.0, 1e-6);
    /* pixel (1, 0) has only green's upper end: 0.1 of it */
    p = f->rgba + 4 * (0 * 4 + 1);
    assert_near(p[1], 0.1, 1e-5);
    assert_near(p[2], 0.9, 1e-5);
    /* untouched pixels keep the background */
    assert_near(f->rgba[4 * 15 + 2], 1.0, 0.0);
    assert_true(f->z[15] == INFINITY);
}

/* Two segments in separate pixels, added in either order and blended in
 * either mode, give the same pixels. */
static void separate_segments_do_not_depend_on_order(void **state)
{
    fixture *f = *state;
    float first[64];
    for (int run = 0; run < 4; run++) {
        coil_blend_free(&f->blend);
        assert_int_equal(
            coil_blend_init(&f->blend, 4, 4, run & 2 ? COIL_BLEND_ORDER_PIXEL : COIL_BLEND_ORDER_SEGMENT, 1 << 20), 1);
        coil_blend_begin(&f->blend, 0, 0, 4, 4);
        background(f);
        for (int k = 0; k < 2; k++) {
            int which = (k + run) & 1;
            if (which) add(f, 0.2f, 0.5f, 1.8f, 0.7f, 0.3f, 5.0f, (coil_color){1, 0, 0});
            else add(f, 2.2f, 3.1f, 3.9f, 2.4f, 0.05f, 2.0f, (coil_color){0, 1, 0});
        }
        coil_blend_resolve(&f->blend, NULL, f->rgba, f->z, 4);
        if (run == 0) memcpy(first, f->rgba, sizeof first);
        else assert_memory_equal(first, f->rgba, sizeof first);
    }
}

/* Segment order blends a whole segment at its mean depth; pixel order
 * each pixel's part at its own depth. A long far-to-near red segment
 * crossing a short green one in the middle of its depth range: at the red
 * segment's near end, pixel order puts red in front of green. */
static void pixel_order_sorts_by_depth_in_the_pixel(void **state)
{
    fixture *f = *state;
    coil_grid *g = &f->grid;
    for (int mode = 0; mode < 2; mode++) {
        coil_blend_free(&f->blend);
        assert_int_equal(coil_blend_init(&f->blend, 4, 4, mode ? COIL_BLEND_ORDER_PIXEL : COIL_BLEND_ORDER_SEGMENT,
                                         1 << 20),
                         1);
        coil_blend_begin(&f->blend, 0, 0, 4, 4);
        background(f);
        /* red along row 0, depth 1 at x = 0 to 9 at x = 4: mean 5 */
        ribbon(g, 0.0f, 0.5f, 4.0f, 0.5f, 0.5f, 0.0f, (coil_color){1, 0, 0});
        g->rz[0] = g->rz[1] = 1.0f;
        g->rz[2] = g->rz[3] = 9.0f;
        assert_int_equal(coil_blend_add_grid(&f->blend, g, 1, 0, 1e-3f, 1e6f), 1);
        /* green crossing pixel (0, 0) at depth 4 */
        add(f, 0.5f, -0.5f, 0.5f, 1.5f, 0.5f, 4.0f, (coil_color){0, 1, 0});
        coil_blend_resolve(&f->blend, NULL, f->rgba, f->z, 4);
        const float *p = f->rgba;
        /* red's depth in pixel (0, 0) is 2, in front of green's 4 */
        if (mode) assert_true(p[0] > p[1]);  /* pixel order: red last, on top */
        else assert_true(p[1] > p[0]);       /* segment order: red (mean 5) first */
    }
}

/* ---- whole renders -------------------------------------------------------- */

static coil_image *render(const char *text, coil_hider hider, int threads)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "test.rib", NULL, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = threads;
    s.hider = hider;
    coil_image *img = NULL;
    s.image_out = &img;
    if (coil_render(ctx, scene, &s, NULL) != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
    return img;
}

static void assert_same_image(const coil_image *a, const coil_image *b)
{
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    size_t n = (size_t)a->width * (size_t)a->height;
    assert_memory_equal(a->rgba, b->rgba, n * 4 * sizeof(float));
    assert_memory_equal(a->z, b->z, n * sizeof(float));
}

/* 32x32 pixels, one to one with camera x, y in [0, 32] (y up). */
#define ORTHO "Format 32 32 1\nProjection \"orthographic\"\nScreenWindow 0 32 0 32\nPixelSamples 2 2\n"

static void blend_without_curves_is_the_reyes_image(void **state)
{
    (void)state;
    const char *scene = ORTHO "PixelFilter \"gaussian\" 2 2\nWorldBegin\nLightSource \"distantlight\" 1\n"
                              "Surface \"plastic\"\nTranslate 16 16 20\nSphere 9 -9 9 360\n"
                              "Translate 6 6 -5\nSphere 4 -4 4 360\nWorldEnd\n";
    coil_image *a = render(scene, COIL_HIDER_HIDDEN, 1), *b = render(scene, COIL_HIDER_BLEND, 1);
    assert_same_image(a, b);
    coil_image_free(a);
    coil_image_free(b);
}

static void curve_area_is_its_ribbon(void **state)
{
    (void)state;
    /* 12 pixels long, 0.3 wide, opaque, over nothing: alpha sums to 3.6. */
    coil_image *img = render(ORTHO "WorldBegin\nSurface \"constant\"\n"
                                   "Curves \"linear\" [2] \"nonperiodic\" \"P\" [10 8.3 5 22 8.3 5] "
                                   "\"constantwidth\" 0.3\nWorldEnd\n",
                             COIL_HIDER_BLEND, 1);
    double sum = 0;
    for (int i = 0; i < 32 * 32; i++) sum += img->rgba[4 * i + 3];
    assert_near(sum, 3.6, 1e-4);
    /* each pixel on its way holds 0.3: a line, not a staircase */
    int row = 32 - 9; /* camera y 8.3 is raster y 23.7 */
    for (int x = 11; x < 21; x++) assert_near(img->rgba[4 * (row * 32 + x) + 3], 0.3, 1e-5);
    coil_image_free(img);
    /* a cubic (Bezier) curve along a straight line, 12 long, 0.25 wide */
    img = render(ORTHO "WorldBegin\nSurface \"constant\"\nBasis \"bezier\" 3 \"bezier\" 3\n"
                       "Curves \"cubic\" [4] \"nonperiodic\" \"P\" [10 20.5 5 14 20.5 5 18 20.5 5 22 20.5 5] "
                       "\"constantwidth\" 0.25\nWorldEnd\n",
                 COIL_HIDER_BLEND, 1);
    sum = 0;
    for (int i = 0; i < 32 * 32; i++) sum += img->rgba[4 * i + 3];
    assert_near(sum, 3.0, 1e-3);
    coil_image_free(img);
}

static void hair_behind_an_opaque_surface_is_hidden(void **state)
{
    (void)state;
    const char *front = ORTHO "WorldBegin\nSurface \"constant\"\nColor [0.2 0.5 0.3]\n"
                              "AttributeBegin\nTranslate 16 16 15\nSphere 12 -12 12 360\nAttributeEnd\n";
    char with[2048], without[2048];
    snprintf(without, sizeof without, "%sWorldEnd\n", front);
    snprintf(with, sizeof with,
             "%sColor [1 1 1]\nCurves \"cubic\" [4] \"nonperiodic\" \"P\" [10 12 30 14 20 30 18 12 30 22 20 30] "
             "\"constantwidth\" 0.4\nCurves \"linear\" [3] \"nonperiodic\" \"P\" [12 16 35 16 17 30 20 16 35] "
             "\"constantwidth\" 2\nWorldEnd\n",
             front);
    coil_image *a = render(without, COIL_HIDER_HIDDEN, 1), *b = render(with, COIL_HIDER_BLEND, 1);
    assert_same_image(a, b);
    coil_image_free(a);
    coil_image_free(b);
}

/* Many crossing curves over a sphere, small buckets: one and two threads. */
static void same_image_on_one_and_two_threads(void **state)
{
    (void)state;
    char text[16384];
    int n = snprintf(text, sizeof text,
                     "Format 48 40 1\nProjection \"perspective\" \"fov\" 40\nOption \"limits\" \"bucketsize\" [8 8]\n"
                     "PixelSamples 2 2\nWorldBegin\nLightSource \"distantlight\" 1\nSurface \"plastic\"\n"
                     "AttributeBegin\nTranslate 0 0 6\nSphere 1.5 -1.5 1.5 360\nAttributeEnd\n"
                     "Surface \"hair\"\nColor [0.3 0.2 0.1]\n");
    for (int k = 0; k < 40; k++) {
        float a = (float)k * 0.157f, r = 2.2f;
        n += snprintf(text + n, sizeof text - (size_t)n,
                      "Curves \"linear\" [3] \"nonperiodic\" \"P\" [%g %g %g %g %g %g %g %g %g] "
                      "\"width\" [0.02 0.01 0.004]\n",
                      r * cosf(a), r * sinf(a), 5.0f + (float)(k % 5) * 0.5f, 0.3f * cosf(a * 3.0f), 0.3f * sinf(a),
                      6.5f - (float)(k % 3), -r * cosf(a + 0.5f), -r * sinf(a + 0.5f), 5.5f);
    }
    snprintf(text + n, sizeof text - (size_t)n, "WorldEnd\n");
    coil_image *a = render(text, COIL_HIDER_BLEND, 1), *b = render(text, COIL_HIDER_BLEND, 2);
    assert_same_image(a, b);
    /* and the hair is there: it darkens some pixels the sphere alone leaves bright */
    coil_image *c = render(text, COIL_HIDER_HIDDEN, 1);
    double diff = 0;
    for (int i = 0; i < 48 * 40 * 4; i++) diff += fabs((double)a->rgba[i] - (double)c->rgba[i]);
    assert_true(diff > 1.0);
    coil_image_free(a);
    coil_image_free(b);
    coil_image_free(c);
}

/* A bucket's fragments are bounded by the memory limit: past it the render
 * stops with a message, rather than growing without end. */
static void bucket_fragments_are_bounded(void **state)
{
    (void)state;
    static char text[65536];
    int n = snprintf(text, sizeof text, ORTHO "WorldBegin\nSurface \"constant\"\n");
    for (int k = 0; k < 200; k++)
        n += snprintf(text + n, sizeof text - (size_t)n,
                      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 %g 10 32 %g 10] \"constantwidth\" 30\n",
                      16.0f + 0.01f * (float)k, 16.0f - 0.01f * (float)k);
    snprintf(text + n, sizeof text - (size_t)n, "WorldEnd\n");
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "test.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_context_set_memory_limit(ctx, 2u << 20);
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 1;
    s.hider = COIL_HIDER_BLEND;
    coil_image *img = NULL;
    s.image_out = &img;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_ERROR_RENDER);
    assert_non_null(strstr(coil_context_error(ctx), "bucketsize"));
    assert_null(img);
    /* the same scene within the default limit renders */
    coil_context_set_memory_limit(ctx, (size_t)1 << 30);
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* ---- the Hider request ------------------------------------------------- */

static coil_scene *load(coil_context *ctx, const char *text)
{
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "test.rib", NULL, &scene) != COIL_OK) return NULL;
    return scene;
}

static void hider_request_sets_the_hider_and_order(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene = load(ctx, "Hider \"blend\" \"order\" \"pixel\"\nWorldBegin\nWorldEnd\n");
    assert_non_null(scene);
    assert_int_equal(scene->options.hider, COIL_HIDER_BLEND);
    assert_int_equal(scene->options.blend_order_pixel, 1);
    coil_scene_free(scene);
    scene = load(ctx, "Hider \"blend\"\nWorldBegin\nWorldEnd\n");
    assert_non_null(scene);
    assert_int_equal(scene->options.hider, COIL_HIDER_BLEND);
    assert_int_equal(scene->options.blend_order_pixel, 0);
    coil_scene_free(scene);
    scene = load(ctx, "Hider \"hidden\"\nWorldBegin\nWorldEnd\n");
    assert_non_null(scene);
    assert_int_equal(scene->options.hider, COIL_HIDER_HIDDEN);
    coil_scene_free(scene);
    assert_null(load(ctx, "Format 8 8 1\nHider \"blend\" \"order\" \"zigzag\"\nWorldBegin\nWorldEnd\n"));
    assert_non_null(strstr(coil_context_error(ctx), "test.rib:2:"));
    assert_non_null(strstr(coil_context_error(ctx), "\"segment\" or \"pixel\""));
    coil_context_free(ctx);
}

/* The scene's Hider "blend" is what --hider blend does; --hider hidden
 * overrides it. */
static void settings_override_the_scene_hider(void **state)
{
    (void)state;
    const char *body = "WorldBegin\nSurface \"constant\"\nCurves \"linear\" [3] \"nonperiodic\" \"P\" "
                       "[4 4 5 16 20 5 28 6 5] \"constantwidth\" 0.35\nWorldEnd\n";
    char plain[1024], blend[1024];
    snprintf(plain, sizeof plain, ORTHO "%s", body);
    snprintf(blend, sizeof blend, ORTHO "Hider \"blend\"\n%s", body);
    coil_image *a = render(blend, COIL_HIDER_DEFAULT, 1), *b = render(plain, COIL_HIDER_BLEND, 1);
    assert_same_image(a, b);
    coil_image *c = render(blend, COIL_HIDER_HIDDEN, 1), *d = render(plain, COIL_HIDER_DEFAULT, 1);
    assert_same_image(c, d);
    assert_true(memcmp(a->rgba, c->rgba, 32 * 32 * 4 * sizeof(float)) != 0);
    coil_image_free(a);
    coil_image_free(b);
    coil_image_free(c);
    coil_image_free(d);
}

/* A curve of four segments diced in four rows inside one pixel: each
 * quad is its own segment, so the pixel gets four fragments. v is once a
 * row (0, 1/4, ... 1), as the shaded centre line leaves it; the entries
 * after it hold a two-column layout's values, which an index at 2j would
 * read (it grouped the quads as segments 1, 3, 3, 3: two fragments). */
static void quads_group_by_their_rows_segments(void **state)
{
    fixture *f = *state;
    coil_grid *g = &f->grid;
    g->nu = 1;
    g->nv = 4;
    g->count = 10;
    for (int j = 0; j <= 4; j++)
        for (int i = 0; i < 2; i++) {
            int k = 2 * j + i;
            g->rx[k] = 0.1f + 0.2f * (float)j;
            g->ry[k] = i ? 0.55f : 0.45f;
            g->rz[k] = 2.0f;
            g->Ci[k] = (coil_color){1, 0, 0};
            g->Oi[k] = (coil_color){1, 1, 1};
        }
    for (int k = 0; k < 10; k++) g->v[k] = k <= 4 ? 0.25f * (float)k : 0.25f * (float)(k / 2);
    coil_blend_begin(&f->blend, 0, 0, 4, 4);
    assert_int_equal(coil_blend_add_grid(&f->blend, g, 4, 0, 1e-3f, 1e6f), 1);
    assert_int_equal(f->blend.nfrags, 4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(axis_aligned_segment_covers_its_area),
        cmocka_unit_test(diagonal_segment_covers_its_area),
        cmocka_unit_test(segment_narrower_than_a_pixel),
        cmocka_unit_test_setup_teardown(two_overlapping_segments_blend_back_to_front, setup, teardown),
        cmocka_unit_test_setup_teardown(separate_segments_do_not_depend_on_order, setup, teardown),
        cmocka_unit_test_setup_teardown(pixel_order_sorts_by_depth_in_the_pixel, setup, teardown),
        cmocka_unit_test_setup_teardown(quads_group_by_their_rows_segments, setup, teardown),
        cmocka_unit_test(blend_without_curves_is_the_reyes_image),
        cmocka_unit_test(curve_area_is_its_ribbon),
        cmocka_unit_test(hair_behind_an_opaque_surface_is_hidden),
        cmocka_unit_test(same_image_on_one_and_two_threads),
        cmocka_unit_test(bucket_fragments_are_bounded),
        cmocka_unit_test(hider_request_sets_the_hider_and_order),
        cmocka_unit_test(settings_override_the_scene_hider),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
