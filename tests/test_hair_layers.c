/* Natural curly hair's layers and maps (thesis 3.1, 4.2.1; src/hair/layers.c,
 * src/hair/curly_map.c). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hair/curly_map.h"
#include "state/curly_maps.h"
#include "image/image.h"
#include "hair/layers.h"
#include "hair_meshes.h"
#include "test_common.h"
#include "util/vecmath.h"

static void sphere_scalp(coil_mesh_data *mesh, coil_scalp *scalp)
{
    assert_true(hair_test_sphere(1.0f, 12, 24, mesh));
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    static const char *const groups[] = {"scalp"};
    sel.groups = groups;
    sel.ngroups = 1;
    char err[256];
    assert_int_equal(coil_scalp_select(mesh, &sel, (size_t)1 << 30, scalp, err, sizeof err), COIL_OK);
}

static void free_sphere(coil_mesh_data *mesh)
{
    /* hair_test_sphere's names are static: only the arrays are ours. */
    free(mesh->P);
    free(mesh->N);
    free(mesh->st);
    free(mesh->tris);
    free(mesh->tri_group);
    free(mesh->tri_material);
}

/* Layer k's vertex i is V_i + (k h / n) N_i, with N_i the unit average of
 * the face normals around V_i: on a sphere, the radial direction. */
static void layer_vertices_sit_along_the_normals(void **state)
{
    (void)state;
    coil_mesh_data mesh;
    coil_scalp scalp;
    sphere_scalp(&mesh, &scalp);
    coil_hair_layers l;
    char err[256];
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 20, 0.1f, (size_t)1 << 30, &l, err, sizeof err), COIL_OK);
    assert_int_equal(l.nlayers, 20);
    for (int k = 1; k <= 20; k++)
        for (int i = 0; i < l.nverts; i++) {
            coil_vec3 want = v3_add(l.base[i], v3_scale(l.N[i], coil_hair_layer_offset(k, 20, 0.1f)));
            coil_vec3 got = l.P[(size_t)(k - 1) * (size_t)l.nverts + (size_t)i];
            assert_true(got.x == want.x && got.y == want.y && got.z == want.z);
            assert_near(v3_length(v3_sub(got, l.base[i])), 0.1 * k / 20.0, 1e-6);
        }
    for (int i = 0; i < l.nverts; i++) {
        assert_near(v3_length(l.N[i]), 1.0, 1e-5);
        /* the sphere's normal is radial; away from the pole the face average is close to it */
        coil_vec3 radial = v3_normalize(l.base[i]);
        assert_true(v3_dot(radial, l.N[i]) > 0.99f);
        /* base vertices and texture coordinates are the mesh's own */
        int v = l.mesh_vertex[i];
        assert_true(l.base[i].x == mesh.P[v].x && l.base[i].y == mesh.P[v].y && l.base[i].z == mesh.P[v].z);
        assert_true(l.st[2 * i] == mesh.st[2 * v] && l.st[2 * i + 1] == mesh.st[2 * v + 1]);
    }
    coil_hair_layers_free(&l);
    coil_scalp_free(&scalp);
    free_sphere(&mesh);
}

/* One vertex list for the scalp: neighbouring triangles share indices, so
 * the layers have no gaps; vertices the sphere splits at its seam (same
 * position, other st) move together. */
