/* Whole renders through the public API, checked against analytic values. */
#include "test_common.h"

#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "coil/shader.h"
#include "scene/scene.h"

static coil_image *render_text(const char *text, int threads, int xs, int ys)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "test.rib", NULL, &scene);
    if (st != COIL_OK) fail_msg("load: %s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = threads;
    s.xsamples = xs;
    s.ysamples = ys;
    coil_image *img = NULL;
    s.image_out = &img;
    st = coil_render(ctx, scene, &s, NULL);
    if (st != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
    return img;
}

static double alpha_sum(const coil_image *img)
{
    double a = 0;
    for (int i = 0; i < img->width * img->height; i++) a += img->rgba[4 * i + 3];
    return a;
}

static void sphere_covers_its_disc(void **state)
{
    (void)state;
    /* Orthographic, 4 units over 64 pixels: a unit sphere is a disc of
     * radius 16 pixels, pi * 256 = 804.25 pixels of coverage. */
    coil_image *img = render_text("Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
                                  "PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n"
                                  "Translate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n",
                                  1, 4, 4);
    assert_int_equal(img->width, 64);
    assert_near(alpha_sum(img), 804.25, 804.25 * 0.005);
    /* the centre is covered, a corner is not; depth is the sphere's front */
    assert_near(img->rgba[(32 * 64 + 32) * 4 + 3], 1.0, 1e-6);
    assert_near(img->rgba[3], 0.0, 1e-6);
    assert_near(img->z[32 * 64 + 32], 4.0, 0.01);
    coil_image_free(img);
}

static void thin_hair_converges_to_its_area(void **state)
{
    (void)state;
    /* A curve 0.01 wide (0.16 pixel) and 3 long (48 pixels): 7.68 pixels of
     * coverage, approached as samples per pixel rise. */
    const char *scene = "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
                        "PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                        "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-1.5 0.1 0  1.5 0.13 0] "
                        "\"constantwidth\" 0.01\nWorldEnd\n";
    double expected = 0.16 * 48.0;
    double err_low, err_high;
    coil_image *img = render_text(scene, 1, 1, 1);
    err_low = fabs(alpha_sum(img) - expected) / expected;
    coil_image_free(img);
    img = render_text(scene, 1, 8, 8);
    err_high = fabs(alpha_sum(img) - expected) / expected;
    coil_image_free(img);
    assert_true(err_high < 0.03);
    assert_true(err_high <= err_low + 1e-9);
}

static void transparent_polygons_composite(void **state)
{
    (void)state;
    coil_image *img = render_text("Format 16 16 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n"
                                  "PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n"
                                  "Opacity [0.5 0.5 0.5]\nColor [1 0 0]\n"
                                  "Polygon \"P\" [-2 -2 2  2 -2 2  2 2 2  -2 2 2]\n"
                                  "Color [0 1 0]\n"
                                  "Polygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n",
                                  1, 2, 2);
    const float *p = &img->rgba[(8 * 16 + 8) * 4];
    /* green (nearer) 0.5, then red through it 0.25; alpha 0.75 */
    assert_near(p[0], 0.25, 1e-5);
    assert_near(p[1], 0.5, 1e-5);
    assert_near(p[3], 0.75, 1e-5);
    coil_image_free(img);
}

