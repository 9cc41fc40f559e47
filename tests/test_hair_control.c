#include "test_common.h"

#include <string.h>
#include "hair/control.h"
#include "hair/strands.h"
#include "hair/stray.h"
#include "hair_meshes.h"

#define LIMIT ((size_t)1 << 30)

/* Two triangles: T0 in the plane z = 0 (normal +z), T1 in x = 2 (normal +x). */
static coil_vec3 tri_P[6] = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}, {2, 0, 0}, {2, 3, 0}, {2, 0, 3}};
static coil_vec3 tri_N[6] = {{0, 0, 1}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
static int tri_idx[6] = {0, 1, 2, 3, 4, 5};

static void two_triangles(coil_scalp *s)
{
    coil_mesh_data m;
    memset(&m, 0, sizeof m);
    m.nverts = 6;
    m.ntris = 2;
    m.P = tri_P;
    m.N = tri_N;
    m.tris = tri_idx;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    char err[256];
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, s, err, sizeof err), COIL_OK);
}

static void assert_vec_near(coil_vec3 a, coil_vec3 b, double tol)
{
    assert_near(a.x, b.x, tol);
    assert_near(a.y, b.y, tol);
    assert_near(a.z, b.z, tol);
}

static void from_scalp(void **state)
{
    (void)state;
    coil_scalp s;
    two_triangles(&s);
    coil_control_params p;
    coil_control_params_defaults(&p);
    assert_near(p.length, 0.3, 1e-6);
    assert_int_equal(p.segments, 4);
    p.length = 2.0f;
    p.segments = 4;
    coil_hair_curves c;
    char err[256];
    assert_int_equal(coil_control_from_scalp(&s, &p, LIMIT, &c, err, sizeof err), COIL_OK);
    assert_int_equal(c.ncurves, 2);
    assert_int_equal(c.total_points, 10);
    assert_int_equal(c.npoints[1], 5);
    assert_int_equal(c.first_point[1], 5);
    /* Root at the centroid, n + 1 points d / n apart along the face normal (4.2.2.1). */
    for (int j = 0; j < 5; j++) {
        assert_vec_near(c.P[j], v3(1, 1, 0.5f * (float)j), 1e-6);
        assert_vec_near(c.P[5 + j], v3(2 + 0.5f * (float)j, 1, 1), 1e-6);
    }
    assert_int_equal(c.root_tri[1], 1);
    assert_vec_near(c.root_bary[0], v3(1.0f / 3, 1.0f / 3, 1.0f / 3), 1e-6);
    assert_vec_near(c.root_N[0], v3(0, 0, 1), 1e-6);
    assert_near(coil_hair_curve_length(&c, 0), 2.0, 1e-6);
    coil_hair_curves_free(&c);

    /* The smooth normal: the mean of T0's vertex normals (0,0,1), (0,0,1), (1,0,1)/sqrt 2. */
    p.smooth_normal = 1;
    assert_int_equal(coil_control_from_scalp(&s, &p, LIMIT, &c, err, sizeof err), COIL_OK);
    coil_vec3 e = v3_normalize(v3(0.70710678f, 0, 2 + 0.70710678f));
    assert_vec_near(c.root_N[0], e, 1e-5);
    assert_vec_near(c.P[4], v3_add(v3(1, 1, 0), v3_scale(e, 2)), 1e-5);
    coil_hair_curves_free(&c);

    p.length = 0;
    assert_int_equal(coil_control_from_scalp(&s, &p, LIMIT, &c, err, sizeof err), COIL_ERROR_INPUT);
    p.length = 1;
    p.segments = 0;
    assert_int_equal(coil_control_from_scalp(&s, &p, LIMIT, &c, err, sizeof err), COIL_ERROR_INPUT);
    p.segments = 4;
    assert_int_equal(coil_control_from_scalp(&s, &p, 64, &c, err, sizeof err), COIL_ERROR_LIMIT);
    coil_scalp_free(&s);
}

static void from_points(void **state)
{
    (void)state;
    coil_scalp s;
    two_triangles(&s);
    const int np[2] = {3, 2};
    const coil_vec3 P[5] = {{0.5f, 1.0f, 0.1f}, {0.5f, 1.0f, 1}, {0.5f, 2, 2}, {2.2f, 1, 1}, {3, 1, 1}};
    coil_hair_curves c;
    char err[256];
    assert_int_equal(coil_control_from_points(&s, 2, np, P, LIMIT, &c, err, sizeof err), COIL_OK);
    assert_memory_equal(c.P, P, sizeof P);
    /* The first root is nearest T0 at (0.5, 1, 0): barycentrics (0.5, 1/6, 1/3). */
    assert_int_equal(c.root_tri[0], 0);
    assert_vec_near(c.root_bary[0], v3(0.5f, 1.0f / 6, 1.0f / 3), 1e-6);
    assert_int_equal(c.root_tri[1], 1);
    coil_hair_curves_free(&c);

    assert_int_equal(coil_control_from_points(NULL, 2, np, P, LIMIT, &c, err, sizeof err), COIL_OK);
    assert_int_equal(c.root_tri[0], -1);
    assert_vec_near(c.root_N[1], v3(1, 0, 0), 1e-6);
    coil_hair_curves_free(&c);

    const int bad[2] = {3, 1};
    assert_int_equal(coil_control_from_points(&s, 2, bad, P, LIMIT, &c, err, sizeof err), COIL_ERROR_INPUT);
    coil_vec3 nan_P[5];
    memcpy(nan_P, P, sizeof P);
    nan_P[2].y = NAN;
    assert_int_equal(coil_control_from_points(&s, 2, np, nan_P, LIMIT, &c, err, sizeof err), COIL_ERROR_INPUT);
    coil_scalp_free(&s);
}

