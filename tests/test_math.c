#include "test_common.h"

#include "util/mem.h"
#include "util/vecmath.h"

static void translate_then_scale(void **state)
{
    (void)state;
    /* RenderMan order: Scale after Translate in the file means the point is
     * scaled first (CTM = S * T with row vectors). */
    coil_mat4 ctm = mat4_identity();
    ctm = mat4_mul(mat4_translate(1, 2, 3), ctm);
    ctm = mat4_mul(mat4_scale(2, 2, 2), ctm);
    coil_vec3 p = mat4_point(&ctm, v3(1, 1, 1));
    assert_near(p.x, 3, 1e-6);
    assert_near(p.y, 4, 1e-6);
    assert_near(p.z, 5, 1e-6);
}

static void rotate_about_z(void **state)
{
    (void)state;
    coil_mat4 r = mat4_rotate(90, 0, 0, 1);
    coil_vec3 p = mat4_point(&r, v3(1, 0, 0));
    assert_near(p.x, 0, 1e-6);
    assert_near(p.y, 1, 1e-6);
    assert_near(p.z, 0, 1e-6);
}

static void inverse_round_trip(void **state)
{
    (void)state;
    coil_mat4 m = mat4_mul(mat4_mul(mat4_rotate(33, 1, 2, 3), mat4_scale(2, 3, 4)), mat4_translate(5, -6, 7));
    coil_mat4 inv;
    assert_int_equal(mat4_invert(m, &inv), 1);
    coil_mat4 id = mat4_mul(m, inv);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) assert_near(id.m[i][j], i == j ? 1 : 0, 1e-5);
    coil_mat4 singular = mat4_scale(1, 0, 1);
    assert_int_equal(mat4_invert(singular, &inv), 0);
}

static void normals_stay_perpendicular(void **state)
{
    (void)state;
    coil_mat4 m = mat4_scale(1, 4, 1);
    coil_mat4 inv;
    mat4_invert(m, &inv);
    /* The plane x + y = 0 has normal (1,1,0) and tangent (1,-1,0). */
    coil_vec3 t = mat4_vector(&m, v3(1, -1, 0));
    coil_vec3 n = mat4_normal(&inv, v3(1, 1, 0));
    assert_near(v3_dot(t, n), 0, 1e-6);
}

static void checked_sizes(void **state)
{
    (void)state;
    size_t out;
    assert_int_equal(coil_mul_size(SIZE_MAX / 2, 3, &out), 0);
    assert_int_equal(coil_mul_size(1000, 1000, &out), 1);
    assert_int_equal(out, 1000000);
    assert_null(coil_alloc(SIZE_MAX / 4, 8));
    coil_arena a;
    coil_arena_init(&a);
    assert_null(coil_arena_alloc(&a, SIZE_MAX / 2, 4));
    for (int i = 0; i < 1000; i++) {
        int *p = coil_arena_alloc(&a, 100, sizeof(int));
        assert_non_null(p);
        assert_int_equal(((uintptr_t)p) % 16, 0);
        assert_int_equal(p[99], 0);
    }
    coil_arena_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(translate_then_scale),
        cmocka_unit_test(rotate_about_z),
        cmocka_unit_test(inverse_round_trip),
        cmocka_unit_test(normals_stay_perpendicular),
        cmocka_unit_test(checked_sizes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
