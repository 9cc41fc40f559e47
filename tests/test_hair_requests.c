/* The hair requests of the scene format (docs/scene-format.md, "Hair"):
 * the whole pipeline from a scene string to a Curves primitive, its counts,
 * widths, hair flag and placement on the head, the variants of each step,
 * and a small render. Bad inputs are in tests/bad/hair_*.rib. */
#include "test_common.h"
#include "ctx_fixture.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "coil/coil.h"
#include "geometry/mesh_data.h"
#include "hair/head_sdf.h"
#include "hair/scalp.h"
#include "image/image.h"
#include "scene/scene.h"
#include "util/vecmath.h"

#define LIMIT ((size_t)1 << 30)

/* The built-in head at detail 1 has 141 triangles in its "scalp" group. */
static int scalp_triangles(int detail)
{
    char err[256];
    coil_mesh_data head;
    assert_int_equal(coil_head_build(test_ctx(), detail, &head), COIL_OK);
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const char *group[] = {"scalp"};
    sel.groups = group;
    sel.ngroups = 1;
    coil_scalp scalp;
    assert_int_equal(coil_scalp_select(&head, &sel, LIMIT, &scalp, err, sizeof err), COIL_OK);
    int n = scalp.ntris;
    coil_scalp_free(&scalp);
    coil_mesh_data_free(&head);
    return n;
}

static void count_warning(void *user, const char *message)
{
    (void)message;
    (*(int *)user)++;
}

static coil_scene *load(const char *text, int *warnings)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    int count = 0;
    coil_context_set_warning_handler(ctx, count_warning, &count);
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "hair.rib", NULL, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    coil_context_free(ctx);
    if (warnings) *warnings = count;
    return scene;
}

/* The message of a scene that must fail, and its status. */
static coil_status load_error(const char *text, char *msg, size_t len)
{
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "hair.rib", NULL, &scene);
    assert_null(scene);
    snprintf(msg, len, "%s", coil_context_error(ctx));
    coil_context_free(ctx);
    return st;
}

static const coil_primitive *only_curves(const coil_scene *scene)
{
    const coil_primitive *found = NULL;
    for (int i = 0; i < scene->nprims; i++)
        if (scene->prims[i].kind == COIL_PRIM_CURVES) {
            assert_null(found);
            found = &scene->prims[i];
        }
    assert_non_null(found);
    return found;
}

/* Placed by Translate 0.1 -0.2 3, Scale 2 2 2: p_camera = 2 p + t (the
 * camera is the world here), so p = (p_camera - t) / 2. */
static coil_vec3 to_object(coil_vec3 q) { return v3((q.x - 0.1f) * 0.5f, (q.y + 0.2f) * 0.5f, (q.z - 3.0f) * 0.5f); }

static const char *pipeline_scene =
    "WorldBegin\n"
    "Translate 0.1 -0.2 3\n"
    "Scale 2 2 2\n"
    "Surface \"hair\" \"Kd\" 0.5 \"Ks\" 0.5 \"Kn\" 0.1 \"Kb\" 1 \"Fr\" 1 \"Ft\" 0\n"
    "Color [0.02 0.015 0.012]\n"
    "HairBegin \"builtin\" \"detail\" 1\n"
    "  Translate 5 5 5\n" /* ignored: the hair stays where HairBegin put the head */
    "  HairScalp \"group\" [\"scalp\"]\n"
    "  HairControlCurves \"length\" 0.3 \"segments\" 3 \"normal\" \"smooth\"\n"
    "  HairStyle \"comb\" \"direction\" [0 0 -1] \"strength\" 1 \"falloff\" 0.1\n"
    "  HairStyle \"gravity\" \"strength\" 2 \"stiffness\" 1\n"
    "  HairDuplicate 2 \"seed\" 1\n"
    "  HairStyle \"length\" \"range\" [0.8 1] \"seed\" 2\n"
    "  HairPolyline \"segments\" 4\n"
    "  HairEmit \"rootwidth\" 0.004 \"tipwidth\" 0.001\n"
    "HairEnd\n"
    "WorldEnd\n";

