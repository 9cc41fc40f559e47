/* Inputs that once crashed, hung or misbehaved (most found by the fuzz
 * targets in fuzz/), fed through the same functions again; and the
 * robustness guarantees that need more than a tests/bad/ file: unreadable
 * files, and RIB written for other RenderMan renderers. */
#include "test_common.h"
#include "ctx_fixture.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "coil/coil.h"
#include "image/image.h"
#include "scene/scene.h"
#include "shadow/shadow.h"

static const char *data_dir(void)
{
    const char *d = getenv("COIL_TEST_DATA");
    assert_non_null(d);
    return d;
}

static void data_path(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", data_dir(), name);
}

typedef struct warnings {
    int count;
    char text[64][512];
} warnings;

static void collect(void *user, const char *message)
{
    warnings *w = user;
    if (w->count < 64) snprintf(w->text[w->count], sizeof w->text[0], "%s", message);
    w->count++;
}

static void silent(void *user, const char *message)
{
    (void)user;
    (void)message;
}

/* fuzz_scene: `Curves "cubic" [] ...` read an empty integer array before
 * any integer buffer existed and formed NULL + 0 (UBSan). It must fail
 * cleanly, and the fuzzer's original input too. */
static void empty_int_array_fails_cleanly(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_string(ctx, "WorldBegin\nCurves \"cubic\" [] \"nonperiodic\"\nWorldEnd\n",
                                            "t.rib", NULL, &scene),
                     COIL_ERROR_INPUT);
    assert_string_equal(coil_context_error(ctx), "t.rib:2:1: error: Curves: missing \"P\"");
    assert_null(scene);
    char path[4096];
    data_path(path, sizeof path, "regressions/scene_empty_int_array.rib");
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_ERROR_INPUT);
    assert_null(scene);
    coil_context_free(ctx);
}

/* fuzz_scene: the demo with the camera moved inside the head. Triangles
 * crossing the eye plane were split 40 levels deep in every bucket and the
 * render never finished; now it takes a fraction of a second. */
