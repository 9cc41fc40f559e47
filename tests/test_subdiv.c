/* SubdivisionMesh through OpenSubdiv (geometry/subdiv.h, rib/req_subdiv.c):
 * the limit surface against what is known of it exactly (a flat regular
 * grid stays flat and each face covers its own square; infinitely sharp
 * creases on every edge of a cube give the cube; a sharp corner stays on
 * its point), and renders of tests/rib/subdiv_*.rib against their analytic
 * coverage, through the REYES and ray-traced hiders and in a shadow map. */
#include "test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "geometry/subdiv.h"
#include "scene/scene.h"

static void silent(void *user, const char *message)
{
    (void)user;
    (void)message;
}

/* ---- the shim on its own ----------------------------------------------- */

/* The unit cube [-1,1]^3, outward faces. */
static const float cube_P[24] = {-1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1, -1, 1, -1, 1, 1, -1, -1, -1, -1, 1, -1, -1};
static const int cube_nv[6] = {4, 4, 4, 4, 4, 4};
static const int cube_verts[24] = {0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6, 6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4};
static const int cube_edges[24] = {0, 1, 1, 3, 3, 2, 2, 0, 4, 5, 5, 7, 7, 6, 6, 4, 0, 6, 1, 7, 2, 4, 3, 5};

static coil_subdiv_input cube_input(void)
{
    coil_subdiv_input in;
    memset(&in, 0, sizeof in);
    in.scheme = COIL_SUBDIV_CATMULL_CLARK;
    in.npoints = 8;
    in.nfaces = 6;
    in.ncorners = 24;
    in.face_nverts = cube_nv;
    in.verts = cube_verts;
    in.nvertex = 3;
    in.vertex = cube_P;
    in.rate = 4;
    return in;
}

static double max_abs_coord(const float *p)
{
    return fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
}

