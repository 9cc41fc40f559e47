/* --stats' stages add up honestly (render/stats.c): output written beside
 * the workers is inside their time and counts once, patch bounding is part
 * of setup, and a worker's wait at the end is a stage of its own. */
#include "test_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"

/* Made-up figures: 2 threads, 0.1 s setup, 0.2 s maps, 1.0 s of worker
 * stages (idle included), output 0.3 s of which 0.05 s at the end. */
static void staged_counts_each_second_once(void **state)
{
    (void)state;
    coil_render_stats s;
    memset(&s, 0, sizeof s);
    s.threads = 2;
    s.seconds_setup = 0.1;
    s.seconds_bound = 0.08; /* inside setup */
    s.seconds_shadow = 0.2;
    s.seconds_dice = 0.2;
    s.seconds_shade = 0.1;
    s.seconds_sample = 0.4;
    s.seconds_filter = 0.1;
    s.seconds_bucket = 0.05;
    s.seconds_wait = 0.05;
    s.seconds_idle = 0.1;
    s.seconds_output = 0.3;
    s.seconds_output_tail = 0.05;
    assert_true(fabs(coil_render_stats_staged(&s) - (0.1 + 0.2 + 1.0 / 2 + 0.05)) < 1e-12);
    s.threads = 0; /* nothing rendered: the sums as they are */
    assert_true(fabs(coil_render_stats_staged(&s) - (0.1 + 0.2 + 1.0 + 0.05)) < 1e-12);
}

/* A real render on 1 and 2 threads: the stages are disjoint spans inside
 * the render, so they never add up to more than it; the output's tail is
 * part of the output. */
static void staged_stays_inside_the_render(void **state)
{
    (void)state;
    const char *text = "Format 160 120 1\nPixelSamples 2 2\nOption \"limits\" \"bucketsize\" [16 16]\n"
                       "Projection \"perspective\" \"fov\" 40\nTranslate 0 0 4\nWorldBegin\n"
                       "LightSource \"distantlight\" 1 \"intensity\" 1\nSurface \"plastic\"\n"
                       "Sphere 1 -1 1 360\nWorldEnd\n";
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_string(ctx, text, "stats.rib", NULL, &scene), COIL_OK);
    for (int threads = 1; threads <= 2; threads++) {
        coil_render_settings set;
        coil_render_settings_init(&set);
        set.write_files = 0;
        set.threads = threads;
        coil_image *img = NULL;
        set.image_out = &img;
        coil_render_stats st;
        assert_int_equal(coil_render(ctx, scene, &set, &st), COIL_OK);
        assert_int_equal(st.threads, threads);
        assert_true(st.seconds_output_tail >= 0.0 && st.seconds_output_tail <= st.seconds_output);
        assert_true(st.seconds_idle >= 0.0);
        assert_true(coil_render_stats_staged(&st) <= st.seconds_total);
        coil_image_free(img);
    }
    coil_scene_free(scene);
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(staged_counts_each_second_once),
        cmocka_unit_test(staged_stays_inside_the_render),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