static void camera_inside_geometry_finishes(void **state)
{
    (void)state;
    char path[4096];
    data_path(path, sizeof path, "regressions/scene_eye_plane_hang.rib");
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_OK);
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 2;
    coil_image *img = NULL;
    s.image_out = &img;
    /* The hang took minutes: the test harness's timeout catches it. */
    coil_status st = coil_render(ctx, scene, &s, NULL);
    if (st != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    assert_non_null(img);
    assert_int_equal(img->width, 640);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* Renders a loaded scene as the scene fuzzer does: 16 x 12 pixels, one
 * sample, 16-texel shadow maps, nothing written. */
static coil_status render_tiny(coil_context *ctx, coil_scene *scene)
{
    for (coil_scene *f = scene; f; f = f->next_frame) {
        f->options.xres = 16;
        f->options.yres = 12;
        f->options.xsamples = f->options.ysamples = 1;
        f->options.ndisplays = 0;
        for (int i = 0; i < f->nlights; i++) f->lights[i].shadow.resolution = 16;
    }
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 1;
    return coil_render(ctx, scene, &s, NULL);
}

/* fuzz_scene: a point at 4e23 made the distant light's shadow camera
 * degenerate, and shadow lookups converted NaN map coordinates to int
 * (UBSan float-cast-overflow). Lookups outside the map, NaN included, now
 * see nothing in front. */
static void shadow_lookup_outside_the_map(void **state)
{
    (void)state;
    float depth[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    coil_depth_map m = {2, 2, depth};
    assert_near(coil_pcf_shadowed(&m, 1.0f, 1.0f, 5.0f, 0.5f, 4, 1, 0.0f, 0), 1.0, 1e-6); /* inside: shadowed */
    assert_near(coil_pcf_shadowed(&m, NAN, 1.0f, 5.0f, 0.5f, 4, 1, 0.0f, 0), 0.0, 1e-6);
    assert_near(coil_pcf_shadowed(&m, 1e30f, -1e30f, 5.0f, 0.5f, 4, 1, 0.0f, 0), 0.0, 1e-6);
    assert_near(coil_pcf_shadowed(&m, INFINITY, 1.0f, 5.0f, 0.5f, 4, 0, 0.0f, 7), 0.0, 1e-6);
    uint32_t start[5] = {0, 1, 1, 1, 1};
    float z[1] = {1.0f}, vis[1] = {0.25f};
    coil_deep_map d = {2, 2, start, z, vis};
    assert_near(coil_deep_visibility(&d, 0.5f, 0.5f, 5.0f, 0.0f, 1, 1, 0.0f, 0), 0.25, 1e-6);
    assert_near(coil_deep_visibility(&d, NAN, NAN, 5.0f, 0.5f, 4, 1, 0.0f, 0), 1.0, 1e-6);
    assert_near(coil_deep_visibility(&d, -3e9f, 0.5f, 5.0f, 0.5f, 4, 1, 0.0f, 0), 1.0, 1e-6);

    char path[4096];
    data_path(path, sizeof path, "regressions/scene_shadow_nan_lookup.rib");
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_OK);
    coil_status st = render_tiny(ctx, scene);
    if (st != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* fuzz_scene: subdivision meshes with a fold (two faces sharing two edges)
 * and faces running the same way along an edge, with creases and
 * "interpolateboundary": OpenSubdiv's irregular patches read uninitialised
 * memory on them and a later mesh crashed. They are skipped with a
 * warning now; the file then stops at its own syntax error. */
static void folded_subdivision_meshes_are_skipped(void **state)
{
    (void)state;
    char path[4096];
    data_path(path, sizeof path, "regressions/scene_subdiv_fold.rib");
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "scene_subdiv_fold.rib:11:"));
    assert_null(scene);
    coil_context_free(ctx);
}

/* fuzz_exr: an EXR whose first channel is one coil does not read (a name
 * sorting after "R") crashed inside OpenEXRCore 3.1's unpacker, which
 * wrote through the NULL pointer meant to skip it. Unused channels are now
 * decoded into scratch memory; the file reads as the 4 x 3 image it is. */
static void exr_with_unused_first_channel_reads(void **state)
{
    (void)state;
    char path[4096];
    data_path(path, sizeof path, "regressions/exr_unused_channel_first.exr");
    coil_image img;
    coil_status st = coil_image_read_exr(test_ctx(), path, &img);
    if (st != COIL_OK) fail_msg("%s", TEST_ERROR);
    assert_int_equal(img.width, 4);
    assert_int_equal(img.height, 3);
    assert_null(img.z);
    for (int i = 0; i < 12; i++) assert_near(img.rgba[i * 4 + 3], 1.0, 0.0); /* no A channel: opaque */
    free(img.rgba);
}

/* fuzz_exr: a damaged header of under 1 KB claimed a data window of
 * 2.7 GB of pixels and the reader allocated them before finding that the
 * chunks were missing or could not hold them. The chunk table is now
 * checked first. The PNG
 * reader has the same guard (deflate compresses at most 1032:1): a 74-byte
 * file claiming 16384 x 16384 pixels is refused as truncated. */
static void tiny_files_claiming_huge_images_are_refused(void **state)
{
    (void)state;
    char path[4096];
    coil_image img;
    data_path(path, sizeof path, "regressions/exr_huge_window_no_chunks.exr");
    assert_int_equal(coil_image_read_exr(test_ctx(), path, &img), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "truncated or corrupt OpenEXR file"));
    assert_null(img.rgba);
    /* Its chunks present, but the first claiming 1.6 GB of pixels from 459
     * bytes: more than any lossless codec packs, refused before allocating. */
    data_path(path, sizeof path, "regressions/exr_huge_window_bad_chunk.exr");
    assert_int_equal(coil_image_read_exr(test_ctx(), path, &img), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "too few for its 1610613312 bytes of pixels"));
    assert_null(img.rgba);
    /* DWAA, which OpenEXRCore 3.1 cannot decode at all, over 8388611 x 20
     * pixels: refused from the header (newer libraries decode it). */
    data_path(path, sizeof path, "regressions/exr_dwaa_huge_window.exr");
    assert_int_equal(coil_image_read_exr(test_ctx(), path, &img), COIL_ERROR_INPUT);
    assert_null(img.rgba);
    data_path(path, sizeof path, "regressions/png_huge_header_no_data.png");
    assert_int_equal(coil_image_read_png(test_ctx(), path, &img), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "truncated or corrupt PNG: the file is too short for the image its header describes"));
    assert_null(img.rgba);
}