static coil_image *render_demo(int threads)
{
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    /* the bald head (scenes/head.coil), which was the built-in demo */
    const char *root = getenv("COIL_SOURCE_ROOT");
    assert_non_null(root);
    char head[4096];
    snprintf(head, sizeof head, "%s/scenes/head.coil", root);
    if (coil_scene_load_file(ctx, head, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = threads;
    s.xsamples = s.ysamples = 2;
    s.has_crop = 1;
    s.crop[0] = 0.3f;
    s.crop[1] = 0.7f;
    s.crop[2] = 0.2f;
    s.crop[3] = 0.6f;
    coil_image *img = NULL;
    s.image_out = &img;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return img;
}

static void same_image_for_any_thread_count(void **state)
{
    (void)state;
    coil_image *a = render_demo(1), *b = render_demo(2);
    assert_int_equal(a->width, b->width);
    assert_true(alpha_sum(a) > 100.0);
    assert_memory_equal(a->rgba, b->rgba, (size_t)a->width * a->height * 4 * sizeof(float));
    assert_memory_equal(a->z, b->z, (size_t)a->width * a->height * sizeof(float));
    coil_image_free(a);
    coil_image_free(b);
}

static void plain_rib_renders_unchanged(void **state)
{
    (void)state;
    const char *root = getenv("COIL_SOURCE_ROOT");
    assert_non_null(root);
    char path[4096];
    snprintf(path, sizeof path, "%s/scenes/spheres.rib", root);
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_file(ctx, path, &scene);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    assert_int_equal(coil_scene_warning_count(scene), 0);
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.xsamples = s.ysamples = 1;
    coil_image *img = NULL;
    s.image_out = &img;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    /* Something was lit: the floor and spheres cover most of the frame. */
    double lit = 0;
    for (int i = 0; i < img->width * img->height; i++) lit += img->rgba[4 * i];
    assert_true(alpha_sum(img) > 0.5 * img->width * img->height);
    assert_true(lit > 0.05 * img->width * img->height);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

static void three_point_rig_follows_the_thesis(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx,
        "Projection \"perspective\" \"fov\" 40\nWorldBegin\nLightRig \"threepoint\" \"shadowmapsize\" 256\n"
        "Translate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n", "rig.rib", NULL, &scene);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    assert_int_equal(scene->nlights, 3);
    assert_int_equal(scene->prims[0].attr->nlights, 3);
    const coil_light *key = &scene->lights[0], *fill = &scene->lights[1], *back = &scene->lights[2];
    /* key: shadows and highlights; fill: neither; back: shadows, no highlights */
    assert_int_equal(key->shadow.source, COIL_SHADOW_AUTO);
    assert_int_equal(key->flags & COIL_LIGHT_NONSPECULAR, 0);
    assert_int_equal(fill->shadow.source, COIL_SHADOW_NONE);
    assert_true(fill->flags & COIL_LIGHT_NONSPECULAR);
    assert_int_equal(back->shadow.source, COIL_SHADOW_AUTO);
    assert_true(back->flags & COIL_LIGHT_NONSPECULAR);
    /* all aimed at the sphere's centre, the back light from behind it */
    for (int i = 0; i < 3; i++) {
        assert_near(scene->lights[i].to.z, 5.0, 1e-4);
        assert_true(scene->lights[i].is_spot);
    }
    assert_true(key->from.z < 5.0f && fill->from.z < 5.0f && back->from.z > 5.0f);
    assert_true(key->from.x < 0.0f && fill->from.x > 0.0f); /* key on the camera's left */
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* A surface that shows the light arriving from one light (parameter
 * "light", its index on the grid), with no cosine: Ci = Cl of that light. */
typedef struct probe {
    float light;
} probe;

static coil_status probe_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    return coil_shader_read_float(params, "light", &((probe *)instance)->light, err, errlen);
}

static void probe_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    int k = (int)((const probe *)instance)->light;
    const coil_vec3 *L;
    const coil_color *Cl;
    int lit = k < coil_light_count(env);
    if (lit) coil_light_eval(env, k, grid, &L, &Cl);
    for (int i = 0; i < grid->count; i++) {
        grid->Ci[i] = lit ? Cl[i] : (coil_color){0, 0, 0};
        grid->Oi[i] = (coil_color){1, 1, 1};
    }
}

static const coil_surface_shader_desc probe_shader = {"probe", sizeof(probe), probe_bind, probe_shade, NULL, NULL};

/* Thesis ch. 5.1.1: key 100%, fill 40%, back 80% of the key's light at the
 * subject. A card at the subject's centre, under the image's centre pixel,
 * shows each light's colour there in turn. */
static void three_point_rig_levels_in_pixels(void **state)
{
    (void)state;
    double level[3];
    for (int k = 0; k < 3; k++) {
        char text[512];
        snprintf(text, sizeof text,
                 "Format 64 48 1\nDeclare \"light\" \"uniform float\"\nProjection \"perspective\" \"fov\" 40\nWorldBegin\n"
                 "LightRig \"threepoint\" \"intensity\" 0.5 \"shadowmapsize\" 64\n"
                 /* smooth: the centre pixel's samples see the light there, not at
                  * the nearest micropolygon corner */
                 "ShadingInterpolation \"smooth\"\n"
                 "Surface \"probe\" \"light\" %d\nTranslate 0 0 5\n"
                 "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n", k);
        coil_context *ctx = coil_context_new();
        assert_int_equal(coil_register_surface_shader(ctx, &probe_shader), COIL_OK);
        coil_scene *scene = NULL;
        if (coil_scene_load_string(ctx, text, "levels.rib", NULL, &scene) != COIL_OK)
            fail_msg("%s", coil_context_error(ctx));
        coil_render_settings s;
        coil_render_settings_init(&s);
        s.write_files = 0;
        coil_image *img = NULL;
        s.image_out = &img;
        assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
        const float *px = &img->rgba[4 * ((img->height / 2) * img->width + img->width / 2)];
        level[k] = px[0];
        assert_near(px[0], px[2], 1e-6); /* white lights */
        coil_image_free(img);
        coil_scene_free(scene);
        coil_context_free(ctx);
    }
    /* The key gives the rig's intensity at the subject; the others their shares. */
    assert_near(level[0], 0.5, 0.01);
    assert_near(level[1] / level[0], 0.4, 0.01);
    assert_near(level[2] / level[0], 0.8, 0.01);
}

/* ---- cancelling (issue 17) ----------------------------------------------
 * A shader that asks for the render to stop while the only bucket is being
 * shaded: through the settings' signal flag, or coil_context_cancel (called
 * here from a render thread, as a UI thread would from outside). */
static volatile sig_atomic_t cancel_flag;
static coil_context *cancel_ctx;
static int cancel_mode; /* 0: set cancel_flag, 1: coil_context_cancel, 2: nothing */
static atomic_int cancel_calls;

static coil_status canceller_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    (void)instance, (void)params, (void)err, (void)errlen;
    return COIL_OK;
}

