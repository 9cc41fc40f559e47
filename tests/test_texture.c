/* Textures: mip level selection, wrap modes, filtering at grazing angles
 * against a supersampled reference, bump and tangent maps, tiled mip-mapped
 * OpenEXR files, the cache's memory bound, bad files, and textured renders. */
#include "test_common.h"

#include <dirent.h>
#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <unistd.h>

#include "coil/coil.h"
#include "coil/shader.h"
#include "core/context.h"
#include "image/image.h"
#include "scene/scene.h"
#include "texture/texture.h"
#include "test_dir.h"

/* ---- helpers ---------------------------------------------------------- */

/* A one-channel texture whose every level holds its level number. */
static coil_texture *level_texture(int size)
{
    coil_texture *tex = coil_texture_alloc("levels", size, size, 1, 0);
    assert_non_null(tex);
    for (int l = 0; l < tex->nlevels; l++) {
        coil_texture_level *L = &tex->levels[l];
        for (int i = 0; i < L->width * L->height; i++) L->texels[i] = (float)l;
    }
    return tex;
}

/* A size x size checkerboard of `checks` squares a side, built into a
 * pyramid like any texture. */
static coil_texture *checker_texture(int size, int checks)
{
    coil_texture *tex = coil_texture_alloc("checker", size, size, 1, 0);
    assert_non_null(tex);
    int cell = size / checks;
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++) tex->levels[0].texels[y * size + x] = (float)(((x / cell) + (y / cell)) & 1);
    coil_texture_build_levels(tex, NULL);
    return tex;
}

static float lookup1(const coil_texture *tex, const coil_texture_options *opt, float s, float t, float dsu,
                     float dtu, float dsv, float dtv)
{
    float out[COIL_TEXTURE_MAX_CHANNELS];
    coil_texture_lookup(tex, opt, 1, &s, &t, &dsu, &dtu, &dsv, &dtv, out);
    return out[0];
}

static void write_png(coil_context *ctx, const coil_display *display, int width, int height, const float *rgba)
{
    coil_image_sink *sink = NULL;
    if (coil_sink_open(ctx, display, width, height, &sink) != COIL_OK ||
        coil_sink_write_rows(ctx, sink, height, rgba, NULL) != COIL_OK || coil_sink_finish(ctx, sink) != COIL_OK)
        fail_msg("%s", coil_context_error(ctx));
}

/* ---- mip levels --------------------------------------------------------- */

static void level_sizes_round_down(void **state)
{
    (void)state;
    int ws[COIL_TEXTURE_MAX_LEVELS], hs[COIL_TEXTURE_MAX_LEVELS];
    int n = coil_texture_level_sizes(100, 60, ws, hs);
    assert_int_equal(n, 7);
    const int ew[7] = {100, 50, 25, 12, 6, 3, 1}, eh[7] = {60, 30, 15, 7, 3, 1, 1};
    for (int l = 0; l < n; l++) {
        assert_int_equal(ws[l], ew[l]);
        assert_int_equal(hs[l], eh[l]);
    }
    assert_int_equal(coil_texture_level_sizes(1, 1, ws, hs), 1);
}

static void mip_level_follows_the_derivative(void **state)
{
    (void)state;
    coil_texture *tex = level_texture(256);
    assert_int_equal(tex->nlevels, 9);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    /* A footprint w texels wide reads level log2(w), blended between levels. */
    const float widths[] = {0.25f, 1.0f, 2.0f, 3.0f, 4.0f, 6.0f, 16.0f, 100.0f, 256.0f, 4096.0f};
    for (size_t k = 0; k < sizeof widths / sizeof widths[0]; k++) {
        float w = widths[k] / 256.0f;
        double expect = widths[k] <= 1.0f ? 0.0 : fmin(log2(widths[k]), 8.0);
        /* Along s, along t, and rotated 45 degrees: the same width. */
        assert_near(lookup1(tex, &opt, 0.3f, 0.6f, w, 0, 0, w * 0.5f), expect, 1e-4);
        assert_near(lookup1(tex, &opt, 0.3f, 0.6f, 0, w * 0.25f, 0, w), expect, 1e-4);
        float d = w / sqrtf(2.0f);
        assert_near(lookup1(tex, &opt, 0.3f, 0.6f, d, d, -d * 0.1f, d * 0.1f), expect, 1e-4);
    }
    /* "width" scales the footprint and "blur" adds to it. */
    opt.swidth = opt.twidth = 4.0f;
    assert_near(lookup1(tex, &opt, 0.5f, 0.5f, 2.0f / 256, 0, 0, 0), 3.0, 1e-4);
    coil_texture_options_init(&opt);
    opt.sblur = opt.tblur = 8.0f / 256.0f;
    assert_near(lookup1(tex, &opt, 0.5f, 0.5f, 0, 0, 0, 0), 3.0, 1e-4);
    /* Anisotropic: the narrow side picks the level (4:1 here). */
    coil_texture_options_init(&opt);
    opt.filter = COIL_TEXTURE_ANISOTROPIC;
    assert_near(lookup1(tex, &opt, 0.5f, 0.5f, 16.0f / 256, 0, 0, 4.0f / 256), 2.0, 1e-4);
    coil_texture_free(tex);
}