static void layers_share_their_vertices(void **state)
{
    (void)state;
    coil_mesh_data mesh;
    coil_scalp scalp;
    sphere_scalp(&mesh, &scalp);
    coil_hair_layers l;
    char err[256];
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 5, 0.05f, (size_t)1 << 30, &l, err, sizeof err), COIL_OK);
    assert_int_equal(l.ntris, scalp.ntris);
    assert_true(l.nverts < 3 * l.ntris / 2);
    int *uses = calloc((size_t)l.nverts, sizeof *uses);
    assert_non_null(uses);
    for (int i = 0; i < 3 * l.ntris; i++) {
        assert_true(l.tris[i] >= 0 && l.tris[i] < l.nverts);
        uses[l.tris[i]]++;
    }
    int shared = 0;
    for (int i = 0; i < l.nverts; i++) shared += uses[i] > 1;
    assert_true(shared > l.nverts / 2);
    free(uses);
    /* the seam: equal base positions get equal layer positions */
    int seams = 0;
    for (int i = 0; i < l.nverts; i++)
        for (int j = i + 1; j < l.nverts; j++)
            if (v3_length(v3_sub(l.base[i], l.base[j])) == 0.0f) {
                seams++;
                for (int k = 0; k < l.nlayers; k++) {
                    coil_vec3 a = l.P[(size_t)k * l.nverts + i], b = l.P[(size_t)k * l.nverts + j];
                    assert_true(a.x == b.x && a.y == b.y && a.z == b.z);
                }
            }
    assert_true(seams > 0);
    coil_hair_layers_free(&l);
    coil_scalp_free(&scalp);
    free_sphere(&mesh);
}

static void bad_layer_counts_and_heights_are_refused(void **state)
{
    (void)state;
    coil_mesh_data mesh;
    coil_scalp scalp;
    sphere_scalp(&mesh, &scalp);
    coil_hair_layers l;
    char err[256];
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 10000000, 0.1f, (size_t)1 << 30, &l, err, sizeof err),
                     COIL_ERROR_LIMIT);
    assert_non_null(strstr(err, "layers"));
    assert_null(l.P);
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 0, 0.1f, (size_t)1 << 30, &l, err, sizeof err),
                     COIL_ERROR_INPUT);
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 20, 0.0f, (size_t)1 << 30, &l, err, sizeof err),
                     COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "height"));
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 20, NAN, (size_t)1 << 30, &l, err, sizeof err),
                     COIL_ERROR_INPUT);
    /* a small memory limit refuses before allocating */
    assert_int_equal(coil_hair_layers_build(&mesh, &scalp, 200, 0.1f, 4096, &l, err, sizeof err), COIL_ERROR_LIMIT);
    coil_scalp_free(&scalp);
    free_sphere(&mesh);
}

/* ---- maps ---------------------------------------------------------------- */

typedef struct slice {
    int res;
    float *opacity, *tangent;
} slice;

static slice make_slice(int density, uint64_t seed, float height)
{
    coil_curly_params p;
    coil_curly_params_defaults(&p);
    p.density = density;
    p.seed = seed;
    p.resolution = 128;
    coil_curly_tile tile;
    char err[256];
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_OK);
    slice s = {p.resolution, malloc(sizeof(float) * 128 * 128), malloc(sizeof(float) * 3 * 128 * 128)};
    assert_non_null(s.opacity);
    assert_non_null(s.tangent);
    coil_curly_slice(&tile, height, s.opacity, s.tangent);
    coil_curly_tile_free(&tile);
    return s;
}

static void free_slice(slice *s)
{
    free(s->opacity);
    free(s->tangent);
}

static double coverage(const slice *s)
{
    double sum = 0;
    for (int i = 0; i < s->res * s->res; i++) sum += s->opacity[i];
    return sum / (s->res * s->res);
}

/* Mean |difference| between rows (or columns) a and b of the opacity map. */
static double line_difference(const slice *s, int a, int b, int rows)
{
    double d = 0;
    for (int i = 0; i < s->res; i++) {
        int ia = rows ? a * s->res + i : i * s->res + a, ib = rows ? b * s->res + i : i * s->res + b;
        d += fabs(s->opacity[ia] - s->opacity[ib]);
    }
    return d / s->res;
}

/* The tile is toroidal: across the right/left and bottom/top edges the map
 * changes no more than between neighbouring columns or rows inside. */
