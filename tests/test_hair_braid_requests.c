/* The cluster requests (HairTexture, HairCornrow, HairParting, HairTwist,
 * HairBraid; docs/scene-format.md) and the "cluster" shader, through the
 * scene loader and a tiny render. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "image/image.h"
#include "scene/scene.h"

#define HEAD_PRELUDE                                                                                                   \
    "Format 48 36 1\nPixelSamples 1 1\nProjection \"perspective\" \"fov\" 30\n"                                         \
    "Translate 0 -0.5 3\nWorldBegin\n"

static coil_context *new_context(void)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    return ctx;
}

static coil_scene *load_ok(coil_context *ctx, const char *text)
{
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "braid.rib", NULL, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    return scene;
}

static coil_status load_error(const char *text, char *msg, size_t len)
{
    coil_context *ctx = new_context();
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "braid.rib", NULL, &scene);
    assert_null(scene);
    snprintf(msg, len, "%s", coil_context_error(ctx));
    coil_context_free(ctx);
    return st;
}

static const coil_mesh *last_mesh(const coil_scene *scene)
{
    for (int i = scene->nprims - 1; i >= 0; i--)
        if (scene->prims[i].kind == COIL_PRIM_MESH) return scene->prims[i].u.mesh;
    return NULL;
}

/* Two hand-placed guides of 3 points: each twist is 3 wisps of
 * (3 - 1) * samples + 1 points, each wisp `layers` cylinders. */
