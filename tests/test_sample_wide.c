/* The 16-lane sampler (src/hide/sample_wide.c) against the portable one:
 * the same grids into two buffers, one sampled each way, must leave every
 * sample's depths, colours and fragments the same to the bit, and the
 * sample positions made 8 at a time must be the portable ones. Skipped on
 * processors without AVX-512, where only the portable sampler runs. */
#include "test_common.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hide/hider.h"
#include "hide/occlusion.h"
#include "hide/hider_internal.h"
#include "util/vecmath.h"

typedef struct rng {
    uint64_t s;
} rng;

static float uniform(rng *r)
{
    r->s = r->s * 6364136223846793005ull + 1442695040888963407ull;
    return (float)(r->s >> 40) / 16777216.0f;
}

enum shape { HAIR, BLOBS, SLIVERS };

/* A grid of nu x nv micropolygons over about [0, 40)^2 raster pixels:
 * thin ribbons (hair), irregular quads up to several pixels wide, or
 * near-degenerate ones with repeated and collinear corners. */
static void random_grid(coil_grid *g, rng *r, int nu, int nv, enum shape shape, float opacity)
{
    g->nu = nu;
    g->nv = nv;
    g->count = (nu + 1) * (nv + 1);
    float x0 = 40.0f * uniform(r), y0 = 40.0f * uniform(r);
    float dx = 3.0f * (uniform(r) - 0.5f), dy = 3.0f * (uniform(r) - 0.5f), z0 = 1.0f + 10.0f * uniform(r);
    for (int j = 0; j <= nv; j++)
        for (int i = 0; i <= nu; i++) {
            int k = j * (nu + 1) + i;
            float x, y;
            if (shape == HAIR) { /* along v, about 0.9 pixels across */
                x = x0 + (float)j * dx * 0.4f + (float)i * 0.9f * dy / 3.0f + 0.05f * uniform(r);
                y = y0 + (float)j * dy * 0.4f - (float)i * 0.9f * dx / 3.0f + 0.05f * uniform(r);
            } else if (shape == BLOBS) {
                x = x0 + 2.5f * (float)i + 1.5f * uniform(r);
                y = y0 + 2.5f * (float)j + 1.5f * uniform(r);
            } else {
                x = x0 + (float)i * 0.5f + (uniform(r) < 0.3f ? 0.0f : 0.01f * uniform(r));
                y = y0 + (float)i * 0.5f + (uniform(r) < 0.5f ? (float)j * 0.25f : 0.0f);
            }
            g->rx[k] = x;
            g->ry[k] = y;
            g->rz[k] = z0 + uniform(r);
            g->Ci[k] = rgb(uniform(r), uniform(r), uniform(r));
            float o = opacity < 0.0f ? uniform(r) : opacity;
            g->Oi[k] = rgb(o, o, uniform(r) < 0.1f ? 1.0f : o);
            g->Ng[k] = v3(0, 0, uniform(r) < 0.2f ? 1.0f : -1.0f);
            g->I[k] = v3(0, 0, 1);
        }
}

static void assert_same_floats(const float *x, const float *y, int n)
{
    for (int s = 0; s < n; s++) {
        uint32_t a, b;
        memcpy(&a, &x[s], sizeof a);
        memcpy(&b, &y[s], sizeof b);
        if (a != b) fail_msg("sample %d: %.9g against %.9g", s, (double)x[s], (double)y[s]);
    }
}

typedef struct mode {
    int xs, ys;
    int depth;    /* shadow-map use: threshold 0.5, no transparent fragments */
    int midpoint; /* and Woo's second depth */
    int cull;     /* cull_transparent */
} mode;

static void compare_samplers(const mode *m, enum shape shape, float opacity, int smooth, int cull_back)
{
    coil_sample_buffer buf[2];
    for (int w = 0; w < 2; w++) {
        assert_int_equal(coil_samples_init(&buf[w], m->xs, m->ys, 36, 30, 11, 1e-3f, 1e6f), 1);
        if (m->depth) assert_int_equal(coil_samples_depth_mode(&buf[w], 0.5f, 0, m->midpoint), 1);
        if (m->cull) assert_int_equal(coil_samples_cull_transparent(&buf[w]), 1);
        buf[w].wide = w;
        buf[w].wide_jitter = w && m->xs * m->ys <= COIL_JITTER_WIDE_SPP && coil_samples_wide_jitter_available();
        /* at 3x3 the region starts left of and above the image, as the
         * first bucket's filter margin does */
        coil_samples_begin(&buf[w], m->xs == 3 ? -3 : 3, m->xs == 3 ? -2 : 5, 36, 30);
    }
    assert_same_floats(buf[0].sx, buf[1].sx, buf[0].nsamples);
    assert_same_floats(buf[0].sy, buf[1].sy, buf[0].nsamples);
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 2048), 1);
    rng r = {(uint64_t)shape * 977 + (uint64_t)(int64_t)(opacity * 1000.0f) + (uint64_t)smooth * 7 + (uint64_t)m->xs};
    uint64_t reached[2] = {0, 0};
    for (int n = 0; n < 60; n++) {
        random_grid(&g, &r, shape == HAIR ? 1 : 1 + (n * 7) % 20, shape == HAIR ? 8 + n % 9 : 1 + n % 5, shape, opacity);
        for (int w = 0; w < 2; w++) reached[w] += coil_samples_add_grid(&buf[w], &g, smooth, cull_back);
    }
    assert_true(reached[0] > 0);
    assert_int_equal(reached[0], reached[1]);
    assert_int_equal(buf[0].hits, buf[1].hits);
    assert_true(buf[0].hits > 0);
    assert_int_equal(buf[0].nfrags, buf[1].nfrags);
    int n = buf[0].nsamples;
    assert_same_floats(buf[0].zopaque, buf[1].zopaque, n);
    assert_same_floats(buf[0].zcull, buf[1].zcull, n);
    if (m->midpoint) assert_same_floats(buf[0].zsecond, buf[1].zsecond, n);
    for (int w = 0; w < 2; w++) coil_samples_resolve(&buf[w]);
    assert_same_floats(buf[0].rr, buf[1].rr, n);
    assert_same_floats(buf[0].rg, buf[1].rg, n);
    assert_same_floats(buf[0].rb, buf[1].rb, n);
    assert_same_floats(buf[0].ra, buf[1].ra, n);
    coil_grid_free(&g);
    for (int w = 0; w < 2; w++) coil_samples_free(&buf[w]);
}

