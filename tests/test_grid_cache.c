/* Grids shaded once for every bucket they straddle (render/grid_cache.c):
 * the cache's own rules, and images that no longer depend on the buckets. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "image/image.h"
#include "render/grid_cache.h"
#include "reyes/grid.h"
#include "reyes/patch.h"
#include "scene/scene.h"

/* A shaded 2x2-micropolygon grid whose values are `base` and up. */
static void fill_grid(coil_grid *g, float base)
{
    assert_int_equal(coil_grid_init(g, 9), 1);
    g->nu = g->nv = 2;
    g->count = 9;
    for (int k = 0; k < 9; k++) {
        g->rx[k] = base + (float)k;
        g->ry[k] = base + 10.0f * (float)k;
        g->rz[k] = base + 0.5f;
        g->Ci[k] = (coil_color){base, (float)k, 0.25f};
        g->Oi[k] = (coil_color){0.5f, 0.5f, 0.5f};
        g->Ng[k] = v3(0, 0, -1);
        g->I[k] = v3(0, 0, 1);
    }
}

static coil_patch piece(const coil_primitive *prim, int element, float u0, float u1)
{
    coil_patch p;
    memset(&p, 0, sizeof p);
    p.prim = prim;
    p.element = element;
    p.u0 = u0;
    p.u1 = u1;
    p.v1 = 1.0f;
    return p;
}

/* A kept grid is found by its piece and grid size only, with its values. */
static void keeps_and_finds_by_piece(void **state)
{
    (void)state;
    coil_primitive prim[2];
    memset(prim, 0, sizeof prim);
    coil_grid_cache *c = coil_grid_cache_new(12, 9, 4 << 20);
    assert_non_null(c);
    coil_grid g;
    fill_grid(&g, 3.0f);
    coil_patch p = piece(&prim[0], 7, 0.0f, 0.5f);
    assert_null(coil_grid_cache_find(c, &p, 2, 2, 0));
    coil_grid_cache_keep(c, &p, 2, 2, &g, 1, 1.0f, 2.0f, 3.0f, 4.0f, 0.5f, 1);
    const coil_cached_grid *k = coil_grid_cache_find(c, &p, 2, 2, 0);
    assert_non_null(k);
    assert_int_equal(k->grid.count, 9);
    assert_int_equal(k->grid.nu, 2);
    for (int i = 0; i < 9; i++) {
        assert_true(k->grid.rx[i] == g.rx[i] && k->grid.ry[i] == g.ry[i] && k->grid.rz[i] == g.rz[i]);
        assert_memory_equal(&k->grid.Ci[i], &g.Ci[i], sizeof(coil_color));
        /* facing kept as Ng.I against (1, 0, 0) */
        assert_true(v3_dot(k->grid.Ng[i], k->grid.I[i]) == v3_dot(g.Ng[i], g.I[i]));
    }
    assert_true(k->minx == 1.0f && k->maxy == 4.0f && k->zmin == 0.5f);
    /* another range, element, primitive or grid size is another piece */
    coil_patch other = piece(&prim[0], 7, 0.0f, 0.25f);
    assert_null(coil_grid_cache_find(c, &other, 2, 2, 0));
    other = piece(&prim[0], 8, 0.0f, 0.5f);
    assert_null(coil_grid_cache_find(c, &other, 2, 2, 0));
    other = piece(&prim[1], 7, 0.0f, 0.5f);
    assert_null(coil_grid_cache_find(c, &other, 2, 2, 0));
    assert_null(coil_grid_cache_find(c, &p, 2, 3, 0));
    /* a bucket after the last one it reaches does not get it */
    assert_null(coil_grid_cache_find(c, &p, 2, 2, 2));
    assert_int_equal(coil_grid_cache_hits(c), 1);
    /* kept twice: the first copy stays */
    coil_grid g2;
    fill_grid(&g2, 50.0f);
    coil_grid_cache_keep(c, &p, 2, 2, &g2, 1, 1.0f, 2.0f, 3.0f, 4.0f, 0.5f, 1);
    assert_true(coil_grid_cache_find(c, &p, 2, 2, 0)->grid.rx[0] == 3.0f);
    coil_grid_free(&g2);
    coil_grid_free(&g);
    coil_grid_cache_free(c);
}

/* An entry goes once its last bucket and every one before it are done,
 * in whatever order they finish; not before. */
