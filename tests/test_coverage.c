/* Geometry that must not vanish (issue: robustness, second round): drawn
 * coverage against the analytic coverage, within 2%, for pieces crossing
 * the eye plane, curves wider than their distance, tiny spheres and huge
 * shading rates; and zoom or shading-rate extremes that must finish with
 * bounded work (split counts, not wall-clock time) or be refused. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"

#define PI 3.14159265358979323846

static void silent(void *user, const char *message)
{
    (void)user;
    (void)message;
}

typedef struct render_result {
    coil_status status;
    coil_image *image;
    coil_render_stats stats;
    char error[512];
} render_result;

static render_result render_text(const char *text)
{
    render_result r;
    memset(&r, 0, sizeof r);
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    r.status = coil_scene_load_string(ctx, text, "coverage.rib", NULL, &scene);
    if (r.status == COIL_OK) {
        coil_render_settings s;
        coil_render_settings_init(&s);
        s.write_files = 0;
        s.threads = 2;
        s.image_out = &r.image;
        r.status = coil_render(ctx, scene, &s, &r.stats);
    }
    snprintf(r.error, sizeof r.error, "%s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
    return r;
}

static double alpha_sum(const coil_image *img)
{
    double a = 0;
    for (int i = 0; i < img->width * img->height; i++) a += img->rgba[4 * i + 3];
    return a;
}

/* Renders `text` and checks the drawn coverage (alpha summed) against
 * `expected` pixels within 2%; `what` names the case in the failure. */
static void expect_coverage(const char *text, double expected, const char *what)
{
    render_result r = render_text(text);
    if (r.status != COIL_OK) fail_msg("%s: %s", what, r.error);
    double drawn = alpha_sum(r.image);
    coil_image_free(r.image);
    if (fabs(drawn - expected) > 0.02 * expected)
        fail_msg("%s: %.3f pixels drawn, %.3f expected", what, drawn, expected);
}

/* Screen position of raster point (x, y) at z = 1 for a perspective camera
 * whose shorter side spans tan(fov/2) (RI spec's default screen window). */
typedef struct view {
    int xres, yres;
    double tan_half;
} view;

static void screen_point(const view *v, double x, double y, double *sx, double *sy)
{
    double aspect = (double)v->xres / v->yres;
    *sx = (2.0 * x / v->xres - 1.0) * aspect * v->tan_half;
    *sy = (1.0 - 2.0 * y / v->yres) * v->tan_half;
}

/* Pixels covered by the floor y = -1, |x| <= w, |z| <= w seen from the
 * eye: a ray through (sx, sy, 1) meets it at depth -1/sy. Evaluated on a
 * fine lattice of n x n points a pixel. */
static double floor_coverage(const view *v, double w, int n)
{
    long hits = 0;
    for (int j = 0; j < v->yres * n; j++)
        for (int i = 0; i < v->xres * n; i++) {
            double sx, sy;
            screen_point(v, (i + 0.5) / n, (j + 0.5) / n, &sx, &sy);
            if (sy >= 0.0) continue;
            double z = -1.0 / sy;
            if (z <= w && fabs(sx) * z <= w) hits++;
        }
    return (double)hits / ((double)n * n);
}

/* The floor reaches behind the camera; every piece in front of it must be
 * drawn however far the floor extends (a fixed eye-split limit dropped 94%
 * of a 2,000-unit floor). */
static void floor_behind_the_camera_is_drawn(void **state)
{
    (void)state;
    const double widths[] = {20.0, 2000.0, 200000.0};
    view v = {320, 240, tan(20.0 * PI / 180.0)};
    for (size_t k = 0; k < sizeof widths / sizeof widths[0]; k++) {
        double w = widths[k];
        char text[1024];
        snprintf(text, sizeof text,
                 "Format 320 240 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
                 "Projection \"perspective\" \"fov\" 40\nWorldBegin\nSurface \"constant\"\n"
                 "Polygon \"P\" [%g -1 %g  %g -1 %g  %g -1 %g  %g -1 %g]\nWorldEnd\n",
                 -w, -w, w, -w, w, w, -w, w);
        char what[64];
        snprintf(what, sizeof what, "floor %g wide", w);
        expect_coverage(text, floor_coverage(&v, w, 4), what);
    }
}

