#include "test_common.h"

#include <string.h>
#include "hair/control.h"
#include "hair/polyline.h"
#include "util/vecmath.h"

#define LIMIT ((size_t)1 << 30)

static void assert_vec_near(coil_vec3 a, coil_vec3 b, double tol)
{
    assert_near(a.x, b.x, tol);
    assert_near(a.y, b.y, tol);
    assert_near(a.z, b.z, tol);
}

static float angle_deg(coil_vec3 a, coil_vec3 b)
{
    float c = v3_dot(a, b) / (v3_length(a) * v3_length(b));
    c = c > 1 ? 1 : c < -1 ? -1 : c;
    return acosf(c) * 180.0f / COIL_PI;
}

static void hermite_ends_and_tangents(void **state)
{
    (void)state;
    coil_vec3 p1 = v3(1, 2, 3), p2 = v3(4, -1, 0.5f), r1 = v3(0.5f, 1, -2), r2 = v3(-1, 0.25f, 3);
    assert_vec_near(coil_hermite_point(p1, p2, r1, r2, 0.0f), p1, 1e-6);
    assert_vec_near(coil_hermite_point(p1, p2, r1, r2, 1.0f), p2, 1e-6);
    /* Derivatives by central differences (the basis is cubic, so they are
     * exact up to rounding): p'(0) = r1, p'(1) = r2. */
    const float h = 1e-2f;
    coil_vec3 d0 = v3_scale(v3_sub(coil_hermite_point(p1, p2, r1, r2, h), coil_hermite_point(p1, p2, r1, r2, -h)),
                            0.5f / h);
    coil_vec3 d1 = v3_scale(
        v3_sub(coil_hermite_point(p1, p2, r1, r2, 1 + h), coil_hermite_point(p1, p2, r1, r2, 1 - h)), 0.5f / h);
    assert_vec_near(d0, r1, 1e-3);
    assert_vec_near(d1, r2, 1e-3);
    /* Midpoint by hand: h1 = h2 = 1/2, h3 = 1/8, h4 = -1/8. */
    coil_vec3 mid = v3_add(v3_scale(v3_add(p1, p2), 0.5f), v3_scale(v3_sub(r1, r2), 0.125f));
    assert_vec_near(coil_hermite_point(p1, p2, r1, r2, 0.5f), mid, 1e-6);
}

static void tangent_choice(void **state)
{
    (void)state;
    /* Points on the parabola y = x^2 at x = 0..3: interior tangents are the
     * central differences, end tangents the parabola's own derivative (the
     * imaginary points extrapolate the nearest three). */
    coil_vec3 p[4] = {{0, 0, 0}, {1, 1, 0}, {2, 4, 0}, {3, 9, 0}}, r[4];
    coil_polyline_tangents(p, 4, r);
    assert_vec_near(r[0], v3(1, 0, 0), 1e-6);
    assert_vec_near(r[1], v3(1, 2, 0), 1e-6);
    assert_vec_near(r[2], v3(1, 4, 0), 1e-6);
    assert_vec_near(r[3], v3(1, 6, 0), 1e-6);
    /* Two points: a straight line. */
    coil_vec3 q[2] = {{0, 0, 0}, {2, 0, 0}}, s[2];
    coil_polyline_tangents(q, 2, s);
    assert_vec_near(s[0], v3(2, 0, 0), 1e-6);
    assert_vec_near(s[1], v3(2, 0, 0), 1e-6);
}

/* Two curves: a bent one (a quarter circle's corners) and a straight one. */
static void make_curves(coil_hair_curves *c)
{
    const int npoints[2] = {5, 3};
    coil_vec3 P[8];
    for (int j = 0; j < 5; j++) {
        float a = 0.5f * COIL_PI * (float)j / 4.0f;
        P[j] = v3(1.0f - cosf(a), sinf(a), 0);
    }
    P[5] = v3(0, 0, 1);
    P[6] = v3(0, 1, 1);
    P[7] = v3(0, 2, 1);
    char err[256];
    assert_int_equal(coil_control_from_points(NULL, 2, npoints, P, LIMIT, c, err, sizeof err), COIL_OK);
}

