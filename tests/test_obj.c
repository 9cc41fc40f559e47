/* The OBJ reader: statements, index forms, vertex splitting, errors, limits. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geometry/mesh_data.h"
#include "ctx_fixture.h"

#define NO_LIMIT ((size_t)1 << 30)

/* Parses text, leaving the message (or "") in err. */
static coil_status parse(const char *text, coil_mesh_data *mesh, char *err, size_t errlen)
{
    coil_status st = coil_obj_parse(test_ctx(), text, strlen(text), "t.obj", NO_LIMIT, mesh);
    snprintf(err, errlen, "%s", st == COIL_OK ? "" : TEST_ERROR);
    return st;
}

static void assert_tri(const coil_mesh_data *m, int t, int a, int b, int c)
{
    assert_int_equal(m->tris[3 * t], a);
    assert_int_equal(m->tris[3 * t + 1], b);
    assert_int_equal(m->tris[3 * t + 2], c);
}

static void assert_position(const coil_mesh_data *m, int v, float x, float y, float z)
{
    assert_true(fabsf(m->P[v].x - x) < 1e-6f);
    assert_true(fabsf(m->P[v].y - y) < 1e-6f);
    assert_true(fabsf(m->P[v].z - z) < 1e-6f);
}

static void expect_error(const char *text, coil_status status, const char *message)
{
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), status);
    assert_string_equal(err, message);
    assert_null(m.P);
    assert_null(m.tris);
}

static void quad_gives_two_triangles(void **state)
{
    (void)state;
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 4);
    assert_int_equal(m.ntris, 2);
    assert_tri(&m, 0, 0, 1, 2);
    assert_tri(&m, 1, 0, 2, 3);
    assert_position(&m, 2, 1.0f, 1.0f, 0.0f);
    assert_null(m.N);
    assert_null(m.st);
    assert_int_equal(m.ngroups, 1);
    assert_string_equal(m.group_names[0], "default");
    assert_int_equal(m.nmaterials, 1);
    assert_string_equal(m.material_names[0], "default");
    assert_int_equal(m.tri_group[0], 0);
    assert_int_equal(m.tri_material[1], 0);
    coil_mesh_data_free(&m);
    assert_null(m.P);
}

static void pentagon_is_a_fan(void **state)
{
    (void)state;
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 5 4 3 2 1\n", &m, err, sizeof err),
                     COIL_OK);
    assert_int_equal(m.ntris, 3);
    /* Output vertices are numbered in order of first use. */
    assert_tri(&m, 0, 0, 1, 2);
    assert_tri(&m, 1, 0, 2, 3);
    assert_tri(&m, 2, 0, 3, 4);
    assert_position(&m, 0, 0.0f, 1.0f, 0.0f);
    coil_mesh_data_free(&m);
}

/* Two triangles sharing an edge share vertices when their (v, vt) agree; a
 * third face using position 1 with another vt splits it. */
static void texture_indices_split_vertices(void **state)
{
    (void)state;
    const char *text =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.25\n"
        "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 1/5 3/3 4/4\n";
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 5);
    assert_int_equal(m.ntris, 3);
    assert_tri(&m, 0, 0, 1, 2);
    assert_tri(&m, 1, 0, 2, 3);
    assert_tri(&m, 2, 4, 2, 3);
    assert_position(&m, 4, 0.0f, 0.0f, 0.0f);
    assert_non_null(m.st);
    assert_true(m.st[8] == 0.5f && m.st[9] == 0.25f);
    assert_true(m.st[4] == 1.0f && m.st[5] == 1.0f);
    coil_mesh_data_free(&m);
}

/* A cube with 8 shared positions and 24 texture coordinates, one per face
 * corner: every corner becomes its own vertex. */
