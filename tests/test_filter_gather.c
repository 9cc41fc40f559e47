/* The pixel filter's gather (coil_samples_filter) against a plain one that
 * takes every sample of every pixel in reach, in double: the fast gather
 * leaves out only terms whose weight is exactly 0, so the two agree to
 * rounding for every filter, width, sample count and region, and a skipped
 * term that weighs anything shows. Then the 16-lane gather against the
 * portable one, to the bit. */
#include "test_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hide/filter_wide.h"
#include "hide/hider.h"
#include "hide/hider_internal.h"

/* A filter's weight of sample s towards the pixel (x, y), as the filter
 * defines it: separable ones by the sample's cell in its own pixel. */
static double weight(const coil_filter_table *t, const coil_sample_buffer *b, int s, int x, int y)
{
    float sx = b->sx[s], sy = b->sy[s];
    if (!t->separable) return coil_filter_table_lookup(t, sx - ((float)x + 0.5f), sy - ((float)y + 0.5f));
    int p = s / b->spp, px = b->px0 + p % b->pw, py = b->py0 + p / b->pw, res = t->resolution;
    int cx = (int)((sx - (float)px) * (float)res), cy = (int)((sy - (float)py) * (float)res);
    cx = cx < 0 ? 0 : cx >= res ? res - 1 : cx;
    cy = cy < 0 ? 0 : cy >= res ? res - 1 : cy;
    int dx = x - px + t->radius_x, dy = y - py + t->radius_y;
    return (double)t->sub_wx[dx * res + cx] * (double)t->sub_wy[dy * res + cy];
}

/* The plain gather of pixel (x, y): every sample of the pixels in reach. */
static void reference(const coil_filter_table *t, const coil_sample_buffer *b, int x, int y, double out[4],
                      float *z)
{
    double r = 0, g = 0, bl = 0, a = 0, w = 0;
    int used = 0;
    for (int py = y - t->radius_y; py <= y + t->radius_y; py++)
        for (int px = x - t->radius_x; px <= x + t->radius_x; px++) {
            int p = (py - b->py0) * b->pw + (px - b->px0);
            used |= b->pixel_used[p];
            for (int s = p * b->spp; s < (p + 1) * b->spp; s++) {
                double wt = weight(t, b, s, x, y);
                r += wt * b->rr[s];
                g += wt * b->rg[s];
                bl += wt * b->rb[s];
                a += wt * b->ra[s];
                w += wt;
            }
        }
    double inv = used && w != 0.0 ? 1.0 / w : 0.0;
    out[0] = r * inv;
    out[1] = g * inv;
    out[2] = bl * inv;
    out[3] = a * inv;
    int p = (y - b->py0) * b->pw + (x - b->px0);
    *z = INFINITY;
    for (int s = p * b->spp; s < (p + 1) * b->spp; s++)
        if (b->zopaque[s] < *z) *z = b->zopaque[s];
}

static unsigned next_random(unsigned *state)
{
    *state = *state * 1664525u + 1013904223u;
    return *state >> 8;
}

/* Resolved samples with colours of every size, depths, some pixels empty. */
static void fill(coil_sample_buffer *b, unsigned seed, int empty_pixels)
{
    unsigned st = seed;
    for (int s = 0; s < b->nsamples; s++) {
        b->rr[s] = (float)(next_random(&st) % 1000) / 999.0f;
        b->rg[s] = (float)(next_random(&st) % 1000) / 99.9f;
        b->rb[s] = (float)(s % 7) * 0.1f;
        b->ra[s] = (float)(next_random(&st) % 2);
        b->zopaque[s] = next_random(&st) % 5 == 0 ? INFINITY : 1.0f + (float)(next_random(&st) % 1000);
    }
    for (int p = 0; p < b->pw * b->ph; p++) b->pixel_used[p] = !empty_pixels || next_random(&st) % 3 != 0;
}

/* Filters the output pixels [x0, x0 + w) x [y0, y0 + h) of a buffer whose
 * region reaches the filter's radius around them, and compares. */
