/* Work REYES saves without changing the image: quads of a mesh diced as one
 * bilinear face (scene/mesh_faces.c, reyes/triangle.c) and grids hidden
 * behind nearer opaque ones not shaded (hide/occlusion.c, render.c). */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "hide/occlusion.h"
#include "image/image.h"
#include "reyes/grid.h"
#include "reyes/patch.h"
#include "scene/scene.h"

static coil_scene *load(coil_context *ctx, const char *text)
{
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "work.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    return scene;
}

static coil_image *render(coil_context *ctx, const coil_scene *scene, coil_render_stats *stats)
{
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    coil_image *img = NULL;
    s.image_out = &img;
    memset(stats, 0, sizeof *stats);
    if (coil_render(ctx, scene, &s, stats) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    return img;
}

static const coil_mesh *only_mesh(const coil_scene *scene)
{
    assert_int_equal(scene->nprims, 1);
    assert_int_equal(scene->prims[0].kind, COIL_PRIM_MESH);
    return scene->prims[0].u.mesh;
}

#define WORLD "Format 32 32 1\nWorldBegin\nTranslate 0 0 5\n"

/* A four-sided polygon is one face whose corners go round it; a bent one, a
 * concave one and a triangle stay triangles. */
static void planar_convex_quads_are_one_face(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene = load(ctx, WORLD "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n");
    const coil_mesh *m = only_mesh(scene);
    assert_int_equal(m->ntris, 2);
    assert_int_equal(m->nfaces, 1);
    int seen[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; k++) {
        assert_true(m->faces[k] >= 0 && m->faces[k] < 4);
        seen[m->faces[k]]++;
    }
    for (int k = 0; k < 4; k++) assert_int_equal(seen[k], 1);
    /* consecutive corners are the polygon's neighbours: opposite corners differ in both x and y */
    coil_vec3 a = m->P[m->faces[0]], c = m->P[m->faces[2]];
    assert_true(a.x != c.x && a.y != c.y);
    coil_scene_free(scene);

    scene = load(ctx, WORLD "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0.6  -1 1 0]\nWorldEnd\n"); /* bent */
    assert_int_equal(only_mesh(scene)->nfaces, 2);
    coil_scene_free(scene);
    scene = load(ctx, WORLD "Polygon \"P\" [-1 -1 0  1 -1 0  -0.5 -0.5 0  -1 1 0]\nWorldEnd\n"); /* concave */
    assert_int_equal(only_mesh(scene)->nfaces, 2);
    coil_scene_free(scene);
    scene = load(ctx, WORLD "Polygon \"P\" [-1 -1 0  1 -1 0  0 1 0]\nWorldEnd\n");
    m = only_mesh(scene);
    assert_int_equal(m->nfaces, 1);
    assert_int_equal(m->faces[3], -1);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* The quad face is the bilinear patch of its corners, and its vertex data
 * (here st) is interpolated the same way. */
static void a_quad_face_dices_as_its_bilinear_patch(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene =
        load(ctx, WORLD "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"st\" [0 0  1 0  1 1  0 1]\nWorldEnd\n");
    const coil_mesh *m = only_mesh(scene);
    coil_patch p;
    memset(&p, 0, sizeof p);
    p.prim = &scene->prims[0];
    p.mesh_face = 1;
    p.u1 = p.v1 = 1.0f;
    coil_grid g;
    assert_true(coil_grid_init(&g, 64));
    coil_patch_dice(&p, 4, 4, &g);
    const int *f = m->faces;
    for (int j = 0; j <= 4; j++)
        for (int i = 0; i <= 4; i++) {
            float u = (float)i / 4.0f, v = (float)j / 4.0f;
            float w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
            coil_vec3 want = v3(0, 0, 0);
            float s = 0.0f;
            for (int k = 0; k < 4; k++) {
                want = v3_add(want, v3_scale(m->P[f[k]], w[k]));
                s += m->st[2 * f[k]] * w[k];
            }
            int q = j * 5 + i;
            assert_near(g.P[q].x, want.x, 1e-5);
            assert_near(g.P[q].y, want.y, 1e-5);
            assert_near(g.P[q].z, want.z, 1e-5);
            assert_near(g.s[q], s, 1e-5);
            /* the face faces the way its triangles did */
            assert_true(v3_dot(v3_cross(g.dPdu[q], g.dPdv[q]), g.Ng[q]) > 0.0f);
        }
    coil_grid_free(&g);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* A square's coverage, box-filtered with many samples, is its area in
 * pixels: 64x64 at 256 samples a pixel has a standard error of about 0.05%. */
static void a_quad_face_covers_its_area(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    /* 2 units at z 5 with fov 90 over 64 pixels: 2/(2*5) * 64 = 12.8 pixels a side */
    coil_scene *scene = load(ctx, "Format 64 64 1\nPixelSamples 16 16\nPixelFilter \"box\" 1 1\n"
                                  "Projection \"perspective\" \"fov\" 90\nWorldBegin\nTranslate 0.13 -0.07 5\n"
                                  "Surface \"constant\"\nRotate 17 0 0 1\n"
                                  "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n");
    coil_render_stats st;
    coil_image *img = render(ctx, scene, &st);
    double alpha = 0.0;
    for (int i = 0; i < img->width * img->height; i++) alpha += img->rgba[4 * i + 3];
    assert_near(alpha, 12.8 * 12.8, 12.8 * 12.8 * 0.005);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* An opaque card in front of another: the far one's grids, listed first,
 * are culled unshaded and the image is the near card's colour. Behind a
 * half-transparent card nothing is culled. */
static void hidden_grids_are_not_shaded(void **state)
{
    (void)state;
    const char *fmt = "Format 32 32 1\nProjection \"perspective\" \"fov\" 40\nWorldBegin\nSurface \"constant\"\n"
                      "Color [0 0 1]\nPolygon \"P\" [-1 -1 8  1 -1 8  1 1 8  -1 1 8]\n"
                      "Color [1 0 0]\nOpacity [%s]\nPolygon \"P\" [-3 -3 4  3 -3 4  3 3 4  -3 3 4]\nWorldEnd\n";
    char text[1024];
    coil_context *ctx = coil_context_new();
    snprintf(text, sizeof text, fmt, "1 1 1");
    coil_scene *scene = load(ctx, text);
    coil_render_stats st;
    coil_image *img = render(ctx, scene, &st);
    assert_true(st.grids_occluded > 0);
    const float *centre = &img->rgba[4 * (16 * 32 + 16)];
    assert_near(centre[0], 1.0, 1e-6);
    assert_near(centre[2], 0.0, 1e-6);
    coil_image_free(img);
    coil_scene_free(scene);

    snprintf(text, sizeof text, fmt, "0.5 0.5 0.5");
    scene = load(ctx, text);
    img = render(ctx, scene, &st);
    assert_int_equal(st.grids_occluded, 0);
    centre = &img->rgba[4 * (16 * 32 + 16)];
    assert_near(centre[0], 0.5, 1e-5);
    assert_near(centre[2], 0.5, 1e-5);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* A depth map keeps a sample whose least opacity channel reaches the
 * threshold (0.5). A card whose corners are each at most 0.2 in one
 * channel, (1, 0.2, 1) on the left and (0.2, 1, 1) on the right, is above
 * it in every channel across its middle quarter, so the middle casts a
 * shadow though no corner alone would. */
static void depth_maps_keep_what_interpolated_opacity_reaches(void **state)
{
    (void)state;
    const char *fmt =
        "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 30\nWorldBegin\n"
        "LightSource \"shadowspot\" 1 \"from\" [0 4 6] \"to\" [0 -1 6] \"coneangle\" 0.8 \"intensity\" 30 "
        "\"shadowmapsize\" 256 \"shadowname\" \"%s\"\n"
        "Surface \"matte\"\nPolygon \"P\" [-3 -1 3  3 -1 3  3 -1 9  -3 -1 9]\n"
        /* one micropolygon: none of its vertices is inside the band */
        "ShadingInterpolation \"smooth\"\nSurface \"constant\"\nShadingRate 100000\n"
        "Polygon \"P\" [-1 2.5 5  1 2.5 5  1 2.5 7  -1 2.5 7] \"Os\" [1 0.2 1  0.2 1 1  0.2 1 1  1 0.2 1]\n"
        "WorldEnd\n";
    char text[2048];
    double level[2];
    for (int k = 0; k < 2; k++) {
        coil_context *ctx = coil_context_new();
        snprintf(text, sizeof text, fmt, k == 0 ? "auto" : "");
        coil_scene *scene = load(ctx, text);
        coil_render_stats st;
        coil_image *img = render(ctx, scene, &st);
        /* the floor under the card's middle: (0, -1, 6) is pixel (32, 52) */
        level[k] = img->rgba[4 * (52 * 64 + 32)];
        coil_image_free(img);
        coil_scene_free(scene);
        coil_context_free(ctx);
    }
    assert_true(level[1] > 0.05);
    assert_true(level[0] < 0.5 * level[1]);
}

static coil_render_stats render_files(const char *text)
{
    coil_context *ctx = coil_context_new();
    coil_scene *scene = load(ctx, text);
    coil_render_settings s;
    coil_render_settings_init(&s);
    coil_render_stats st;
    memset(&st, 0, sizeof st);
    if (coil_render(ctx, scene, &s, &st) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
    return st;
}

static long file_size(const char *path, unsigned char **data)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    *data = malloc((size_t)n);
    assert_non_null(*data);
    assert_int_equal(fread(*data, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    return n;
}

/* `count` cards of opacity `opacity` in front of an opaque card, rendered to
 * a PNG alone and with an EXR beside it that asks for depth (so nothing is
 * culled): the PNGs must be the same byte for byte. Returns the two renders'
 * stats; *far_z is the EXR's depth at the centre. */
static void layered_cards(int count, const char *opacity, coil_render_stats *culled, coil_render_stats *exact,
                          double *far_z)
{
    char dir[] = "/tmp/coil-reyes-work-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char layers[4096] = "";
    size_t n = 0;
    for (int k = 0; k < count; k++)
        n += (size_t)snprintf(layers + n, sizeof layers - n,
                              "Polygon \"P\" [-2 -2 %d  2 -2 %d  2 2 %d  -2 2 %d]\n", 4 + k, 4 + k, 4 + k, 4 + k);
    const char *fmt = "Format 32 32 1\nProjection \"perspective\" \"fov\" 40\nDisplay \"%s/a.png\" \"file\" \"rgba\"\n%s"
                      "WorldBegin\nSurface \"constant\"\nColor [1 0.5 0.25]\nOpacity [%s]\n%s"
                      "Opacity [1 1 1]\nColor [0 0 1]\nPolygon \"P\" [-9 -9 40  9 -9 40  9 9 40  -9 9 40]\nWorldEnd\n";
    char text[8192], extra[512], a[600], b[600];
    snprintf(text, sizeof text, fmt, dir, "", opacity, layers);
    *culled = render_files(text);
    snprintf(a, sizeof a, "%s/a.png", dir);
    snprintf(b, sizeof b, "%s/b.png", dir);
    assert_int_equal(rename(a, b), 0);
    snprintf(extra, sizeof extra, "Display \"+%s/a.exr\" \"openexr\" \"rgbaz\"\n", dir);
    snprintf(text, sizeof text, fmt, dir, extra, opacity, layers);
    *exact = render_files(text);
    unsigned char *pa, *pb;
    long na = file_size(a, &pa), nb = file_size(b, &pb);
    assert_int_equal(na, nb);
    assert_memory_equal(pa, pb, (size_t)na);
    free(pa);
    free(pb);
    coil_context *ctx = coil_context_new();
    coil_image img;
    snprintf(a, sizeof a, "%s/a.exr", dir);
    if (coil_image_read_exr(ctx, a, &img) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    *far_z = img.z[16 * 32 + 16];
    free(img.rgba);
    free(img.z);
    coil_context_free(ctx);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

/* Twenty cards of opacity 0.5 let through 2^-20 of what is behind them,
 * under the compositing cutoff: the opaque card behind them is not shaded
 * when no output stores depth, the PNG is the same, and the EXR that asks
 * for depth gets the far card's, behind the layers. */
static void transparent_layers_hide_what_is_behind_them(void **state)
{
    (void)state;
    coil_render_stats culled, exact;
    double z;
    layered_cards(20, "0.5 0.5 0.5", &culled, &exact, &z);
    assert_true(culled.grids_occluded > exact.grids_occluded);
    assert_true(culled.sample_hits < exact.sample_hits);
    assert_near(z, 40.0, 0.01);
}

/* Opacity over 1 in a channel lets (1 - o)^n grow again: six cards of
 * (1.5, 0.95, 0.95) pass 0.05^6 by their largest channel but 0.5^6 in red,
 * so nothing may be culled behind them. */
static void opacity_outside_one_culls_nothing(void **state)
{
    (void)state;
    coil_render_stats culled, exact;
    double z;
    layered_cards(6, "1.5 0.95 0.95", &culled, &exact, &z);
    assert_int_equal(culled.sample_hits, exact.sample_hits);
}

/* The test itself: every sample of the pixels a box touches must be nearer. */
static void occlusion_asks_every_sample_the_box_touches(void **state)
{
    (void)state;
    coil_sample_buffer b;
    assert_true(coil_samples_init(&b, 2, 2, 8, 8, 1, 1e-3f, 1e3f));
    coil_samples_begin(&b, 10, 20, 8, 8);
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 5.0f)); /* nothing there yet */
    for (int s = 0; s < b.nsamples; s++) b.zcull[s] = 2.0f;
    assert_true(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 5.0f));
    assert_true(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 2.0f)); /* as the hider: not nearer */
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 1.5f));
    /* one far sample in the last pixel the box reaches (x 14, y 23) */
    b.zcull[((23 - 20) * 8 + (14 - 10)) * 4 + 3] = 9.0f;
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 5.0f));
    /* a box ending a rounding step short of pixel 14 still asks it */
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 13.9999f, 23.5f, 5.0f));
    assert_true(coil_samples_occluded(&b, 12.0f, 22.0f, 13.5f, 23.5f, 5.0f));
    /* outside the region, or not a number: never occluded */
    assert_false(coil_samples_occluded(&b, 40.0f, 22.0f, 41.0f, 23.0f, 5.0f));
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 13.0f, 23.0f, NAN));
    coil_samples_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(planar_convex_quads_are_one_face),
        cmocka_unit_test(a_quad_face_dices_as_its_bilinear_patch),
        cmocka_unit_test(a_quad_face_covers_its_area),
        cmocka_unit_test(hidden_grids_are_not_shaded),
        cmocka_unit_test(depth_maps_keep_what_interpolated_opacity_reaches),
        cmocka_unit_test(transparent_layers_hide_what_is_behind_them),
        cmocka_unit_test(opacity_outside_one_culls_nothing),
        cmocka_unit_test(occlusion_asks_every_sample_the_box_touches),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