static void box_pyramid_averages(void **state)
{
    (void)state;
    coil_texture *tex = coil_texture_alloc("ramp", 8, 4, 2, 0);
    assert_non_null(tex);
    for (int i = 0; i < 32; i++) {
        tex->levels[0].texels[2 * i] = (float)i;
        tex->levels[0].texels[2 * i + 1] = 1.0f;
    }
    coil_texture_build_levels(tex, NULL);
    assert_int_equal(tex->nlevels, 4);
    /* Level 1 texel (0,0) is the mean of texels 0, 1, 8, 9. */
    assert_near(tex->levels[1].texels[0], (0 + 1 + 8 + 9) / 4.0, 1e-5);
    assert_near(tex->levels[1].texels[1], 1.0, 1e-6);
    /* The 1x1 level is the mean of everything. */
    assert_near(tex->levels[3].texels[0], 15.5, 1e-4);
    coil_texture_free(tex);
}

/* ---- wrap modes and channels ------------------------------------------ */

static void wrap_modes(void **state)
{
    (void)state;
    coil_texture *tex = coil_texture_alloc("ramp", 4, 4, 1, 1);
    assert_non_null(tex);
    for (int y = 0; y < 4; y++)
        for (int x = 0; x < 4; x++) tex->levels[0].texels[y * 4 + x] = (float)(x + 1);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    float s[4] = {0.375f, 1.375f, -0.625f, 1.0f}, t[4] = {0.5f, 0.5f, 0.5f, 0.5f}, out[4];
    /* periodic (the default): s and s + 1 read alike, the seam blends 4 and 1 */
    coil_texture_lookup(tex, &opt, 4, s, t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 2.0, 1e-5);
    assert_near(out[1], 2.0, 1e-5);
    assert_near(out[2], 2.0, 1e-5);
    assert_near(out[3], 2.5, 1e-5);
    opt.swrap = COIL_WRAP_CLAMP;
    coil_texture_lookup(tex, &opt, 4, s, t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 2.0, 1e-5);
    assert_near(out[1], 4.0, 1e-5);
    assert_near(out[2], 1.0, 1e-5);
    assert_near(out[3], 4.0, 1e-5);
    opt.swrap = COIL_WRAP_BLACK;
    coil_texture_lookup(tex, &opt, 4, s, t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 2.0, 1e-5);
    assert_near(out[1], 0.0, 1e-6);
    assert_near(out[2], 0.0, 1e-6);
    assert_near(out[3], 2.0, 1e-5); /* half of the edge texel */
    float far = 1.5f;
    coil_texture_lookup(tex, &opt, 1, &far, t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 0.0, 1e-6);
    /* t wraps on its own: black in t leaves s's periodic mode alone */
    opt.swrap = COIL_WRAP_PERIODIC;
    opt.twrap = COIL_WRAP_BLACK;
    float tt = 2.0f;
    coil_texture_lookup(tex, &opt, 1, s, &tt, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 0.0, 1e-6);
    /* NaN coordinates read as 0 rather than anything undefined */
    float sn = NAN;
    coil_texture_lookup(tex, &opt, 1, &sn, t, NULL, NULL, NULL, NULL, out);
    assert_true(isfinite(out[0]));
    coil_texture_free(tex);
}

static void channel_selection_and_fill(void **state)
{
    (void)state;
    coil_texture *tex = coil_texture_alloc("rgb", 2, 2, 3, 0);
    assert_non_null(tex);
    for (int i = 0; i < 4; i++) {
        tex->levels[0].texels[3 * i] = 0.25f;
        tex->levels[0].texels[3 * i + 1] = 0.5f;
        tex->levels[0].texels[3 * i + 2] = 0.75f;
    }
    coil_texture_build_levels(tex, NULL);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    opt.first_channel = 1;
    opt.channels = 3;
    opt.fill = -1.0f;
    float s = 0.5f, t = 0.5f, out[3];
    coil_texture_lookup(tex, &opt, 1, &s, &t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], 0.5, 1e-6);
    assert_near(out[1], 0.75, 1e-6);
    assert_near(out[2], -1.0, 1e-6);
    /* A missing texture gives the fill everywhere. */
    coil_texture_lookup(NULL, &opt, 1, &s, &t, NULL, NULL, NULL, NULL, out);
    assert_near(out[0], -1.0, 1e-6);
    coil_texture_free(tex);
}

static void options_from_parameters(void **state)
{
    (void)state;
    const float blur = 0.01f, width = 2.0f, first = 1.0f, bad = -1.0f;
    const char *aniso = "anisotropic", *clamp = "clamp", *nonsense = "mirror";
    coil_param p[5] = {
        {.name = "opacityblur", .type = COIL_PARAM_FLOAT, .count = 1, .floats = &blur},
        {.name = "opacitywidth", .type = COIL_PARAM_FLOAT, .count = 1, .floats = &width},
        {.name = "opacityfirstchannel", .type = COIL_PARAM_INTEGER, .count = 1, .floats = &first},
        {.name = "opacityfilter", .type = COIL_PARAM_STRING, .count = 1, .strings = &aniso},
        {.name = "opacitytwrap", .type = COIL_PARAM_STRING, .count = 1, .strings = &clamp},
    };
    coil_param_list list = {p, 5};
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    char err[256] = "";
    assert_int_equal(coil_texture_options_read(&opt, &list, "opacity", err, sizeof err), COIL_OK);
    assert_near(opt.sblur, 0.01, 1e-7);
    assert_near(opt.tblur, 0.01, 1e-7);
    assert_near(opt.swidth, 2.0, 0);
    assert_int_equal(opt.first_channel, 1);
    assert_int_equal(opt.filter, COIL_TEXTURE_ANISOTROPIC);
    assert_int_equal(opt.swrap, COIL_WRAP_DEFAULT);
    assert_int_equal(opt.twrap, COIL_WRAP_CLAMP);
    /* Without the prefix nothing is read. */
    coil_texture_options_init(&opt);
    assert_int_equal(coil_texture_options_read(&opt, &list, NULL, err, sizeof err), COIL_OK);
    assert_near(opt.sblur, 0.0, 0);
    coil_param q = {.name = "blur", .type = COIL_PARAM_FLOAT, .count = 1, .floats = &bad};
    coil_param_list one = {&q, 1};
    assert_int_equal(coil_texture_options_read(&opt, &one, NULL, err, sizeof err), COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "\"blur\""));
    coil_param r = {.name = "swrap", .type = COIL_PARAM_STRING, .count = 1, .strings = &nonsense};
    one.items = &r;
    assert_int_equal(coil_texture_options_read(&opt, &one, NULL, err, sizeof err), COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "periodic"));
}

