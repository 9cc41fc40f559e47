/* The stochastic hider against hand-computed coverage and compositing. */
#include "test_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hide/hider.h"
#include "util/vecmath.h"

/* A grid of one micropolygon: a raster rectangle at depth z, flat colour. */
static void rect_grid(coil_grid *g, float x0, float y0, float x1, float y1, float z, coil_color ci, coil_color oi)
{
    g->nu = g->nv = 1;
    g->count = 4;
    float xs[4] = {x0, x1, x0, x1}, ys[4] = {y0, y0, y1, y1};
    for (int k = 0; k < 4; k++) {
        g->rx[k] = xs[k];
        g->ry[k] = ys[k];
        g->rz[k] = z;
        g->Ci[k] = ci;
        g->Oi[k] = oi;
        g->Ng[k] = v3(0, 0, -1);
        g->I[k] = v3(0, 0, 1);
    }
}

typedef struct fixture {
    coil_grid grid;
    coil_sample_buffer buf;
    coil_filter_table box;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    assert_int_equal(coil_grid_init(&f->grid, 256), 1);
    assert_int_equal(coil_samples_init(&f->buf, 4, 4, 8, 8, 7, 1e-3f, 1e6f), 1);
    assert_int_equal(coil_filter_table_init(&f->box, COIL_FILTER_BOX, 1, 1), 1);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    coil_grid_free(&f->grid);
    coil_samples_free(&f->buf);
    coil_filter_table_free(&f->box);
    free(f);
    return 0;
}

static void pixel(fixture *f, int x, int y, float out[4])
{
    float z;
    coil_samples_filter(&f->buf, &f->box, x, y, 1, 1, out, &z, 1);
}

static void transparent_over_opaque_any_order(void **state)
{
    fixture *f = *state;
    for (int order = 0; order < 2; order++) {
        coil_samples_begin(&f->buf, 0, 0, 4, 4);
        for (int k = 0; k < 2; k++) {
            if ((k == 0) == (order == 0))
                rect_grid(&f->grid, -1, -1, 5, 5, 2.0f, rgb(1, 0, 0), rgb(1, 1, 1)); /* opaque red behind */
            else
                rect_grid(&f->grid, -1, -1, 5, 5, 1.0f, rgb(0, 0.5f, 0), rgb(0.5f, 0.5f, 0.5f)); /* half green */
            coil_samples_add_grid(&f->buf, &f->grid, 1, 0);
        }
        coil_samples_resolve(&f->buf);
        float p[4];
        pixel(f, 1, 1, p);
        /* C = 0.5 green + (1 - 0.5) red; alpha 1. */
        assert_near(p[0], 0.5, 1e-6);
        assert_near(p[1], 0.5, 1e-6);
        assert_near(p[2], 0.0, 1e-6);
        assert_near(p[3], 1.0, 1e-6);
    }
}

static void layers_multiply_transmission(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, 0, 0, 4, 4);
    /* Three layers of opacity 0.5 given back to front: 1 - 0.5^3 = 0.875. */
    float depths[3] = {3, 1, 2};
    for (int k = 0; k < 3; k++) {
        rect_grid(&f->grid, -1, -1, 5, 5, depths[k], rgb(0.5f, 0.5f, 0.5f), rgb(0.5f, 0.5f, 0.5f));
        coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    }
    coil_samples_resolve(&f->buf);
    float p[4];
    pixel(f, 2, 2, p);
    assert_near(p[3], 0.875, 1e-6);
    assert_near(p[0], 0.875, 1e-6); /* white premultiplied */
}

static void nearest_opaque_wins(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, 0, 0, 4, 4);
    rect_grid(&f->grid, -1, -1, 5, 5, 1.0f, rgb(0, 0, 1), rgb(1, 1, 1));
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    rect_grid(&f->grid, -1, -1, 5, 5, 0.5f, rgb(0, 1, 0), rgb(1, 1, 1));
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    rect_grid(&f->grid, -1, -1, 5, 5, 4.0f, rgb(1, 0, 0), rgb(0.5f, 0.5f, 0.5f)); /* hidden */
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    coil_samples_resolve(&f->buf);
    float p[4];
    pixel(f, 0, 3, p);
    assert_near(p[0], 0, 1e-6);
    assert_near(p[1], 1, 1e-6);
    assert_near(p[2], 0, 1e-6);
}