static void cube_with_per_face_texture_coordinates(void **state)
{
    (void)state;
    static const int faces[6][4] = {{1, 2, 3, 4}, {5, 8, 7, 6}, {1, 5, 6, 2},
                                    {2, 6, 7, 3}, {3, 7, 8, 4}, {5, 1, 4, 8}};
    static const float corners[8][3] = {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0},
                                        {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    char text[2048];
    size_t n = 0;
    for (int i = 0; i < 8; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "v %g %g %g\n", corners[i][0], corners[i][1],
                              corners[i][2]);
    for (int i = 0; i < 24; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "vt %d 0.%d\n", i, i % 10);
    for (int f = 0; f < 6; f++)
        n += (size_t)snprintf(text + n, sizeof text - n, "f %d/%d %d/%d %d/%d %d/%d\n", faces[f][0],
                              4 * f + 1, faces[f][1], 4 * f + 2, faces[f][2], 4 * f + 3, faces[f][3],
                              4 * f + 4);
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 24);
    assert_int_equal(m.ntris, 12);
    for (int f = 0; f < 6; f++)
        for (int c = 0; c < 4; c++) {
            int v = 4 * f + c; /* numbered in order of first use */
            const float *p = corners[faces[f][c] - 1];
            assert_position(&m, v, p[0], p[1], p[2]);
            assert_true(m.st[2 * v] == (float)v);
        }
    /* Each quad is a fan around its first corner. */
    assert_tri(&m, 4, 8, 9, 10);
    assert_tri(&m, 5, 8, 10, 11);
    coil_mesh_data_free(&m);
}

static void negative_indices_count_back(void **state)
{
    (void)state;
    const char *text =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\n"
        "v 0 1 0\nf 1 -2 -1\n"; /* -1 is now the fourth position */
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 4);
    assert_tri(&m, 0, 0, 1, 2);
    assert_tri(&m, 1, 0, 2, 3);
    assert_position(&m, 3, 0.0f, 1.0f, 0.0f);
    coil_mesh_data_free(&m);
}

static void normals_and_mixed_texture(void **state)
{
    (void)state;
    const char *text =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.25 0.75\nvn 0 0 2\n"
        "f 1/1/1 2/1/1 3/1/1\nf 1//1 3//1 4//1\n";
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 6);
    assert_non_null(m.N);
    assert_non_null(m.st);
    for (int v = 0; v < m.nverts; v++) {
        assert_true(m.N[v].x == 0.0f && m.N[v].y == 0.0f && m.N[v].z == 1.0f); /* normalised */
        float s = v < 3 ? 0.25f : 0.0f, t = v < 3 ? 0.75f : 0.0f;               /* none: 0 */
        assert_true(m.st[2 * v] == s && m.st[2 * v + 1] == t);
    }
    coil_mesh_data_free(&m);
}

/* Corners without vn in a file that has some get computed normals, shared
 * by the corners at the same position. */
static void missing_normals_are_computed(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 1 0 0\n"
                       "f 1//1 2//1 4//1\nf 1 3 2\n";
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.nverts, 6);
    assert_true(m.N[0].x == 1.0f);
    /* Computed normals are shared by every corner at one position: v1 and
     * v2 touch both faces (normals (0,-1,0) and (0,0,-1), equal areas), v3
     * only the second. */
    const float h = 0.70710678f;
    const coil_vec3 want[3] = {{0, -h, -h}, {0, 0, -1}, {0, -h, -h}};
    for (int v = 3; v < 6; v++) {
        assert_true(fabsf(m.N[v].x - want[v - 3].x) < 1e-6f);
        assert_true(fabsf(m.N[v].y - want[v - 3].y) < 1e-6f);
        assert_true(fabsf(m.N[v].z - want[v - 3].z) < 1e-6f);
    }
    coil_mesh_data_free(&m);
}