/* ---- aliasing --------------------------------------------------------- */

/* A ground plane seen at a grazing angle: a camera 1 above it looking along
 * it, image rows y in (0.01, 0.3] below the horizon, a checkerboard of 64
 * squares over 8 units of ground. Each pixel's (s, t) and footprint come
 * from its centre and its neighbours' centres; the reference is the mean
 * of 16 x 16 point samples of the exact checkerboard over the pixel. */
#define GW 48
#define GH 48

static void ground_st(float px, float py, float *s, float *t)
{
    float x = (px / GW - 0.5f) * 0.6f;
    float y = 0.01f + (py / GH) * 0.29f;
    float z = 1.0f / y; /* distance along the ground */
    *s = (x * z) / 8.0f + 0.5f;
    *t = z / 8.0f;
}

static float checker_exact(float s, float t)
{
    s -= floorf(s);
    t -= floorf(t);
    return (float)((((int)(s * 64.0f)) + ((int)(t * 64.0f))) & 1);
}

static double ground_error(const coil_texture *tex, const coil_texture_options *opt, int with_footprint)
{
    double sum2 = 0.0;
    for (int py = 0; py < GH; py++)
        for (int px = 0; px < GW; px++) {
            float s, t, s1, t1, s2, t2;
            ground_st(px + 0.5f, py + 0.5f, &s, &t);
            ground_st(px + 1.5f, py + 0.5f, &s1, &t1);
            ground_st(px + 0.5f, py + 1.5f, &s2, &t2);
            float v = with_footprint ? lookup1(tex, opt, s, t, s1 - s, t1 - t, s2 - s, t2 - t)
                                     : lookup1(tex, opt, s, t, 0, 0, 0, 0);
            double ref = 0.0;
            for (int j = 0; j < 16; j++)
                for (int i = 0; i < 16; i++) {
                    float ss, st;
                    ground_st(px + (i + 0.5f) / 16.0f, py + (j + 0.5f) / 16.0f, &ss, &st);
                    ref += checker_exact(ss, st);
                }
            ref /= 256.0;
            sum2 += (v - ref) * (v - ref);
        }
    return sqrt(sum2 / (GW * GH));
}

static void grazing_checkerboard_does_not_alias(void **state)
{
    (void)state;
    coil_texture *tex = checker_texture(512, 64);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    double point = ground_error(tex, &opt, 0);
    double trilinear = ground_error(tex, &opt, 1);
    opt.filter = COIL_TEXTURE_ANISOTROPIC;
    double aniso = ground_error(tex, &opt, 1);
    print_message("RMS error against the supersampled reference: point %.3f, trilinear %.3f, anisotropic %.3f\n",
                  point, trilinear, aniso);
    /* Point sampling aliases (about half the far pixels are wrong); the
     * filtered lookups stay near the reference everywhere. */
    assert_true(point > 0.3);
    assert_true(trilinear < 0.16);
    assert_true(aniso < 0.1);
    assert_true(aniso < trilinear);
    coil_texture_free(tex);
}

/* ---- bump and tangent maps ---------------------------------------------- */

typedef struct plane_grid {
    coil_vec3 P[9], N[9], Ng[9], dPdu[9], dPdv[9];
    float u[9], v[9], s[9], t[9], du[9], dv[9];
    coil_shading_grid g;
} plane_grid;

/* 3 x 3 points of the plane z = 0, (s, t) = (u, v) over [0.25, 0.75]. */
static void plane_init(plane_grid *p, float nz)
{
    memset(p, 0, sizeof *p);
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
            int k = j * 3 + i;
            p->u[k] = p->s[k] = 0.25f + 0.25f * (float)i;
            p->v[k] = p->t[k] = 0.25f + 0.25f * (float)j;
            p->P[k] = (coil_vec3){p->u[k], p->v[k], 0};
            p->N[k] = p->Ng[k] = (coil_vec3){0, 0, nz};
            p->dPdu[k] = (coil_vec3){1, 0, 0};
            p->dPdv[k] = (coil_vec3){0, 1, 0};
            p->du[k] = p->dv[k] = 0.25f;
        }
    p->g = (coil_shading_grid){.count = 9, .nu = 3, .nv = 3, .P = p->P, .N = p->N, .Ng = p->Ng, .I = p->P,
                               .dPdu = p->dPdu, .dPdv = p->dPdv, .u = p->u, .v = p->v, .s = p->s, .t = p->t,
                               .du = p->du, .dv = p->dv};
}

