#include "test_common.h"

#include <string.h>
#include "hair/control.h"
#include "hair/interpolate.h"
#include "hair/stray.h"
#include "hair_meshes.h"

#define LIMIT ((size_t)1 << 30)
#define CONTROL_LENGTH 0.5f

typedef struct fixture {
    coil_mesh_data mesh;
    coil_scalp scalp;
    coil_hair_curves controls;
} fixture;

/* The sphere's crown, parted at x = 0 (part 1 where x > 0). Each control
 * rises along the face normal and then turns away from the parting, toward
 * +x in part 1 and -x in part 0: 4 points, length CONTROL_LENGTH. */
static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    char err[256];
    if (!f || !hair_test_sphere_scalp(1.0f, 16, 24, LIMIT, &f->mesh, &f->scalp)) return -1;
    if (coil_scalp_split_parts(&f->scalp, v3(0, 0, 0), v3(1, 0, 0), err, sizeof err) != COIL_OK) return -1;
    int n = f->scalp.ntris;
    int *np = calloc((size_t)n, sizeof(int));
    coil_vec3 *P = calloc((size_t)n * 4, sizeof(coil_vec3));
    if (!np || !P) return -1;
    for (int t = 0; t < n; t++) {
        coil_vec3 c = f->scalp.centroid[t], N = f->scalp.face_N[t];
        coil_vec3 d = v3(f->scalp.part[t] == 1 ? 1.0f : -1.0f, 0, 0);
        np[t] = 4;
        P[4 * t] = c;
        P[4 * t + 1] = v3_add(c, v3_scale(N, 0.2f));
        P[4 * t + 2] = v3_add(P[4 * t + 1], v3_scale(v3_normalize(v3_add(N, d)), 0.15f));
        P[4 * t + 3] = v3_add(P[4 * t + 2], v3_scale(d, 0.15f));
    }
    coil_status st = coil_control_from_points(&f->scalp, n, np, P, LIMIT, &f->controls, err, sizeof err);
    free(np);
    free(P);
    if (st != COIL_OK) return -1;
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

static void weights(void **state)
{
    fixture *f = *state;
    int index[COIL_INTERPOLATE_MAX_NEIGHBOURS];
    float weight[COIL_INTERPOLATE_MAX_NEIGHBOURS];
    for (int t = 0; t < f->scalp.ntris; t += 3) {
        coil_vec3 root = coil_scalp_point(&f->scalp, t, v3(0.6f, 0.3f, 0.1f));
        int part = f->scalp.part[t];
        int found = coil_hair_interpolate_neighbours(&f->controls, root, part, 3, 1.0f, index, weight);
        assert_int_equal(found, 3);
        double sum = 0;
        float previous = 0;
        for (int i = 0; i < found; i++) {
            sum += weight[i];
            assert_int_equal(f->controls.part[index[i]], part);
            float d = v3_length(v3_sub(f->controls.P[f->controls.first_point[index[i]]], root));
            assert_true(d >= previous);
            previous = d;
            if (i > 0) assert_true(weight[i] <= weight[i - 1]);
        }
        assert_near(sum, 1.0, 1e-6);
        /* k = 2, power 1 is appendix C.2: W1 = n2 / (n1 + n2). */
        found = coil_hair_interpolate_neighbours(&f->controls, root, part, 2, 1.0f, index, weight);
        float n1 = v3_length(v3_sub(f->controls.P[f->controls.first_point[index[0]]], root));
        float n2 = v3_length(v3_sub(f->controls.P[f->controls.first_point[index[1]]], root));
        assert_near(weight[0], n2 / (n1 + n2), 1e-6);
        assert_near(weight[1], n1 / (n1 + n2), 1e-6);
    }
    /* A root on a control's root takes that control alone. */
    int found = coil_hair_interpolate_neighbours(&f->controls, f->controls.P[0], f->controls.part[0], 3, 1.0f, index, weight);
    assert_int_equal(found, 3);
    assert_int_equal(index[0], 0);
    assert_near(weight[0], 1.0, 0);
    assert_near(weight[1], 0.0, 0);
    /* No control in the part: nothing to blend. */
    assert_int_equal(coil_hair_interpolate_neighbours(&f->controls, f->controls.P[0], 7, 3, 1.0f, index, weight), 0);
}