static void maps_are_continuous_across_opposite_edges(void **state)
{
    (void)state;
    slice s = make_slice(600, 3, 0.5f);
    int r = s.res;
    for (int rows = 0; rows < 2; rows++) {
        double inside = 0;
        for (int i = 1; i < r; i++) inside += line_difference(&s, i - 1, i, rows);
        inside /= r - 1;
        double seam = line_difference(&s, r - 1, 0, rows);
        /* random neighbours differ by about `inside`; a cut would be far more */
        assert_true(seam < 1.6 * inside);
        /* a pair of far-apart lines differs far more than neighbours */
        assert_true(line_difference(&s, 0, r / 2, rows) > 1.5 * inside);
    }
    free_slice(&s);
}

static void coverage_grows_with_density(void **state)
{
    (void)state;
    double last = 0;
    const int densities[] = {100, 300, 900};
    for (int i = 0; i < 3; i++) {
        slice s = make_slice(densities[i], 7, 0.5f);
        double c = coverage(&s);
        assert_true(c > last * 1.3);
        assert_true(c < 1.0);
        last = c;
        free_slice(&s);
    }
}

/* Where a strand is, the map holds a unit tangent growing away from the
 * scalp (z >= 0); in the gaps, T = 0 (RGB 0.5). */
static void tangents_are_unit_length(void **state)
{
    (void)state;
    slice s = make_slice(600, 11, 0.3f);
    int strands = 0;
    for (int i = 0; i < s.res * s.res; i++) {
        float t[3];
        for (int c = 0; c < 3; c++) t[c] = 2.0f * s.tangent[3 * i + c] - 1.0f;
        double len = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        if (s.opacity[i] > 0.0f) {
            strands++;
            assert_near(len, 1.0, 2e-3); /* half precision */
            assert_true(t[2] >= 0.0f);
        } else {
            assert_near(len, 0.0, 1e-6);
        }
        assert_true(s.opacity[i] >= 0.0f && s.opacity[i] <= 1.0f);
    }
    assert_true(strands > s.res * s.res / 20);
    free_slice(&s);
}

/* Same parameters and seed: the same pixels; another seed: others. Layers
 * at different heights differ. */
static void maps_depend_only_on_their_parameters(void **state)
{
    (void)state;
    slice a = make_slice(400, 5, 0.5f), b = make_slice(400, 5, 0.5f), c = make_slice(400, 6, 0.5f);
    slice d = make_slice(400, 5, 0.6f);
    size_t n = (size_t)a.res * (size_t)a.res;
    assert_memory_equal(a.opacity, b.opacity, n * sizeof(float));
    assert_memory_equal(a.tangent, b.tangent, 3 * n * sizeof(float));
    assert_true(memcmp(a.opacity, c.opacity, n * sizeof(float)) != 0);
    assert_true(memcmp(a.opacity, d.opacity, n * sizeof(float)) != 0);
    free_slice(&a);
    free_slice(&b);
    free_slice(&c);
    free_slice(&d);
}

/* Written once to EXR (coil curlymap) and read back, the maps are the
 * pixels generated in memory, bit for bit. */
static void map_files_hold_the_generated_pixels(void **state)
{
    (void)state;
    coil_curly_params p;
    coil_curly_params_defaults(&p);
    p.resolution = 64;
    p.density = 200;
    p.seed = 9;
    char err[512];
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_context_set_threads(ctx, 2); /* layers sliced two at a time: a batch of 2, then 1 */
    assert_int_equal(coil_curly_maps_write(ctx, "test_curly_maps", &p, 3, err, sizeof err), COIL_OK);
    coil_curly_tile tile;
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_OK);
    float opacity[64 * 64], tangent[3 * 64 * 64];
    for (int k = 1; k <= 3; k++) {
        coil_curly_slice(&tile, (float)k / 3.0f, opacity, tangent);
        for (int kind = 0; kind < 2; kind++) {
            char path[256];
            assert_true(coil_curly_map_name(path, sizeof path, "test_curly_maps", (coil_curly_map_kind)kind, k, 1));
            coil_image img;
            memset(&img, 0, sizeof img);
            assert_int_equal(coil_image_read_exr(ctx, path, &img), COIL_OK);
            assert_int_equal(img.width, 64);
            assert_int_equal(img.height, 64);
            for (int i = 0; i < 64 * 64; i++)
                for (int c = 0; c < 3; c++) {
                    float want = kind == COIL_CURLY_OPACITY ? opacity[i] : tangent[3 * i + c];
                    assert_true(img.rgba[4 * i + c] == want);
                }
            free(img.rgba);
            free(img.z);
            remove(path);
        }
    }
    coil_curly_tile_free(&tile);
    /* an unwritable prefix fails and leaves nothing */
    assert_int_equal(coil_curly_maps_write(ctx, "no_such_directory/maps", &p, 1, err, sizeof err), COIL_ERROR_IO);
    coil_context_free(ctx);
}