static void bump_tilts_the_normal_down_the_slope(void **state)
{
    (void)state;
    /* Height h = s: displaced by a*h along N the plane rises along +x, so
     * its normal leans to -x: (-a, 0, 1) / |.|. */
    coil_texture *tex = coil_texture_alloc("ramp", 64, 64, 1, 0);
    assert_non_null(tex);
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) tex->levels[0].texels[y * 64 + x] = ((float)x + 0.5f) / 64.0f;
    tex->swrap = tex->twrap = COIL_WRAP_CLAMP;
    coil_texture_build_levels(tex, NULL);
    const float a = 0.5f;
    plane_grid p;
    plane_init(&p, 1.0f);
    coil_vec3 N[9];
    coil_texture_bump(tex, NULL, &p.g, NULL, NULL, a, N);
    float len = sqrtf(1.0f + a * a);
    for (int k = 0; k < 9; k++) {
        assert_near(N[k].x, -a / len, 0.02);
        assert_near(N[k].y, 0.0, 1e-4);
        assert_near(N[k].z, 1.0 / len, 0.02);
    }
    /* N facing the other way: the bump keeps N's side and the same slope. */
    plane_init(&p, -1.0f);
    coil_texture_bump(tex, NULL, &p.g, NULL, NULL, a, N);
    assert_near(N[4].x, -a / len, 0.02);
    assert_near(N[4].z, -1.0 / len, 0.02);
    /* A height rising along t leans the normal to -y. */
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) tex->levels[0].texels[y * 64 + x] = ((float)y + 0.5f) / 64.0f;
    coil_texture_build_levels(tex, NULL);
    plane_init(&p, 1.0f);
    coil_texture_bump(tex, NULL, &p.g, NULL, NULL, a, N);
    assert_near(N[4].x, 0.0, 1e-4);
    assert_true(N[4].y < -0.4f);
    /* No texture: the normal, normalised. */
    coil_texture_bump(NULL, NULL, &p.g, NULL, NULL, a, N);
    assert_near(N[4].z, 1.0, 1e-6);
    coil_texture_free(tex);
}

static void grid_lookups_take_the_footprint_from_neighbours(void **state)
{
    (void)state;
    /* Points 0.25 apart in s and t on a 256-texel texture: 64 texels, level
     * 6; coordinates scaled by 1/16 (a texture tiled the other way) are 4
     * texels apart: level 2. The last row and column use the previous
     * neighbour, so every point agrees. */
    coil_texture *tex = level_texture(256);
    plane_grid p;
    plane_init(&p, 1.0f);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    float out[9], s[9], t[9];
    coil_texture_float(tex, &opt, &p.g, NULL, NULL, out);
    for (int k = 0; k < 9; k++) assert_near(out[k], 6.0, 1e-4);
    for (int k = 0; k < 9; k++) {
        s[k] = p.s[k] / 16.0f;
        t[k] = p.t[k] / 16.0f;
    }
    coil_texture_float(tex, &opt, &p.g, s, t, out);
    for (int k = 0; k < 9; k++) assert_near(out[k], 2.0, 1e-4);
    /* The colour lookup writes fill beyond the texture's one channel. */
    coil_color c[9];
    opt.fill = 0.5f;
    coil_texture_color(tex, &opt, &p.g, s, t, c);
    assert_near(c[4].r, 2.0, 1e-4);
    assert_near(c[4].g, 0.5, 0);
    coil_texture_free(tex);
}

static void tangent_map_gives_unit_vectors_in_the_surface_frame(void **state)
{
    (void)state;
    /* Texels encode T = (0, 0.6, 0.8): (T + 1) / 2. */
    coil_texture *tex = coil_texture_alloc("tangent", 4, 4, 3, 0);
    assert_non_null(tex);
    for (int i = 0; i < 16; i++) {
        tex->levels[0].texels[3 * i] = 0.5f;
        tex->levels[0].texels[3 * i + 1] = 0.8f;
        tex->levels[0].texels[3 * i + 2] = 0.9f;
    }
    coil_texture_build_levels(tex, NULL);
    plane_grid p;
    plane_init(&p, 1.0f);
    coil_vec3 T[9];
    coil_texture_tangent(tex, NULL, &p.g, NULL, NULL, T);
    for (int k = 0; k < 9; k++) {
        assert_near(T[k].x, 0.0, 1e-5);
        assert_near(T[k].y, 0.6, 1e-5);
        assert_near(T[k].z, 0.8, 1e-5);
    }
    /* Rotating the surface frame (dPdu along y) rotates T with it. */
    for (int k = 0; k < 9; k++) {
        p.dPdu[k] = (coil_vec3){0, 2, 0};
        p.dPdv[k] = (coil_vec3){-1, 0, 0};
    }
    coil_texture_tangent(tex, NULL, &p.g, NULL, NULL, T);
    assert_near(T[0].x, -0.6, 1e-5);
    assert_near(T[0].y, 0.0, 1e-5);
    assert_near(sqrtf(T[0].x * T[0].x + T[0].y * T[0].y + T[0].z * T[0].z), 1.0, 1e-5);
    coil_texture_free(tex);
}

/* ---- files ------------------------------------------------------------- */

/* A texture that cannot be written (its directory is missing) is an I/O
 * error naming the file and the reason; nothing is left anywhere. */