/* With Clipping, the part nearer than the near plane goes and the rest stays. */
static void floor_with_near_clipping_keeps_the_far_part(void **state)
{
    (void)state;
    view v = {320, 240, tan(20.0 * PI / 180.0)};
    render_result r = render_text("Format 320 240 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
                                  "Projection \"perspective\" \"fov\" 40\nClipping 0.5 10000\n"
                                  "WorldBegin\nSurface \"constant\"\n"
                                  "Polygon \"P\" [-2000 -1 -2000  2000 -1 -2000  2000 -1 2000  -2000 -1 2000]\n"
                                  "WorldEnd\n");
    if (r.status != COIL_OK) fail_msg("%s", r.error);
    /* everything visible is beyond z = 2.7 (the bottom row), so near 0.5 clips nothing */
    double expected = floor_coverage(&v, 2000.0, 4);
    assert_near(alpha_sum(r.image), expected, 0.02 * expected);
    coil_image_free(r.image);
}

/* A camera-facing curve from x = -1 to 1 at z = 5, as wide as it likes:
 * the ribbon spans the whole height of the frame once it is wider than
 * 2 * 5 * tan(20 degrees), and its columns are those with |x / z| <= 0.2. */
static void wide_curves_are_drawn(void **state)
{
    (void)state;
    view v = {320, 240, tan(20.0 * PI / 180.0)};
    double sx0, sy0, sx1, sy1;
    screen_point(&v, 0.0, 0.0, &sx0, &sy0);
    screen_point(&v, 320.0, 0.0, &sx1, &sy1);
    double columns = 320.0 * (0.4 / (sx1 - sx0));
    double expected = columns * 240.0;
    const double widths[] = {9.9, 10.1, 100.0, 1e6};
    for (size_t k = 0; k < sizeof widths / sizeof widths[0]; k++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "Format 320 240 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
                 "Projection \"perspective\" \"fov\" 40\nWorldBegin\nSurface \"constant\"\n"
                 "Translate 0 0 5\nCurves \"linear\" [2] \"nonperiodic\" \"P\" [-1 0 0  1 0 0] "
                 "\"constantwidth\" [%g]\nWorldEnd\n",
                 widths[k]);
        char what[64];
        snprintf(what, sizeof what, "curve %g wide", widths[k]);
        expect_coverage(text, expected, what);
    }
}

/* Disc of a sphere of radius r at distance d on the axis, in pixels. */
static double sphere_disc(const view *v, double r, double d)
{
    double pixels_per_unit = 0.5 * v->yres / v->tan_half;
    double radius = tan(asin(r / d)) * pixels_per_unit;
    return PI * radius * radius;
}

/* 48 spheres of radius 0.04 (0.87 pixels each) and 0.02 (0.22 pixels) at
 * z = 5, spread over the frame so their sub-pixel offsets vary: the total
 * drawn must be the total area. One sphere diced by its screen size alone
 * became a degenerate micropolygon from pole to pole. */
static void small_spheres_keep_their_area(void **state)
{
    (void)state;
    view v = {64, 48, tan(20.0 * PI / 180.0)};
    const double radii[] = {0.04, 0.02};
    for (size_t k = 0; k < 2; k++) {
        double r = radii[k];
        char text[16384];
        int n = snprintf(text, sizeof text,
                         "Format 64 48 1\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
                         "Projection \"perspective\" \"fov\" 40\nWorldBegin\nSurface \"constant\"\n");
        int count = 0;
        for (int j = 0; j < 6; j++)
            for (int i = 0; i < 8; i++) {
                /* on a plane z = 5; off-axis spheres' discs are slightly
                 * larger ellipses, so keep them near the centre */
                double x = -0.7 + 0.2 * i + 0.013 * j, y = -0.5 + 0.2 * j + 0.017 * i;
                n += snprintf(text + n, sizeof text - (size_t)n,
                              "TransformBegin\nTranslate %g %g 5\nSphere %g %g %g 360\nTransformEnd\n",
                              x, y, r, -r, r);
                count++;
            }
        snprintf(text + n, sizeof text - (size_t)n, "WorldEnd\n");
        /* each off-axis disc is stretched by 1/cos^3 of its angle: at most 0.2% here */
        char what[64];
        snprintf(what, sizeof what, "%d spheres of radius %g", count, r);
        expect_coverage(text, count * sphere_disc(&v, r, 5.0), what);
    }
}

/* ShadingRate 1000 on a sphere of about 140 pixels: micropolygons of 31
 * pixels a side still make a round silhouette. */