static void canceller_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    (void)instance, (void)env;
    atomic_fetch_add(&cancel_calls, 1);
    if (cancel_mode == 0) cancel_flag = 1;
    if (cancel_mode == 1) coil_context_cancel(cancel_ctx);
    for (int i = 0; i < grid->count; i++) {
        grid->Ci[i] = (coil_color){1, 1, 1};
        grid->Oi[i] = (coil_color){1, 1, 1};
    }
}

static const coil_surface_shader_desc canceller_shader = {"canceller", 0, canceller_bind, canceller_shade, NULL, NULL};

/* One 64-pixel bucket holding 16 spheres: 16 grids at least. */
static coil_scene *one_bucket_scene(coil_context *ctx)
{
    char text[4096];
    int n = snprintf(text, sizeof text, "Format 64 64 1\nOption \"limits\" \"bucketsize\" [64 64]\n"
                     "Projection \"perspective\" \"fov\" 40\nWorldBegin\nSurface \"canceller\"\n");
    for (int i = 0; i < 16; i++)
        n += snprintf(text + n, sizeof text - (size_t)n, "AttributeBegin\nTranslate %g %g 8\nSphere 0.3 -0.3 0.3 360\n"
                      "AttributeEnd\n", (i % 4) - 1.5, (i / 4) - 1.5);
    snprintf(text + n, sizeof text - (size_t)n, "WorldEnd\n");
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "cancel.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    return scene;
}

static void cancel_inside_a_bucket_stops_the_render(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    assert_int_equal(coil_register_surface_shader(ctx, &canceller_shader), COIL_OK);
    cancel_ctx = ctx;
    coil_scene *scene = one_bucket_scene(ctx);
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 1;
    s.cancel = &cancel_flag;
    coil_image *img = NULL;
    s.image_out = &img;

    /* The signal flag, set during the first grid: the bucket stops there. */
    cancel_flag = 0, cancel_mode = 0, cancel_calls = 0;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_ERROR_RENDER);
    assert_string_equal(coil_context_error(ctx), "interrupted");
    assert_int_equal(cancel_calls, 1);
    assert_null(img);

    /* coil_context_cancel from a render thread, with two threads. */
    cancel_flag = 0, cancel_mode = 1, cancel_calls = 0;
    s.threads = 2;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_ERROR_RENDER);
    assert_string_equal(coil_context_error(ctx), "interrupted");
    assert_true(cancel_calls <= 2);

    /* The request is cleared when coil_render returns, and a successful
     * render leaves no earlier message behind. */
    cancel_mode = 2;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    assert_string_equal(coil_context_error(ctx), "");
    assert_non_null(img);
    coil_image_free(img);
    img = NULL;

    /* A request made before the render stops it at once. */
    coil_context_cancel(ctx);
    cancel_calls = 0;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_ERROR_RENDER);
    assert_int_equal(cancel_calls, 0);
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_OK);
    coil_image_free(img);

    /* An inverted crop window is refused, as CropWindow refuses one. */
    s.has_crop = 1;
    s.crop[0] = 0.75f, s.crop[1] = 0.25f, s.crop[2] = 0.0f, s.crop[3] = 1.0f;
    img = NULL;
    assert_int_equal(coil_render(ctx, scene, &s, NULL), COIL_ERROR_INPUT);
    assert_string_equal(coil_context_error(ctx),
                        "crop window 0.75 0.25 0 1: empty or inverted (want x0 < x1, y0 < y1)");
    assert_null(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sphere_covers_its_disc),
        cmocka_unit_test(thin_hair_converges_to_its_area),
        cmocka_unit_test(transparent_polygons_composite),
        cmocka_unit_test(same_image_for_any_thread_count),
        cmocka_unit_test(plain_rib_renders_unchanged),
        cmocka_unit_test(three_point_rig_follows_the_thesis),
        cmocka_unit_test(three_point_rig_levels_in_pixels),
        cmocka_unit_test(cancel_inside_a_bucket_stops_the_render),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
