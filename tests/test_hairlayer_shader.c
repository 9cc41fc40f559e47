/* The hairlayer surface (appendix A) through whole renders: Os times the
 * opacity map in colour and alpha, T from the tangent map in the layer's
 * (s, t, N) frame. Maps are registered in memory. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "coil/texture.h"
#include "render_fixture.h"

/* A constant 8x8 map of `channels` values v. */
static void constant_map(coil_context *ctx, const char *name, int channels, const float *v)
{
    float px[8 * 8 * 3];
    for (int i = 0; i < 64; i++)
        for (int c = 0; c < channels; c++) px[i * channels + c] = v[c];
    assert_int_equal(coil_texture_register(ctx, name, 8, 8, channels, px, COIL_WRAP_PERIODIC, COIL_WRAP_PERIODIC),
                     COIL_OK);
}

/* A square facing the camera (s along x, t along y) under a distant light
 * shining along -x, shaded by hairlayer with the given maps; returns the
 * centre pixel (rgba). */
static void render_square(const char *maps, float out[4])
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    const float one = 1.0f, half = 0.5f;
    const float along_s[3] = {1.0f, 0.5f, 0.5f}, along_t[3] = {0.5f, 1.0f, 0.5f};
    constant_map(ctx, "one", 1, &one);
    constant_map(ctx, "half", 1, &half);
    constant_map(ctx, "along_s", 3, along_s);
    constant_map(ctx, "along_t", 3, along_t);
    char text[2048];
    snprintf(text, sizeof text,
             "Format 8 8 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 2 2\n"
             "PixelFilter \"box\" 1 1\nWorldBegin\n"
             "LightSource \"distantlight\" 1 \"from\" [1 0 5] \"to\" [0 0 5] \"intensity\" 1\n"
             "Surface \"hairlayer\" \"Kd\" 0.5 \"Ks\" 0 \"Fr\" 1 \"Ft\" 1 \"tile\" 1 %s\n"
             "Polygon \"P\" [-2 -2 5  2 -2 5  2 2 5  -2 2 5] \"st\" [0 1  1 1  1 0  0 0]\nWorldEnd\n",
             maps);
    coil_image *img = render_text_in(ctx, text, "square.rib");
    memcpy(out, img->rgba + 4 * (4 * 8 + 4), 4 * sizeof(float));
    coil_image_free(img);
    coil_context_free(ctx);
}

/* Kajiya-Kay diffuse: Kd Cs Cl sin(T, L). The light runs along s: a hair
 * along s gets none of it, a hair along t all of it. */
static void tangent_comes_from_the_map_in_the_st_frame(void **state)
{
    (void)state;
    float px[4];
    render_square("\"opacitymap\" \"one\" \"tangentmap\" \"along_s\"", px);
    assert_near(px[0], 0.0, 1e-3);
    assert_near(px[3], 1.0, 1e-5);
    render_square("\"opacitymap\" \"one\" \"tangentmap\" \"along_t\"", px);
    assert_near(px[0], 0.5, 1e-3);
}

/* Os is multiplied by the map in colour and in alpha alike. */
static void opacity_map_scales_colour_and_alpha(void **state)
{
    (void)state;
    float full[4], half[4];
    render_square("\"opacitymap\" \"one\" \"tangentmap\" \"along_t\"", full);
    render_square("\"opacitymap\" \"half\" \"tangentmap\" \"along_t\"", half);
    assert_near(half[3], 0.5, 1e-4);
    assert_near(half[0], 0.5 * full[0], 1e-4);
    /* the shape map multiplies too */
    render_square("\"opacitymap\" \"half\" \"shapemap\" \"half\" \"tangentmap\" \"along_t\"", half);
    assert_near(half[3], 0.25, 1e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tangent_comes_from_the_map_in_the_st_frame),
        cmocka_unit_test(opacity_map_scales_colour_and_alpha),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