static void half_pixel_coverage(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, 0, 0, 4, 4);
    /* Covers x in [0, 2.5): pixel 2 is half covered, stratified 4x4 samples
     * in columns put exactly 8 of 16 samples left of x = 2.5. */
    rect_grid(&f->grid, -1, -1, 2.5f, 5, 1.0f, rgb(1, 1, 1), rgb(1, 1, 1));
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    coil_samples_resolve(&f->buf);
    float p[4];
    pixel(f, 2, 1, p);
    assert_near(p[3], 0.5, 1e-6);
    pixel(f, 1, 1, p);
    assert_near(p[3], 1.0, 1e-6);
    pixel(f, 3, 1, p);
    assert_near(p[3], 0.0, 1e-6);
}

static void shared_edges_counted_once(void **state)
{
    fixture *f = *state;
    /* A 3x3 grid of micropolygons with irregular interior vertices tiles
     * the region; at opacity 0.5 any double-counted sample would show as
     * alpha 0.75 instead of 0.5. */
    coil_grid *g = &f->grid;
    g->nu = g->nv = 3;
    g->count = 16;
    for (int j = 0; j <= 3; j++)
        for (int i = 0; i <= 3; i++) {
            int k = j * 4 + i;
            float jx = (i > 0 && i < 3) ? 0.37f * (float)((i * 7 + j * 3) % 5 - 2) / 2.0f : 0.0f;
            float jy = (j > 0 && j < 3) ? 0.29f * (float)((i * 5 + j * 11) % 5 - 2) / 2.0f : 0.0f;
            g->rx[k] = -1.0f + 2.0f * (float)i + jx;
            g->ry[k] = -1.0f + 2.0f * (float)j + jy;
            g->rz[k] = 1.0f;
            g->Ci[k] = rgb(0.5f, 0.5f, 0.5f);
            g->Oi[k] = rgb(0.5f, 0.5f, 0.5f);
            g->Ng[k] = v3(0, 0, -1);
            g->I[k] = v3(0, 0, 1);
        }
    const int rates[][2] = {{4, 4}, {1, 1}, {2, 1}, {5, 3}};
    for (size_t r = 0; r < sizeof rates / sizeof rates[0]; r++) {
        coil_sample_buffer buf;
        assert_int_equal(coil_samples_init(&buf, rates[r][0], rates[r][1], 4, 4, 7, 1e-3f, 1e6f), 1);
        coil_samples_begin(&buf, 0, 0, 4, 4);
        coil_samples_add_grid(&buf, g, 1, 0);
        coil_samples_resolve(&buf);
        for (int s = 0; s < buf.nsamples; s++) assert_near(buf.ra[s], 0.5, 1e-6);
        coil_samples_free(&buf);
    }
}

static void back_faces_culled_when_one_sided(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, 0, 0, 4, 4);
    rect_grid(&f->grid, -1, -1, 5, 5, 1.0f, rgb(1, 1, 1), rgb(1, 1, 1));
    for (int k = 0; k < 4; k++) f->grid.Ng[k] = v3(0, 0, 1); /* facing away from the eye */
    assert_int_equal(coil_samples_add_grid(&f->buf, &f->grid, 0, 1), 0);
    assert_int_equal(coil_samples_add_grid(&f->buf, &f->grid, 0, 0), 1);
}

/* The separable gather must give what the 2-D kernel gives. */
static void separable_filter_matches_kernel(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, 0, 0, 8, 8);
    /* a gradient of colours so that every weight matters */
    for (int s = 0; s < f->buf.nsamples; s++) {
        f->buf.head[s] = -1;
        f->buf.rr[s] = f->buf.sx[s] * 0.1f;
        f->buf.rg[s] = f->buf.sy[s] * 0.1f;
        f->buf.rb[s] = (float)(s % 7) * 0.1f;
        f->buf.ra[s] = (float)(s % 5) * 0.25f;
    }
    memset(f->buf.pixel_used, 1, 8 * 8);
    coil_filter_kind kinds[3] = {COIL_FILTER_GAUSSIAN, COIL_FILTER_TRIANGLE, COIL_FILTER_SINC};
    float widths[3] = {2.0f, 3.0f, 4.0f};
    for (int k = 0; k < 3; k++) {
        coil_filter_table t;
        assert_int_equal(coil_filter_table_init(&t, kinds[k], widths[k], widths[k]), 1);
        assert_true(t.separable);
        float a[8 * 8 * 4], b2[8 * 8 * 4], z[8 * 8];
        int r = t.radius_x;
        coil_samples_filter(&f->buf, &t, r, r, 8 - 2 * r, 8 - 2 * r, a, z, 8 - 2 * r);
        t.separable = 0;
        coil_samples_filter(&f->buf, &t, r, r, 8 - 2 * r, 8 - 2 * r, b2, z, 8 - 2 * r);
        for (int i = 0; i < (8 - 2 * r) * (8 - 2 * r) * 4; i++) assert_near(a[i], b2[i], 2e-3);
        coil_filter_table_free(&t);
    }
}

