/* Shadow-map bounds: a lookup decided by the map's nearest/farthest depth
 * windows gives exactly (bit for bit) what reading every texel gives, over
 * many random lookups on random maps, and a light's batched lookups equal
 * its lookups one point at a time. */
#include "test_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "shadow/shadow.h"
#include "util/random.h"

/* A reproducible uniform float in [lo, hi). */
static float uniform(uint64_t *state, float lo, float hi)
{
    *state = coil_mix64(*state + 0x9E3779B97F4A7C15ull);
    return lo + (hi - lo) * (float)(*state >> 40) * (1.0f / 16777216.0f);
}

/* A map of near (1..2) and far (8..9) patches, with single texels of the
 * other kind sprinkled in (so a window one texel short would miss them),
 * some empty texels (+inf) and one NaN. */
static coil_depth_map random_map(int w, int h, uint64_t seed)
{
    coil_depth_map m = {.width = w, .height = h, .depth = malloc((size_t)w * (size_t)h * sizeof(float))};
    assert_non_null(m.depth);
    uint64_t st = seed;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int patch = (int)(coil_mix64(seed ^ (uint64_t)((y / 5) * 131 + x / 6)) & 3u);
            float u = uniform(&st, 0.0f, 1.0f);
            int near = patch == 0 ? u < 0.9f : patch == 1 ? u < 0.04f : patch == 2 ? u < 0.5f : 0;
            float d = near ? uniform(&st, 1.0f, 2.0f) : uniform(&st, 8.0f, 9.0f);
            if (patch == 3 && u < 0.05f) d = INFINITY;
            m.depth[(size_t)y * (size_t)w + (size_t)x] = d;
        }
    m.depth[(size_t)(h / 2) * (size_t)w + (size_t)(w / 3)] = NAN;
    return m;
}

static int same_float(float a, float b) { return memcmp(&a, &b, sizeof a) == 0; }

/* The threads drawing a map make its bounds' cells bucket by bucket, in
 * any order, and the windows after: the same bounds, bit for bit, as
 * made from the whole map at once. */