static void groups_materials_and_ignored_statements(void **state)
{
    (void)state;
    const char *text =
        "# comment\r\nmtllib a.mtl\r\no thing\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\n"
        "f 1 2 3\r\ng scalp left side\r\nusemtl hair\r\ns off\r\nf 1 2 3 # trailing comment\r\n"
        "l 1 2\r\np 1\r\ng\r\nf 1 2 3\r\ng scalp\r\nusemtl default\r\nf 3 2 1\r\n";
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.ntris, 4);
    assert_int_equal(m.ngroups, 2);
    assert_string_equal(m.group_names[1], "scalp");
    assert_int_equal(m.nmaterials, 2);
    assert_string_equal(m.material_names[1], "hair");
    static const int groups[] = {0, 1, 0, 1}, materials[] = {0, 1, 1, 0};
    for (int t = 0; t < 4; t++) {
        assert_int_equal(m.tri_group[t], groups[t]);
        assert_int_equal(m.tri_material[t], materials[t]);
    }
    coil_mesh_data_free(&m);
}

static void continuation_lines_and_numbers(void **state)
{
    (void)state;
    const char *text = "v 1e-3 -2.5E+2 .5\nv +1 3. \\\n -0\nv 123456789012345678901234 0.1 1e-50\n"
                       "f 1 2 \\\r\n 3\n";
    coil_mesh_data m;
    char err[256];
    assert_int_equal(parse(text, &m, err, sizeof err), COIL_OK);
    assert_int_equal(m.ntris, 1);
    assert_true(m.P[0].x == 1e-3f && m.P[0].y == -250.0f && m.P[0].z == 0.5f);
    assert_true(m.P[1].x == 1.0f && m.P[1].y == 3.0f && m.P[1].z == 0.0f);
    assert_true(m.P[2].x == 123456789012345678901234.0f && m.P[2].y == 0.1f && m.P[2].z == 0.0f);
    coil_mesh_data_free(&m);
    /* An error after a continuation is reported on its physical line. */
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n  9\n", COIL_ERROR_INPUT,
                 "t.obj:5:3: error: position index 9 out of range (the file has 3)");
}

static void errors_name_line_and_column(void **state)
{
    (void)state;
    const char *tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    char text[256];
    snprintf(text, sizeof text, "%sf 1 2 5\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:7: error: position index 5 out of range (the file has 3)");
    snprintf(text, sizeof text, "%sf 1 0 2\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:5: error: position index 0 is invalid (indices start at 1)");
    snprintf(text, sizeof text, "%sf 1 2 -4\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:7: error: position index -4 out of range (3 defined so far)");
    snprintf(text, sizeof text, "%sf 1/1 2 3\n", tri);
    expect_error(text, COIL_ERROR_INPUT,
                 "t.obj:4:5: error: texture coordinate index 1 out of range (the file has 0)");
    snprintf(text, sizeof text, "%sf 1//x 2 3\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:6: error: malformed normal index 'x'");
    snprintf(text, sizeof text, "%sf 1/2/3/4 2 3\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:3: error: malformed face vertex '1/2/3/4'");
    snprintf(text, sizeof text, "%sf 1// 2 3\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:3: error: malformed face vertex '1//'");
    snprintf(text, sizeof text, "%s  f 1 2\n", tri);
    expect_error(text, COIL_ERROR_INPUT, "t.obj:4:3: error: face with fewer than 3 vertices");
    expect_error("v 0 1.2.3 0\n", COIL_ERROR_INPUT, "t.obj:1:5: error: malformed number '1.2.3'");
    expect_error("v 0 0\t- 0\n", COIL_ERROR_INPUT, "t.obj:1:7: error: malformed number '-'");
    expect_error("v 1 2 3\nv 0 0 nan\n", COIL_ERROR_INPUT, "t.obj:2:7: error: non-finite number 'nan'");
    expect_error("v 0 -Inf 0\n", COIL_ERROR_INPUT, "t.obj:1:5: error: non-finite number '-Inf'");
    expect_error("v 0 0 1e39\n", COIL_ERROR_INPUT, "t.obj:1:7: error: non-finite number '1e39'");
    expect_error("v 0 0\n", COIL_ERROR_INPUT, "t.obj:1:1: error: 'v' needs x, y and z");
    expect_error("vn 0 0 1 1\n", COIL_ERROR_INPUT, "t.obj:1:10: error: too many values for 'vn' (at most 3)");
    expect_error("v 0 0 0\n# no faces\n", COIL_ERROR_INPUT, "t.obj: error: no faces (empty mesh)");
    expect_error("", COIL_ERROR_INPUT, "t.obj: error: no faces (empty mesh)");
}