static void twist_polygon_count(void **state)
{
    (void)state;
    coil_context *ctx = new_context();
    coil_scene *scene = load_ok(ctx, HEAD_PRELUDE
                                "HairBegin \"builtin\" \"detail\" 1\n"
                                "HairControlCurves \"nvertices\" [3 3] \"P\" [0 1 0  0 1.2 0  0 1.4 0.1  0.2 1 0  0.2 1.2 0  0.3 1.4 0]\n"
                                "HairTwist \"samples\" 4 \"sides\" 5 \"segments\" 3 \"layers\" 2 \"layerradii\" [1 0.7]\n"
                                "HairEnd\nWorldEnd\n");
    const coil_mesh *m = last_mesh(scene);
    assert_non_null(m);
    int per_cylinder = 5 * (2 * 4 * 3) * 2;
    assert_int_equal(m->ntris, 2 * 3 * 2 * per_cylinder);
    assert_non_null(m->st);
    assert_non_null(m->N);
    assert_non_null(m->Cs);
    assert_true(scene->prims[scene->nprims - 1].attr->hair);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* Cornrow rows on the built-in head: every vertex of the braids (camera
 * space here is object space moved by the camera's translation) stays
 * outside, which the library test measures with the signed distance; here
 * the request path runs and makes rows x wisps x layers cylinders. */
static void cornrows_and_parting(void **state)
{
    (void)state;
    coil_context *ctx = new_context();
    coil_scene *scene = load_ok(ctx, HEAD_PRELUDE
                                "HairTexture \"parting\" \"p\" \"pattern\" \"strips\" \"cells\" [1 22] \"resolution\" [64 64]\n"
                                "HairTexture \"strands\" \"s\" \"resolution\" [32 64] \"strands\" 20\n"
                                "HairBegin \"builtin\" \"detail\" 1\n"
                                "HairScalp \"group\" [\"scalp\"]\n"
                                "Surface \"cluster\" \"model\" \"plastic\" \"colormap\" \"p\" \"opacitymap\" \"p\"\n"
                                "HairParting \"strips\" \"cells\" [1 22]\n"
                                "HairCornrow \"u\" [0.93 0.43] \"v\" [0.2 0.8] \"rows\" 4 \"points\" 6\n"
                                "Surface \"cluster\" \"colormap\" \"s\" \"opacitymap\" \"s\" \"bumpmap\" \"s\"\n"
                                "HairBraid \"samples\" 2 \"sides\" 4 \"segments\" 1 \"layers\" 1\n"
                                "HairEnd\nWorldEnd\n");
    const coil_mesh *m = last_mesh(scene);
    assert_non_null(m);
    assert_int_equal(m->ntris, 4 * 3 * 4 * (5 * 2) * 2);
    /* the layer came first: the scalp's triangles */
    assert_true(scene->nprims >= 2);
    coil_render_settings rs;
    coil_render_settings_init(&rs);
    rs.threads = 1;
    rs.write_files = 0;
    coil_image *img = NULL;
    rs.image_out = &img;
    assert_int_equal(coil_render(ctx, scene, &rs, NULL), COIL_OK);
    assert_non_null(img);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

static void parting_guides(void **state)
{
    (void)state;
    coil_context *ctx = new_context();
    coil_scene *scene = load_ok(ctx, HEAD_PRELUDE
                                "HairBegin \"builtin\" \"detail\" 1\n"
                                "HairScalp \"group\" [\"scalp\"]\n"
                                "HairParting \"hexagons\" \"cells\" [12 6] \"layer\" 0 \"guides\" 1 \"length\" 0.2 \"segments\" 2\n"
                                "HairTwist \"samples\" 1 \"sides\" 3 \"segments\" 1 \"layers\" 1 \"clusters\" 2\n"
                                "HairEnd\nWorldEnd\n");
    const coil_mesh *m = last_mesh(scene);
    assert_non_null(m);
    int per_guide = 2 * 3 * 2 * 2; /* 2 wisps x 3 sides x 2 segments x 2 */
    assert_int_equal(m->ntris % per_guide, 0);
    int guides = m->ntris / per_guide;
    print_message("%d hexagon cells on the scalp\n", guides);
    assert_true(guides > 5 && guides < 72);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

static void expect_error(const char *body, const char *where, const char *what, coil_status status)
{
    char text[2048], msg[1024];
    snprintf(text, sizeof text, HEAD_PRELUDE "HairBegin \"builtin\" \"detail\" 1\n"
                                             "HairControlCurves \"nvertices\" [2] \"P\" [0 1 0  0 1.3 0]\n"
                                             "%s\nHairEnd\nWorldEnd\n", body);
    assert_int_equal(load_error(text, msg, sizeof msg), status);
    if (!strstr(msg, where) || !strstr(msg, what)) fail_msg("message \"%s\" lacks \"%s\" or \"%s\"", msg, where, what);
}

static void bad_requests(void **state)
{
    (void)state;
    expect_error("HairTwist \"sides\" 0", "braid.rib:8:11: error: HairTwist", "\"sides\"", COIL_ERROR_INPUT);
    expect_error("HairTwist \"clusterradius\" -1", "braid.rib:8:11", "\"clusterradius\"", COIL_ERROR_INPUT);
    expect_error("HairBraid \"radius\" -0.5", "braid.rib:8:11", "\"radius\"", COIL_ERROR_INPUT);
    expect_error("HairBraid \"segments\" 100000000", "braid.rib:8:11", "\"segments\"", COIL_ERROR_LIMIT);
    expect_error("HairTwist \"flatness\" 2", "braid.rib:8:11", "HairBraid", COIL_ERROR_INPUT);
    expect_error("HairTwist \"sidez\" 4", "braid.rib:8:11", "unknown parameter", COIL_ERROR_INPUT);
    expect_error("HairBraid \"layers\" 2 \"layerradii\" [1]", "braid.rib:8:22", "one radius per layer", COIL_ERROR_INPUT);
    expect_error("HairCornrow \"u\" [0 0.5] \"v\" [0.3 0.6] \"rows\" 3 \"points\" 1", "braid.rib:8:48", "\"points\"",
                 COIL_ERROR_INPUT);
    expect_error("HairCornrow \"start\" [0 1 0] \"end\" [0 1 0 1 1 1]", "braid.rib:8:29", "same number",
                 COIL_ERROR_INPUT);
    expect_error("HairParting \"triangles\"", "braid.rib:8:13", "unknown pattern", COIL_ERROR_INPUT);
    expect_error("HairParting \"squares\"", "braid.rib:8:1", "no scalp", COIL_ERROR_INPUT);
    expect_error("HairTexture \"strands\" \"x\" \"resolution\" [100000 4]", "braid.rib:8:1", "texture size",
                 COIL_ERROR_INPUT);
    expect_error("HairTexture \"strands\" \"x\" \"resolution\" [64 8192] \"strands\" 100000 \"maxwidth\" 64",
                 "braid.rib:8:1", "limit", COIL_ERROR_LIMIT);
    expect_error("Surface \"cluster\" \"model\" \"fur\"", "braid.rib:8", "model", COIL_ERROR_INPUT);
    char msg[512];
    assert_int_equal(load_error(HEAD_PRELUDE "HairTwist\nWorldEnd\n", msg, sizeof msg), COIL_ERROR_INPUT);
    assert_non_null(strstr(msg, "outside a hair block"));
    assert_int_equal(load_error(HEAD_PRELUDE "HairBegin \"builtin\" \"detail\" 1\nHairBraid\nHairEnd\nWorldEnd\n", msg,
                                sizeof msg),
                     COIL_ERROR_INPUT);
    assert_non_null(strstr(msg, "no guide curves"));
    /* A huge but valid request is refused as a limit before allocating. */
    coil_context *ctx = coil_context_new();
    coil_context_set_memory_limit(ctx, 64u << 20);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_string(ctx, HEAD_PRELUDE "HairBegin \"builtin\" \"detail\" 1\n"
                                                 "HairControlCurves \"nvertices\" [2] \"P\" [0 1 0  0 1.3 0]\n"
                                                 "HairBraid \"samples\" 1024 \"sides\" 256 \"segments\" 1024 \"clusters\" 16\n"
                                                 "HairEnd\nWorldEnd\n",
                                            "braid.rib", NULL, &scene),
                     COIL_ERROR_LIMIT);
    assert_null(scene);
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(twist_polygon_count),
        cmocka_unit_test(cornrows_and_parting),
        cmocka_unit_test(parting_guides),
        cmocka_unit_test(bad_requests),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