static void drops_grids_when_their_buckets_are_done(void **state)
{
    (void)state;
    coil_primitive prim;
    memset(&prim, 0, sizeof prim);
    coil_grid_cache *c = coil_grid_cache_new(6, 9, 4 << 20);
    coil_grid g;
    fill_grid(&g, 0.0f);
    coil_patch a = piece(&prim, 0, 0.0f, 1.0f), b = piece(&prim, 1, 0.0f, 1.0f);
    coil_grid_cache_keep(c, &a, 2, 2, &g, 0, 0, 0, 1, 1, 0, 1); /* buckets up to 1 */
    coil_grid_cache_keep(c, &b, 2, 2, &g, 0, 0, 0, 1, 1, 0, 3); /* up to 3 */
    coil_grid_cache_bucket_done(c, 1); /* 1 before 0 (another thread): nothing goes */
    assert_non_null(coil_grid_cache_find(c, &a, 2, 2, 1));
    coil_grid_cache_bucket_done(c, 0); /* 0 and 1 done */
    assert_null(coil_grid_cache_find(c, &a, 2, 2, 0));
    assert_non_null(coil_grid_cache_find(c, &b, 2, 2, 2));
    coil_grid_cache_bucket_done(c, 3);
    assert_non_null(coil_grid_cache_find(c, &b, 2, 2, 2)); /* 2 still to do */
    coil_grid_cache_bucket_done(c, 2);
    assert_null(coil_grid_cache_find(c, &b, 2, 2, 3));
    /* a grid whose buckets are all done is not kept at all */
    coil_grid_cache_keep(c, &a, 2, 2, &g, 0, 0, 0, 1, 1, 0, 3);
    assert_null(coil_grid_cache_find(c, &a, 2, 2, 3));
    coil_grid_cache_keep(c, &a, 2, 2, &g, 0, 0, 0, 1, 1, 0, 5);
    assert_non_null(coil_grid_cache_find(c, &a, 2, 2, 4));
    coil_grid_free(&g);
    coil_grid_cache_free(c);
}

/* The cache takes memory in 2 MiB chunks and no more than its limit: the
 * grids that fit in one chunk are kept, the next is not. */
static void keeps_no_more_than_its_limit(void **state)
{
    (void)state;
    coil_primitive prim;
    memset(&prim, 0, sizeof prim);
    coil_grid g;
    fill_grid(&g, 0.0f);
    coil_grid_cache *c = coil_grid_cache_new(1, 9, 1 << 20); /* under a chunk: nothing */
    coil_patch a = piece(&prim, 0, 0.0f, 1.0f);
    coil_grid_cache_keep(c, &a, 2, 2, &g, 1, 0, 0, 1, 1, 0, 0);
    assert_null(coil_grid_cache_find(c, &a, 2, 2, 0));
    coil_grid_cache_free(c);
    /* one chunk of this grid's blocks */
    size_t block = coil_grid_cache_block_bytes(coil_grid_cache_entry_bytes(9, 1, 0));
    assert_true(block > 0);
    c = coil_grid_cache_new(1, 9, 2 << 20);
    int kept = 0;
    for (int i = 0; i < 5000; i++) {
        coil_patch p = piece(&prim, i, 0.0f, 1.0f);
        coil_grid_cache_keep(c, &p, 2, 2, &g, 1, 0, 0, 1, 1, 0, 0);
        kept += coil_grid_cache_find(c, &p, 2, 2, 0) != NULL;
    }
    assert_int_equal(kept, (int)(((size_t)2 << 20) / block));
    coil_grid_cache_free(c);
    coil_grid_free(&g);
}

/* Blocks are under a quarter over their entries, from 256
 * bytes to a whole chunk; a grid too big for a chunk gets none. */
static void blocks_fit_their_entries(void **state)
{
    (void)state;
    for (size_t bytes = 1; bytes <= ((size_t)2 << 20); bytes += bytes / 7 + 1) {
        size_t block = coil_grid_cache_block_bytes(bytes);
        assert_true(block >= bytes);
        assert_true(block % 64 == 0);
        assert_true(block <= 256 || 4 * block < 5 * bytes);
    }
    assert_int_equal(coil_grid_cache_block_bytes((size_t)2 << 20), (size_t)2 << 20);
    assert_int_equal(coil_grid_cache_block_bytes(((size_t)2 << 20) + 1), 0);
    /* an opaque grid's entry holds no Oi */
    assert_int_equal(coil_grid_cache_entry_bytes(100, 0, 0) - coil_grid_cache_entry_bytes(100, 0, 1),
                     100 * sizeof(coil_color));
}

/* A grid whose every Oi is exactly 1 is kept without its own copy of Oi,
 * yet reads back the same floats; one partly transparent vertex keeps them. */
static void opaque_grids_read_back_the_same(void **state)
{
    (void)state;
    coil_primitive prim;
    memset(&prim, 0, sizeof prim);
    coil_grid_cache *c = coil_grid_cache_new(4, 9, 4 << 20);
    coil_grid g;
    fill_grid(&g, 1.0f);
    for (int k = 0; k < 9; k++) g.Oi[k] = (coil_color){1.0f, 1.0f, 1.0f};
    coil_patch a = piece(&prim, 0, 0.0f, 1.0f), b = piece(&prim, 1, 0.0f, 1.0f);
    coil_grid_cache_keep(c, &a, 2, 2, &g, 1, 0, 0, 1, 1, 0, 3);
    g.Oi[4].g = 0.999f;
    coil_grid_cache_keep(c, &b, 2, 2, &g, 1, 0, 0, 1, 1, 0, 3);
    const coil_cached_grid *ka = coil_grid_cache_find(c, &a, 2, 2, 1), *kb = coil_grid_cache_find(c, &b, 2, 2, 1);
    assert_non_null(ka);
    assert_non_null(kb);
    coil_color one = {1.0f, 1.0f, 1.0f};
    for (int k = 0; k < 9; k++) {
        assert_memory_equal(&ka->grid.Oi[k], &one, sizeof one);
        assert_memory_equal(&kb->grid.Oi[k], &g.Oi[k], sizeof one);
        assert_memory_equal(&ka->grid.Ci[k], &g.Ci[k], sizeof one);
        assert_true(ka->grid.rx[k] == g.rx[k] && ka->grid.ry[k] == g.ry[k] && ka->grid.rz[k] == g.rz[k]);
    }
    /* the opaque one shares the cache's ones, the other its own copy */
    assert_ptr_not_equal(ka->grid.Oi, kb->grid.Oi);
    assert_true((const unsigned char *)kb->grid.Oi > (const unsigned char *)kb);
    assert_true((const unsigned char *)ka->grid.Oi < (const unsigned char *)ka ||
                (const unsigned char *)ka->grid.Oi >= (const unsigned char *)ka + coil_grid_cache_entry_bytes(9, 1, 1));
    coil_grid_free(&g);
    coil_grid_cache_free(c);
}