static void memory_limit_is_checked_before_allocating(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    coil_mesh_data m;
    assert_int_equal(coil_obj_parse(test_ctx(), text, strlen(text), "t.obj", 100, &m), COIL_ERROR_LIMIT);
    assert_non_null(strstr(TEST_ERROR, "t.obj: error: the mesh needs about "));
    assert_non_null(strstr(TEST_ERROR, "over the memory limit of 100 bytes"));
    assert_null(m.P);
    assert_int_equal(coil_obj_parse(test_ctx(), text, strlen(text), "t.obj", 4096, &m), COIL_OK);
    coil_mesh_data_free(&m);
}

/* The parser must stay inside the buffer: feed it every prefix of a file
 * and corrupted copies, each in a block of exactly its length. */
static void prefixes_and_corruptions_never_crash(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\r\nv 1.5 0 0\nvt 0 1\nvn 0 0 1\nv 1 1e2 0 \\\n\n"
                       "g a\nf 1/1/1 2/1/1 -1/1/1\nf 1//1 2//1 3//1 # c\nusemtl m\nf -1 -2 -3\n";
    size_t len = strlen(text);
    uint32_t seed = 12345;
    for (int round = 0; round < 2000; round++) {
        size_t n = round < (int)len ? (size_t)round + 1 : len;
        char *copy = malloc(n);
        assert_non_null(copy);
        memcpy(copy, text, n);
        if (round >= (int)len) {
            for (int k = 0; k < 3; k++) {
                seed = seed * 1664525u + 1013904223u;
                copy[(seed >> 8) % n] = (char)(seed >> 24);
            }
        }
        coil_mesh_data m;
        coil_context *ctx = coil_context_new(); /* its message is this round's */
        coil_status status = coil_obj_parse(ctx, copy, n, "fuzz", NO_LIMIT, &m);
        if (status == COIL_OK) {
            for (int i = 0; i < 3 * m.ntris; i++) assert_true(m.tris[i] >= 0 && m.tris[i] < m.nverts);
            coil_mesh_data_free(&m);
        } else {
            assert_true(coil_context_error(ctx)[0] != '\0');
        }
        coil_context_free(ctx);
        free(copy);
    }
}

static void reads_a_file(void **state)
{
    (void)state;
    const char *dir = getenv("COIL_TEST_DATA");
    assert_non_null(dir);
    char path[1024];
    snprintf(path, sizeof path, "%s/tetra.obj", dir);
    coil_mesh_data m;
    assert_int_equal(coil_obj_read(test_ctx(), path, &m), COIL_OK);
    assert_int_equal(m.nverts, 12);
    assert_int_equal(m.ntris, 4);
    assert_int_equal(m.ngroups, 3);
    assert_string_equal(m.group_names[1], "bottom");
    assert_string_equal(m.group_names[2], "sides");
    assert_string_equal(m.material_names[2], "red");
    static const int groups[] = {1, 2, 2, 2}, materials[] = {1, 1, 1, 2};
    for (int t = 0; t < 4; t++) {
        assert_int_equal(m.tri_group[t], groups[t]);
        assert_int_equal(m.tri_material[t], materials[t]);
        /* Each face's file normal agrees with its winding (outwards). */
        const int *tri = m.tris + 3 * t;
        coil_vec3 a = m.P[tri[0]], b = m.P[tri[1]], c = m.P[tri[2]];
        coil_vec3 u = {b.x - a.x, b.y - a.y, b.z - a.z}, v = {c.x - a.x, c.y - a.y, c.z - a.z};
        coil_vec3 n = {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
        coil_vec3 f = m.N[tri[0]];
        assert_true(n.x * f.x + n.y * f.y + n.z * f.z > 0.0f);
    }
    /* The slanted face: positions 2, 3, 4 by relative index, vt 1..3. */
    assert_position(&m, m.tris[9], 1.0f, 0.0f, 0.0f);
    assert_true(fabsf(m.N[m.tris[9]].x - 0.57735f) < 1e-5f);
    assert_true(m.st[2 * m.tris[10]] == 1.0f);
    coil_mesh_data_free(&m);
}

static void missing_file(void **state)
{
    (void)state;
    char dir[] = "/tmp/coil_obj_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/absent.obj", dir);
    coil_mesh_data m;
    char expected[512];
    assert_int_equal(coil_obj_read(test_ctx(), path, &m), COIL_ERROR_INPUT);
    snprintf(expected, sizeof expected, "%s: error: cannot open: No such file or directory", path);
    assert_string_equal(TEST_ERROR, expected);
    assert_null(m.P);
    /* A directory opens but cannot be read. */
    assert_int_equal(coil_obj_read(test_ctx(), dir, &m), COIL_ERROR_INPUT);
    assert_non_null(strstr(TEST_ERROR, "error: cannot"));
    rmdir(dir);
}