static void unwritable_texture_file_fails_cleanly(void **state)
{
    test_dir *dir = *state;
    char path[600];
    dir_file(dir, "missing/ramp.tex", path, sizeof path);
    coil_texture *tex = coil_texture_alloc("ramp", 8, 8, 1, 0);
    assert_non_null(tex);
    for (int i = 0; i < 64; i++) tex->levels[0].texels[i] = 0.5f;
    coil_texture_build_levels(tex, NULL);
    char err[512] = "";
    assert_int_equal(coil_texture_write_exr(tex, path, err, sizeof err), COIL_ERROR_IO);
    assert_non_null(strstr(err, "missing/ramp.tex: cannot write the texture: "));
    assert_non_null(strstr(err, "No such file or directory"));
    assert_int_equal(count_entries(dir, NULL, 0), 0);
    coil_texture_free(tex);
}

static void tiled_mip_exr_round_trip(void **state)
{
    test_dir *dir = *state;
    char path[600];
    dir_file(dir, "ramp.tex", path, sizeof path);
    coil_texture *tex = coil_texture_alloc("ramp", 100, 60, 3, 0);
    assert_non_null(tex);
    for (int i = 0; i < 6000; i++)
        for (int c = 0; c < 3; c++) tex->levels[0].texels[3 * i + c] = (float)((i * 7 + c * 13) % 101) / 100.0f;
    tex->swrap = COIL_WRAP_CLAMP;
    tex->twrap = COIL_WRAP_BLACK;
    coil_texture_build_levels(tex, NULL);
    char err[512] = "";
    assert_int_equal(coil_texture_write_exr(tex, path, err, sizeof err), COIL_OK);
    assert_int_equal(count_entries(dir, NULL, 0), 1); /* no temporary left behind */

    /* OpenEXR itself sees a tiled file in its mip-map level mode. */
    exr_context_t ctx;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    assert_int_equal(exr_start_read(&ctx, path, &init), EXR_ERR_SUCCESS);
    exr_storage_t storage;
    assert_int_equal(exr_get_storage(ctx, 0, &storage), EXR_ERR_SUCCESS);
    assert_int_equal(storage, EXR_STORAGE_TILED);
    uint32_t tw, th;
    exr_tile_level_mode_t mode;
    exr_tile_round_mode_t round;
    assert_int_equal(exr_get_tile_descriptor(ctx, 0, &tw, &th, &mode, &round), EXR_ERR_SUCCESS);
    assert_int_equal(mode, EXR_TILE_MIPMAP_LEVELS);
    assert_int_equal(round, EXR_TILE_ROUND_DOWN);
    int32_t levels = 0, lw = 0, lh = 0;
    assert_int_equal(exr_get_tile_levels(ctx, 0, &levels, NULL), EXR_ERR_SUCCESS);
    assert_int_equal(levels, 7);
    assert_int_equal(exr_get_level_sizes(ctx, 0, 3, 3, &lw, &lh), EXR_ERR_SUCCESS);
    assert_int_equal(lw, 12);
    assert_int_equal(lh, 7);
    exr_finish(&ctx);

    coil_texture *back = NULL;
    assert_int_equal(coil_texture_read_file(path, 1e9, &back, err, sizeof err), COIL_OK);
    assert_int_equal(back->nlevels, 7);
    assert_int_equal(back->channels, 3);
    assert_int_equal(back->swrap, COIL_WRAP_CLAMP);
    assert_int_equal(back->twrap, COIL_WRAP_BLACK);
    for (int l = 0; l < 7; l++) {
        assert_int_equal(back->levels[l].width, tex->levels[l].width);
        assert_int_equal(back->levels[l].height, tex->levels[l].height);
        size_t n = (size_t)tex->levels[l].width * (size_t)tex->levels[l].height * 3;
        assert_memory_equal(back->levels[l].texels, tex->levels[l].texels, n * sizeof(float));
    }
    coil_texture_free(back);
    coil_texture_free(tex);
}