static void coarse_shading_rate_keeps_the_silhouette(void **state)
{
    (void)state;
    view v = {64, 48, tan(20.0 * PI / 180.0)};
    render_result r = render_text("Format 64 48 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
                                  "Projection \"perspective\" \"fov\" 40\nShadingRate 1000\n"
                                  "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                                  "Sphere 0.5 -0.5 0.5 360\nWorldEnd\n");
    if (r.status != COIL_OK) fail_msg("%s", r.error);
    double expected = sphere_disc(&v, 0.5, 5.0);
    assert_near(alpha_sum(r.image), expected, 0.02 * expected);
    coil_image_free(r.image);
}

/* A field of view too narrow for 32-bit positions is refused with a reason
 * (fov 1e-7 and 0.0001 never finished); a narrow but usable one renders. */
static void degenerate_cameras_are_refused(void **state)
{
    (void)state;
    const char *fovs[] = {"1e-7", "0.0001"};
    for (int k = 0; k < 2; k++) {
        char text[512];
        snprintf(text, sizeof text,
                 "Format 64 48 1\nProjection \"perspective\" \"fov\" %s\nWorldBegin\n"
                 "Translate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n",
                 fovs[k]);
        render_result r = render_text(text);
        assert_int_equal(r.status, COIL_ERROR_INPUT);
        if (!strstr(r.error, "degenerate camera")) fail_msg("message: %s", r.error);
        assert_null(r.image);
    }
    render_result r = render_text("Format 64 48 1\nProjection \"perspective\" \"fov\" 0.5\n"
                                  "ScreenWindow -1e-3 1e-3 -1e-3 1e-3\nWorldBegin\n"
                                  "Translate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n");
    assert_int_equal(r.status, COIL_ERROR_INPUT); /* 0.5 degrees x 1e-3: 1.4e-7 radians a pixel */
    r = render_text("Format 64 48 1\nPixelFilter \"box\" 1 1\nProjection \"perspective\" \"fov\" 0.5\nWorldBegin\nSurface \"constant\"\n"
                    "Translate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n");
    if (r.status != COIL_OK) fail_msg("%s", r.error);
    assert_near(alpha_sum(r.image), 64 * 48, 1e-3); /* the sphere fills the view */
    coil_image_free(r.image);
}

/* Work stays bounded by what can be seen: ShadingRate 1e-30 is diced at
 * one sample's area, and a tiny orthographic ScreenWindow (where splitting
 * stops shrinking pieces) finishes with a bounded number of splits. */
static void extreme_rates_and_windows_do_bounded_work(void **state)
{
    (void)state;
    render_result fine = render_text("Format 64 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n"
                                     "ShadingRate 1e-30\nWorldBegin\nTranslate 0 0 5\n"
                                     "Sphere 1 -1 1 360\nWorldEnd\n");
    if (fine.status != COIL_OK) fail_msg("%s", fine.error);
    render_result quarter = render_text("Format 64 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n"
                                        "ShadingRate 0.25\nWorldBegin\nTranslate 0 0 5\n"
                                        "Sphere 1 -1 1 360\nWorldEnd\n");
    if (quarter.status != COIL_OK) fail_msg("%s", quarter.error);
    /* 2x2 samples: 1e-30 is diced like 0.25, one sample's area */
    assert_true(fine.stats.micropolygons == quarter.stats.micropolygons);
    coil_image_free(fine.image);
    coil_image_free(quarter.image);

    render_result tiny = render_text("Format 64 48 1\nPixelFilter \"box\" 1 1\nScreenWindow -1e-9 1e-9 -1e-9 1e-9\nWorldBegin\n"
                                     "Surface \"constant\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n");
    if (tiny.status != COIL_OK) fail_msg("%s", tiny.error);
    assert_true(tiny.stats.splits < 100000);
    assert_near(alpha_sum(tiny.image), 64 * 48, 1e-3);
    coil_image_free(tiny.image);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(floor_behind_the_camera_is_drawn),
        cmocka_unit_test(floor_with_near_clipping_keeps_the_far_part),
        cmocka_unit_test(wide_curves_are_drawn),
        cmocka_unit_test(small_spheres_keep_their_area),
        cmocka_unit_test(coarse_shading_rate_keeps_the_silhouette),
        cmocka_unit_test(degenerate_cameras_are_refused),
        cmocka_unit_test(extreme_rates_and_windows_do_bounded_work),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
