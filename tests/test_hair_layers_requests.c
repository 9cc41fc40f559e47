/* HairLayers through the scene loader and the renderer: layers become mesh
 * primitives marked as hair with their own surfaces, bad inputs are errors
 * at file:line:col before anything is made. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "scene/scene.h"
#include "render_fixture.h"

#define HEADER                                                                                                       \
    "Format 48 36 1\nProjection \"perspective\" \"fov\" 30\nPixelSamples 2 2\n"                                     \
    "Scale 1 1 -1\nTranslate 0 0 -2.7\nRotate 12 1 0 0\nTranslate 0 -0.5 0\nWorldBegin\n"                           \
    "LightSource \"distantlight\" 1 \"from\" [0 1 -1] \"to\" [0 0 0]\n"

static const char *const good_block =
    "Surface \"hairlayer\" \"Ks\" 0.1\nColor [0.1 0.05 0.02]\n"
    "HairBegin \"builtin\" \"detail\" 1\nHairScalp \"group\" [\"scalp\"]\n"
    "HairLayers 4 \"height\" 0.05 \"density\" 60 \"resolution\" 32 \"seed\" 2\nHairEnd\n";

static coil_status load(coil_context *ctx, const char *body, coil_scene **scene)
{
    char text[4096];
    snprintf(text, sizeof text, "%s%sWorldEnd\n", HEADER, body);
    coil_context_set_warning_handler(ctx, NULL, NULL);
    return coil_scene_load_string(ctx, text, "layers.coil", NULL, scene);
}

static void layers_are_hair_meshes_with_their_own_surfaces(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    if (load(ctx, good_block, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    assert_int_equal(scene->nprims, 4);
    for (int k = 0; k < 4; k++) {
        const coil_primitive *p = &scene->prims[k];
        assert_int_equal(p->kind, COIL_PRIM_MESH);
        assert_true(p->attr->hair);
        assert_false(p->attr->two_sided);
        assert_string_equal(p->attr->surface->desc->name, "hairlayer");
        assert_non_null(p->u.mesh->st);
        assert_non_null(p->u.mesh->N);
        if (k > 0) {
            /* one surface per layer (its maps); lower layers darker */
            assert_ptr_not_equal(p->attr->surface, scene->prims[k - 1].attr->surface);
            assert_true(p->attr->color.r > scene->prims[k - 1].attr->color.r);
        }
    }
    assert_near(scene->prims[3].attr->color.r, 0.1, 1e-6);
    assert_near(scene->prims[0].attr->color.r, 0.03, 1e-6);
    /* it renders: some hair over an empty background */
    coil_scene_free(scene);
    char text[4096];
    snprintf(text, sizeof text, "%s%sWorldEnd\n", HEADER, good_block);
    coil_image *img = render_text_in(ctx, text, "layers.coil");
    double alpha = 0;
    for (int i = 0; i < img->width * img->height; i++) alpha += img->rgba[4 * i + 3];
    assert_true(alpha > 2.0); /* a few pixels' worth: nothing drawn is 0 */
    assert_true(alpha < img->width * img->height);
    coil_image_free(img);
    coil_context_free(ctx);
}

/* The error must name the file, the line and the request. */
static void expect_error(const char *body, coil_status want, const char *where, const char *what)
{
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    coil_status st = load(ctx, body, &scene);
    if (st == COIL_OK) fail_msg("loaded: %s", body);
    assert_int_equal(st, want);
    const char *msg = coil_context_error(ctx);
    if (!strstr(msg, where) || !strstr(msg, "error: HairLayers") || !strstr(msg, what))
        fail_msg("message \"%s\" lacks \"%s\" or \"%s\"", msg, where, what);
    assert_null(scene);
    coil_context_free(ctx);
}

#define BLOCK(surface, layers)                                                                                        \
    surface "HairBegin \"builtin\" \"detail\" 1\nHairScalp \"group\" [\"scalp\"]\n" layers "\nHairEnd\n"
#define LAYER_SURFACE "Surface \"hairlayer\"\n"

static void bad_inputs_are_errors_at_their_place(void **state)
{
    (void)state;
    /* HEADER has 9 lines: the surface is line 10, HairBegin 11, HairScalp 12, HairLayers 13 */
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 10000000"), COIL_ERROR_LIMIT, "layers.coil:13:", "256");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 0"), COIL_ERROR_INPUT, "layers.coil:13:", "at least 1");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"height\" 0"), COIL_ERROR_INPUT, "layers.coil:13:15:",
                 "height");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"density\" 100000000"), COIL_ERROR_INPUT, "layers.coil:13:",
                 "density");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"resolution\" 1000000"), COIL_ERROR_INPUT, "layers.coil:13:",
                 "resolution");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"curlradius\" -1"), COIL_ERROR_INPUT, "layers.coil:13:",
                 "curlradius");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"layercolors\" [1 1 1]"), COIL_ERROR_INPUT, "layers.coil:13:",
                 "layercolors");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"maps\" \"no/such/maps\""), COIL_ERROR_INPUT,
                 "layers.coil:13:", "no/such/maps");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"shapemap\" \"missing.png\""), COIL_ERROR_INPUT,
                 "layers.coil:13:", "missing.png");
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 20 \"hieght\" 1"), COIL_ERROR_INPUT, "layers.coil:13:", "hieght");
    expect_error(BLOCK("Surface \"hair\"\n", "HairLayers 20"), COIL_ERROR_INPUT, "layers.coil:13:", "hairlayer");
    /* maps over the memory limit: refused before they are made */
    expect_error(BLOCK(LAYER_SURFACE, "HairLayers 256 \"resolution\" 4096"), COIL_ERROR_LIMIT, "layers.coil:13:",
                 "memory");
}

static void layers_need_a_scalp_and_a_block(void **state)
{
    (void)state;
    expect_error(LAYER_SURFACE "HairLayers 20\n", COIL_ERROR_INPUT, "layers.coil:11:", "HairBegin");
    expect_error(LAYER_SURFACE "HairBegin \"builtin\" \"detail\" 1\nHairLayers 20\nHairEnd\n", COIL_ERROR_INPUT,
                 "layers.coil:12:", "HairScalp");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(layers_are_hair_meshes_with_their_own_surfaces),
        cmocka_unit_test(bad_inputs_are_errors_at_their_place),
        cmocka_unit_test(layers_need_a_scalp_and_a_block),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