/* Spheres, a semi-transparent card and hair ribbons across the frame: at
 * 12-pixel buckets nearly every grid straddles buckets. */
static const char *scene_text =
    "Format 96 72 1\nPixelSamples 2 2\nPixelFilter \"gaussian\" 2 2\n"
    "Projection \"perspective\" \"fov\" 40\n%s"
    "WorldBegin\n"
    "LightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0] \"intensity\" 1\n"
    "LightSource \"ambientlight\" 2 \"intensity\" 0.2\n"
    "Translate 0 0 4\n"
    "AttributeBegin\nSurface \"plastic\"\nColor [0.8 0.5 0.3]\nSphere 1 -1 1 360\nAttributeEnd\n"
    "AttributeBegin\nTranslate 0.7 0.3 -0.8\nSurface \"matte\"\nColor [0.2 0.6 0.9]\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n"
    "AttributeBegin\nSurface \"constant\"\nColor [0.9 0.9 0.2]\nOpacity [0.4 0.4 0.4]\n"
    "Polygon \"P\" [-1.5 -0.2 -1.2  1.5 -0.6 -1.2  1.5 0.4 -1.4  -1.5 0.6 -1.4]\nAttributeEnd\n"
    "AttributeBegin\nSurface \"hair\"\nColor [0.2 0.1 0.05]\n"
    "Curves \"cubic\" [4 4 4] \"nonperiodic\" \"P\" [-1.6 -1 -1.5  -0.5 0 -1.6  0.5 -0.5 -1.5  1.6 1 -1.6"
    "  -1.6 1 -1.5  -0.5 0.2 -1.6  0.5 0 -1.5  1.6 -1 -1.6  -1 -1.2 -1.7  -0.5 0 -1.7  0 1 -1.7  0.3 1.2 -1.7]"
    " \"constantwidth\" [0.03]\nAttributeEnd\n"
    "WorldEnd\n";

static coil_image *render_with(coil_context *ctx, int bucket, int threads, coil_render_stats *stats)
{
    char option[96] = "", text[4096];
    if (bucket > 0) snprintf(option, sizeof option, "Option \"limits\" \"bucketsize\" [%d %d]\n", bucket, bucket);
    snprintf(text, sizeof text, scene_text, option);
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "cache.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = threads;
    coil_image *img = NULL;
    s.image_out = &img;
    memset(stats, 0, sizeof *stats);
    if (coil_render(ctx, scene, &s, stats) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_scene_free(scene);
    return img;
}

/* Pieces no longer split at bucket edges and straddling grids are shaded
 * once: the image is the same at any bucket size and thread count, and
 * small buckets shade no more points than one bucket for the image. */
static void image_does_not_depend_on_buckets(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_render_stats whole, small, small3;
    coil_image *ref = render_with(ctx, 128, 1, &whole); /* one bucket */
    coil_image *a = render_with(ctx, 12, 1, &small);
    coil_image *b = render_with(ctx, 12, 3, &small3);
    assert_int_equal(whole.grids_reused, 0);
    assert_true(small.grids_reused > 0);
    size_t n = (size_t)ref->width * (size_t)ref->height * 4;
    assert_memory_equal(a->rgba, ref->rgba, n * sizeof(float));
    assert_memory_equal(b->rgba, ref->rgba, n * sizeof(float));
    /* every grid shaded once: the same points as with one bucket, give or
     * take grids a bucket found hidden that another had to shade */
    assert_true(small.shaded_points <= whole.shaded_points + whole.shaded_points / 20);
    assert_true(small.shaded_points >= whole.shaded_points - whole.shaded_points / 20);
    coil_image_free(ref);
    coil_image_free(a);
    coil_image_free(b);
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(keeps_and_finds_by_piece),
        cmocka_unit_test(drops_grids_when_their_buckets_are_done),
        cmocka_unit_test(keeps_no_more_than_its_limit),
        cmocka_unit_test(blocks_fit_their_entries),
        cmocka_unit_test(opaque_grids_read_back_the_same),
        cmocka_unit_test(image_does_not_depend_on_buckets),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