static void test_smooth_cube_inside(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = cube_input();
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    /* Closed: every face drawn, (rate+1)^2 points and 2 rate^2 triangles each. */
    assert_int_equal(out.nverts, 6 * 25);
    assert_int_equal(out.ntris, 6 * 32);
    double far = 0.0, near = 10.0;
    for (int v = 0; v < out.nverts; v++) {
        const float *p = out.vertex + 3 * v, *n = out.N + 3 * v;
        double r = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
        far = fmax(far, max_abs_coord(p));
        near = fmin(near, r);
        /* The cube is convex and symmetric: limit normals point away from its centre. */
        assert_true(p[0] * n[0] + p[1] * n[1] + p[2] * n[2] > 0.0f);
    }
    /* Triangles keep the faces' orientation: their winding agrees with the normals. */
    for (int t = 0; t < out.ntris; t++) {
        const int *v = out.tris + 3 * t;
        const float *a = out.vertex + 3 * v[0], *b = out.vertex + 3 * v[1], *c = out.vertex + 3 * v[2];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double g[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const float *n = out.N + 3 * v[0];
        assert_true(g[0] * n[0] + g[1] * n[1] + g[2] * n[2] > 0.0);
    }
    /* Strictly inside the cube (the smooth limit touches no control point). */
    assert_true(far < 0.9);
    assert_true(near > 0.5);
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

static void test_sharp_cube_is_the_cube(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = cube_input();
    float sharp[12];
    for (int e = 0; e < 12; e++) sharp[e] = 10.0f;
    in.ncrease_edges = 12;
    in.crease_edges = cube_edges;
    in.crease_sharpness = sharp;
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    for (int v = 0; v < out.nverts; v++) assert_near(max_abs_coord(out.vertex + 3 * v), 1.0, 1e-5);
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

static void test_corner_stays(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = cube_input();
    const int corner[1] = {3};
    const float sharp[1] = {10.0f};
    in.ncorner_tags = 1;
    in.corner_points = corner;
    in.corner_sharpness = sharp;
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    int found = 0;
    for (int v = 0; v < out.nverts; v++) {
        const float *p = out.vertex + 3 * v;
        if (fabs(p[0] - 1.0) < 1e-5 && fabs(p[1] - 1.0) < 1e-5 && fabs(p[2] - 1.0) < 1e-5) found++;
    }
    /* Point 3 (1,1,1) is a corner of three faces; each face's grid reaches it. */
    assert_int_equal(found, 3);
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

/* A flat 4 by 4 grid of points (3 by 3 unit quads) in z = 0. */
static float grid_P[48];
static int grid_nv[9], grid_verts[36];

static coil_subdiv_input grid_input(coil_subdiv_boundary boundary)
{
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            grid_P[3 * (4 * j + i)] = (float)i;
            grid_P[3 * (4 * j + i) + 1] = (float)j;
            grid_P[3 * (4 * j + i) + 2] = 0.0f;
        }
    for (int j = 0, f = 0; j < 3; j++)
        for (int i = 0; i < 3; i++, f++) {
            grid_nv[f] = 4;
            int *q = grid_verts + 4 * f;
            q[0] = 4 * j + i, q[1] = q[0] + 1, q[2] = q[0] + 5, q[3] = q[0] + 4;
        }
    coil_subdiv_input in;
    memset(&in, 0, sizeof in);
    in.npoints = 16;
    in.nfaces = 9;
    in.ncorners = 36;
    in.face_nverts = grid_nv;
    in.verts = grid_verts;
    in.nvertex = 3;
    in.vertex = grid_P;
    in.boundary = boundary;
    in.rate = 4;
    return in;
}

static void test_flat_grid_stays_flat(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = grid_input(COIL_SUBDIV_BOUNDARY_EDGE_CORNER);
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    assert_int_equal(out.ntris, 9 * 32);
    for (int v = 0; v < out.nverts; v++) {
        const float *p = out.vertex + 3 * v;
        assert_near(p[2], 0.0, 1e-6);
        assert_near(out.N[3 * v + 2], 1.0, 1e-5);
        /* The middle face is regular: it covers its own square, linearly in (u,v). */
        if (out.face[v] == 4) {
            assert_near(p[0], 1.0 + out.uv[2 * v], 1e-5);
            assert_near(p[1], 1.0 + out.uv[2 * v + 1], 1e-5);
        }
        assert_true(p[0] >= -1e-5f && p[0] <= 3.00001f && p[1] >= -1e-5f && p[1] <= 3.00001f);
    }
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

static void test_boundary_faces_need_the_tag(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = grid_input(COIL_SUBDIV_BOUNDARY_NONE);
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    /* Without "interpolateboundary" only the middle face has a limit surface. */
    assert_int_equal(out.ntris, 32);
    for (int v = 0; v < out.nverts; v++) assert_int_equal(out.face[v], 4);
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

static void test_hole_and_facevarying(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_subdiv_input in = grid_input(COIL_SUBDIV_BOUNDARY_EDGE_CORNER);
    const int hole[1] = {4};
    in.nholes = 1;
    in.holes = hole;
    /* s = the face's index at every corner: face-varying data stays per face. */
    float fv[36];
    for (int c = 0; c < 36; c++) fv[c] = (float)(c / 4);
    in.nfacevarying = 1;
    in.facevarying = fv;
    coil_subdiv_output out;
    assert_int_equal(coil_subdiv_tessellate(ctx, &in, &out), COIL_OK);
    assert_int_equal(out.ntris, 8 * 32);
    for (int v = 0; v < out.nverts; v++) {
        assert_int_not_equal(out.face[v], 4);
        assert_near(out.facevarying[v], out.face[v], 1e-6);
    }
    coil_subdiv_output_free(&out);
    coil_context_free(ctx);
}

/* ---- renders of tests/rib/subdiv_*.rib --------------------------------- */

static char *read_rib(const char *name)
{
    const char *root = getenv("COIL_SOURCE_ROOT");
    assert_non_null(root);
    char path[1024];
    snprintf(path, sizeof path, "%s/tests/rib/%s", root, name);
    FILE *f = fopen(path, "rb");
    if (!f) fail_msg("cannot open %s", path);
    char *text = calloc(1, 1 << 16);
    assert_non_null(text);
    size_t n = fread(text, 1, (1 << 16) - 1, f);
    fclose(f);
    text[n] = '\0';
    return text;
}

/* Renders `text` in memory with `hider`; returns the summed alpha (pixels
 * covered) and, when `centre` is given, the red of the middle pixel. */
static double render_coverage(const char *text, coil_hider hider, double *centre)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "subdiv.rib", NULL, &scene);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    coil_image *img = NULL;
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.write_files = 0;
    s.threads = 2;
    s.hider = hider;
    s.image_out = &img;
    st = coil_render(ctx, scene, &s, NULL);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    double a = 0.0;
    for (int i = 0; i < img->width * img->height; i++) a += img->rgba[4 * i + 3];
    if (centre) *centre = img->rgba[4 * ((img->height / 2) * img->width + img->width / 2)];
    coil_image_free(img);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return a;
}

static void expect_within(double drawn, double expected, const char *what)
{
    if (fabs(drawn - expected) > 0.02 * expected) fail_msg("%s: %.1f pixels drawn, %.1f expected", what, drawn, expected);
}

static void test_sharp_cube_silhouette(void **state)
{
    (void)state;
    char *text = read_rib("subdiv_cube_sharp.rib");
    /* 2 sqrt 2 by 2 of a 4 by 4 window over 100 by 100 pixels. */
    double expected = (2.0 * sqrt(2.0) / 4.0 * 100.0) * (2.0 / 4.0 * 100.0);
    expect_within(render_coverage(text, COIL_HIDER_HIDDEN, NULL), expected, "hidden");
    expect_within(render_coverage(text, COIL_HIDER_RAYTRACE, NULL), expected, "raytrace");
    free(text);
}

static void test_hole_removes_its_face(void **state)
{
    (void)state;
    char *text = read_rib("subdiv_grid_hole.rib");
    expect_within(render_coverage(text, COIL_HIDER_HIDDEN, NULL), 8.0 * 25.0 * 25.0, "hidden");
    expect_within(render_coverage(text, COIL_HIDER_RAYTRACE, NULL), 8.0 * 25.0 * 25.0, "raytrace");
    /* Without the hole tag the middle square is drawn too. */
    char *hole = strstr(text, "\"hole\"");
    assert_non_null(hole);
    memcpy(hole, "\"xole\"", 6);
    expect_within(render_coverage(text, COIL_HIDER_HIDDEN, NULL), 9.0 * 25.0 * 25.0, "no hole");
    free(text);
}

static void test_casts_shadow(void **state)
{
    (void)state;
    /* A sharp cube between a spotlight with an automatic map and the floor:
     * the floor's middle, under the cube, is dark only with the map. */
    char *text = read_rib("subdiv_shadow.rib");
    double shadowed, lit;
    render_coverage(text, COIL_HIDER_HIDDEN, &shadowed);
    char *name = strstr(text, "\"auto\"");
    assert_non_null(name);
    memcpy(name, "\"\"    ", 6);
    render_coverage(text, COIL_HIDER_HIDDEN, &lit);
    assert_true(lit > 0.2);
    assert_true(shadowed < 0.1 * lit);
    free(text);
}

/* Triangles the smooth cube becomes at `xres` square pixels, seen from
 * `distance`, under a memory limit of `limit` bytes (0: the default). */
static int cube_triangles(int xres, double distance, size_t limit)
{
    char text[1024];
    snprintf(text, sizeof text,
             "Format %d %d 1\nProjection \"perspective\" \"fov\" 40\nTranslate 0 0 %g\nWorldBegin\n"
             "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] [0 1 3 2 2 3 5 4 4 5 7 6 6 7 1 0 1 7 5 3 6 0 2 4]"
             " [] [] [] [] \"P\" [-1 -1 1 1 -1 1 -1 1 1 1 1 1 -1 1 -1 1 1 -1 -1 -1 -1 1 -1 -1]\nWorldEnd\n",
             xres, xres, distance);
    coil_context *ctx = coil_context_new();
    if (limit) coil_context_set_memory_limit(ctx, limit);
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "rates.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    assert_int_equal(scene->nprims, 1);
    assert_int_equal(scene->prims[0].kind, COIL_PRIM_MESH);
    int n = scene->prims[0].u.mesh->ntris;
    coil_scene_free(scene);
    coil_context_free(ctx);
    return n;
}

static void test_rates_follow_screen_size(void **state)
{
    (void)state;
    int small = cube_triangles(32, 20.0, 0), large = cube_triangles(1024, 3.0, 0);
    /* Far and small: the fewest segments (2 per edge, 8 triangles a face). */
    assert_int_equal(small, 6 * 8);
    /* Close and large: many more, each face edge at most 64 segments. */
    assert_true(large > 50 * small);
    assert_true(large <= 6 * 2 * 64 * 64);
    /* A memory limit of 16 MiB allows 16384 triangles: the rates are halved to fit. */
    int limited = cube_triangles(1024, 3.0, (size_t)16 << 20);
    assert_true(limited <= 16384 && limited < large);
}

typedef struct warn_count {
    const char *needle;
    int n;
} warn_count;

static void count_warning(void *user, const char *message)
{
    warn_count *w = user;
    if (strstr(message, w->needle)) w->n++;
}

/* Loads `text`; returns how many warnings contained `needle`, and in *nmeshes
 * the primitives it made (all meshes). */
static int load_counting(const char *text, const char *needle, int *nmeshes)
{
    coil_context *ctx = coil_context_new();
    warn_count w = {needle, 0};
    coil_context_set_warning_handler(ctx, count_warning, &w);
    coil_scene *scene = NULL;
    if (coil_scene_load_string(ctx, text, "tags.rib", NULL, &scene) != COIL_OK) fail_msg("%s", coil_context_error(ctx));
    *nmeshes = scene->nprims;
    for (int i = 0; i < scene->nprims; i++) assert_int_equal(scene->prims[i].kind, COIL_PRIM_MESH);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return w.n;
}

static void test_unknown_tag_warns_once(void **state)
{
    (void)state;
    const char *text = "WorldBegin\n"
                       "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"facevaryingpropagatecorners\" "
                       "\"interpolateboundary\"] [1 0 0 0] [1] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
                       "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"facevaryingpropagatecorners\"] "
                       "[1 0] [1] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
                       "WorldEnd\n";
    int meshes;
    assert_int_equal(load_counting(text, "tag \"facevaryingpropagatecorners\" is not supported", &meshes), 1);
    /* The second mesh has no "interpolateboundary": its one face is all boundary. */
    assert_int_equal(meshes, 1);
}

/* Topology OpenSubdiv's limit surfaces are not given is skipped with a
 * warning, and the meshes around it still load: a fold (faces 0 and 3
 * share two edges) with creases read uninitialised memory in the library,
 * faces running the same way along an edge, and an edge of three faces. */
static void test_unsupported_topology_is_skipped(void **state)
{
    (void)state;
    const char *good = "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"interpolateboundary\"] [0 0] [] [] "
                       "\"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n";
    const char *bad[3] = {
        "SubdivisionMesh \"catmull-clark\" [4 4 4] [0 1 2 3  1 0 4 5  3 2 1 8] [\"interpolateboundary\" \"crease\"] "
        "[0 0 2 1] [0 1] [3] \"P\" [0 0 0  1 0 0  1 1 0  0 1 0  0 -1 0  1 -1 0  0 0 1  1 0 1  0.5 0.5 0.5]\n",
        "SubdivisionMesh \"catmull-clark\" [4 4] [0 1 2 3  0 1 4 5] [\"interpolateboundary\"] [0 0] [] [] "
        "\"P\" [0 0 0  1 0 0  1 1 0  0 1 0  1 -1 0  0 -1 0]\n",
        "SubdivisionMesh \"catmull-clark\" [4 4 4] [0 1 2 3  1 0 4 5  0 1 6 7] [\"interpolateboundary\"] [0 0] [] [] "
        "\"P\" [0 0 0  1 0 0  1 1 0  0 1 0  0 -1 0  1 -1 0  1 0 1  0 0 1]\n",
    };
    const char *why[3] = {"share more than one edge", "run the same way along the edge", "is in 3 faces"};
    for (int k = 0; k < 3; k++) {
        char text[2048];
        snprintf(text, sizeof text, "WorldBegin\n%s%s%sWorldEnd\n", good, bad[k], good);
        int meshes;
        assert_int_equal(load_counting(text, why[k], &meshes), 1);
        assert_int_equal(meshes, 2);
    }
}

static void test_hierarchical_mesh(void **state)
{
    (void)state;
    /* PRMan's hierarchical form: a third count per tag and [stringargs];
     * the hierarchical edits warn and the rest is a SubdivisionMesh. */
    const char *text = "WorldBegin\n"
                       "HierarchicalSubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"interpolateboundary\" "
                       "\"vertexedit\"] [0 0 0  2 1 2] [1 0] [0.5] [\"P\" \"add\"] "
                       "\"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
                       "WorldEnd\n";
    int meshes;
    assert_int_equal(load_counting(text, "HierarchicalSubdivisionMesh: tag \"vertexedit\" is not supported", &meshes),
                     1);
    assert_int_equal(meshes, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_smooth_cube_inside),
        cmocka_unit_test(test_unsupported_topology_is_skipped),
        cmocka_unit_test(test_sharp_cube_is_the_cube),
        cmocka_unit_test(test_corner_stays),
        cmocka_unit_test(test_flat_grid_stays_flat),
        cmocka_unit_test(test_boundary_faces_need_the_tag),
        cmocka_unit_test(test_hole_and_facevarying),
        cmocka_unit_test(test_sharp_cube_silhouette),
        cmocka_unit_test(test_hole_removes_its_face),
        cmocka_unit_test(test_casts_shadow),
        cmocka_unit_test(test_unknown_tag_warns_once),
        cmocka_unit_test(test_rates_follow_screen_size),
        cmocka_unit_test(test_hierarchical_mesh),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
