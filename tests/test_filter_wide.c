/* The pixel filter's 16-lane gather (src/hide/filter_wide.c) against the
 * portable one: the same samples filtered each way must give the same
 * pixels and depths to the bit, for every separable filter and sample
 * count, regions whose width is not a multiple of four, empty pixels,
 * colours of every size (Inf too), and samples outside their strata.
 * Skipped on processors without AVX-512, where only the portable gather
 * runs. */
#include "test_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hide/hider.h"
#include "hide/filter_wide.h"
#include "hide/hider_internal.h"

static unsigned next_random(unsigned *state)
{
    *state = *state * 1664525u + 1013904223u;
    return *state >> 8;
}

/* Resolved samples: colours of every size and sign, some Inf, depths, some
 * pixels empty; with `moved`, some samples anywhere in their pixels. */
static void fill(coil_sample_buffer *b, unsigned seed, int moved)
{
    unsigned st = seed;
    for (int s = 0; s < b->nsamples; s++) {
        b->rr[s] = (float)(next_random(&st) % 1000) / 999.0f;
        b->rg[s] = (float)((int)(next_random(&st) % 2001) - 1000) / 9.99f;
        b->rb[s] = next_random(&st) % 997 == 0 ? INFINITY : (float)(s % 7) * 0.1f;
        b->ra[s] = (float)(next_random(&st) % 2);
        b->zopaque[s] = next_random(&st) % 5 == 0 ? INFINITY : 1.0f + (float)(next_random(&st) % 1000);
        if (moved && next_random(&st) % 50 == 0) {
            int p = s / b->spp;
            b->sx[s] = (float)(b->px0 + p % b->pw) + (float)(next_random(&st) % 1000) / 1000.0f;
            b->sy[s] = (float)(b->py0 + p / b->pw) + (float)(next_random(&st) % 1000) / 1000.0f;
        }
    }
    for (int p = 0; p < b->pw * b->ph; p++) b->pixel_used[p] = next_random(&st) % 4 != 0;
}

/* The region [x0, x0 + w) x [y0, y0 + h) filtered both ways. */
static void compare(const coil_filter_table *t, coil_sample_buffer *b, int x0, int y0, int w, int h, const char *what)
{
    const int stride = w + 3; /* past the region: must stay untouched */
    size_t n = (size_t)stride * (size_t)h;
    float *rgba[2], *z[2];
    for (int i = 0; i < 2; i++) {
        rgba[i] = malloc(sizeof(float) * 4 * n);
        z[i] = malloc(sizeof(float) * n);
        assert_non_null(rgba[i]);
        assert_non_null(z[i]);
        for (size_t k = 0; k < 4 * n; k++) rgba[i][k] = -7.0f;
        for (size_t k = 0; k < n; k++) z[i][k] = -7.0f;
        b->wide = i;
        coil_samples_filter(b, t, x0, y0, w, h, rgba[i], z[i], stride);
    }
    if (memcmp(rgba[0], rgba[1], sizeof(float) * 4 * n) != 0)
        for (size_t k = 0; k < 4 * n; k++)
            if (memcmp(&rgba[0][k], &rgba[1][k], sizeof(float)) != 0)
                fail_msg("%s: pixel %zu channel %zu: portable %.9g, wide %.9g", what, k / 4, k % 4,
                         (double)rgba[0][k], (double)rgba[1][k]);
    assert_memory_equal(z[0], z[1], sizeof(float) * n);
    for (int i = 0; i < 2; i++) {
        free(rgba[i]);
        free(z[i]);
    }
}

static int wide_or_skip(void)
{
#ifdef COIL_FILTER_WIDE
    if (coil_samples_wide_available()) return 1;
#endif
    return 0;
}

typedef struct filter_case {
    coil_filter_kind kind;
    float xwidth, ywidth;
} filter_case;

/* gaussian 2 (the gather's plan skips strata), triangle 3 (it skips
 * nothing), box, sinc (negative weights, two and three pixels of reach) */
static const filter_case filters[] = {
    {COIL_FILTER_GAUSSIAN, 2.0f, 2.0f}, {COIL_FILTER_TRIANGLE, 3.0f, 3.0f}, {COIL_FILTER_BOX, 1.0f, 1.0f},
    {COIL_FILTER_GAUSSIAN, 2.5f, 1.5f}, {COIL_FILTER_SINC, 4.0f, 4.0f},     {COIL_FILTER_SINC, 6.0f, 2.0f},
};
static const int samples[][2] = {{2, 2}, {4, 4}, {4, 2}, {8, 8}, {3, 3}};
static const int widths[] = {1, 5, 8, 13};

static void same_as_portable(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    for (size_t fi = 0; fi < sizeof filters / sizeof filters[0]; fi++)
        for (size_t si = 0; si < sizeof samples / sizeof samples[0]; si++)
            for (size_t wi = 0; wi < sizeof widths / sizeof widths[0]; wi++)
                for (int moved = 0; moved < 2; moved++) {
                    coil_filter_table t;
                    assert_int_equal(
                        coil_filter_table_init(&t, filters[fi].kind, filters[fi].xwidth, filters[fi].ywidth), 1);
                    int w = widths[wi], h = 6, rx = t.radius_x, ry = t.radius_y;
                    coil_sample_buffer b;
                    assert_int_equal(coil_samples_init(&b, samples[si][0], samples[si][1], w + 2 * rx, h + 2 * ry, 9,
                                                       1e-3f, 1e6f),
                                     1);
                    coil_samples_begin(&b, 301 - rx, 77 - ry, w + 2 * rx, h + 2 * ry);
                    fill(&b, (unsigned)(fi * 131 + si * 17 + wi * 3 + (size_t)moved), moved);
                    char what[96];
                    snprintf(what, sizeof what, "%s %gx%g, %dx%d samples, %d wide%s", coil_filter_name(t.kind),
                             (double)t.xwidth, (double)t.ywidth, samples[si][0], samples[si][1], w,
                             moved ? ", samples moved" : "");
                    compare(&t, &b, 301, 77, w, h, what);
                    coil_samples_free(&b);
                    coil_filter_table_free(&t);
                }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_as_portable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