static void pipeline_gives_placed_hair(void **state)
{
    (void)state;
    int warnings = -1;
    coil_scene *scene = load(pipeline_scene, &warnings);
    assert_int_equal(warnings, 0); /* every documented parameter is declared */
    const coil_primitive *prim = only_curves(scene);
    const coil_curves *c = prim->u.curves;
    int controls = scalp_triangles(1);
    assert_int_equal(controls, 141);
    assert_int_equal(c->ncurves, controls * (2 + 1)); /* two copies each, and the control */
    assert_false(c->cubic);
    assert_int_equal(prim->attr->hair, 1);
    assert_non_null(c->width);
    assert_null(c->Cs);

    char err[256];
    coil_mesh_data head;
    assert_int_equal(coil_head_build(test_ctx(), 1, &head), COIL_OK);
    coil_head_sdf sdf;
    assert_int_equal(coil_head_sdf_build(&head, LIMIT, &sdf, err, sizeof err), COIL_OK);
    for (int i = 0; i < c->ncurves; i++) {
        assert_int_equal(c->nverts[i], 3 * 4 + 1); /* 3 spans x 4 segments + 1 */
        const coil_vec3 *P = c->P + c->first_vertex[i];
        const float *w = c->width + c->first_varying[i];
        /* widths in camera units: object widths times the scale 2 */
        assert_near(w[0], 0.008, 1e-6);
        assert_near(w[c->nverts[i] - 1], 0.002, 1e-6);
        for (int j = 1; j < c->nverts[i]; j++) assert_true(w[j] <= w[j - 1] + 1e-7f);
        /* the root on the head, every other point outside it by the offset */
        assert_near(coil_head_sdf_query(&sdf, to_object(P[0])).distance, 0.0, 1e-3);
        for (int j = 1; j < c->nverts[i]; j++)
            assert_true(coil_head_sdf_query(&sdf, to_object(P[j])).distance >= 0.002f * 0.99f);
    }
    coil_head_sdf_free(&sdf);
    coil_mesh_data_free(&head);
    coil_scene_free(scene);
}

/* The text of a hair block on the detail-1 head with `steps` inside. */
static coil_scene *load_block(const char *steps)
{
    char text[4096];
    snprintf(text, sizeof text,
             "WorldBegin\nSurface \"hair\"\nHairBegin \"builtin\" \"detail\" 1\n"
             "HairScalp \"group\" [\"scalp\"]\n%s\nHairEnd\nWorldEnd\n", steps);
    return load(text, NULL);
}

static void step_variants(void **state)
{
    (void)state;
    /* keepcontrols 0: the copies only */
    coil_scene *scene = load_block("HairControlCurves \"segments\" 2\nHairDuplicate 3 \"keepcontrols\" 0\n"
                                   "HairPolyline \"segments\" 1\nHairEmit");
    assert_int_equal(only_curves(scene)->u.curves->ncurves, 141 * 3);
    assert_int_equal(only_curves(scene)->u.curves->nverts[0], 3);
    coil_scene_free(scene);
    /* interpolation: the controls and the new hairs */
    scene = load_block("HairControlCurves\nHairInterpolate 500 \"neighbours\" 2 \"seed\" 4\nHairEmit");
    assert_int_equal(only_curves(scene)->u.curves->ncurves, 141 + 500);
    coil_scene_free(scene);
    /* stray hairs: delete three (one named twice), reshape and offset others */
    scene = load_block("HairControlCurves \"segments\" 2\n"
                       "HairStray \"delete\" [0 5 5 140]\n"
                       "HairStray \"offset\" 3 [0 -0.05 0] \"ramp\" 0\n"
                       "HairStray \"reshape\" 4 \"P\" [0 0 0  0 2 0  0 3 0  0 4 0]\nHairEmit");
    const coil_curves *c = only_curves(scene)->u.curves;
    assert_int_equal(c->ncurves, 141 - 3);
    assert_int_equal(c->nverts[4], 4);
    coil_scene_free(scene);
    /* adaptive polylines keep every control point: at least as many points */
    scene = load_block("HairControlCurves \"segments\" 4\nHairStyle \"curl\" \"amplitude\" 0.01\n"
                       "HairPolyline \"maxangle\" 5 \"maxsegments\" 8\nHairEmit \"Cs\" [0.2 0.1 0.05] "
                       "\"colourvariation\" 0.5 \"seed\" 3");
    c = only_curves(scene)->u.curves;
    assert_int_equal(c->ncurves, 141);
    assert_non_null(c->Cs);
    /* the colour is per strand, each within 1 +- 0.5 of the given one */
    for (int i = 0; i < c->ncurves; i++) {
        coil_color first = c->Cs[c->first_varying[i]], last = c->Cs[c->first_varying[i] + c->nverts[i] - 1];
        assert_near(first.r, last.r, 0);
        assert_true(first.r >= 0.1f - 1e-6f && first.r <= 0.3f + 1e-6f);
        assert_near(first.g / first.r, 0.5, 1e-5);
    }
    coil_scene_free(scene);
    /* explicit controls with no scalp, the cut, collision off */
    scene = load("WorldBegin\nHairBegin \"builtin\"\nHairCollision \"off\"\n"
                 "HairControlCurves \"nvertices\" [3 2] \"P\" [0 2 0  0 2.5 0  0 3 0   1 2 0  1 3 0]\n"
                 "HairStyle \"cut\" \"length\" 0.5\nHairPolyline \"segments\" 2\nHairEmit\nHairEnd\nWorldEnd\n",
                 NULL);
    c = only_curves(scene)->u.curves;
    assert_int_equal(c->ncurves, 2);
    assert_near(c->P[c->first_vertex[0] + c->nverts[0] - 1].y, 2.5, 1e-5);
    assert_near(c->P[c->first_vertex[1] + c->nverts[1] - 1].y, 2.5, 1e-5);
    coil_scene_free(scene);
}