static int wide_or_skip(void)
{
#ifdef COIL_SAMPLE_WIDE
    if (coil_samples_wide_available()) return 1;
#endif
    return 0;
}

static void images_at_4x4(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    const mode m = {4, 4, 0, 0, 0};
    const enum shape shapes[3] = {HAIR, BLOBS, SLIVERS};
    const float opacities[3] = {1.0f, 0.4f, -1.0f}; /* opaque, transparent, mixed */
    for (int s = 0; s < 3; s++)
        for (int o = 0; o < 3; o++)
            for (int smooth = 0; smooth < 2; smooth++) compare_samplers(&m, shapes[s], opacities[o], smooth, smooth);
}

static void other_sample_counts(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    const mode modes[3] = {{3, 3, 0, 0, 0}, {5, 2, 0, 0, 1}, {1, 1, 0, 0, 0}};
    for (int k = 0; k < 3; k++) {
        compare_samplers(&modes[k], HAIR, -1.0f, 1, 0);
        compare_samplers(&modes[k], BLOBS, 1.0f, 0, 0);
        compare_samplers(&modes[k], BLOBS, 0.3f, 1, 1);
    }
}

static void depth_maps(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    const mode modes[2] = {{1, 1, 1, 0, 0}, {1, 1, 1, 1, 0}};
    for (int k = 0; k < 2; k++) {
        compare_samplers(&modes[k], HAIR, -1.0f, 1, 0);
        compare_samplers(&modes[k], BLOBS, 1.0f, 0, 0);
        compare_samplers(&modes[k], SLIVERS, 0.7f, 1, 0);
    }
}

/* Opaque axis-aligned quads whose corners lie on stratum edges (every 0.75
 * pixels at 4x4), far from the origin: a sample jittered close to the top
 * of its stratum rounds onto the next stratum's edge, which belongs to the
 * quad on its far side, and it must still be covered (a hole otherwise),
 * the same way by both samplers. */
static void stratum_aligned_quads_leave_no_holes(void **state)
{
    (void)state;
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 41 * 41), 1);
    int runs = wide_or_skip() ? 2 : 1;
    coil_sample_buffer buf[2];
    for (int w = 0; w < runs; w++) assert_int_equal(coil_samples_init(&buf[w], 4, 4, 26, 26, 5, 1e-3f, 1e6f), 1);
    for (int t = 0; t < 40; t++) { /* a bucket's worth at forty places: a hole is about one in 300,000 samples */
        float x0 = 1000.0f + 23.0f * (float)t, y0 = 500.0f + 15.0f * (float)t;
        g.nu = g.nv = 40;
        g.count = 41 * 41;
        for (int j = 0; j <= 40; j++)
            for (int i = 0; i <= 40; i++) {
                int k = j * 41 + i;
                g.rx[k] = x0 + 0.75f * (float)i;
                g.ry[k] = y0 + 0.75f * (float)j;
                g.rz[k] = 2.0f;
                g.Ci[k] = rgb(0.5f, 0.5f, 0.5f);
                g.Oi[k] = rgb(1.0f, 1.0f, 1.0f);
                g.Ng[k] = v3(0, 0, -1);
                g.I[k] = v3(0, 0, 1);
            }
        for (int w = 0; w < runs; w++) {
            buf[w].wide = w;
            coil_samples_begin(&buf[w], (int)x0 + 2, (int)y0 + 2, 26, 26); /* inside the grid's 30 x 30 pixels */
            coil_samples_add_grid(&buf[w], &g, 0, 0);
            for (int s = 0; s < buf[w].nsamples; s++)
                if (!(buf[w].zopaque[s] < INFINITY))
                    fail_msg("sampler %d: sample %d at (%.9g, %.9g) is a hole", w, s, (double)buf[w].sx[s],
                             (double)buf[w].sy[s]);
        }
        if (runs == 2) assert_same_floats(buf[0].zopaque, buf[1].zopaque, buf[0].nsamples);
    }
    for (int w = 0; w < runs; w++) coil_samples_free(&buf[w]);
    coil_grid_free(&g);
}