static void check_region(const coil_filter_table *t, coil_sample_buffer *b, int x0, int y0, int w, int h,
                         const char *what)
{
    float *rgba = malloc(sizeof(float) * 4 * (size_t)(w * h)), *z = malloc(sizeof(float) * (size_t)(w * h));
    assert_non_null(rgba);
    assert_non_null(z);
    coil_samples_filter(b, t, x0, y0, w, h, rgba, z, w);
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++) {
            double want[4];
            float zwant;
            reference(t, b, x, y, want, &zwant);
            const float *got = rgba + ((size_t)(y - y0) * (size_t)w + (size_t)(x - x0)) * 4;
            for (int c = 0; c < 4; c++)
                if (!(fabs(got[c] - want[c]) <= 2e-6 * (1.0 + fabs(want[c]))))
                    fail_msg("%s: pixel (%d, %d) channel %d: %.9g, the plain gather %.9g", what, x, y, c,
                             (double)got[c], want[c]);
            assert_true(z[(size_t)(y - y0) * (size_t)w + (size_t)(x - x0)] == zwant);
        }
    free(rgba);
    free(z);
}

typedef struct filter_case {
    coil_filter_kind kind;
    float xwidth, ywidth;
} filter_case;

/* gaussian 2: a neighbour's strata half in reach, a corner's a quarter (the
 * gather skips the others); triangle 3: every stratum of every neighbour
 * weighs something (nothing may be skipped); sinc 4 and 6 reach two and
 * three pixels; catmull-rom takes the 2-D path. */
static const filter_case filters[] = {
    {COIL_FILTER_GAUSSIAN, 2.0f, 2.0f}, {COIL_FILTER_TRIANGLE, 3.0f, 3.0f}, {COIL_FILTER_BOX, 1.0f, 1.0f},
    {COIL_FILTER_BOX, 2.0f, 2.0f},      {COIL_FILTER_GAUSSIAN, 2.5f, 1.5f}, {COIL_FILTER_SINC, 3.0f, 3.0f},
    {COIL_FILTER_SINC, 4.0f, 4.0f},     {COIL_FILTER_SINC, 6.0f, 2.0f},     {COIL_FILTER_CATMULL_ROM, 4.0f, 4.0f},
    {COIL_FILTER_TRIANGLE, 2.0f, 1.0f},
};
static const int samples[][2] = {{1, 1}, {2, 2}, {3, 2}, {4, 4}, {5, 3}, {8, 8}};

static void every_filter_and_sample_count(void **state)
{
    (void)state;
    for (size_t fi = 0; fi < sizeof filters / sizeof filters[0]; fi++)
        for (size_t si = 0; si < sizeof samples / sizeof samples[0]; si++) {
            coil_filter_table t;
            assert_int_equal(coil_filter_table_init(&t, filters[fi].kind, filters[fi].xwidth, filters[fi].ywidth), 1);
            int w = 5, h = 4, rx = t.radius_x, ry = t.radius_y;
            coil_sample_buffer b;
            assert_int_equal(coil_samples_init(&b, samples[si][0], samples[si][1], w + 2 * rx, h + 2 * ry, 9, 1e-3f,
                                               1e6f),
                             1);
            /* a bucket at the image's top left corner: its reach is outside */
            coil_samples_begin(&b, -rx, -ry, w + 2 * rx, h + 2 * ry);
            fill(&b, (unsigned)(fi * 31 + si), 0);
            char what[96];
            snprintf(what, sizeof what, "%s %gx%g, %dx%d samples", coil_filter_name(t.kind), (double)t.xwidth,
                     (double)t.ywidth, samples[si][0], samples[si][1]);
            check_region(&t, &b, 0, 0, w, h, what);
            /* far from the origin (a crop window's bucket), some pixels empty */
            coil_samples_begin(&b, 1203 - rx, 871 - ry, w + 2 * rx, h + 2 * ry);
            fill(&b, (unsigned)(fi * 17 + si + 5), 1);
            check_region(&t, &b, 1203, 871, w, h, what);
            coil_samples_free(&b);
            coil_filter_table_free(&t);
        }
}