static void positions_depend_only_on_pixel(void **state)
{
    (void)state;
    float a, b, c, d;
    coil_sample_position(42, 100, 200, 4, 4, 5, &a, &b);
    coil_sample_position(42, 100, 200, 4, 4, 5, &c, &d);
    assert_true(a == c && b == d);
    /* stratum (1, 1) of pixel (100, 200) */
    assert_true(a >= 100.25f && a < 100.5f && b >= 200.25f && b < 200.5f);
    coil_sample_position(43, 100, 200, 4, 4, 5, &c, &d);
    assert_true(a != c || b != d);
}

/* Twenty-four semi-transparent layers (curly hair's textured layers), added
 * in the order `order` gives, composited into out (rgba per sample). */
static void composite_layers(fixture *f, const int *order, float cutoff, float *out)
{
    assert_true(f->buf.xs * f->buf.ys == 16);
    f->buf.opaque_transmittance = cutoff;
    coil_samples_begin(&f->buf, 0, 0, 4, 4);
    for (int k = 0; k < 24; k++) {
        int l = order[k];
        /* two layers share each depth, so ties must not show the order */
        float z = 1.0f + (float)(l / 2);
        coil_color c = rgb(0.02f * (float)l, 0.3f - 0.01f * (float)l, 0.25f);
        rect_grid(&f->grid, -1, -1, 5, 5, z, c, rgb(0.45f, 0.5f, 0.55f));
        coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    }
    rect_grid(&f->grid, -1, -1, 5, 5, 50.0f, rgb(1, 1, 1), rgb(1, 1, 1)); /* an opaque backdrop */
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    coil_samples_resolve(&f->buf);
    for (int s = 0; s < f->buf.nsamples; s++) {
        out[4 * s] = f->buf.rr[s];
        out[4 * s + 1] = f->buf.rg[s];
        out[4 * s + 2] = f->buf.rb[s];
        out[4 * s + 3] = f->buf.ra[s];
    }
}

/* Compositing stops once a sample is opaque: the result is what compositing
 * every layer gives, within the cutoff, and does not depend on the order
 * the layers arrived in. */
static void opaque_samples_stop_compositing(void **state)
{
    fixture *f = *state;
    int forward[24], backward[24], shuffled[24];
    for (int k = 0; k < 24; k++) {
        forward[k] = k;
        backward[k] = 23 - k;
        shuffled[k] = (k * 7) % 24;
    }
    float a[4 * 4 * 16 * 4], b[4 * 4 * 16 * 4], c[4 * 4 * 16 * 4], all[4 * 4 * 16 * 4];
    composite_layers(f, forward, COIL_OPAQUE_TRANSMITTANCE, a);
    composite_layers(f, backward, COIL_OPAQUE_TRANSMITTANCE, b);
    composite_layers(f, shuffled, COIL_OPAQUE_TRANSMITTANCE, c);
    composite_layers(f, forward, 0.0f, all);
    assert_memory_equal(a, b, sizeof a);
    assert_memory_equal(a, c, sizeof a);
    int stopped = 0;
    for (int i = 0; i < 4 * 4 * 16 * 4; i++) {
        assert_near(a[i], all[i], COIL_OPAQUE_TRANSMITTANCE);
        stopped |= a[i] != all[i];
    }
    assert_true(stopped); /* the backdrop, at least, was never reached */
}

/* The filter margin left of and above the image has negative pixel
 * coordinates: its samples are covered like any others (they used to be
 * skipped, darkening the image's first row and column). */
static void margin_left_and_above_is_sampled(void **state)
{
    fixture *f = *state;
    coil_samples_begin(&f->buf, -1, -1, 4, 4);
    rect_grid(&f->grid, -3, -3, 5, 5, 1.0f, rgb(1, 1, 1), rgb(1, 1, 1));
    coil_samples_add_grid(&f->buf, &f->grid, 0, 0);
    coil_samples_resolve(&f->buf);
    for (int s = 0; s < f->buf.nsamples; s++) assert_true(f->buf.ra[s] == 1.0f);
}

/* Which side of the triangle p, q, r a point is on, in double: 1 inside,
 * -1 outside, 0 too close to an edge to say (float rounding decides). */
static int point_in_triangle(const double *p, const double *q, const double *r, double x, double y)
{
    double area = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    if (area == 0.0) return -1;
    const double *v[3] = {p, q, r};
    int inside = 1;
    for (int k = 0; k < 3; k++) {
        const double *u = v[k], *w = v[(k + 1) % 3];
        double e = ((w[0] - u[0]) * (y - u[1]) - (w[1] - u[1]) * (x - u[0])) * (area > 0.0 ? 1.0 : -1.0);
        double len = hypot(w[0] - u[0], w[1] - u[1]);
        if (e < -1e-4 * len) return -1;
        if (e <= 1e-4 * len) inside = 0;
    }
    return inside;
}