/* Three explicit curves of 2, 3 and 4 points on the y axis at x = 0, 1, 2. */
static coil_hair_curves three(void)
{
    const int np[3] = {2, 3, 4};
    coil_vec3 P[9];
    int k = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < np[i]; j++) P[k++] = v3((float)i, (float)j, 0);
    coil_hair_curves c;
    char err[256];
    assert_int_equal(coil_control_from_points(NULL, 3, np, P, LIMIT, &c, err, sizeof err), COIL_OK);
    return c;
}

static void stray_delete(void **state)
{
    (void)state;
    coil_hair_curves c = three();
    char err[256];
    const int gone[3] = {1, 1, 0};
    assert_int_equal(coil_hair_delete(&c, gone, 3, err, sizeof err), COIL_OK);
    assert_int_equal(c.ncurves, 1);
    assert_int_equal(c.total_points, 4);
    assert_int_equal(c.first_point[0], 0);
    assert_vec_near(c.P[3], v3(2, 3, 0), 0);
    assert_int_equal(coil_hair_curves_check(&c, err, sizeof err), COIL_OK);
    const int out_of_range[1] = {1};
    assert_int_equal(coil_hair_delete(&c, out_of_range, 1, err, sizeof err), COIL_ERROR_INPUT);
    assert_int_equal(c.ncurves, 1);
    coil_hair_curves_free(&c);
}

static void stray_reshape_and_offset(void **state)
{
    (void)state;
    coil_hair_curves c = three();
    char err[256];
    const coil_vec3 shape[5] = {{1, 0, 0}, {1, 1, 1}, {1, 2, 2}, {1, 3, 3}, {1, 4, 4}};
    assert_int_equal(coil_hair_reshape(&c, 1, 5, shape, LIMIT, err, sizeof err), COIL_OK);
    assert_int_equal(c.npoints[1], 5);
    assert_int_equal(c.first_point[2], 7);
    assert_int_equal(c.total_points, 11);
    assert_memory_equal(c.P + 2, shape, sizeof shape);
    assert_vec_near(c.P[7], v3(2, 0, 0), 0);
    assert_vec_near(c.P[10], v3(2, 3, 0), 0);
    assert_int_equal(coil_hair_curves_check(&c, err, sizeof err), COIL_OK);
    assert_int_equal(coil_hair_reshape(&c, 3, 5, shape, LIMIT, err, sizeof err), COIL_ERROR_INPUT);
    assert_int_equal(coil_hair_reshape(&c, 0, 1, shape, LIMIT, err, sizeof err), COIL_ERROR_INPUT);

    /* Offset with a ramp: the tip moves in full, the middle by its arc-length fraction, the root not at all. */
    assert_int_equal(coil_hair_offset(&c, 2, v3(0, 0, -3), 1, err, sizeof err), COIL_OK);
    assert_vec_near(c.P[7], v3(2, 0, 0), 0);
    assert_vec_near(c.P[8], v3(2, 1, -1), 1e-6);
    assert_vec_near(c.P[10], v3(2, 3, -3), 1e-6);
    assert_int_equal(coil_hair_offset(&c, 0, v3(1, 0, 0), 0, err, sizeof err), COIL_OK);
    assert_vec_near(c.P[0], v3(0, 0, 0), 0);
    assert_vec_near(c.P[1], v3(1, 1, 0), 0);
    assert_int_equal(coil_hair_offset(&c, -1, v3(1, 0, 0), 0, err, sizeof err), COIL_ERROR_INPUT);
    coil_hair_curves_free(&c);
}

static void append_and_emit(void **state)
{
    (void)state;
    coil_hair_curves a = three(), b = three();
    char err[256];
    assert_int_equal(coil_hair_curves_append(&a, &b, LIMIT, err, sizeof err), COIL_OK);
    assert_int_equal(a.ncurves, 6);
    assert_int_equal(a.total_points, 18);
    assert_int_equal(a.first_point[3], 9);
    assert_int_equal(coil_hair_curves_check(&a, err, sizeof err), COIL_OK);
    coil_hair_curves_free(&b);

    coil_emit_params params;
    coil_emit_params_defaults(&params);
    params.root_width = 0.01f;
    params.tip_width = 0.002f;
    params.use_colour = 1;
    params.colour_variation = 0.5f;
    coil_hair_strands s;
    assert_int_equal(coil_hair_emit(&a, &params, LIMIT, &s, err, sizeof err), COIL_OK);
    assert_int_equal(s.nstrands, 6);
    assert_int_equal(s.npoints[2], 4);
    assert_memory_equal(s.P, a.P, (size_t)a.total_points * sizeof(coil_vec3));
    /* Width linear in arc length: curve 2 has points at s = 0, 1/3, 2/3, 1. */
    assert_near(s.width[5], 0.01, 1e-7);
    assert_near(s.width[6], 0.01 - 0.008 / 3, 1e-6);
    assert_near(s.width[8], 0.002, 1e-7);
    for (int i = 0; i < 6; i++) {
        float f = s.Cs[i].r / params.colour.r;
        assert_true(f >= 0.5f - 1e-6f && f <= 1.5f + 1e-6f);
        assert_near(s.Cs[i].g / params.colour.g, f, 1e-5);
    }
    coil_hair_strands_free(&s);
    params.tip_width = -1;
    assert_int_equal(coil_hair_emit(&a, &params, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);
    coil_hair_curves_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(from_scalp),   cmocka_unit_test(from_points),
        cmocka_unit_test(stray_delete), cmocka_unit_test(stray_reshape_and_offset),
        cmocka_unit_test(append_and_emit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