/* Hair is marked for the hair shadow maps; the attributes after it are not. */
static void hair_flag(void **state)
{
    (void)state;
    coil_scene *scene = load("WorldBegin\n"
                             "AttributeBegin\nAttribute \"coil\" \"hair\" [1]\n"
                             "Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 1 0 1 1] \"constantwidth\" 0.01\n"
                             "AttributeEnd\n"
                             "Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 1 0 1 1]\n"
                             "HairBegin \"builtin\" \"detail\" 1\nHairScalp \"group\" [\"scalp\"]\n"
                             "HairControlCurves\nHairEmit\nSphere 1 -1 1 360\nHairEnd\nWorldEnd\n",
                             NULL);
    assert_int_equal(scene->nprims, 4);
    assert_int_equal(scene->prims[0].attr->hair, 1);
    assert_int_equal(scene->prims[1].attr->hair, 0);
    assert_int_equal(scene->prims[2].kind, COIL_PRIM_CURVES);
    assert_int_equal(scene->prims[2].attr->hair, 1);
    assert_int_equal(scene->prims[3].kind, COIL_PRIM_SPHERE);
    assert_int_equal(scene->prims[3].attr->hair, 0);
    coil_scene_free(scene);
}

static void errors_name_the_request(void **state)
{
    (void)state;
    char msg[1024];
    assert_int_equal(load_error("WorldBegin\nHairBegin \"builtin\"\nHairStyle \"gravity\"\n", msg, sizeof msg),
                     COIL_ERROR_INPUT);
    assert_string_equal(msg, "hair.rib:3:1: error: HairStyle: no hair curves yet (HairControlCurves makes them)");
    assert_int_equal(load_error("WorldBegin\nHairBegin \"builtin\"\nHairScalp \"group\" [\"scalp\"]\n"
                                "HairControlCurves \"segments\" 0\n", msg, sizeof msg),
                     COIL_ERROR_INPUT);
    assert_string_equal(msg, "hair.rib:4:19: error: HairControlCurves: \"segments\" must be an integer from 1 to 10000, "
                             "got 0");
    assert_int_equal(load_error("WorldBegin\nHairBegin \"builtin\"\nHairBegin \"builtin\"\n", msg, sizeof msg),
                     COIL_ERROR_INPUT);
    assert_string_equal(msg, "hair.rib:3:1: error: HairBegin: hair blocks do not nest (HairBegin at hair.rib:2:1 "
                             "is open)");
    assert_int_equal(load_error("WorldBegin\nAttributeBegin\nHairBegin \"builtin\"\nAttributeEnd\nHairEnd\n", msg,
                                sizeof msg),
                     COIL_ERROR_INPUT);
    assert_string_equal(msg, "hair.rib:5:1: error: HairEnd: the block holding HairBegin (hair.rib:3:1) was closed "
                             "before HairEnd");
    assert_int_equal(load_error("WorldBegin\nHairBegin \"builtin\"\nHairCollision \"maybe\"\n", msg, sizeof msg),
                     COIL_ERROR_INPUT);
    assert_string_equal(msg, "hair.rib:3:15: error: HairCollision: unknown mode \"maybe\" (use \"on\" or \"off\")");
}

/* HairScalp "mask": a PNG relative to the scene's directory selects the
 * same triangles as the library given the same mask as floats. */