/* A micropolygon whose corners are finite but so far apart that the
 * boundary's slopes overflow (as a fuzzed scene made): a pixel row's span
 * is then infinite, and both samplers must pass over the row rather than
 * convert an infinity to a stratum (undefined; the sanitizer build traps). */
static void overflowing_spans_are_passed_over(void **state)
{
    (void)state;
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 4), 1);
    g.nu = g.nv = 1;
    g.count = 4;
    const float corner[4][2] = {{3.0e38f, 0.0f}, {3.1e38f, 0.0f}, {-3.0e38f, 100.0f}, {-3.1e38f, 100.0f}};
    for (int k = 0; k < 4; k++) {
        g.rx[k] = corner[k][0];
        g.ry[k] = corner[k][1];
        g.rz[k] = 2.0f;
        g.Ci[k] = rgb(0.5f, 0.5f, 0.5f);
        g.Oi[k] = rgb(1.0f, 1.0f, 1.0f);
        g.Ng[k] = v3(0, 0, -1);
        g.I[k] = v3(0, 0, 1);
    }
    int runs = wide_or_skip() ? 2 : 1;
    coil_sample_buffer buf[2];
    for (int w = 0; w < runs; w++) {
        assert_int_equal(coil_samples_init(&buf[w], 4, 4, 16, 16, 5, 1e-3f, 1e6f), 1);
        buf[w].wide = w;
        coil_samples_begin(&buf[w], 0, 40, 16, 16); /* rows where every side's span is -inf */
        coil_samples_add_grid(&buf[w], &g, 0, 0);
    }
    if (runs == 2) assert_same_floats(buf[0].zopaque, buf[1].zopaque, buf[0].nsamples);
    for (int w = 0; w < runs; w++) coil_samples_free(&buf[w]);
    coil_grid_free(&g);
}

/* The occlusion test with the wide sampler's per-pixel bound (occlusion.c)
 * answers as a scan of every sample's zcull does: random boxes and depths
 * over a buffer of random opaque and transparent grids. */
static void occlusion_with_the_pixel_bound_is_exact(void **state)
{
    (void)state;
    if (!wide_or_skip()) skip();
    coil_sample_buffer buf;
    assert_int_equal(coil_samples_init(&buf, 4, 4, 36, 30, 11, 1e-3f, 1e6f), 1);
    buf.wide = 1;
    assert_non_null(buf.zpixel);
    coil_samples_begin(&buf, 3, 5, 36, 30);
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 2048), 1);
    rng r = {4242};
    for (int n = 0; n < 40; n++) {
        random_grid(&g, &r, 1 + (n * 7) % 20, 1 + n % 5, BLOBS, n % 3 == 0 ? -1.0f : 1.0f);
        coil_samples_add_grid(&buf, &g, n & 1, 0);
    }
    int occluded = 0, visible = 0;
    for (int t = 0; t < 4000; t++) {
        float x0 = 45.0f * uniform(&r), y0 = 40.0f * uniform(&r);
        float x1 = x0 + 6.0f * uniform(&r), y1 = y0 + 6.0f * uniform(&r), zmin = 1.0f + 12.0f * uniform(&r);
        int want = 1, any = 0;
        for (int s = 0; s < buf.nsamples; s++) {
            int px = buf.px0 + s / buf.spp % buf.pw, py = buf.py0 + s / buf.spp / buf.pw;
            /* the pixels occlusion.c visits: the box padded by 1/64 */
            if ((float)px < floorf(x0 - 1.0f / 64.0f) || (float)px > floorf(x1 + 1.0f / 64.0f) ||
                (float)py < floorf(y0 - 1.0f / 64.0f) || (float)py > floorf(y1 + 1.0f / 64.0f))
                continue;
            any = 1;
            if (zmin < buf.zcull[s]) want = 0;
        }
        if (!any) continue;
        int got = coil_samples_occluded(&buf, x0, y0, x1, y1, zmin);
        if (got != want) fail_msg("box (%g, %g)-(%g, %g) at %g: %d, the samples say %d", (double)x0, (double)y0,
                                  (double)x1, (double)y1, (double)zmin, got, want);
        occluded += got;
        visible += !got;
    }
    assert_true(occluded > 100 && visible > 100); /* both answers exercised */
    coil_grid_free(&g);
    coil_samples_free(&buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(images_at_4x4),
        cmocka_unit_test(other_sample_counts),
        cmocka_unit_test(depth_maps),
        cmocka_unit_test(stratum_aligned_quads_leave_no_holes),
        cmocka_unit_test(overflowing_spans_are_passed_over),
        cmocka_unit_test(occlusion_with_the_pixel_bound_is_exact),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