/* A file that exists but cannot be read: a scene, an archive, an OBJ. Git
 * keeps no modes, so the file is made unreadable here; root reads anyway,
 * so the test is skipped as root. */
static void unreadable_files_fail_with_their_name(void **state)
{
    (void)state;
    if (geteuid() == 0) {
        print_message("running as root, which can read a mode-000 file: skipped\n");
        skip();
    }
    char dir[] = "/tmp/coil-unreadable-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char locked[600], obj[600], main_rib[600], obj_rib[600];
    snprintf(locked, sizeof locked, "%s/locked.rib", dir);
    snprintf(obj, sizeof obj, "%s/locked.obj", dir);
    snprintf(main_rib, sizeof main_rib, "%s/main.rib", dir);
    snprintf(obj_rib, sizeof obj_rib, "%s/obj.rib", dir);
    FILE *f = fopen(locked, "w");
    fputs("WorldBegin\nWorldEnd\n", f);
    fclose(f);
    f = fopen(obj, "w");
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", f);
    fclose(f);
    f = fopen(main_rib, "w");
    fputs("# includes an unreadable file\nReadArchive \"locked.rib\"\n", f);
    fclose(f);
    f = fopen(obj_rib, "w");
    fputs("WorldBegin\n  Geometry \"obj\" \"filename\" \"locked.obj\"\nWorldEnd\n", f);
    fclose(f);
    assert_int_equal(chmod(locked, 0), 0);
    assert_int_equal(chmod(obj, 0), 0);

    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    char want[2048];
    assert_int_equal(coil_scene_load_file(ctx, locked, &scene), COIL_ERROR_INPUT);
    snprintf(want, sizeof want, "cannot open '%s': Permission denied", locked);
    assert_string_equal(coil_context_error(ctx), want);
    assert_null(scene);
    assert_int_equal(coil_scene_load_file(ctx, main_rib, &scene), COIL_ERROR_INPUT);
    snprintf(want, sizeof want, "%s:2:1: error: cannot open 'locked.rib': Permission denied", main_rib);
    assert_string_equal(coil_context_error(ctx), want);
    assert_int_equal(coil_scene_load_file(ctx, obj_rib, &scene), COIL_ERROR_INPUT);
    snprintf(want, sizeof want,
             "%s:2:3: error: Geometry \"obj\": locked.obj: cannot open: Permission denied", obj_rib);
    assert_string_equal(coil_context_error(ctx), want);
    assert_null(scene);
    coil_context_free(ctx);

    /* The readers coil uses for shadow maps and textures. */
    coil_image img;
    assert_int_equal(coil_image_read_exr(test_ctx(), obj, &img), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "Permission denied"));
    assert_int_equal(coil_image_read_png(test_ctx(), obj, &img), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "Permission denied"));

    unlink(locked);
    unlink(obj);
    unlink(main_rib);
    unlink(obj_rib);
    rmdir(dir);
}

/* RIB written for other RenderMan renderers: every request outside coil's
 * subset is named once (with its line), unknown RSL shaders fall back to
 * defaultsurface (lights are skipped), and the sphere renders. */