static void mask_selection(void **state)
{
    (void)state;
    char tmpl[] = "/tmp/coil_hairmask_XXXXXX";
    char *dir = mkdtemp(tmpl);
    assert_non_null(dir);
    char path[512], err[256];
    snprintf(path, sizeof path, "%s/mask.png", dir);
    /* 4 x 4: the top two rows (t < 0.5) white, the rest black */
    float rgba[4 * 4 * 4], grey[16];
    for (int i = 0; i < 16; i++) {
        float v = i < 8 ? 1.0f : 0.0f;
        rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = v;
        rgba[4 * i + 3] = 1.0f;
        grey[i] = v;
    }
    coil_display display = {.path = path, .format = COIL_DISPLAY_PNG, .channels = COIL_CHANNEL_RGB, .bits = 8};
    coil_context *ctx = coil_context_new();
    coil_image_sink *sink = NULL;
    assert_int_equal(coil_sink_open(ctx, &display, 4, 4, &sink), COIL_OK);
    assert_int_equal(coil_sink_write_rows(ctx, sink, 4, rgba, NULL), COIL_OK);
    assert_int_equal(coil_sink_finish(ctx, sink), COIL_OK);

    coil_scene *scene = NULL;
    const char *text = "WorldBegin\nHairBegin \"builtin\" \"detail\" 2\n"
                       "HairScalp \"group\" [\"scalp\"] \"mask\" \"mask.png\"\nHairControlCurves\nHairEmit\n"
                       "HairEnd\nWorldEnd\n";
    if (coil_scene_load_string(ctx, text, "mask.rib", dir, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    int got = only_curves(scene)->u.curves->ncurves;
    coil_scene_free(scene);
    coil_context_free(ctx);

    coil_mesh_data head;
    assert_int_equal(coil_head_build(test_ctx(), 2, &head), COIL_OK);
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const char *group[] = {"scalp"};
    sel.groups = group;
    sel.ngroups = 1;
    sel.mask = grey;
    sel.mask_width = sel.mask_height = 4;
    coil_scalp scalp;
    assert_int_equal(coil_scalp_select(&head, &sel, LIMIT, &scalp, err, sizeof err), COIL_OK);
    assert_int_equal(got, scalp.ntris);
    assert_true(got > 0 && got < 606); /* a real part of the detail-2 scalp */
    coil_scalp_free(&scalp);
    coil_mesh_data_free(&head);
    unlink(path);
    rmdir(dir);
}

/* A tiny render: hair alone covers part of the frame; on the head it adds
 * to the head's coverage. */
static double coverage(const char *body)
{
    char text[4096];
    snprintf(text, sizeof text,
             "Format 48 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n"
             "Translate 0 -0.4 3\nRotate 180 0 1 0\nWorldBegin\nLightRig \"threepoint\"\n%s\nWorldEnd\n", body);
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "hair.rib", NULL, &scene) != COIL_OK)
        fail_msg("load: %s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 1;
    coil_image *img = NULL;
    s.image_out = &img;
    if (coil_render(ctx, scene, &s, NULL) != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    double a = 0;
    for (int i = 0; i < img->width * img->height; i++) a += img->rgba[4 * i + 3];
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return a;
}

static void renders(void **state)
{
    (void)state;
    const char *hair = "Surface \"hair\" \"Ft\" 0\nColor [0.02 0.02 0.02]\nHairBegin \"builtin\" \"detail\" 1\n"
                       "HairScalp \"group\" [\"scalp\"]\nHairControlCurves \"length\" 0.4\n"
                       "HairStyle \"gravity\" \"strength\" 2\nHairDuplicate 4\nHairPolyline \"segments\" 4\n"
                       "HairEmit \"rootwidth\" 0.01\nHairEnd\n";
    char both[2048];
    snprintf(both, sizeof both, "AttributeBegin\nSurface \"matte\"\nGeometry \"head\" \"detail\" 1\nAttributeEnd\n%s", hair);
    double hair_alone = coverage(hair);
    double head_alone = coverage("Surface \"matte\"\nGeometry \"head\" \"detail\" 1\n");
    double head_and_hair = coverage(both);
    assert_true(hair_alone > 20.0); /* pixels' worth of alpha out of 2,304 */
    assert_true(head_and_hair > head_alone + 5.0);
    assert_true(head_and_hair < 48.0 * 48.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pipeline_gives_placed_hair),
        cmocka_unit_test(step_variants),
        cmocka_unit_test(hair_flag),
        cmocka_unit_test(errors_name_the_request),
        cmocka_unit_test(mask_selection),
        cmocka_unit_test(renders),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
