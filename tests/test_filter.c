#include "test_common.h"

#include "filter/filter.h"

static const coil_filter_kind kinds[] = {COIL_FILTER_BOX, COIL_FILTER_TRIANGLE, COIL_FILTER_CATMULL_ROM,
                                         COIL_FILTER_GAUSSIAN, COIL_FILTER_SINC};

/* Numerical integral over the support, midpoint rule. */
static double integral(coil_filter_kind k, float w)
{
    const int n = 400;
    double sum = 0, h = (double)w / n;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            float x = (float)(-w / 2 + (i + 0.5) * h), y = (float)(-w / 2 + (j + 0.5) * h);
            sum += coil_filter_eval(k, w, w, x, y) * h * h;
        }
    return sum;
}

static void symmetric(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        float w = coil_filter_default_width(kinds[i]);
        for (float x = -w / 2; x <= w / 2; x += 0.13f)
            for (float y = -w / 2; y <= w / 2; y += 0.17f) {
                float f = coil_filter_eval(kinds[i], w, w, x, y);
                assert_near(coil_filter_eval(kinds[i], w, w, -x, y), f, 1e-6);
                assert_near(coil_filter_eval(kinds[i], w, w, x, -y), f, 1e-6);
                assert_near(coil_filter_eval(kinds[i], w, w, y, x), f, 1e-5); /* square support */
            }
    }
}

static void support(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        float w = 3.0f;
        assert_true(coil_filter_eval(kinds[i], w, w, 0, 0) > 0.0f);
        assert_near(coil_filter_eval(kinds[i], w, w, 1.5001f, 0), 0, 0);
        assert_near(coil_filter_eval(kinds[i], w, w, 0, -1.5001f), 0, 0);
        assert_near(coil_filter_eval(kinds[i], w, w, 5, 5), 0, 0);
    }
}

static void known_values(void **state)
{
    (void)state;
    /* RI spec formulas at hand-computed points. */
    assert_near(coil_filter_eval(COIL_FILTER_BOX, 1, 1, 0.49f, -0.49f), 1.0, 0);
    assert_near(coil_filter_eval(COIL_FILTER_TRIANGLE, 2, 2, 0.5f, 0.0f), 0.5, 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_TRIANGLE, 2, 2, 0.5f, 0.5f), 0.25, 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_GAUSSIAN, 2, 2, 0.5f, 0.0f), exp(-0.5), 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_CATMULL_ROM, 4, 4, 0, 0), 2.0, 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_CATMULL_ROM, 4, 4, 1.0f, 0), 0.0, 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_CATMULL_ROM, 4, 4, 1.5f, 0), -0.125, 1e-6); /* -3.375 + 11.25 - 12 + 4 */
    assert_near(coil_filter_eval(COIL_FILTER_SINC, 4, 4, 0.5f, 0), 2.0 / 3.14159265358979323846, 1e-6);
    assert_near(coil_filter_eval(COIL_FILTER_SINC, 4, 4, 1.0f, 0), 0.0, 1e-6);
}

static void normalisable(void **state)
{
    (void)state;
    /* Every filter integrates to a positive total, so dividing by the sum of
     * weights normalises it; the box integral is its area. */
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        float w = coil_filter_default_width(kinds[i]);
        assert_true(integral(kinds[i], w) > 0.1);
    }
    assert_near(integral(COIL_FILTER_BOX, 2), 4.0, 1e-3);
    assert_near(integral(COIL_FILTER_TRIANGLE, 2), 1.0, 1e-3);
}

static void table_matches_kernel(void **state)
{
    (void)state;
    coil_filter_table t;
    assert_int_equal(coil_filter_table_init(&t, COIL_FILTER_GAUSSIAN, 2, 2), 1);
    assert_int_equal(t.radius_x, 1);
    for (float x = -0.99f; x < 1.0f; x += 0.1f) {
        float y = x * 0.5f;
        assert_near(coil_filter_table_lookup(&t, x, y), coil_filter_eval(COIL_FILTER_GAUSSIAN, 2, 2, x, y), 0.05);
    }
    assert_near(coil_filter_table_lookup(&t, 1.2f, 0), 0, 0);
    coil_filter_table_free(&t);
    assert_int_equal(coil_filter_table_init(&t, COIL_FILTER_BOX, 1, 1), 1);
    assert_int_equal(t.radius_x, 0);
    coil_filter_table_free(&t);
    assert_int_equal(coil_filter_table_init(&t, COIL_FILTER_BOX, -1, 1), 0);
}

static void names(void **state)
{
    (void)state;
    coil_filter_kind k;
    assert_int_equal(coil_filter_from_name("catmull-rom", &k), 1);
    assert_int_equal(k, COIL_FILTER_CATMULL_ROM);
    assert_int_equal(coil_filter_from_name("RiSincFilter", &k), 1);
    assert_int_equal(k, COIL_FILTER_SINC);
    assert_int_equal(coil_filter_from_name("lanczos", &k), 0);
    assert_string_equal(coil_filter_name(COIL_FILTER_GAUSSIAN), "gaussian");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(symmetric), cmocka_unit_test(support), cmocka_unit_test(known_values),
        cmocka_unit_test(normalisable), cmocka_unit_test(table_matches_kernel), cmocka_unit_test(names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