static void make_texture_from_png(void **state)
{
    test_dir *dir = *state;
    char png[600], out[600];
    dir_file(dir, "in.png", png, sizeof png);
    dir_file(dir, "out.tex", out, sizeof out);
    /* A 32 x 16 image: left half red, right half blue, opaque. */
    float rgba[32 * 16 * 4];
    for (int i = 0; i < 32 * 16; i++) {
        int left = (i % 32) < 16;
        rgba[4 * i] = left ? 1.0f : 0.0f;
        rgba[4 * i + 1] = 0.0f;
        rgba[4 * i + 2] = left ? 0.0f : 1.0f;
        rgba[4 * i + 3] = 1.0f;
    }
    coil_display display = {.path = png, .format = COIL_DISPLAY_PNG, .channels = COIL_CHANNEL_RGB, .bits = 8};
    coil_context *ctx = coil_context_new();
    write_png(ctx, &display, 32, 16, rgba);
    assert_int_equal(coil_make_texture(ctx, png, out, COIL_WRAP_CLAMP, COIL_WRAP_PERIODIC, "gaussian", 2, 2), COIL_OK);
    const coil_texture *tex = NULL;
    assert_int_equal(coil_texture_open(ctx, out, &tex), COIL_OK);
    int w, h, c, levels;
    coil_texture_info(tex, &w, &h, &c, &levels);
    assert_int_equal(w, 32);
    assert_int_equal(h, 16);
    assert_int_equal(c, 3); /* opaque: no alpha channel */
    assert_int_equal(levels, 6);
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    opt.channels = 3;
    float s[2] = {0.1f, 0.9f}, t[2] = {0.5f, 0.5f}, rgb[6];
    coil_texture_lookup(tex, &opt, 2, s, t, NULL, NULL, NULL, NULL, rgb);
    assert_near(rgb[0], 1.0, 1e-3);
    assert_near(rgb[2], 0.0, 1e-3);
    assert_near(rgb[3], 0.0, 1e-3);
    assert_near(rgb[5], 1.0, 1e-3);
    assert_true(coil_texture_memory(ctx) > 0);
    /* A plain PNG is a texture too (its pyramid built in memory). */
    assert_int_equal(coil_texture_open(ctx, png, &tex), COIL_OK);
    coil_texture_info(tex, NULL, NULL, NULL, &levels);
    assert_int_equal(levels, 6);
    /* A bad filter name fails before anything is read or written. */
    assert_int_equal(coil_make_texture(ctx, png, out, COIL_WRAP_CLAMP, COIL_WRAP_CLAMP, "bicubic", 2, 2),
                     COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "bicubic"));
    /* Written as images are: through a symbolic link to the file it names
     * (the link stays a link), never onto a directory. */
    char link[600], target[600];
    dir_file(dir, "link.tex", link, sizeof link);
    dir_file(dir, "target.tex", target, sizeof target);
    assert_int_equal(symlink("target.tex", link), 0);
    assert_int_equal(coil_make_texture(ctx, png, link, COIL_WRAP_CLAMP, COIL_WRAP_CLAMP, "box", 1, 1), COIL_OK);
    struct stat sb;
    assert_int_equal(lstat(link, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    assert_int_equal(coil_texture_open(ctx, target, &tex), COIL_OK);
    assert_int_equal(coil_make_texture(ctx, png, dir->path, COIL_WRAP_CLAMP, COIL_WRAP_CLAMP, "box", 1, 1),
                     COIL_ERROR_IO);
    assert_non_null(strstr(coil_context_error(ctx), "directory"));
    unlink(link);
    unlink(target);
    coil_context_free(ctx);
}

static void bad_texture_files_give_clear_errors(void **state)
{
    test_dir *dir = *state;
    char missing[600], junk[600], cut[600], whole[600];
    dir_file(dir, "missing.tex", missing, sizeof missing);
    dir_file(dir, "junk.exr", junk, sizeof junk);
    dir_file(dir, "cut.tex", cut, sizeof cut);
    dir_file(dir, "whole.tex", whole, sizeof whole);
    coil_context *ctx = coil_context_new();
    assert_int_equal(coil_texture_open(ctx, missing, NULL), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "cannot open"));

    /* EXR magic, then garbage. */
    FILE *f = fopen(junk, "wb");
    assert_non_null(f);
    const unsigned char bytes[] = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 'x', 'y', 'z', 0, 9, 9, 9, 9};
    fwrite(bytes, 1, sizeof bytes, f);
    fclose(f);
    assert_int_equal(coil_texture_open(ctx, junk, NULL), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "OpenEXR"));

    /* A texture file cut in half. */
    coil_texture *tex = checker_texture(256, 8);
    char err[512];
    assert_int_equal(coil_texture_write_exr(tex, whole, err, sizeof err), COIL_OK);
    coil_texture_free(tex);
    f = fopen(whole, "rb");
    assert_non_null(f);
    static unsigned char data[1 << 20];
    size_t n = fread(data, 1, sizeof data, f);
    fclose(f);
    f = fopen(cut, "wb");
    fwrite(data, 1, n / 2, f);
    fclose(f);
    assert_int_equal(coil_texture_open(ctx, cut, NULL), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "corrupt"));

    /* Not an image at all, and not a file. */
    f = fopen(junk, "wb");
    fputs("plain text, not an image\n", f);
    fclose(f);
    assert_int_equal(coil_texture_open(ctx, junk, NULL), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "not a PNG or OpenEXR file"));
    assert_int_equal(coil_texture_open(ctx, dir->path, NULL), COIL_ERROR_INPUT);
    assert_non_null(strstr(coil_context_error(ctx), "not a regular file"));
    coil_context_free(ctx);
}

static void missing_texture_in_a_scene_names_the_request(void **state)
{
    test_dir *dir = *state;
    char missing[600], scene[2048];
    dir_file(dir, "nowhere.tex", missing, sizeof missing);
    snprintf(scene, sizeof scene, "WorldBegin\nSurface \"paintedplastic\"\n  \"texturename\" \"%s\"\nWorldEnd\n",
             missing);
    coil_context *ctx = coil_context_new();
    coil_scene *s = NULL;
    assert_int_equal(coil_scene_load_string(ctx, scene, "scene.rib", NULL, &s), COIL_ERROR_INPUT);
    const char *msg = coil_context_error(ctx);
    assert_non_null(strstr(msg, "scene.rib:2:"));
    assert_non_null(strstr(msg, "cannot open"));
    assert_non_null(strstr(msg, "texturename"));
    coil_context_free(ctx);
}