/* Every sample of convex, concave, folded, bow-tie and degenerate
 * micropolygons is covered as point-in-triangle tests say, and once, at
 * several sample counts per pixel (the stepping from stratum to stratum and
 * pixel to pixel), over a region of odd size. */
static void coverage_matches_point_tests(void **state)
{
    fixture *f = *state;
    const float shapes[][8] = {
        /* a, b, c, d (grid order; the outline is a, b, d, c) */
        {0.3f, 0.2f, 4.7f, 0.6f, 0.5f, 2.8f, 4.2f, 2.5f},   /* convex */
        {0.2f, 0.2f, 3.0f, 1.2f, 0.4f, 2.8f, 4.6f, 2.9f},   /* concave at b */
        {0.2f, 0.2f, 4.8f, 0.4f, 2.0f, 1.0f, 4.6f, 2.9f},   /* folded: the triangles overlap */
        {0.2f, 0.2f, 4.8f, 0.3f, 4.7f, 2.7f, 0.3f, 2.8f},   /* bow-tie */
        {1.1f, 0.7f, 4.9f, 1.3f, 1.1f, 0.7f, 3.9f, 2.95f},  /* c on a: one triangle */
        {0.5f, 0.5f, 1.5f, 1.5f, 2.5f, 2.5f, 3.5f, 3.5f},   /* a line: nothing */
    };
    /* one chunk of samples a pixel row (4 x 4, 3 x 2), several (5 x 3), and
     * rows that run across pixels (shadow maps' 1 x 1, 2 x 1) */
    const int rates[][2] = {{4, 4}, {3, 2}, {5, 3}, {1, 1}, {2, 1}};
    for (size_t r = 0; r < sizeof rates / sizeof rates[0]; r++) {
        coil_sample_buffer buf;
        assert_int_equal(coil_samples_init(&buf, rates[r][0], rates[r][1], 5, 3, 11, 1e-3f, 1e6f), 1);
        for (size_t q = 0; q < sizeof shapes / sizeof shapes[0]; q++) {
            rect_grid(&f->grid, 0, 0, 1, 1, 1.0f, rgb(0.5f, 0.5f, 0.5f), rgb(0.5f, 0.5f, 0.5f));
            double v[4][2];
            for (int k = 0; k < 4; k++) {
                f->grid.rx[k] = shapes[q][2 * k];
                f->grid.ry[k] = shapes[q][2 * k + 1];
                v[k][0] = shapes[q][2 * k];
                v[k][1] = shapes[q][2 * k + 1];
            }
            coil_samples_begin(&buf, 0, 0, 5, 3);
            coil_samples_add_grid(&buf, &f->grid, 0, 0);
            int checked = 0;
            for (int s = 0; s < buf.nsamples; s++) {
                int in0 = point_in_triangle(v[0], v[1], v[3], buf.sx[s], buf.sy[s]);
                int in1 = point_in_triangle(v[0], v[3], v[2], buf.sx[s], buf.sy[s]);
                int stored = 0;
                for (int k = buf.head[s]; k >= 0; k = buf.frags[k].next) stored++;
                assert_true(stored <= 1); /* a sample in both triangles counts once */
                if (in0 == 1 || in1 == 1) {
                    assert_int_equal(stored, 1);
                    checked++;
                } else if (in0 == -1 && in1 == -1) {
                    assert_int_equal(stored, 0);
                }
            }
            /* the shapes that have an inside did cover samples */
            if (q + 1 < sizeof shapes / sizeof shapes[0]) assert_true(checked > 0);
        }
        coil_samples_free(&buf);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(transparent_over_opaque_any_order, setup, teardown),
        cmocka_unit_test_setup_teardown(layers_multiply_transmission, setup, teardown),
        cmocka_unit_test_setup_teardown(nearest_opaque_wins, setup, teardown),
        cmocka_unit_test_setup_teardown(half_pixel_coverage, setup, teardown),
        cmocka_unit_test_setup_teardown(shared_edges_counted_once, setup, teardown),
        cmocka_unit_test_setup_teardown(back_faces_culled_when_one_sided, setup, teardown),
        cmocka_unit_test_setup_teardown(separable_filter_matches_kernel, setup, teardown),
        cmocka_unit_test(positions_depend_only_on_pixel),
        cmocka_unit_test_setup_teardown(opaque_samples_stop_compositing, setup, teardown),
        cmocka_unit_test_setup_teardown(margin_left_and_above_is_sampled, setup, teardown),
        cmocka_unit_test_setup_teardown(coverage_matches_point_tests, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