static void foreign_rib_loads_warns_once_and_renders(void **state)
{
    (void)state;
    char path[4096];
    data_path(path, sizeof path, "foreign.rib");
    coil_context *ctx = coil_context_new();
    warnings *w = calloc(1, sizeof *w);
    assert_non_null(w);
    coil_context_set_warning_handler(ctx, collect, w);
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_file(ctx, path, &scene);
    if (st != COIL_OK) fail_msg("load: %s", coil_context_error(ctx));

    /* Once per request name although Bound appears four times (one inside
     * EditAttributeBegin, skipped silently) and someRSLshader twice. */
    static const char *const once[] = {
        "'Shutter' is not supported by coil; skipped",
        "'Displacement' is not supported by coil; skipped",
        "'Bound' is not supported by coil; skipped",
        "'Detail' is not supported by coil; skipped",
        "'TrimCurve' is not supported by coil; skipped",
        "'Blobby' is not supported by coil; skipped",
        "Procedural \"RunProgram\" is not supported by coil; skipped",
        "Procedural \"DelayedReadArchive\": cannot open 'not_there.rib': No such file or directory; it draws nothing",
        "'MotionBegin' is not supported by coil; skipped",
        "'EditAttributeBegin' is not supported by coil; skipped",
        "'Resource' is not supported by coil; skipped",
        "surface shader \"someRSLshader\" not found; using defaultsurface",
        "surface shader \"anotherRSLshader\" not found; using defaultsurface",
        "light shader \"areaLightRSL\" not found; the light is skipped",
        "Basis: an explicit basis matrix applies to patches; Curves keep the last named basis",
        "Atmosphere \"fog\" is not supported by coil; ignored",
    };
    for (size_t i = 0; i < sizeof once / sizeof once[0]; i++) {
        int n = 0;
        for (int k = 0; k < w->count && k < 64; k++)
            if (strstr(w->text[k], once[i])) {
                n++;
                /* "path:line:col: warning: ..." */
                assert_int_equal(strncmp(w->text[k], path, strlen(path)), 0);
                assert_non_null(strstr(w->text[k], ": warning: "));
            }
        if (n != 1) fail_msg("\"%s\": %d warnings, expected 1", once[i], n);
    }
    /* The Bound warning is at its first use, line 24. */
    int found = 0;
    for (int k = 0; k < w->count && k < 64; k++) {
        char want[4200];
        snprintf(want, sizeof want, "%s:24:5: warning: 'Bound' is not supported by coil; skipped", path);
        found |= strcmp(w->text[k], want) == 0;
    }
    assert_true(found);
    assert_int_equal(coil_scene_warning_count(scene), w->count);
    assert_true(w->count <= 64);

    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 1;
    coil_image *img = NULL;
    s.image_out = &img;
    st = coil_render(ctx, scene, &s, NULL);
    if (st != COIL_OK) fail_msg("render: %s", coil_context_error(ctx));
    /* Only the last sphere is drawn: centred, about 13 pixels in radius on
     * 64 x 48 (fov 40 over the 48 rows, 5 units away). */
    assert_int_equal(img->width, 64);
    assert_int_equal(img->height, 48);
    const float *centre = img->rgba + (24 * 64 + 32) * 4;
    assert_near(centre[3], 1.0, 1e-4);
    assert_true(centre[0] > 0.05f); /* lit by the distant light */
    double coverage = 0.0;
    for (int i = 0; i < 64 * 48; i++) coverage += img->rgba[i * 4 + 3];
    double r = 2.7474774 / 5.0 * 24.0; /* cot(20 deg) / distance * half height */
    assert_near(coverage, 3.14159265 * r * r, 0.05 * 3.14159265 * r * r);
    assert_near(img->rgba[3], 0.0, 1e-6);
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
    free(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(empty_int_array_fails_cleanly),
        cmocka_unit_test(camera_inside_geometry_finishes),
        cmocka_unit_test(shadow_lookup_outside_the_map),
        cmocka_unit_test(exr_with_unused_first_channel_reads),
        cmocka_unit_test(folded_subdivision_meshes_are_skipped),
        cmocka_unit_test(tiny_files_claiming_huge_images_are_refused),
        cmocka_unit_test(unreadable_files_fail_with_their_name),
        cmocka_unit_test(foreign_rib_loads_warns_once_and_renders),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