static void make_texture_request(void **state)
{
    test_dir *dir = *state;
    char png[600], tex[600], scene[4096];
    dir_file(dir, "in.png", png, sizeof png);
    dir_file(dir, "out.tex", tex, sizeof tex);
    float rgba[8 * 8 * 4];
    for (int i = 0; i < 64; i++) {
        rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = 0.5f;
        rgba[4 * i + 3] = 1.0f;
    }
    coil_display display = {.path = png, .format = COIL_DISPLAY_PNG, .channels = COIL_CHANNEL_RGB, .bits = 8};
    coil_context *ctx = coil_context_new();
    write_png(ctx, &display, 8, 8, rgba);

    /* MakeTexture runs while the scene loads; the Surface after it opens the result. */
    snprintf(scene, sizeof scene,
             "MakeTexture \"%s\" \"%s\" \"clamp\" \"black\" \"triangle\" 0 0\n"
             "WorldBegin\nSurface \"paintedplastic\" \"texturename\" \"%s\"\nWorldEnd\n",
             png, tex, tex);
    coil_scene *s = NULL;
    assert_int_equal(coil_scene_load_string(ctx, scene, "make.rib", NULL, &s), COIL_OK);
    coil_scene_free(s);
    const coil_texture *t = NULL;
    assert_int_equal(coil_texture_open(ctx, tex, &t), COIL_OK);
    int levels = 0;
    coil_texture_info(t, NULL, NULL, NULL, &levels);
    assert_int_equal(levels, 4);
    assert_int_equal(t->swrap, COIL_WRAP_CLAMP);
    assert_int_equal(t->twrap, COIL_WRAP_BLACK);

    /* Bad arguments are errors at the argument, a missing input at the request. */
    static const struct { const char *text, *expect; } bad[] = {
        {"MakeTexture \"a.png\" \"b.tex\" \"mirror\" \"clamp\" \"box\" 1 1\n", "bad.rib:1:29: error"},
        {"MakeTexture \"a.png\" \"b.tex\" \"clamp\" \"clamp\" \"bicubic\" 1 1\n", "unknown filter"},
        {"MakeTexture \"a.png\" \"b.tex\" \"clamp\" \"clamp\" \"box\" -1 1\n", "swidth must be 0..64"},
        {"\nMakeTexture \"no-such-picture.png\" \"b.tex\" \"clamp\" \"clamp\" \"box\" 1 1\n", "bad.rib:2:1: error"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        s = NULL;
        assert_int_equal(coil_scene_load_string(ctx, bad[i].text, "bad.rib", NULL, &s), COIL_ERROR_INPUT);
        if (!strstr(coil_context_error(ctx), bad[i].expect)) fail_msg("%s", coil_context_error(ctx));
    }
    assert_non_null(strstr(coil_context_error(ctx), "cannot open"));
    assert_int_equal(access("b.tex", F_OK), -1);
    coil_context_free(ctx);
}

/* ---- memory --------------------------------------------------------------- */

static void texture_memory_respects_the_limit(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_context_set_memory_limit(ctx, 200 * 1024);
    static float pixels[128 * 128 * 4];
    /* 128 x 128 x 1 float with levels: about 87 KiB. Two fit, a third not. */
    assert_int_equal(coil_texture_register(ctx, "a", 128, 128, 1, pixels, COIL_WRAP_DEFAULT, COIL_WRAP_DEFAULT),
                     COIL_OK);
    assert_int_equal(coil_texture_register(ctx, "b", 128, 128, 1, pixels, COIL_WRAP_DEFAULT, COIL_WRAP_DEFAULT),
                     COIL_OK);
    size_t held = coil_texture_memory(ctx);
    assert_true(held > 150 * 1024 && held <= 200 * 1024);
    assert_int_equal(coil_texture_register(ctx, "c", 128, 128, 1, pixels, COIL_WRAP_DEFAULT, COIL_WRAP_DEFAULT),
                     COIL_ERROR_LIMIT);
    assert_non_null(strstr(coil_context_error(ctx), "memory limit"));
    /* Replacing a texture counts only the new one. */
    assert_int_equal(coil_texture_register(ctx, "b", 128, 128, 1, pixels, COIL_WRAP_DEFAULT, COIL_WRAP_DEFAULT),
                     COIL_OK);
    assert_int_equal(coil_texture_memory(ctx), held);
    /* One texture over the limit on its own, refused before allocating. */
    assert_int_equal(coil_texture_register(ctx, "big", 1 << 14, 1 << 14, 4, pixels, COIL_WRAP_DEFAULT,
                                           COIL_WRAP_DEFAULT),
                     COIL_ERROR_LIMIT);
    assert_int_equal(coil_texture_memory(ctx), held);
    assert_int_equal(coil_texture_register(ctx, "d", 0, 5, 1, pixels, COIL_WRAP_DEFAULT, COIL_WRAP_DEFAULT),
                     COIL_ERROR_INPUT);
    coil_context_free(ctx);
}

static void file_textures_count_against_the_limit(void **state)
{
    test_dir *dir = *state;
    char path[600];
    dir_file(dir, "big.tex", path, sizeof path);
    coil_texture *tex = checker_texture(256, 8);
    char err[512];
    assert_int_equal(coil_texture_write_exr(tex, path, err, sizeof err), COIL_OK);
    coil_texture_free(tex);
    coil_context *ctx = coil_context_new();
    coil_context_set_memory_limit(ctx, 100 * 1024); /* the texture needs about 350 KiB */
    assert_int_equal(coil_texture_open(ctx, path, NULL), COIL_ERROR_LIMIT);
    assert_non_null(strstr(coil_context_error(ctx), "--max-memory"));
    assert_int_equal(coil_texture_memory(ctx), 0);
    coil_context_set_memory_limit(ctx, 1024 * 1024);
    assert_int_equal(coil_texture_open(ctx, path, NULL), COIL_OK);
    coil_context_free(ctx);
}

/* ---- renders ------------------------------------------------------------ */

static coil_image *render_with(coil_context *ctx, const char *text, int threads, coil_status expect)
{
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "test.rib", NULL, &scene);
    if (st != COIL_OK) fail_msg("load: %s", coil_context_error(ctx));
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = threads;
    s.xsamples = s.ysamples = 2;
    coil_image *img = NULL;
    s.image_out = &img;
    st = coil_render(ctx, scene, &s, NULL);
    coil_scene_free(scene);
    if (st != expect) fail_msg("render: status %d: %s", (int)st, coil_context_error(ctx));
    return img;
}

