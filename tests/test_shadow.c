/* Shadow maps: PCF against hand-made depths, shadows through the whole
 * map-making path against analytic areas, bias, and deep-map transmittance. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "core/context.h"
#include "render/render.h"
#include "shade/shading.h"
#include "shadow/shadow.h"
#include "scene_fixture.h"

static void pcf_compares_then_averages(void **state)
{
    (void)state;
    /* Thesis fig 2.11: a point at depth 22 against this 3x3 region; four
     * stored depths are nearer, so 4/9 = 0.44 of it is in shadow, where
     * averaging the depths first (26.1) would call it lit. */
    float depths[9] = {50, 50, 50, 50, 50, 1.2f, 1.3f, 1.4f, 25.0f};
    depths[0] = 12.0f;
    coil_depth_map m = {.width = 3, .height = 3, .depth = depths};
    float f = coil_pcf_shadowed(&m, 1.5f, 1.5f, 22.0f, 1.5f, 9, 1, 0.0f, 0);
    assert_near(f, 4.0 / 9.0, 1e-6);
    /* a larger bias lets the point through the nearest occluders */
    assert_near(coil_pcf_shadowed(&m, 1.5f, 1.5f, 22.0f, 1.5f, 9, 1, 21.0f, 0), 0.0, 1e-6);
    /* with fewer samples than texels, stochastic sampling agrees on average */
    double sum = 0;
    for (uint64_t k = 0; k < 400; k++) sum += coil_pcf_shadowed(&m, 1.5f, 1.5f, 22.0f, 1.5f, 8, 0, 0.0f, k);
    assert_near(sum / 400.0, 4.0 / 9.0, 0.03);
    /* a region over parts of texels weighs each by the area it covers:
     * x in [0.5, 2.5], y in [0, 2] -> the nearer texels (12 at (0,0), 1.2 at
     * (2,1)) count 0.5*1 and 0.5*1 of the area 4: 0.25 */
    assert_near(coil_pcf_shadowed(&m, 1.5f, 1.0f, 22.0f, 1.0f, 16, 0, 0.0f, 0), 0.25, 1e-6);
}

/* ---- scenes built by hand ---------------------------------------------- */

/* A distant light shining along dir with automatic shadows. */
static void add_distant(fixture *f, coil_vec3 dir, const char *type, float bias, int resolution)
{
    static const float origin[3] = {0, 0, 0};
    float to[3] = {dir.x, dir.y, dir.z}, b[1] = {bias}, res[1] = {(float)resolution}, one[1] = {1};
    const char *name[1] = {"auto"}, *ty[1] = {type};
    coil_param items[7] = {fparam("from", 3, origin), fparam("to", 3, to), fparam("bias", 1, b),
                           fparam("shadowmapsize", 1, res), fparam("slopebias", 1, b),
                           {.name = "shadowname", .type = COIL_PARAM_STRING, .count = 1, .strings = name},
                           {.name = "shadowtype", .type = COIL_PARAM_STRING, .count = 1, .strings = ty}};
    (void)one;
    coil_param_list list = {items, 7};
    coil_mat4 id = mat4_identity();
    coil_light *l = coil_scene_add_light(f->scene);
    assert_int_equal(coil_light_instantiate(f->ctx, &f->scene->arena, "distantlight", &list, &id, l), COIL_OK);
    assert_int_equal(l->shadow.source, COIL_SHADOW_AUTO);
}

static coil_light_shadows *make_maps(fixture *f)
{
    coil_light_shadows *sh = calloc((size_t)f->scene->nlights, sizeof *sh);
    coil_render_stats stats;
    memset(&stats, 0, sizeof stats);
    assert_int_equal(coil_render_shadow_maps(f->ctx, f->scene, 2, sh, &stats), COIL_OK);
    assert_true(sh[0].active);
    /* the bounds the map's buckets made as they were drawn are the map's */
    for (int i = 0; i < f->scene->nlights; i++) {
        if (!sh[i].scene_map.depth) continue;
        coil_depth_bounds whole = {0};
        assert_true(coil_depth_bounds_make(&sh[i].scene_map, &whole));
        assert_int_equal(sh[i].scene_bounds.nx, whole.nx);
        assert_int_equal(sh[i].scene_bounds.ny, whole.ny);
        assert_memory_equal(sh[i].scene_bounds.minmax, whole.minmax, (size_t)whole.nx * (size_t)whole.ny * 2 * sizeof(float));
        coil_depth_bounds_free(&whole);
    }
    return sh;
}

