#include "test_common.h"

#include <string.h>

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

/* A render thread's pages: aligned to whole huge pages, zeroed, each
 * byte writable, an absurd size refused; freed with the size asked. */
static void pages_are_whole_zeroed_and_checked(void **state)
{
    (void)state;
    assert_null(coil_pages_alloc(SIZE_MAX - 16));
    static const size_t sizes[] = {1, 4096, COIL_HUGE_PAGE_BYTES - 1, COIL_HUGE_PAGE_BYTES, 3 * COIL_HUGE_PAGE_BYTES + 5};
    for (int k = 0; k < 5; k++) {
        unsigned char *p = coil_pages_alloc(sizes[k]);
        assert_non_null(p);
        assert_int_equal((uintptr_t)p % COIL_HUGE_PAGE_BYTES, 0);
        size_t nonzero = 0;
        for (size_t i = 0; i < sizes[k]; i++) nonzero += p[i] != 0;
        assert_int_equal(nonzero, 0);
        memset(p, 0xab, sizes[k]);
        assert_int_equal(p[sizes[k] - 1], 0xab);
        coil_pages_free(p, sizes[k]);
    }
    coil_pages_free(NULL, 10); /* nothing, like free */
    /* grown pages keep what they held, and the rest is zero */
    size_t size = COIL_HUGE_PAGE_BYTES + 100;
    unsigned char *p = coil_pages_grow(NULL, 0, size);
    assert_non_null(p);
    for (size_t i = 0; i < size; i++) p[i] = (unsigned char)(i * 7 + 1);
    for (int k = 0; k < 3; k++) {
        unsigned char *q = coil_pages_grow(p, size, 2 * size + 3);
        assert_non_null(q);
        assert_int_equal((uintptr_t)q % COIL_HUGE_PAGE_BYTES, 0);
        size_t wrong = 0, nonzero = 0;
        for (size_t i = 0; i < size; i++) wrong += q[i] != (unsigned char)(i * 7 + 1);
        for (size_t i = size + COIL_HUGE_PAGE_BYTES; i < 2 * size + 3; i++) nonzero += q[i] != 0; /* past the old pages */
        assert_int_equal(wrong, 0);
        assert_int_equal(nonzero, 0);
        for (size_t i = size; i < 2 * size + 3; i++) q[i] = (unsigned char)(i * 7 + 1);
        p = q;
        size = 2 * size + 3;
    }
    coil_pages_free(p, size);
    /* a block grows from malloc's memory into pages once they are worth it */
    size_t pages = 0, had = 0;
    unsigned char *b = NULL;
    for (size_t want = 1000; want < 5 * COIL_HUGE_PAGE_BYTES; want = want * 3 + 1) {
        size_t before = pages;
        unsigned char *q = coil_block_grow(b, &pages, had, want);
        assert_non_null(q);
        size_t wrong = 0;
        for (size_t i = 0; i < had; i++) wrong += q[i] != (unsigned char)(i * 5 + 3);
        assert_int_equal(wrong, 0);
        for (size_t i = had; i < want; i++) q[i] = (unsigned char)(i * 5 + 3);
        /* into pages once worth it, and never back */
        assert_int_equal(pages != 0, before != 0 || coil_pages_worth(want));
        if (before) assert_true(pages >= before);
        if (pages) assert_int_equal((uintptr_t)q % COIL_HUGE_PAGE_BYTES, 0);
        b = q;
        had = want;
    }
    assert_true(pages != 0);
    coil_block_free(b, pages);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(translate_then_scale),
        cmocka_unit_test(rotate_about_z),
        cmocka_unit_test(inverse_round_trip),
        cmocka_unit_test(normals_stay_perpendicular),
        cmocka_unit_test(checked_sizes),
        cmocka_unit_test(pages_are_whole_zeroed_and_checked),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