static int compare_vec3(const void *a, const void *b)
{
    const coil_vec3 *p = a, *q = b;
    if (p->x != q->x) return p->x < q->x ? -1 : 1;
    if (p->y != q->y) return p->y < q->y ? -1 : 1;
    if (p->z != q->z) return p->z < q->z ? -1 : 1;
    return 0;
}

/* The scanned head (8,844 positions, 8,842 quads, v/vt with separate
 * indices), if the shared data directory beside the project is present
 * (shared/data/, as scenes/straight_lps.coil expects). How fast it loads is
 * coil-bench's business, not a test's. */
static void reads_the_scanned_head(void **state)
{
    (void)state;
    const char *root = getenv("COIL_SOURCE_ROOT");
    char path[4096];
    if (!root || snprintf(path, sizeof path, "%s/../shared/data/lps_head.obj", root) >= (int)sizeof path ||
        access(path, R_OK) != 0) {
        skip();
        return;
    }
    coil_mesh_data m;
    assert_int_equal(coil_obj_read(test_ctx(), path, &m), COIL_OK);
    assert_int_equal(m.ntris, 2 * 8842);
    assert_non_null(m.st);
    assert_null(m.N);
    /* 13 ZBrush polygroups (Group19 first) after "default". */
    assert_int_equal(m.ngroups, 14);
    assert_string_equal(m.group_names[1], "Group19");
    assert_int_equal(m.nmaterials, 2);
    assert_string_equal(m.material_names[1], "defaultMat");
    /* Every source position is used by some corner. */
    coil_vec3 *sorted = malloc((size_t)m.nverts * sizeof *sorted);
    assert_non_null(sorted);
    memcpy(sorted, m.P, (size_t)m.nverts * sizeof *sorted);
    qsort(sorted, (size_t)m.nverts, sizeof *sorted, compare_vec3);
    int distinct = m.nverts > 0;
    for (int i = 1; i < m.nverts; i++) distinct += compare_vec3(&sorted[i - 1], &sorted[i]) != 0;
    assert_true(distinct <= 8844 && distinct > 8700);
    free(sorted);
    coil_mesh_data_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(quad_gives_two_triangles),
        cmocka_unit_test(pentagon_is_a_fan),
        cmocka_unit_test(texture_indices_split_vertices),
        cmocka_unit_test(cube_with_per_face_texture_coordinates),
        cmocka_unit_test(negative_indices_count_back),
        cmocka_unit_test(normals_and_mixed_texture),
        cmocka_unit_test(missing_normals_are_computed),
        cmocka_unit_test(groups_materials_and_ignored_statements),
        cmocka_unit_test(continuation_lines_and_numbers),
        cmocka_unit_test(errors_name_line_and_column),
        cmocka_unit_test(memory_limit_is_checked_before_allocating),
        cmocka_unit_test(prefixes_and_corruptions_never_crash),
        cmocka_unit_test(reads_a_file),
        cmocka_unit_test(missing_file),
        cmocka_unit_test(reads_the_scanned_head),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
