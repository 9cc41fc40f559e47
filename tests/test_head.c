/* The built-in head: counts, closedness, orientation, normals, bounds, scalp. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geometry/mesh_data.h"
#include "ctx_fixture.h"

static coil_vec3 sub(coil_vec3 a, coil_vec3 b) { coil_vec3 r = {a.x - b.x, a.y - b.y, a.z - b.z}; return r; }
static float dot(coil_vec3 a, coil_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static coil_vec3 cross(coil_vec3 a, coil_vec3 b)
{
    coil_vec3 r = {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return r;
}

static void build(int detail, coil_mesh_data *m)
{
    assert_int_equal(coil_head_build(test_ctx(), detail, m), COIL_OK);
}

static void triangle_counts_follow_detail(void **state)
{
    (void)state;
    for (int detail = 1; detail <= 8; detail++) {
        coil_mesh_data m;
        build(detail, &m);
        /* 20d columns by 16d latitude bands, fans at the two poles. */
        assert_int_equal(m.ntris, 2 * 20 * detail * (16 * detail - 1));
        assert_int_equal(m.nverts, 2 + (16 * detail - 1) * (20 * detail + 1));
        if (detail == 4) assert_true(m.ntris > 9000 && m.ntris < 11000);
        for (int i = 0; i < 3 * m.ntris; i++) assert_true(m.tris[i] >= 0 && m.tris[i] < m.nverts);
        coil_mesh_data_free(&m);
    }
}

static void rejects_detail_out_of_range(void **state)
{
    (void)state;
    coil_mesh_data m;
    assert_int_equal(coil_head_build(test_ctx(), 0, &m), COIL_ERROR_INPUT);
    assert_string_equal(TEST_ERROR, "head detail 0 is outside 1..8");
    assert_null(m.P);
    assert_int_equal(coil_head_build(test_ctx(), 9, &m), COIL_ERROR_INPUT);
}

typedef struct { int a, b; } edge;

static int compare_edge(const void *x, const void *y)
{
    const edge *p = x, *q = y;
    if (p->a != q->a) return p->a < q->a ? -1 : 1;
    return (p->b > q->b) - (p->b < q->b);
}

static const coil_vec3 *sort_points;

static int compare_point_index(const void *x, const void *y)
{
    coil_vec3 p = sort_points[*(const int *)x], q = sort_points[*(const int *)y];
    if (p.x != q.x) return p.x < q.x ? -1 : 1;
    if (p.y != q.y) return p.y < q.y ? -1 : 1;
    return (p.z > q.z) - (p.z < q.z);
}

/* With the st seam's twin vertices merged by position, every directed edge
 * appears once and its reverse once: closed, and consistently oriented. */
static void closed_and_consistently_oriented(void **state)
{
    (void)state;
    for (int detail = 1; detail <= 4; detail += 3) {
        coil_mesh_data m;
        build(detail, &m);
        int *order = malloc((size_t)m.nverts * sizeof *order), *canon = malloc((size_t)m.nverts * sizeof *canon);
        edge *edges = malloc((size_t)m.ntris * 3 * sizeof *edges);
        assert_true(order && canon && edges);
        for (int v = 0; v < m.nverts; v++) order[v] = v;
        sort_points = m.P;
        qsort(order, (size_t)m.nverts, sizeof *order, compare_point_index);
        int merged = 0;
        for (int i = 0; i < m.nverts; i++) {
            int same = i > 0 && compare_point_index(&order[i - 1], &order[i]) == 0;
            canon[order[i]] = same ? canon[order[i - 1]] : order[i];
            merged += same;
        }
        /* Exactly the seam column is doubled: one twin per inner ring. */
        assert_int_equal(merged, 16 * detail - 1);
        for (int t = 0; t < m.ntris; t++)
            for (int k = 0; k < 3; k++) {
                edges[3 * t + k].a = canon[m.tris[3 * t + k]];
                edges[3 * t + k].b = canon[m.tris[3 * t + (k + 1) % 3]];
                assert_true(edges[3 * t + k].a != edges[3 * t + k].b);
            }
        size_t n = (size_t)m.ntris * 3;
        qsort(edges, n, sizeof *edges, compare_edge);
        for (size_t i = 0; i < n; i++) {
            if (i > 0) assert_true(compare_edge(&edges[i - 1], &edges[i]) != 0);
            edge reverse = {edges[i].b, edges[i].a};
            assert_non_null(bsearch(&reverse, edges, n, sizeof *edges, compare_edge));
        }
        free(order);
        free(canon);
        free(edges);
        coil_mesh_data_free(&m);
    }
}

