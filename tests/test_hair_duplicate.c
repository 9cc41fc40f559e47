#include "test_common.h"

#include <string.h>
#include "hair/control.h"
#include "hair/duplicate.h"
#include "hair/style.h"
#include "util/random.h"
#include "hair_meshes.h"

#define LIMIT ((size_t)1 << 30)

/* Chi-square of Turk points over the 4 triangles the edge midpoints cut a
 * triangle into (equal areas, so 1/4 each): 40,000 samples, 3 degrees of
 * freedom, rejected at p = 0.001 above 16.27. In barycentrics the corner
 * triangles are a > 1/2, b > 1/2, c > 1/2, and the middle one the rest. */
static double turk_chi_square(uint64_t seed)
{
    const int n = 40000;
    int count[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; i++) {
        float r1 = coil_random4(seed, 99, (uint64_t)i, 0, 0), r2 = coil_random4(seed, 99, (uint64_t)i, 0, 1);
        coil_vec3 b = coil_triangle_uniform_bary(r1, r2);
        assert_true(b.x >= 0 && b.y >= 0 && b.z >= 0);
        assert_near(b.x + b.y + b.z, 1.0, 1e-6);
        count[b.x > 0.5f ? 0 : b.y > 0.5f ? 1 : b.z > 0.5f ? 2 : 3]++;
    }
    double chi = 0, e = n / 4.0;
    for (int k = 0; k < 4; k++) chi += (count[k] - e) * (count[k] - e) / e;
    return chi;
}

static void turk_uniform(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 3; seed++) assert_true(turk_chi_square(seed) < 16.27);
    /* Turk's corners: r1 = 0 is A, r1 = 1 and r2 = 0 is B, r2 = 1 is C. */
    coil_vec3 a = coil_triangle_uniform_bary(0, 0.3f), b = coil_triangle_uniform_bary(1, 0), c = coil_triangle_uniform_bary(1, 1);
    assert_near(a.x, 1, 1e-6);
    assert_near(b.y, 1, 1e-6);
    assert_near(c.z, 1, 1e-6);
}

typedef struct fixture {
    coil_mesh_data mesh;
    coil_scalp scalp;
    coil_hair_curves controls;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    char err[256];
    if (!f || !hair_test_sphere_scalp(1.0f, 12, 16, LIMIT, &f->mesh, &f->scalp)) return -1;
    coil_control_params cp;
    coil_control_params_defaults(&cp);
    if (coil_control_from_scalp(&f->scalp, &cp, LIMIT, &f->controls, err, sizeof err) != COIL_OK) return -1;
    /* Shape them so a rigid move is visible in every point. */
    coil_style_op ops[2] = {coil_style_op_defaults(COIL_STYLE_GRAVITY), coil_style_op_defaults(COIL_STYLE_CURL)};
    if (coil_style_apply(&f->controls, ops, 2, NULL, 0, LIMIT, err, sizeof err) != COIL_OK) return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    coil_hair_curves_free(&f->controls);
    coil_scalp_free(&f->scalp);
    hair_test_mesh_free(&f->mesh);
    free(f);
    return 0;
}