/* The gather's plan rests on each sample lying in its stratum; samples put
 * elsewhere in their pixels (one sample in the middle of the bucket, moved
 * down and across or only across, then all of them) must still give the
 * plain gather's sums. */
static void samples_outside_their_strata(void **state)
{
    (void)state;
    coil_filter_table t;
    assert_int_equal(coil_filter_table_init(&t, COIL_FILTER_GAUSSIAN, 2.0f, 2.0f), 1);
    const int w = 6, h = 6;
    /* samples across and down, which sample moves where (-1: every sample
     * anywhere): at 4x4 the stratum (0, 0) to the bottom right, at 8x8 the
     * stratum (4, 0) to the left edge, into lane vectors the plan leaves out
     * for some neighbours */
    const struct {
        int xs, ys, k;
        float mx, my;
    } rounds[] = {{4, 4, 0, 0.99f, 0.99f}, {8, 8, 4, 0.01f, 0.05f}, {4, 4, 0, -1.0f, -1.0f}};
    for (size_t round = 0; round < sizeof rounds / sizeof rounds[0]; round++) {
        coil_sample_buffer b;
        assert_int_equal(coil_samples_init(&b, rounds[round].xs, rounds[round].ys, w + 2, h + 2, 3, 1e-3f, 1e6f), 1);
        coil_samples_begin(&b, 40 - 1, 20 - 1, w + 2, h + 2);
        fill(&b, 77u + (unsigned)round, 0);
        unsigned st = 5;
        for (int s = 0; s < b.nsamples; s++) {
            int p = s / b.spp;
            int px = b.px0 + p % b.pw, py = b.py0 + p / b.pw;
            if (rounds[round].mx < 0.0f) {
                b.sx[s] = (float)px + (float)(next_random(&st) % 1000) / 1000.0f;
                b.sy[s] = (float)py + (float)(next_random(&st) % 1000) / 1000.0f;
            } else if (px == 43 && py == 23 && s % b.spp == rounds[round].k) {
                b.sx[s] = (float)px + rounds[round].mx;
                b.sy[s] = (float)py + rounds[round].my;
            }
        }
        char what[64];
        snprintf(what, sizeof what, "%dx%d, samples moved (round %d)", b.xs, b.ys, (int)round);
        check_region(&t, &b, 40, 20, w, h, what);
        coil_samples_free(&b);
    }
    coil_filter_table_free(&t);
}

/* Depth: the nearest of the pixel's own samples, a NaN passed over, and of
 * two zeros the first in sample order (as the plain minimum gives). */
static void depth_is_the_plain_minimum(void **state)
{
    (void)state;
    coil_sample_buffer b;
    assert_int_equal(coil_samples_init(&b, 4, 4, 1, 1, 3, 1e-3f, 1e6f), 1);
    coil_samples_begin(&b, 0, 0, 1, 1);
    for (int s = 0; s < 16; s++) b.zopaque[s] = 10.0f + (float)s;
    b.zopaque[3] = NAN;
    b.zopaque[9] = 2.5f;
    assert_true(coil_samples_pixel_depth(&b, 0, 0) == 2.5f);
    b.zopaque[6] = -0.0f;
    b.zopaque[13] = 0.0f;
    float z = coil_samples_pixel_depth(&b, 0, 0);
    assert_true(z == 0.0f && signbit(z));
    for (int s = 0; s < 16; s++) b.zopaque[s] = NAN;
    assert_true(isinf(coil_samples_pixel_depth(&b, 0, 0)));
    coil_samples_free(&b);
}

/* The 16-lane gather (src/hide/filter_wide.c) against the portable one:
 * the same samples filtered each way must give the same pixels and depths
 * to the bit, for every separable filter and sample count, regions whose
 * width is not a multiple of four, empty pixels, colours of either sign
 * and Inf, and samples outside their strata. Skipped on processors
 * without AVX-512, where only the portable gather runs. */