static void fixed_segments(void **state)
{
    (void)state;
    coil_hair_curves c, out;
    make_curves(&c);
    coil_polyline_params params;
    coil_polyline_params_defaults(&params);
    assert_int_equal(params.segments, 5);
    params.segments = 4;
    char err[256];
    assert_int_equal(coil_hair_polyline(&c, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    assert_int_equal(out.ncurves, 2);
    assert_int_equal(out.npoints[0], 4 * 4 + 1);
    assert_int_equal(out.npoints[1], 2 * 4 + 1);
    assert_int_equal(out.first_point[1], 17);
    assert_int_equal(out.total_points, 26);
    /* Control points are kept at every m-th point. */
    for (int j = 0; j < 5; j++) assert_vec_near(out.P[4 * j], c.P[j], 1e-6);
    /* The straight, evenly spaced curve stays straight and evenly spaced. */
    for (int j = 0; j <= 8; j++) assert_vec_near(out.P[17 + j], v3(0, 0.25f * (float)j, 1), 1e-5);
    /* The bent one stays near its circle. */
    for (int j = 0; j < 17; j++) {
        coil_vec3 d = v3_sub(out.P[j], v3(1, 0, 0));
        assert_near(v3_length(d), 1.0, 0.01);
    }
    assert_int_equal(out.root_tri[0], -1);
    coil_hair_curves_free(&out);

    params.segments = 0;
    assert_int_equal(coil_hair_polyline(&c, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    params.segments = 4;
    assert_int_equal(coil_hair_polyline(&c, &params, 64, &out, err, sizeof err), COIL_ERROR_LIMIT);
    coil_hair_curves_free(&c);
}

/* Each thread holds its own scratch, so the memory check counts it once per
 * thread: the smallest limit one thread fits in is too small for four. */
static void scratch_is_counted_per_thread(void **state)
{
    (void)state;
    coil_hair_curves c, out;
    make_curves(&c);
    coil_polyline_params params;
    coil_polyline_params_defaults(&params);
    params.threads = 1;
    char err[256];
    size_t lo = 64, hi = 1 << 20; /* fails at lo, fits at hi */
    assert_int_equal(coil_hair_polyline(&c, &params, hi, &out, err, sizeof err), COIL_OK);
    coil_hair_curves_free(&out);
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        coil_status st = coil_hair_polyline(&c, &params, mid, &out, err, sizeof err);
        if (st == COIL_OK) {
            coil_hair_curves_free(&out);
            hi = mid;
        } else {
            assert_int_equal(st, COIL_ERROR_LIMIT);
            lo = mid;
        }
    }
    params.threads = 4;
    assert_int_equal(coil_hair_polyline(&c, &params, hi, &out, err, sizeof err), COIL_ERROR_LIMIT);
    coil_hair_curves_free(&c);
}

static void adaptive_angle_bound(void **state)
{
    (void)state;
    coil_hair_curves c, out;
    make_curves(&c);
    coil_polyline_params params;
    coil_polyline_params_defaults(&params);
    char err[256];
    const float bounds[3] = {10.0f, 4.0f, 1.5f};
    int previous = 0;
    for (int b = 0; b < 3; b++) {
        params.max_angle = bounds[b];
        params.max_segments = 64;
        assert_int_equal(coil_hair_polyline(&c, &params, LIMIT, &out, err, sizeof err), COIL_OK);
        const coil_vec3 *p = out.P;
        for (int j = 1; j + 1 < out.npoints[0]; j++)
            assert_true(angle_deg(v3_sub(p[j], p[j - 1]), v3_sub(p[j + 1], p[j])) <= bounds[b] + 1e-3f);
        /* The curve turns 90 degrees, so it needs at least 90 / bound segments. */
        assert_true(out.npoints[0] - 1 >= (int)(90.0f / bounds[b]));
        assert_true(out.npoints[0] > previous);
        previous = out.npoints[0];
        /* A straight curve needs one segment per span. */
        assert_int_equal(out.npoints[1], 3);
        coil_hair_curves_free(&out);
    }
    /* The cap wins over the bound. */
    params.max_angle = 1.0f;
    params.max_segments = 3;
    assert_int_equal(coil_hair_polyline(&c, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    assert_int_equal(out.npoints[0], 4 * 3 + 1);
    coil_hair_curves_free(&out);
    params.max_angle = 180.0f;
    assert_int_equal(coil_hair_polyline(&c, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    coil_hair_curves_free(&c);
}

static void arc_length_resample(void **state)
{
    (void)state;
    /* Unevenly spaced points on a line: resampling spaces them evenly. */
    coil_vec3 p[4] = {{0, 0, 0}, {0.1f, 0, 0}, {0.3f, 0, 0}, {1, 0, 0}}, out[6];
    coil_vec3 scratch[128];
    assert_true(coil_polyline_resample_scratch(4) <= 128);
    coil_polyline_resample(p, 4, 6, out, scratch);
    float total = 0;
    for (int j = 1; j < 6; j++) total += v3_length(v3_sub(out[j], out[j - 1]));
    for (int j = 1; j < 6; j++) assert_near(v3_length(v3_sub(out[j], out[j - 1])), total / 5, 0.02 * total / 5);
    assert_vec_near(out[0], p[0], 0);
    assert_vec_near(out[5], p[3], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hermite_ends_and_tangents), cmocka_unit_test(tangent_choice),
        cmocka_unit_test(fixed_segments),            cmocka_unit_test(adaptive_angle_bound),
        cmocka_unit_test(arc_length_resample),       cmocka_unit_test(scratch_is_counted_per_thread),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
