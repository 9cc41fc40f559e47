/* Curly hair is 20 or more semi-transparent layers over the head (thesis
 * 3.1, 5.4.1): the hider must composite them exactly and independently of
 * the order they are submitted in. Whole renders through the public API,
 * checked against the analytic result. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "render_fixture.h"

/* n squares of colour c and opacity a at depths 2..3 (in the order given
 * by `order`), over an opaque background square of colour b at depth 10;
 * orthographic, 8x8 pixels, every pixel fully covered. */
static char *layers_scene(int n, const int *order, float a, float c, float b)
{
    size_t cap = 4096 + (size_t)n * 256;
    char *text = malloc(cap);
    assert_non_null(text);
    size_t len = (size_t)snprintf(text, cap,
                                  "Format 8 8 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n"
                                  "PixelSamples 2 2\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n"
                                  "AttributeBegin\nColor [%g %g %g]\n"
                                  "Polygon \"P\" [-4 -4 10  4 -4 10  4 4 10  -4 4 10]\nAttributeEnd\n",
                                  (double)b, (double)b, (double)b);
    for (int i = 0; i < n; i++) {
        int k = order ? order[i] : i;
        double z = 2.0 + (double)k / (double)n;
        len += (size_t)snprintf(text + len, cap - len,
                                "AttributeBegin\nColor [%g %g %g]\nOpacity [%g %g %g]\n"
                                "Polygon \"P\" [-4 -4 %g  4 -4 %g  4 4 %g  -4 4 %g]\nAttributeEnd\n",
                                (double)c, (double)c, (double)c, (double)a, (double)a, (double)a, z, z, z, z);
    }
    snprintf(text + len, cap - len, "WorldEnd\n");
    return text;
}

static coil_image *render(const char *text)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_image *img = render_text_in(ctx, text, "layers.rib");
    coil_context_free(ctx);
    return img;
}

/* Front to back: C = sum_i a c (1 - a)^i + (1 - a)^n b (constant: Ci = Os Cs). */
static double analytic(int n, double a, double c, double b)
{
    double keep = 1.0, sum = 0.0;
    for (int i = 0; i < n; i++) {
        sum += keep * a * c;
        keep *= 1.0 - a;
    }
    return sum + keep * b;
}

static void check_layers(int n, double a)
{
    const float c = 0.8f, b = 0.1f;
    char *text = layers_scene(n, NULL, (float)a, c, b);
    coil_image *img = render(text);
    double want = analytic(n, a, c, b);
    for (int i = 0; i < img->width * img->height; i++) {
        assert_near(img->rgba[4 * i], want, 1e-4);
        assert_near(img->rgba[4 * i + 3], 1.0, 1e-5);
    }
    coil_image_free(img);
    free(text);
}

static void twenty_layers_match_the_analytic_result(void **state)
{
    (void)state;
    check_layers(20, 0.15);
    check_layers(24, 0.3);
    check_layers(32, 0.05);
}

static void one_layer_over_the_background(void **state)
{
    (void)state;
    check_layers(1, 0.5);
}

/* The same 24 layers submitted front to back, back to front and shuffled
 * give the same image. */
static void compositing_is_independent_of_submission_order(void **state)
{
    (void)state;
    enum { N = 24 };
    int forward[N], backward[N], shuffled[N];
    for (int i = 0; i < N; i++) forward[i] = i, backward[i] = N - 1 - i, shuffled[i] = (i * 7 + 3) % N;
    const int *orders[] = {forward, backward, shuffled};
    coil_image *first = NULL;
    for (int o = 0; o < 3; o++) {
        char *text = layers_scene(N, orders[o], 0.2f, 0.7f, 0.05f);
        coil_image *img = render(text);
        free(text);
        if (!first) {
            first = img;
            continue;
        }
        for (int i = 0; i < img->width * img->height * 4; i++) assert_near(img->rgba[i], first->rgba[i], 1e-6);
        coil_image_free(img);
    }
    assert_near(first->rgba[0], analytic(N, 0.2, 0.7, 0.05), 1e-4);
    coil_image_free(first);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(twenty_layers_match_the_analytic_result),
        cmocka_unit_test(one_layer_over_the_background),
        cmocka_unit_test(compositing_is_independent_of_submission_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