/* Negative and Inf colours, NaN depths and zeros of either sign; with
 * `moved`, some samples anywhere in their pixels. */
static void unusual_samples(coil_sample_buffer *b, unsigned seed, int moved)
{
    unsigned st = seed;
    for (int s = 0; s < b->nsamples; s++) {
        if (next_random(&st) % 3 == 0) b->rg[s] = -b->rg[s];
        if (next_random(&st) % 997 == 0) b->rb[s] = INFINITY;
        unsigned z = next_random(&st) % 40;
        if (z < 3) b->zopaque[s] = z == 0 ? NAN : z == 1 ? 0.0f : -0.0f;
        if (moved && next_random(&st) % 50 == 0) {
            int p = s / b->spp;
            b->sx[s] = (float)(b->px0 + p % b->pw) + (float)(next_random(&st) % 1000) / 1000.0f;
            b->sy[s] = (float)(b->py0 + p / b->pw) + (float)(next_random(&st) % 1000) / 1000.0f;
        }
    }
}

/* The region [x0, x0 + w) x [y0, y0 + h) filtered both ways. */
static void compare_wide(const coil_filter_table *t, coil_sample_buffer *b, int x0, int y0, int w, int h, const char *what)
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

/* gaussian 2 (the gather's plan skips strata), triangle 3 (it skips
 * nothing), box, sinc (negative weights, two and three pixels of reach) */
static const filter_case wide_filters[] = {
    {COIL_FILTER_GAUSSIAN, 2.0f, 2.0f}, {COIL_FILTER_TRIANGLE, 3.0f, 3.0f}, {COIL_FILTER_BOX, 1.0f, 1.0f},
    {COIL_FILTER_GAUSSIAN, 2.5f, 1.5f}, {COIL_FILTER_SINC, 4.0f, 4.0f},     {COIL_FILTER_SINC, 6.0f, 2.0f},
};
static const int wide_samples[][2] = {{2, 2}, {4, 4}, {4, 2}, {8, 8}, {3, 3}};
static const int widths[] = {1, 5, 8, 13};

static void wide_same_as_portable(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    for (size_t fi = 0; fi < sizeof wide_filters / sizeof wide_filters[0]; fi++)
        for (size_t si = 0; si < sizeof wide_samples / sizeof wide_samples[0]; si++)
            for (size_t wi = 0; wi < sizeof widths / sizeof widths[0]; wi++)
                for (int moved = 0; moved < 2; moved++) {
                    coil_filter_table t;
                    assert_int_equal(
                        coil_filter_table_init(&t, wide_filters[fi].kind, wide_filters[fi].xwidth, wide_filters[fi].ywidth), 1);
                    int w = widths[wi], h = 6, rx = t.radius_x, ry = t.radius_y;
                    coil_sample_buffer b;
                    assert_int_equal(coil_samples_init(&b, wide_samples[si][0], wide_samples[si][1], w + 2 * rx, h + 2 * ry, 9,
                                                       1e-3f, 1e6f),
                                     1);
                    coil_samples_begin(&b, 301 - rx, 77 - ry, w + 2 * rx, h + 2 * ry);
                    fill(&b, (unsigned)(fi * 131 + si * 17 + wi * 3 + (size_t)moved), 1);
                    unusual_samples(&b, 7u + (unsigned)fi, moved);
                    char what[96];
                    snprintf(what, sizeof what, "%s %gx%g, %dx%d samples, %d wide%s", coil_filter_name(t.kind),
                             (double)t.xwidth, (double)t.ywidth, wide_samples[si][0], wide_samples[si][1], w,
                             moved ? ", samples moved" : "");
                    compare_wide(&t, &b, 301, 77, w, h, what);
                    coil_samples_free(&b);
                    coil_filter_table_free(&t);
                }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_filter_and_sample_count),
        cmocka_unit_test(samples_outside_their_strata),
        cmocka_unit_test(depth_is_the_plain_minimum),
        cmocka_unit_test(wide_same_as_portable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