static void keeps_shape_and_triangle(void **state)
{
    fixture *f = *state;
    coil_duplicate_params params;
    coil_duplicate_params_defaults(&params);
    params.copies = 7;
    params.seed = 42;
    coil_hair_curves out;
    char err[256];
    assert_int_equal(coil_hair_duplicate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    assert_int_equal(out.ncurves, f->controls.ncurves * 8);
    for (int c = 0; c < f->controls.ncurves; c++) {
        const coil_vec3 *p = f->controls.P + f->controls.first_point[c];
        int n = f->controls.npoints[c];
        int tri = f->controls.root_tri[c];
        for (int k = 0; k < 8; k++) {
            int i = c * 8 + k;
            const coil_vec3 *q = out.P + out.first_point[i];
            assert_int_equal(out.npoints[i], n);
            assert_int_equal(out.root_tri[i], tri);
            assert_int_equal(out.part[i], f->controls.part[c]);
            coil_vec3 b = out.root_bary[i];
            assert_true(b.x >= 0 && b.y >= 0 && b.z >= 0);
            assert_near(b.x + b.y + b.z, 1.0, 1e-5);
            /* The root is the point of those barycentrics: inside the triangle. */
            coil_vec3 r = coil_scalp_point(&f->scalp, tri, b);
            assert_near(q[0].x, r.x, 1e-5);
            assert_near(q[0].y, r.y, 1e-5);
            assert_near(q[0].z, r.z, 1e-5);
            /* Copy minus original is the same vector at every point. */
            coil_vec3 d0 = v3_sub(q[0], p[0]);
            for (int j = 1; j < n; j++) {
                coil_vec3 d = v3_sub(q[j], p[j]);
                assert_near(d.x, d0.x, 1e-5);
                assert_near(d.y, d0.y, 1e-5);
                assert_near(d.z, d0.z, 1e-5);
            }
            if (k == 0) assert_near(v3_length(d0), 0, 0); /* the control itself comes first */
        }
    }
    /* Deterministic given the seed, different with another. */
    coil_hair_curves again;
    assert_int_equal(coil_hair_duplicate(&f->controls, &f->scalp, &params, LIMIT, &again, err, sizeof err), COIL_OK);
    assert_memory_equal(again.P, out.P, (size_t)out.total_points * sizeof(coil_vec3));
    coil_hair_curves_free(&again);
    params.seed = 43;
    assert_int_equal(coil_hair_duplicate(&f->controls, &f->scalp, &params, LIMIT, &again, err, sizeof err), COIL_OK);
    assert_true(memcmp(again.P, out.P, (size_t)out.total_points * sizeof(coil_vec3)) != 0);
    coil_hair_curves_free(&again);
    coil_hair_curves_free(&out);

    params.keep_controls = 0;
    params.copies = 3;
    assert_int_equal(coil_hair_duplicate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    assert_int_equal(out.ncurves, f->controls.ncurves * 3);
    coil_hair_curves_free(&out);
}

static void limits(void **state)
{
    fixture *f = *state;
    coil_duplicate_params params;
    coil_duplicate_params_defaults(&params);
    coil_hair_curves out;
    char err[256];
    /* A billion duplicates: refused by the size estimate, nothing allocated. */
    enum { NCONTROLS = 1000 };
    int np_many[NCONTROLS];
    coil_vec3 *P_many = calloc(2 * NCONTROLS, sizeof(coil_vec3));
    assert_non_null(P_many);
    for (int i = 0; i < NCONTROLS; i++) {
        np_many[i] = 2;
        P_many[2 * i] = f->scalp.centroid[i % f->scalp.ntris];
        P_many[2 * i + 1] = v3_add(P_many[2 * i], v3(0, 0.3f, 0));
    }
    coil_hair_curves many;
    assert_int_equal(coil_control_from_points(&f->scalp, NCONTROLS, np_many, P_many, LIMIT, &many, err, sizeof err),
                     COIL_OK);
    free(P_many);
    params.copies = COIL_DUPLICATE_MAX_COPIES;
    assert_true((double)many.ncurves * params.copies >= 1e9);
    assert_int_equal(coil_hair_duplicate(&many, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_LIMIT);
    assert_null(out.P);
    params.copies = COIL_DUPLICATE_MAX_COPIES + 1;
    assert_int_equal(coil_hair_duplicate(&many, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    /* A small memory limit refuses a modest request. */
    params.copies = 100;
    assert_int_equal(coil_hair_duplicate(&many, &f->scalp, &params, 10000, &out, err, sizeof err), COIL_ERROR_LIMIT);
    assert_non_null(strstr(err, "memory limit"));
    coil_hair_curves_free(&many);
    /* Unattached controls cannot be duplicated. */
    coil_hair_curves loose;
    const int np[1] = {2};
    const coil_vec3 P[2] = {{0, 0, 0}, {0, 1, 0}};
    assert_int_equal(coil_control_from_points(NULL, 1, np, P, LIMIT, &loose, err, sizeof err), COIL_OK);
    params.copies = 2;
    assert_int_equal(coil_hair_duplicate(&loose, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    coil_hair_curves_free(&loose);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(turk_uniform),
        cmocka_unit_test_setup_teardown(keeps_shape_and_triangle, setup, teardown),
        cmocka_unit_test_setup_teardown(limits, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