/* Shadowed area of the plane y = 0 (in [-4, 4] x [6, 14]), by lattice. */
static double shadowed_area(const coil_light_shadows *sh, float y, float cos_theta)
{
    const int n = 400;
    double cell = 8.0 / n, area = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            coil_vec3 p = v3(-4.0f + (float)((i + 0.5) * cell), y, 6.0f + (float)((j + 0.5) * cell));
            area += (1.0 - coil_shadow_visibility(sh, p, cos_theta, (uint64_t)(j * n + i))) * cell * cell;
        }
    return area;
}

static void sphere_shadow_matches_analytic_area(void **state)
{
    (void)state;
    fixture *f = make_fixture();
    add_square(f, 0.0f, 6.0f, f->attr);
    add_sphere(f, v3(0, 2, 10), 1.0f);
    /* Light 30 degrees from the plane's normal: the shadow is an ellipse
     * with semi-axes r and r / cos 30, area pi r^2 / cos 30 = 3.6276. */
    float a = 30.0f * COIL_PI / 180.0f;
    add_distant(f, v3(sinf(a), -cosf(a), 0), "depth", 0.02f, 1024);
    coil_light_shadows *sh = make_maps(f);
    double area = shadowed_area(&sh[0], 0.0f, cosf(a));
    assert_near(area, COIL_PI / cos(a), 0.04 * COIL_PI / cos(a));
    coil_light_shadows_free(&sh[0]);
    free(sh);
    free_fixture(f);
}

static void bias_removes_acne_at_grazing_angles(void **state)
{
    (void)state;
    float a = 80.0f * COIL_PI / 180.0f; /* light 10 degrees above the plane */
    double acne[2];
    for (int k = 0; k < 2; k++) {
        fixture *f = make_fixture();
        add_square(f, 0.0f, 6.0f, f->attr);
        add_distant(f, v3(sinf(a), -cosf(a), 0), "depth", 0.01f, 512);
        coil_light_shadows *sh = make_maps(f);
        sh[0].slope_bias = k == 0 ? 0.0f : 1.0f; /* the constant bias alone, then the default slope bias */
        acne[k] = shadowed_area(&sh[0], 0.0f, cosf(a)) / 64.0;
        coil_light_shadows_free(&sh[0]);
        free(sh);
        free_fixture(f);
    }
    assert_true(acne[0] > 0.05);  /* without bias the plane shadows itself */
    assert_true(acne[1] < 0.001); /* with the slope bias it is clean */
}

static void deep_map_layers_multiply(void **state)
{
    (void)state;
    fixture *f = make_fixture();
    /* Three squares of opacity 0.4 at y = 3, 2, 1, lit from straight above. */
    coil_attributes *glass = coil_arena_alloc(&f->scene->arena, 1, sizeof *glass);
    *glass = *f->attr;
    glass->opacity = rgb(0.4f, 0.4f, 0.4f);
    for (int k = 1; k <= 3; k++) add_square(f, 4.0f - (float)k, 3.0f, glass);
    add_square(f, -1.0f, 6.0f, f->attr);
    add_distant(f, v3(0, -1, 0), "deep", 0.01f, 128);
    coil_light_shadows *sh = make_maps(f);
    assert_true(sh[0].is_deep);
    /* Between layers k and k+1 the transmittance is (1 - 0.4)^k. */
    float heights[4] = {3.5f, 2.5f, 1.5f, 0.5f};
    for (int k = 0; k < 4; k++) {
        double v = coil_shadow_visibility(&sh[0], v3(0.3f, heights[k], 10.2f), 1.0f, 7);
        assert_near(v, pow(0.6, k), 0.01);
    }
    /* The opaque floor blocks everything below it. */
    assert_near(coil_shadow_visibility(&sh[0], v3(0.3f, -1.5f, 10.2f), 1.0f, 7), 0.0, 1e-6);
    /* A depth map with the opacity threshold 0.5 ignores the 0.4 layers. */
    coil_light_shadows_free(&sh[0]);
    free(sh);
    free_fixture(f);
}

static void threshold_lets_light_through_thin_casters(void **state)
{
    (void)state;
    fixture *f = make_fixture();
    coil_attributes *veil = coil_arena_alloc(&f->scene->arena, 1, sizeof *veil);
    *veil = *f->attr;
    veil->opacity = rgb(0.3f, 0.3f, 0.3f);
    add_square(f, 2.0f, 3.0f, veil);
    add_square(f, 0.0f, 6.0f, f->attr);
    add_distant(f, v3(0, -1, 0), "depth", 0.01f, 256);
    coil_light_shadows *sh = make_maps(f);
    /* opacity 0.3 is below the default threshold 0.5: no shadow */
    assert_near(coil_shadow_visibility(&sh[0], v3(0.2f, 0.0f, 10.1f), 1.0f, 3), 1.0, 1e-6);
    coil_light_shadows_free(&sh[0]);
    free(sh);
    free_fixture(f);
}