static void encloses_positive_volume(void **state)
{
    (void)state;
    coil_mesh_data m;
    build(4, &m);
    double volume = 0.0;
    for (int t = 0; t < m.ntris; t++) {
        const int *tri = m.tris + 3 * t;
        volume += dot(m.P[tri[0]], cross(m.P[tri[1]], m.P[tri[2]])) / 6.0;
    }
    /* Cranium about (4/3) pi 0.35 0.4 0.45 = 0.26, plus face and neck. */
    assert_true(volume > 0.25 && volume < 0.5);
    coil_mesh_data_free(&m);
}

static void bounds_as_documented(void **state)
{
    (void)state;
    coil_mesh_data m;
    build(4, &m);
    coil_vec3 lo = m.P[0], hi = m.P[0];
    float chin = 1.0f;
    for (int v = 0; v < m.nverts; v++) {
        coil_vec3 p = m.P[v];
        lo.x = fminf(lo.x, p.x), lo.y = fminf(lo.y, p.y), lo.z = fminf(lo.z, p.z);
        hi.x = fmaxf(hi.x, p.x), hi.y = fmaxf(hi.y, p.y), hi.z = fmaxf(hi.z, p.z);
        if (p.z > 0.25f) chin = fminf(chin, p.y); /* the lowest point of the face */
    }
    assert_true(fabsf(hi.y - 1.0f) < 0.01f);         /* crown */
    assert_true(fabsf(lo.y + 0.6f) < 0.01f);         /* neck cut */
    assert_true(chin > 0.0f && chin < 0.08f);
    assert_true(fabsf(lo.x + hi.x) < 1e-3f);         /* symmetric, centred on x = 0 */
    assert_true(hi.x - lo.x > 0.7f && hi.x - lo.x < 0.82f);   /* width with the ears */
    assert_true(hi.z > 0.45f && hi.z < 0.55f);       /* the nose tip */
    assert_true(lo.z > -0.55f && lo.z < -0.45f);     /* the back of the head */
    /* The nose is the frontmost point, on the midline at mid-face height. */
    int tip = 0;
    for (int v = 0; v < m.nverts; v++)
        if (m.P[v].z > m.P[tip].z) tip = v;
    assert_true(fabsf(m.P[tip].x) < 0.02f && m.P[tip].y > 0.33f && m.P[tip].y < 0.48f);
    coil_mesh_data_free(&m);
}

static void normals_unit_and_outward(void **state)
{
    (void)state;
    for (int detail = 1; detail <= 8; detail += 7) {
        coil_mesh_data m;
        build(detail, &m);
        assert_non_null(m.N);
        const coil_vec3 cranium_centre = {0.0f, 0.6f, -0.05f};
        for (int v = 0; v < m.nverts; v++) {
            coil_vec3 n = m.N[v];
            assert_true(isfinite(n.x) && isfinite(n.y) && isfinite(n.z));
            assert_true(fabsf(dot(n, n) - 1.0f) < 1e-4f);
            if (m.P[v].y > 0.6f) assert_true(dot(n, sub(m.P[v], cranium_centre)) > 0.0f);
        }
        /* No folds: every triangle faces the way its vertex normals do. */
        for (int t = 0; t < m.ntris; t++) {
            const int *tri = m.tris + 3 * t;
            coil_vec3 face = cross(sub(m.P[tri[1]], m.P[tri[0]]), sub(m.P[tri[2]], m.P[tri[0]]));
            coil_vec3 mean = {0, 0, 0};
            for (int k = 0; k < 3; k++) {
                mean.x += m.N[tri[k]].x, mean.y += m.N[tri[k]].y, mean.z += m.N[tri[k]].z;
            }
            assert_true(dot(face, face) > 0.0f);
            assert_true(dot(face, mean) > 0.0f);
        }
        /* st: longitude / 2 pi and latitude, both in [0, 1]. */
        for (int i = 0; i < 2 * m.nverts; i++) assert_true(m.st[i] >= 0.0f && m.st[i] <= 1.0f);
        coil_mesh_data_free(&m);
    }
}

static int vertex_all_in_group(const coil_mesh_data *m, int v, int group)
{
    int found = 0;
    for (int t = 0; t < m->ntris; t++)
        for (int k = 0; k < 3; k++)
            if (m->tris[3 * t + k] == v) {
                if (m->tri_group[t] != group) return 0;
                found = 1;
            }
    return found;
}

static int nearest_vertex(const coil_mesh_data *m, coil_vec3 p)
{
    int best = 0;
    for (int v = 1; v < m->nverts; v++)
        if (dot(sub(m->P[v], p), sub(m->P[v], p)) < dot(sub(m->P[best], p), sub(m->P[best], p))) best = v;
    return best;
}