static void paintedplastic_shows_its_texture(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    /* Red on the left half of s, green on the right. */
    static float pixels[16 * 16 * 3];
    for (int i = 0; i < 256; i++) {
        int left = (i % 16) < 8;
        pixels[3 * i] = left ? 1.0f : 0.0f;
        pixels[3 * i + 1] = left ? 0.0f : 1.0f;
        pixels[3 * i + 2] = 0.0f;
    }
    assert_int_equal(coil_texture_register(ctx, "halves", 16, 16, 3, pixels, COIL_WRAP_CLAMP, COIL_WRAP_CLAMP),
                     COIL_OK);
    /* A square facing the camera, s along x: only ambient light, so Ci = Ka * texture. */
    const char *scene = "Format 32 32 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n"
                        "PixelFilter \"box\" 1 1\nWorldBegin\nLightSource \"ambientlight\" 1 \"intensity\" 1\n"
                        "Surface \"paintedplastic\" \"texturename\" \"halves\" \"Kd\" 0 \"Ks\" 0\n"
                        "Translate 0 0 5\nPolygon \"P\" [-1 1 0  1 1 0  1 -1 0  -1 -1 0]\n"
                        "  \"st\" [0 0  1 0  1 1  0 1]\nWorldEnd\n";
    coil_image *one = render_with(ctx, scene, 1, COIL_OK);
    coil_image *two = render_with(ctx, scene, 2, COIL_OK);
    const float *left = one->rgba + (16 * 32 + 4) * 4, *right = one->rgba + (16 * 32 + 27) * 4;
    assert_near(left[0], 1.0, 0.02);
    assert_near(left[1], 0.0, 0.02);
    assert_near(right[0], 0.0, 0.02);
    assert_near(right[1], 1.0, 0.02);
    /* The same image for any thread count. */
    assert_memory_equal(one->rgba, two->rgba, (size_t)32 * 32 * 4 * sizeof(float));
    coil_image_free(one);
    coil_image_free(two);
    coil_context_free(ctx);
}

/* A lab's shader naming a texture at render time: a missing file fails the
 * render (no image) with the file's name. */
typedef struct lab_params {
    char name[64];
} lab_params;

static coil_status lab_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    lab_params *m = instance;
    snprintf(m->name, sizeof m->name, "%s", coil_param_string(params, "map", ""));
    return COIL_OK;
}

static void lab_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    const lab_params *m = instance;
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    coil_texture_color(coil_texture_find(env, m->name), &opt, grid, NULL, NULL, grid->Ci);
    for (int i = 0; i < grid->count; i++) grid->Oi[i] = (coil_color){1, 1, 1};
}

static void lab_shader_missing_texture_fails_the_render(void **state)
{
    (void)state;
    static const coil_surface_shader_desc lab = {
        .name = "lab", .instance_size = sizeof(lab_params), .bind = lab_bind, .shade = lab_shade};
    coil_context *ctx = coil_context_new();
    assert_int_equal(coil_register_surface_shader(ctx, &lab), COIL_OK);
    const char *scene = "Format 8 8 1\nProjection \"orthographic\"\nWorldBegin\n"
                        "Surface \"lab\" \"string map\" \"no-such-texture.tex\"\nTranslate 0 0 5\nSphere 1 -1 1 360\n"
                        "WorldEnd\n";
    coil_image *img = render_with(ctx, scene, 1, COIL_ERROR_INPUT);
    assert_null(img);
    assert_non_null(strstr(coil_context_error(ctx), "no-such-texture.tex"));
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(level_sizes_round_down),
        cmocka_unit_test(mip_level_follows_the_derivative),
        cmocka_unit_test(box_pyramid_averages),
        cmocka_unit_test(wrap_modes),
        cmocka_unit_test(channel_selection_and_fill),
        cmocka_unit_test(options_from_parameters),
        cmocka_unit_test(grazing_checkerboard_does_not_alias),
        cmocka_unit_test(bump_tilts_the_normal_down_the_slope),
        cmocka_unit_test(grid_lookups_take_the_footprint_from_neighbours),
        cmocka_unit_test(tangent_map_gives_unit_vectors_in_the_surface_frame),
        cmocka_unit_test_setup_teardown(tiled_mip_exr_round_trip, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(make_texture_from_png, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(bad_texture_files_give_clear_errors, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(missing_texture_in_a_scene_names_the_request, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(make_texture_request, make_dir, remove_dir),
        cmocka_unit_test(texture_memory_respects_the_limit),
        cmocka_unit_test_setup_teardown(file_textures_count_against_the_limit, make_dir, remove_dir),
        cmocka_unit_test(paintedplastic_shows_its_texture),
        cmocka_unit_test_setup_teardown(unwritable_texture_file_fails_cleanly, make_dir, remove_dir),
        cmocka_unit_test(lab_shader_missing_texture_fails_the_render),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