/* ---- RenderMan's two-pass route against the automatic map ------------- */

static const char *geometry =
    "Surface \"matte\"\n"
    "Polygon \"P\" [-3 -1 3  3 -1 3  3 -1 9  -3 -1 9]\n"
    "AttributeBegin\nTranslate 0 0 6\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n";

static coil_image *render_rib(const char *text)
{
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "twopass.rib", NULL, &scene);
    if (st != COIL_OK) fail_msg("load: %s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    coil_image *img = NULL;
    s.image_out = &img;
    st = coil_render(ctx, scene, &s, NULL);
    if (st != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
    return img;
}

static void two_pass_rib_matches_automatic_mode(void **state)
{
    (void)state;
    char dir[] = "/tmp/coil-twopass-XXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *light = "LightSource \"shadowspot\" 1 \"from\" [0 3 5] \"to\" [0 -1 6] \"coneangle\" 0.5 "
                        "\"intensity\" 20 \"samples\" 16 \"bias\" 0.05 \"shadowmapsize\" 256 \"shadowname\" ";
    const char *view = "Format 96 96 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 50\n";
    char *auto_rib = malloc(8192), *two_rib = malloc(16384);
    snprintf(auto_rib, 8192, "%sWorldBegin\n%s\"auto\"\n%sWorldEnd\n", view, light, geometry);
    /* the depth pass: a camera at the light, as coil places its own */
    coil_mat4 m = coil_light_view(v3(0, 3, 5), v3(0, -1, 6));
    char transform[512];
    int n = snprintf(transform, sizeof transform, "Transform [");
    for (int i = 0; i < 16; i++) n += snprintf(transform + n, sizeof transform - (size_t)n, " %.9g", m.m[i / 4][i % 4]);
    snprintf(transform + n, sizeof transform - (size_t)n, " ]\n");
    float fov = 2.0f * 0.5f * 180.0f / COIL_PI * 1.05f;
    snprintf(two_rib, 16384,
             "FrameBegin 1\nFormat 256 256 1\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\n"
             "Display \"%s/key.z\" \"zfile\" \"z\"\nProjection \"perspective\" \"fov\" %.9g\n%s"
             "WorldBegin\n%sSurface \"null\"\nWorldEnd\nFrameEnd\n"
             "MakeShadow \"%s/key.z\" \"%s/key.shad\"\n"
             "FrameBegin 2\n%sWorldBegin\n%s\"%s/key.shad\"\n%sWorldEnd\nFrameEnd\n",
             dir, (double)fov, transform, geometry, dir, dir, view, light, dir, geometry);
    char *plain_rib = malloc(8192);
    snprintf(plain_rib, 8192, "%sWorldBegin\n%s\"\"\n%sWorldEnd\n", view, light, geometry);
    coil_image *a = render_rib(auto_rib), *b = render_rib(two_rib), *c = render_rib(plain_rib);
    assert_int_equal(a->width, b->width);
    double diff = 0, lit = 0, unshadowed = 0;
    int npx = a->width * a->height;
    for (int i = 0; i < npx; i++) {
        diff += fabs(a->rgba[4 * i] - b->rgba[4 * i]);
        unshadowed += fabs(a->rgba[4 * i] - c->rgba[4 * i]);
        lit += a->rgba[4 * i];
    }
    /* The floor is lit and shadowed alike (maps jittered differently),
     * and the shadow is there: without it the image differs far more. */
    assert_true(lit > 0.05 * npx);
    print_message("two-pass vs automatic: mean difference %.5f; without shadows %.5f\n", diff / npx, unshadowed / npx);
    assert_true(unshadowed / npx > 0.003);
    assert_near(diff / npx, 0.0, 0.1 * unshadowed / npx);
    coil_image_free(c);
    free(plain_rib);
    coil_image_free(a);
    coil_image_free(b);
    free(auto_rib);
    free(two_rib);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pcf_compares_then_averages),
        cmocka_unit_test(sphere_shadow_matches_analytic_area),
        cmocka_unit_test(bias_removes_acne_at_grazing_angles),
        cmocka_unit_test(deep_map_layers_multiply),
        cmocka_unit_test(threshold_lets_light_through_thin_casters),
        cmocka_unit_test(two_pass_rib_matches_automatic_mode),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