static void bounds_made_in_pieces_equal_bounds_made_whole(void **state)
{
    (void)state;
    static const int sizes[][2] = {{37, 29}, {64, 64}, {5, 3}, {1, 1}, {130, 7}};
    static const int pieces[] = {COIL_BOUND_STEP, 4 * COIL_BOUND_STEP, 16, 128};
    for (int s = 0; s < 5; s++)
        for (int p = 0; p < 4; p++) {
            int w = sizes[s][0], h = sizes[s][1], size = pieces[p];
            coil_depth_map m = random_map(w, h, 41u + (uint64_t)s);
            coil_depth_bounds whole = {0}, built = {0};
            assert_true(coil_depth_bounds_make(&m, &whole));
            float *cells = coil_depth_cells_alloc(&m);
            assert_non_null(cells);
            /* NaN marks a cell not yet made (a made one never is) */
            const int nx = (w + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP, ny = (h + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP;
            for (size_t i = 0; i < (size_t)nx * (size_t)ny * 2; i++) cells[i] = NAN;
            /* last piece first: the order the threads finish in is any;
             * each piece makes its own cells and touches no other */
            for (int y0 = (h - 1) / size * size; y0 >= 0; y0 -= size)
                for (int x0 = (w - 1) / size * size; x0 >= 0; x0 -= size) {
                    int made_before = 0, made_after = 0, outside_changed = 0;
                    for (size_t i = 0; i < (size_t)nx * (size_t)ny * 2; i++) made_before += cells[i] == cells[i];
                    float *copy = malloc((size_t)nx * (size_t)ny * 2 * sizeof *copy);
                    assert_non_null(copy);
                    memcpy(copy, cells, (size_t)nx * (size_t)ny * 2 * sizeof *copy);
                    coil_depth_cells_make(&m, cells, x0, y0, size, size);
                    for (int cy = 0; cy < ny; cy++)
                        for (int cx = 0; cx < nx; cx++) {
                            size_t i = 2 * ((size_t)cy * (size_t)nx + (size_t)cx);
                            int inside = cx * COIL_BOUND_STEP >= x0 && cx * COIL_BOUND_STEP < x0 + size &&
                                         cy * COIL_BOUND_STEP >= y0 && cy * COIL_BOUND_STEP < y0 + size;
                            made_after += (cells[i] == cells[i]) + (cells[i + 1] == cells[i + 1]);
                            if (inside) {
                                assert_true(cells[i] == cells[i] && cells[i + 1] == cells[i + 1]);
                            } else {
                                outside_changed += memcmp(&cells[i], &copy[i], 2 * sizeof *cells) != 0;
                            }
                        }
                    assert_int_equal(outside_changed, 0);
                    assert_true(made_after > made_before);
                    free(copy);
                }
            assert_true(coil_depth_bounds_from_cells(&m, cells, &built));
            assert_int_equal(built.nx, whole.nx);
            assert_int_equal(built.ny, whole.ny);
            assert_memory_equal(built.minmax, whole.minmax, (size_t)whole.nx * (size_t)whole.ny * 2 * sizeof(float));
            coil_depth_cells_free(&m, cells);
            coil_depth_bounds_free(&whole);
            coil_depth_bounds_free(&built);
            free(m.depth);
        }
}

static void bounded_pcf_equals_full_pcf(void **state)
{
    (void)state;
    static const int sizes[][2] = {{37, 29}, {64, 64}, {5, 3}, {1, 1}};
    static const int samples[] = {1, 4, 9, 16, 64};
    long decided = 0, total = 0;
    for (int s = 0; s < 4; s++) {
        int w = sizes[s][0], h = sizes[s][1];
        coil_depth_map m = random_map(w, h, 17u + (uint64_t)s);
        coil_depth_bounds b = {0};
        assert_true(coil_depth_bounds_make(&m, &b));
        assert_int_equal(b.nx, (w + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP);
        uint64_t st = 99u + (uint64_t)s;
        for (int i = 0; i < 40000; i++) {
            float x = uniform(&st, -4.0f, (float)w + 4.0f), y = uniform(&st, -4.0f, (float)h + 4.0f);
            /* receivers in front of, between and behind the two depth bands */
            float z = uniform(&st, 0.0f, 10.0f), bias = uniform(&st, 0.0f, 0.3f);
            float radius = i % 17 == 0 ? 0.0f : uniform(&st, 0.2f, 4.5f);
            int n = samples[i % 5], regular = (i / 5) % 2;
            uint64_t key = (uint64_t)i;
            float full = coil_pcf_shadowed(&m, x, y, z, radius, n, regular, bias, key);
            float fast = coil_pcf_shadowed_bounded(&m, &b, x, y, z, radius, n, regular, bias, key);
            if (!same_float(full, fast))
                fail_msg("map %dx%d at (%.9g, %.9g) z %.9g r %.9g samples %d bias %.9g: full %.9g, bounded %.9g", w, h,
                         (double)x, (double)y, (double)z, (double)radius, n, (double)bias, (double)full, (double)fast);
            decided += full == 0.0f || full == 1.0f;
            total++;
        }
        coil_depth_bounds_free(&b);
        coil_depth_map_free(&m);
    }
    /* the lookups are a mix of decided and partial ones */
    assert_true(decided > total / 4 && decided < total * 9 / 10);
}

/* Points that are NaN, at infinity or far off the map stay lit, as without
 * bounds. */
static void bounded_pcf_refuses_bad_points(void **state)
{
    (void)state;
    coil_depth_map m = random_map(16, 16, 5);
    coil_depth_bounds b = {0};
    assert_true(coil_depth_bounds_make(&m, &b));
    const float bad[][2] = {{NAN, 3.0f}, {3.0f, NAN}, {INFINITY, 3.0f}, {-1e30f, 2.0f}, {2.0f, 1e30f}};
    for (int i = 0; i < 5; i++)
        for (int r = 0; r < 3; r++) {
            float radius = (float)r * 0.75f;
            float full = coil_pcf_shadowed(&m, bad[i][0], bad[i][1], 9.5f, radius, 16, 0, 0.0f, 3);
            float fast = coil_pcf_shadowed_bounded(&m, &b, bad[i][0], bad[i][1], 9.5f, radius, 16, 0, 0.0f, 3);
            assert_true(same_float(full, fast));
            assert_true(full == 0.0f);
        }
    coil_depth_bounds_free(&b);
    coil_depth_map_free(&m);
}

/* A composite light (scene and hair maps) looked up in batches, with
 * bounds, against the same light one point at a time without them. */
static void batched_lookups_equal_single_ones(void **state)
{
    (void)state;
    const int res = 48;
    coil_light_shadows with, without;
    memset(&with, 0, sizeof with);
    with.active = 1;
    coil_mat4 view = coil_light_view(v3(0, 0, -5), v3(0, 0, 0));
    coil_camera_init_view(&with.camera, &view, 1, 40.0f, 1.0f, res, res, 1e-4f, 1e30f);
    with.scene_map = random_map(res, res, 7);
    with.hair_map = random_map(res, res, 8);
    /* the maps' depths are 1..9: put them around z = 0 in the light's space, 4..14 */
    for (int t = 0; t < res * res; t++) {
        with.scene_map.depth[t] += 4.0f;
        with.hair_map.depth[t] += 3.0f;
    }
    assert_true(coil_depth_bounds_make(&with.scene_map, &with.scene_bounds));
    assert_true(coil_depth_bounds_make(&with.hair_map, &with.hair_bounds));
    with.samples = 16;
    with.blur = 0.03f;
    with.bias = 0.01f;
    with.slope_bias = 1.0f;
    without = with;
    memset(&without.scene_bounds, 0, sizeof without.scene_bounds);
    memset(&without.hair_bounds, 0, sizeof without.hair_bounds);
    enum { N = 1000 };
    coil_vec3 *P = malloc(N * sizeof *P);
    float *cos_theta = malloc(N * sizeof *cos_theta), *vis = malloc(N * sizeof *vis);
    uint64_t *key = malloc(N * sizeof *key), st = 1;
    assert_true(P && cos_theta && vis && key);
    for (int k = 0; k < N; k++) {
        P[k] = v3(uniform(&st, -2.5f, 2.5f), uniform(&st, -2.5f, 2.5f), uniform(&st, -5.5f, 10.0f));
        cos_theta[k] = k % 50 == 0 ? NAN : uniform(&st, -1.0f, 1.0f);
        key[k] = (uint64_t)k * 77u;
    }
    for (int pass = 0; pass < 2; pass++) {
        with.regular = without.regular = pass;
        coil_shadow_visibility_n(&with, N, P, cos_theta, key, vis);
        int partial = 0;
        for (int k = 0; k < N; k++) {
            float one = coil_shadow_visibility(&without, P[k], cos_theta[k], key[k]);
            if (!same_float(one, vis[k])) fail_msg("point %d: one at a time %.9g, batched %.9g", k, (double)one, (double)vis[k]);
            partial += one > 0.0f && one < 1.0f;
        }
        assert_true(partial > N / 20);
    }
    free(P);
    free(cos_theta);
    free(vis);
    free(key);
    coil_light_shadows_free(&with);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bounded_pcf_equals_full_pcf),
        cmocka_unit_test(bounds_made_in_pieces_equal_bounds_made_whole),
        cmocka_unit_test(bounded_pcf_refuses_bad_points),
        cmocka_unit_test(batched_lookups_equal_single_ones),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