static void scalp_group_covers_the_hair_region(void **state)
{
    (void)state;
    coil_mesh_data m;
    build(4, &m);
    assert_int_equal(m.ngroups, 2);
    assert_string_equal(m.group_names[0], "skin");
    assert_string_equal(m.group_names[1], "scalp");
    assert_int_equal(m.nmaterials, 2);
    assert_string_equal(m.material_names[1], "scalp");
    double area[2] = {0.0, 0.0};
    for (int t = 0; t < m.ntris; t++) {
        assert_int_equal(m.tri_material[t], m.tri_group[t]);
        assert_true(m.tri_group[t] == 0 || m.tri_group[t] == 1);
        const int *tri = m.tris + 3 * t;
        coil_vec3 c = cross(sub(m.P[tri[1]], m.P[tri[0]]), sub(m.P[tri[2]], m.P[tri[0]]));
        area[m.tri_group[t]] += 0.5 * sqrt(dot(c, c));
    }
    double scalp_share = area[1] / (area[0] + area[1]);
    assert_true(scalp_share > 0.2 && scalp_share < 0.5);

    int crown = 0, nose = 0;
    for (int v = 0; v < m.nverts; v++) {
        if (m.P[v].y > m.P[crown].y) crown = v;
        if (m.P[v].z > m.P[nose].z) nose = v;
    }
    assert_true(vertex_all_in_group(&m, crown, 1));
    assert_true(vertex_all_in_group(&m, nose, 0));
    const coil_vec3 occiput = {0.0f, 0.6f, -0.5f}, forehead_top = {0.0f, 0.9f, 0.3f};
    const coil_vec3 chin = {0.0f, 0.08f, 0.4f}, ear = {0.39f, 0.47f, -0.04f}, brow = {0.1f, 0.63f, 0.38f};
    assert_true(vertex_all_in_group(&m, nearest_vertex(&m, occiput), 1));
    assert_true(vertex_all_in_group(&m, nearest_vertex(&m, forehead_top), 1));
    assert_true(vertex_all_in_group(&m, nearest_vertex(&m, chin), 0));
    assert_true(vertex_all_in_group(&m, nearest_vertex(&m, ear), 0));
    assert_true(vertex_all_in_group(&m, nearest_vertex(&m, brow), 0));
    coil_mesh_data_free(&m);
}

static void deterministic(void **state)
{
    (void)state;
    coil_mesh_data a, b;
    build(2, &a);
    build(2, &b);
    assert_memory_equal(a.P, b.P, (size_t)a.nverts * sizeof *a.P);
    assert_memory_equal(a.tris, b.tris, (size_t)a.ntris * 3 * sizeof *a.tris);
    coil_mesh_data_free(&a);
    coil_mesh_data_free(&b);
}

/* A copy is the whole mesh, names and groups included, and owns its arrays. */
static void copies_are_whole(void **state)
{
    (void)state;
    coil_mesh_data a, b;
    build(1, &a);
    assert_true(coil_mesh_data_copy(&a, &b));
    assert_int_equal(b.nverts, a.nverts);
    assert_int_equal(b.ntris, a.ntris);
    assert_true(b.P != a.P && b.tris != a.tris);
    assert_memory_equal(a.P, b.P, (size_t)a.nverts * sizeof *a.P);
    assert_memory_equal(a.N, b.N, (size_t)a.nverts * sizeof *a.N);
    assert_memory_equal(a.st, b.st, (size_t)a.nverts * 2 * sizeof *a.st);
    assert_memory_equal(a.tris, b.tris, (size_t)a.ntris * 3 * sizeof *a.tris);
    assert_memory_equal(a.tri_group, b.tri_group, (size_t)a.ntris * sizeof *a.tri_group);
    assert_int_equal(b.ngroups, a.ngroups);
    for (int g = 0; g < a.ngroups; g++) assert_string_equal(b.group_names[g], a.group_names[g]);
    coil_mesh_data_free(&a); /* b stands alone */
    assert_string_equal(b.group_names[1], "scalp");
    coil_mesh_data_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(triangle_counts_follow_detail),
        cmocka_unit_test(rejects_detail_out_of_range),
        cmocka_unit_test(closed_and_consistently_oriented),
        cmocka_unit_test(encloses_positive_volume),
        cmocka_unit_test(bounds_as_documented),
        cmocka_unit_test(normals_unit_and_outward),
        cmocka_unit_test(scalp_group_covers_the_hair_region),
        cmocka_unit_test(deterministic),
        cmocka_unit_test(copies_are_whole),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
