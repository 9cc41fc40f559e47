/* Hair generation on several threads gives the curves one thread gives, bit
 * for bit (src/util/parallel.h). */
#include "test_common.h"

#include <string.h>
#include "hair/control.h"
#include "hair/duplicate.h"
#include "hair/head_sdf.h"
#include "hair/interpolate.h"
#include "util/parallel.h"
#include "hair/polyline.h"
#include "hair/style.h"
#include "hair_meshes.h"

#define LIMIT ((size_t)1 << 30)

typedef struct fixture {
    coil_mesh_data mesh;
    coil_scalp scalp;
    coil_head_sdf sdf;
    coil_hair_curves controls;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    char err[256];
    if (!f || !hair_test_sphere_scalp(1.0f, 12, 16, LIMIT, &f->mesh, &f->scalp)) return -1;
    if (coil_head_sdf_build(&f->mesh, LIMIT, &f->sdf, err, sizeof err) != COIL_OK) return -1;
    coil_control_params cp;
    coil_control_params_defaults(&cp);
    if (coil_control_from_scalp(&f->scalp, &cp, LIMIT, &f->controls, err, sizeof err) != COIL_OK) return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    coil_hair_curves_free(&f->controls);
    coil_head_sdf_free(&f->sdf);
    coil_scalp_free(&f->scalp);
    hair_test_mesh_free(&f->mesh);
    free(f);
    return 0;
}

static void assert_same_curves(const coil_hair_curves *a, const coil_hair_curves *b)
{
    assert_int_equal(a->ncurves, b->ncurves);
    assert_int_equal(a->total_points, b->total_points);
    assert_memory_equal(a->npoints, b->npoints, (size_t)a->ncurves * sizeof(int));
    assert_memory_equal(a->first_point, b->first_point, (size_t)a->ncurves * sizeof(int));
    assert_memory_equal(a->root_tri, b->root_tri, (size_t)a->ncurves * sizeof(int));
    assert_memory_equal(a->root_bary, b->root_bary, (size_t)a->ncurves * sizeof(coil_vec3));
    assert_memory_equal(a->P, b->P, (size_t)a->total_points * sizeof(coil_vec3));
}

/* Every item is visited once, whatever the thread count. */
static int count_visits(void *user, int begin, int end)
{
    int *visits = user;
    for (int i = begin; i < end; i++) visits[i]++;
    return 1;
}

static void ranges_cover_every_item_once(void **state)
{
    (void)state;
    int visits[1000];
    int threads[4] = {1, 2, 3, 7};
    for (int t = 0; t < 4; t++) {
        memset(visits, 0, sizeof visits);
        assert_int_equal(coil_parallel(1000, threads[t], 10, count_visits, visits), 1);
        for (int i = 0; i < 1000; i++) assert_int_equal(visits[i], 1);
    }
    assert_int_equal(coil_parallel(0, 4, 1, count_visits, visits), 1);
}

static int fail_second_half(void *user, int begin, int end)
{
    (void)user;
    (void)end;
    return begin < 50;
}

static void a_failed_range_fails_the_whole(void **state)
{
    (void)state;
    assert_int_equal(coil_parallel(100, 2, 1, fail_second_half, NULL), 0);
    assert_int_equal(coil_parallel(100, 1, 1, fail_second_half, NULL), 1); /* one range from 0 */
}

/* Styling with collision, duplicates, interpolation and polylines, on 1 and
 * on 3 threads. */
static void build(const fixture *f, int threads, coil_hair_curves *dup, coil_hair_curves *interp,
                  coil_hair_curves *lines)
{
    char err[256];
    coil_head_sdf sdf = f->sdf;
    sdf.threads = threads;
    coil_hair_curves styled;
    assert_int_equal(coil_hair_curves_copy(&f->controls, LIMIT, &styled, err, sizeof err), COIL_OK);
    coil_style_op ops[3] = {coil_style_op_defaults(COIL_STYLE_GRAVITY), coil_style_op_defaults(COIL_STYLE_JITTER),
                            coil_style_op_defaults(COIL_STYLE_COMB)};
    ops[0].strength = 3.0f; /* pulls the hair into the sphere: collision has work */
    assert_int_equal(coil_style_apply(&styled, ops, 3, &sdf, 0.01f, LIMIT, err, sizeof err), COIL_OK);

    coil_duplicate_params dp;
    coil_duplicate_params_defaults(&dp);
    dp.copies = 9;
    dp.seed = 5;
    dp.threads = threads;
    assert_int_equal(coil_hair_duplicate(&styled, &f->scalp, &dp, LIMIT, dup, err, sizeof err), COIL_OK);
    coil_style_push_outside(dup, &sdf, 0.01f);

    coil_interpolate_params ip;
    coil_interpolate_params_defaults(&ip);
    ip.count = 700;
    ip.seed = 3;
    ip.threads = threads;
    assert_int_equal(coil_hair_interpolate(&styled, &f->scalp, &ip, LIMIT, interp, err, sizeof err), COIL_OK);

    coil_polyline_params pp;
    coil_polyline_params_defaults(&pp);
    pp.max_angle = 5.0f; /* adaptive: the counts differ by curve */
    pp.threads = threads;
    assert_int_equal(coil_hair_polyline(dup, &pp, LIMIT, lines, err, sizeof err), COIL_OK);
    coil_hair_curves_free(&styled);
}

static void threads_give_the_same_hair(void **state)
{
    fixture *f = *state;
    coil_hair_curves d1, i1, l1, d3, i3, l3;
    build(f, 1, &d1, &i1, &l1);
    build(f, 3, &d3, &i3, &l3);
    assert_same_curves(&d1, &d3);
    assert_same_curves(&i1, &i3);
    assert_same_curves(&l1, &l3);
    /* every point but the roots ends at least the offset outside the sphere */
    for (int c = 0; c < d1.ncurves; c++)
        for (int j = 1; j < d1.npoints[c]; j++)
            assert_true(coil_head_sdf_query(&f->sdf, d1.P[d1.first_point[c] + j]).distance >= 0.0099f);
    coil_hair_curves_free(&d1); coil_hair_curves_free(&i1); coil_hair_curves_free(&l1);
    coil_hair_curves_free(&d3); coil_hair_curves_free(&i3); coil_hair_curves_free(&l3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ranges_cover_every_item_once),
        cmocka_unit_test(a_failed_range_fails_the_whole),
        cmocka_unit_test_setup_teardown(threads_give_the_same_hair, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
