/* The fast paths of texture lookups: many points in one call (looked up a
 * chunk at a time) give what one call per point gives, and a multi-map grid
 * lookup (coil_texture_grid_maps, sharing the footprint and texel weights)
 * gives what one lookup per map gives, bit for bit. */
#include "test_common.h"

#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "coil/shader.h"
#include "texture/texture.h"

/* Deterministic values in [0, 1). */
static float next(uint32_t *x)
{
    *x ^= *x << 13;
    *x ^= *x >> 17;
    *x ^= *x << 5;
    return (float)(*x >> 8) / 16777216.0f;
}

/* A width x height texture of random texels and its pyramid. */
static coil_texture *noise_texture(int width, int height, int channels, uint32_t seed)
{
    coil_texture *tex = coil_texture_alloc("noise", width, height, channels, 0);
    assert_non_null(tex);
    for (size_t i = 0; i < (size_t)width * (size_t)height * (size_t)channels; i++)
        tex->levels[0].texels[i] = next(&seed);
    coil_texture_build_levels(tex, NULL);
    tex->swrap = tex->twrap = COIL_WRAP_PERIODIC;
    return tex;
}

enum { POINTS = 200 };

static void chunked_lookups_equal_single_lookups(void **state)
{
    (void)state;
    coil_texture *tex = noise_texture(37, 64, 3, 7);
    float s[POINTS], t[POINTS], d[4][POINTS];
    uint32_t x = 11;
    for (int i = 0; i < POINTS; i++) {
        /* Coordinates beyond [0, 1] for the wrap modes; footprints from a
         * tenth of a texel to beyond the whole texture. */
        s[i] = 3.0f * next(&x) - 1.0f;
        t[i] = 3.0f * next(&x) - 1.0f;
        for (int k = 0; k < 4; k++) d[k][i] = (next(&x) - 0.5f) * 0.01f * (float)(1 << (i % 10));
    }
    const coil_texture_wrap wraps[] = {COIL_WRAP_PERIODIC, COIL_WRAP_CLAMP, COIL_WRAP_BLACK};
    for (int w = 0; w < 3; w++)
        for (int blur = 0; blur < 2; blur++)
            for (int derivs = 0; derivs < 2; derivs++) {
                coil_texture_options opt;
                coil_texture_options_init(&opt);
                opt.swrap = wraps[w];
                opt.twrap = wraps[(w + 1) % 3];
                opt.sblur = opt.tblur = blur ? 0.02f : 0.0f;
                opt.channels = 4; /* one more than the texture has: the fill */
                opt.fill = 0.5f;
                float all[POINTS * 4], one[4];
                const float *du = derivs ? d[0] : NULL, *dtu = derivs ? d[1] : NULL;
                const float *dv = derivs ? d[2] : NULL, *dtv = derivs ? d[3] : NULL;
                coil_texture_lookup(tex, &opt, POINTS, s, t, du, dtu, dv, dtv, all);
                for (int i = 0; i < POINTS; i++) {
                    coil_texture_lookup(tex, &opt, 1, s + i, t + i, derivs ? du + i : NULL, derivs ? dtu + i : NULL,
                                        derivs ? dv + i : NULL, derivs ? dtv + i : NULL, one);
                    assert_memory_equal(one, all + 4 * i, sizeof one);
                }
            }
    coil_texture_free(tex);
}

/* A 13 x 11 grid (more points than one chunk) of (s, t) in a tilted,
 * stretched parallelogram, so footprints vary over it. */
typedef struct test_grid {
    float s[143], t[143];
    coil_shading_grid g;
} test_grid;

static void grid_init(test_grid *g, float scale)
{
    memset(g, 0, sizeof *g);
    for (int j = 0; j < 11; j++)
        for (int i = 0; i < 13; i++) {
            int k = j * 13 + i;
            g->s[k] = 0.3f + scale * (0.05f * (float)i + 0.01f * (float)j) + 0.001f * (float)(i * j);
            g->t[k] = 0.6f + scale * (0.02f * (float)j - 0.004f * (float)i);
        }
    g->g = (coil_shading_grid){.count = 143, .nu = 13, .nv = 11, .s = g->s, .t = g->t};
}

static void multi_map_lookup_equals_one_lookup_per_map(void **state)
{
    (void)state;
    /* a and b: the same size (shared weights), c another size, d 1 channel. */
    coil_texture *a = noise_texture(64, 64, 5, 1), *b = noise_texture(64, 64, 3, 2);
    coil_texture *c = noise_texture(50, 20, 3, 3), *d = noise_texture(64, 64, 1, 4);
    const float scales[] = {0.02f, 0.3f, 4.0f};
    for (int sc = 0; sc < 3; sc++) {
        test_grid g;
        grid_init(&g, scales[sc]);
        coil_texture_options opt[7];
        for (int k = 0; k < 7; k++) coil_texture_options_init(&opt[k]);
        opt[0].channels = 3;                            /* a: colour */
        opt[1].first_channel = 3, opt[1].fill = 1.0f;   /* a: opacity */
        opt[2].first_channel = 4;                       /* a: height */
        opt[3].channels = 3, opt[3].swrap = COIL_WRAP_CLAMP; /* b, another wrap mode */
        opt[4].channels = 2;                            /* c */
        opt[5].channels = 2, opt[5].fill = 0.25f;       /* d: the fill in channel 1 */
        opt[6].filter = COIL_TEXTURE_ANISOTROPIC, opt[6].channels = 3; /* b, anisotropic */
        const coil_texture *texs[8] = {a, a, a, b, c, d, b, NULL};
        coil_texture_map maps[9];
        float *together[9], *alone[9];
        for (int k = 0; k < 9; k++) {
            /* 8: a second batch (COIL_TEXTURE_GRID_MAPS at a time), map 0 again. */
            int o = k < 8 ? k : 0;
            int ch = k == 7 ? 1 : opt[o < 7 ? o : 0].channels;
            together[k] = calloc(143 * (size_t)ch, sizeof(float));
            alone[k] = calloc(143 * (size_t)ch, sizeof(float));
            assert_non_null(together[k]);
            assert_non_null(alone[k]);
            maps[k] = (coil_texture_map){texs[o], k == 7 ? NULL : &opt[o], together[k]};
            coil_texture_grid(maps[k].tex, maps[k].opt, &g.g, NULL, NULL, alone[k]);
        }
        coil_texture_grid_maps(&g.g, NULL, NULL, 9, maps);
        for (int k = 0; k < 9; k++) {
            int o = k < 8 ? k : 0;
            int ch = k == 7 ? 1 : opt[o < 7 ? o : 0].channels;
            assert_memory_equal(together[k], alone[k], 143 * (size_t)ch * sizeof(float));
            free(together[k]);
            free(alone[k]);
        }
    }
    coil_texture_free(a);
    coil_texture_free(b);
    coil_texture_free(c);
    coil_texture_free(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(chunked_lookups_equal_single_lookups),
        cmocka_unit_test(multi_map_lookup_equals_one_lookup_per_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
