/* Work REYES saves without changing the image: quads of a mesh diced as one
 * bilinear face (scene/mesh_faces.c, reyes/triangle.c) and grids hidden
 * behind nearer opaque ones not shaded (hide/occlusion.c, render.c). */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "hide/occlusion.h"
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

/* The test itself: every sample of the pixels a box touches must be nearer. */
static void occlusion_asks_every_sample_the_box_touches(void **state)
{
    (void)state;
    coil_sample_buffer b;
    assert_true(coil_samples_init(&b, 2, 2, 8, 8, 1, 1e-3f, 1e3f));
    coil_samples_begin(&b, 10, 20, 8, 8);
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 5.0f)); /* nothing there yet */
    for (int s = 0; s < b.nsamples; s++) b.zopaque[s] = 2.0f;
    assert_true(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 5.0f));
    assert_true(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 2.0f)); /* as the hider: not nearer */
    assert_false(coil_samples_occluded(&b, 12.0f, 22.0f, 14.5f, 23.5f, 1.5f));
    /* one far sample in the last pixel the box reaches (x 14, y 23) */
    b.zopaque[((23 - 20) * 8 + (14 - 10)) * 4 + 3] = 9.0f;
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
        cmocka_unit_test(occlusion_asks_every_sample_the_box_touches),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