static void bad_map_parameters_are_refused(void **state)
{
    (void)state;
    coil_curly_params p;
    char err[256];
    coil_curly_tile tile;
    coil_curly_params_defaults(&p);
    p.density = 0;
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "density"));
    coil_curly_params_defaults(&p);
    p.density = 10000000;
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_ERROR_LIMIT);
    coil_curly_params_defaults(&p);
    p.strand_radius = 0.0f;
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_ERROR_INPUT);
    coil_curly_params_defaults(&p);
    p.resolution = 4096;
    p.density = 100000;
    p.strand_radius = 0.05f;
    assert_int_equal(coil_curly_tile_build(&p, (size_t)1 << 30, &tile, err, sizeof err), COIL_ERROR_LIMIT);
    assert_null(tile.P);
}

static void half_rounding_matches_openexr(void **state)
{
    (void)state;
    assert_true(coil_round_to_half(1.0f) == 1.0f);
    assert_true(coil_round_to_half(0.5f) == 0.5f);
    /* 1 + 2^-11 is halfway between 1 and 1 + 2^-10: ties to even */
    assert_true(coil_round_to_half(1.0f + 1.0f / 2048.0f) == 1.0f);
    assert_true(coil_round_to_half(1.0f + 3.0f / 2048.0f) == 1.0f + 2.0f / 1024.0f);
    assert_true(coil_round_to_half(-0.3f) == -coil_round_to_half(0.3f));
    /* the smallest subnormal half is 2^-24 */
    assert_true(coil_round_to_half(ldexpf(1.0f, -24)) == ldexpf(1.0f, -24));
    assert_true(coil_round_to_half(ldexpf(1.0f, -26)) == 0.0f);
    assert_true(coil_round_to_half(70000.0f) == INFINITY);
    /* rounding up carries into the exponent; the largest half is 65504 */
    assert_true(coil_round_to_half(2.0f - 1.0f / 4096.0f) == 2.0f);
    assert_true(coil_round_to_half(65519.0f) == 65504.0f);
    /* at the smallest normal half, 2^-14, and the subnormal step below it */
    assert_true(coil_round_to_half(ldexpf(1.0f, -14) * (1.0f + 1.0f / 4096.0f)) == ldexpf(1.0f, -14));
    assert_true(coil_round_to_half(ldexpf(3.0f, -25)) == ldexpf(1.0f, -23));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(layer_vertices_sit_along_the_normals),
        cmocka_unit_test(layers_share_their_vertices),
        cmocka_unit_test(bad_layer_counts_and_heights_are_refused),
        cmocka_unit_test(maps_are_continuous_across_opposite_edges),
        cmocka_unit_test(coverage_grows_with_density),
        cmocka_unit_test(tangents_are_unit_length),
        cmocka_unit_test(maps_depend_only_on_their_parameters),
        cmocka_unit_test(map_files_hold_the_generated_pixels),
        cmocka_unit_test(bad_map_parameters_are_refused),
        cmocka_unit_test(half_rounding_matches_openexr),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