static void keeps_length_and_parting(void **state)
{
    fixture *f = *state;
    coil_interpolate_params params;
    coil_interpolate_params_defaults(&params);
    params.count = 600;
    params.points = 12;
    params.seed = 9;
    coil_hair_curves out;
    char err[256];
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    int nc = f->controls.ncurves;
    assert_int_equal(out.ncurves, nc + 600);
    assert_memory_equal(out.P, f->controls.P, (size_t)f->controls.total_points * sizeof(coil_vec3));
    int per_part[2] = {0, 0};
    for (int i = nc; i < out.ncurves; i++) {
        const coil_vec3 *p = out.P + out.first_point[i];
        assert_int_equal(out.npoints[i], 12);
        /* Rooted inside its triangle. */
        coil_vec3 b = out.root_bary[i];
        assert_true(b.x >= 0 && b.y >= 0 && b.z >= 0);
        coil_vec3 r = coil_scalp_point(&f->scalp, out.root_tri[i], b);
        assert_near(v3_length(v3_sub(r, p[0])), 0, 1e-5);
        assert_int_equal(out.part[i], f->scalp.part[out.root_tri[i]]);
        /* Length kept within 3 % of the controls'. */
        assert_near(coil_hair_curve_length(&out, i), CONTROL_LENGTH, 0.03 * CONTROL_LENGTH);
        /* The parting holds: every hair turns away from it as its own side's
         * controls do (blending across would cancel the turn near x = 0). */
        float turn = p[11].x - p[0].x;
        if (out.part[i] == 1) assert_true(turn > 0.15f);
        else assert_true(turn < -0.15f);
        per_part[out.part[i]]++;
    }
    assert_true(per_part[0] > 200 && per_part[1] > 200);

    /* Deterministic given the seed. */
    coil_hair_curves again;
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, LIMIT, &again, err, sizeof err), COIL_OK);
    assert_memory_equal(again.P, out.P, (size_t)out.total_points * sizeof(coil_vec3));
    coil_hair_curves_free(&again);
    coil_hair_curves_free(&out);
}

static void parts_without_controls_grow_nothing(void **state)
{
    fixture *f = *state;
    char err[256];
    /* Delete the controls of part 0. */
    int *gone = calloc((size_t)f->controls.ncurves, sizeof(int));
    int ngone = 0;
    for (int c = 0; c < f->controls.ncurves; c++)
        if (f->controls.part[c] == 0) gone[ngone++] = c;
    assert_int_equal(coil_hair_delete(&f->controls, gone, ngone, err, sizeof err), COIL_OK);
    free(gone);
    coil_interpolate_params params;
    coil_interpolate_params_defaults(&params);
    params.count = 200;
    params.keep_controls = 0;
    coil_hair_curves out;
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_OK);
    assert_int_equal(out.ncurves, 200);
    for (int i = 0; i < out.ncurves; i++) assert_int_equal(out.part[i], 1);
    /* points 0: as many as the controls have. */
    assert_int_equal(out.npoints[0], 4);
    coil_hair_curves_free(&out);
}

static void bad_requests(void **state)
{
    fixture *f = *state;
    coil_interpolate_params params;
    coil_interpolate_params_defaults(&params);
    coil_hair_curves out;
    char err[256];
    params.neighbours = 0;
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    coil_interpolate_params_defaults(&params);
    params.count = 2000000000;
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_LIMIT);
    params.count = 100000;
    assert_int_equal(coil_hair_interpolate(&f->controls, &f->scalp, &params, 100000, &out, err, sizeof err), COIL_ERROR_LIMIT);
    assert_null(out.P);
    coil_hair_curves loose;
    const int np[1] = {2};
    const coil_vec3 P[2] = {{0, 0, 0}, {0, 1, 0}};
    assert_int_equal(coil_control_from_points(NULL, 1, np, P, LIMIT, &loose, err, sizeof err), COIL_OK);
    params.count = 10;
    assert_int_equal(coil_hair_interpolate(&loose, &f->scalp, &params, LIMIT, &out, err, sizeof err), COIL_ERROR_INPUT);
    coil_hair_curves_free(&loose);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(weights, setup, teardown),
        cmocka_unit_test_setup_teardown(keeps_length_and_parting, setup, teardown),
        cmocka_unit_test_setup_teardown(parts_without_controls_grow_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(bad_requests, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
