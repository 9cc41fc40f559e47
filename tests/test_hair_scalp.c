#include "test_common.h"

#include <string.h>
#include "hair/scalp.h"
#include "hair_meshes.h"

#define LIMIT ((size_t)1 << 30)

/* Four triangles with hand-computed centroids, normals and areas:
 *   T0 (0,0,0) (1,0,0) (0,1,0): normal +z, area 0.5, centroid (1/3, 1/3, 0), group scalp
 *   T1 (0,0,1) (0,1,1) (2,0,1): normal -z, area 1,   centroid (2/3, 1/3, 1), group default
 *   T2 (0,2,0) (0,2,1) (0,3,0): normal -x, area 0.5, centroid (0, 7/3, 1/3), group skin
 *   T3 (3,0,0) (3,1,0) (3,0,1): normal +x, area 0.5, centroid (3, 1/3, 1/3), group scalp, material hairmat
 * st: T0 at (0.1, 0.1), T1 (0.9, 0.1), T2 (0.1, 0.9), T3 (0.9, 0.9). */
static coil_vec3 quad_P[12] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1}, {2, 0, 1},
                               {0, 2, 0}, {0, 2, 1}, {0, 3, 0}, {3, 0, 0}, {3, 1, 0}, {3, 0, 1}};
static coil_vec3 quad_N[12] = {{0, 0, 2}, {0, 0, 1}, {0.6f, 0, 0.8f}, {0, 0, -1}, {0, 0, -1}, {0, 0, -1},
                               {-1, 0, 0}, {-1, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 0}};
static float quad_st[24] = {.1f, .1f, .1f, .1f, .1f, .1f, .9f, .1f, .9f, .1f, .9f, .1f,
                            .1f, .9f, .1f, .9f, .1f, .9f, .9f, .9f, .9f, .9f, .9f, .9f};
static int quad_tris[12] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
static int quad_group[4] = {1, 0, 2, 1};
static int quad_material[4] = {0, 0, 0, 1};

static coil_mesh_data quad_mesh(void)
{
    coil_mesh_data m;
    memset(&m, 0, sizeof m);
    m.nverts = 12;
    m.ntris = 4;
    m.P = quad_P;
    m.N = quad_N;
    m.st = quad_st;
    m.tris = quad_tris;
    m.ngroups = 3;
    m.group_names = hair_test_group_names;
    m.tri_group = quad_group;
    m.nmaterials = 2;
    m.material_names = hair_test_material_names;
    m.tri_material = quad_material;
    return m;
}

static void assert_vec(coil_vec3 a, float x, float y, float z)
{
    assert_near(a.x, x, 1e-6);
    assert_near(a.y, y, 1e-6);
    assert_near(a.z, z, 1e-6);
}

/* Selects with sel and returns the mesh triangle indices kept, as a bit mask. */
static int select_mask(const coil_scalp_selection *sel)
{
    coil_mesh_data m = quad_mesh();
    coil_scalp s;
    char err[256];
    assert_int_equal(coil_scalp_select(&m, sel, LIMIT, &s, err, sizeof err), COIL_OK);
    int mask = 0;
    for (int t = 0; t < s.ntris; t++) mask |= 1 << s.mesh_tri[t];
    coil_scalp_free(&s);
    return mask;
}

static void centroids_normals_areas(void **state)
{
    (void)state;
    coil_mesh_data m = quad_mesh();
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    coil_scalp s;
    char err[256];
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_OK);
    assert_int_equal(s.ntris, 4);
    assert_vec(s.centroid[0], 1.0f / 3, 1.0f / 3, 0);
    assert_vec(s.centroid[1], 2.0f / 3, 1.0f / 3, 1);
    assert_vec(s.centroid[2], 0, 7.0f / 3, 1.0f / 3);
    assert_vec(s.centroid[3], 3, 1.0f / 3, 1.0f / 3);
    assert_vec(s.face_N[0], 0, 0, 1);
    assert_vec(s.face_N[1], 0, 0, -1);
    assert_vec(s.face_N[2], -1, 0, 0);
    assert_vec(s.face_N[3], 1, 0, 0);
    assert_near(s.area[0], 0.5, 1e-6);
    assert_near(s.area[1], 1.0, 1e-6);
    assert_near(s.area[2], 0.5, 1e-6);
    assert_near(s.total_area, 2.5, 1e-6);
    /* Vertex normals copied and normalised; a zero one falls back to the face normal. */
    assert_vec(s.N[0], 0, 0, 1);
    assert_vec(s.N[2], 0.6f, 0, 0.8f);
    assert_vec(s.N[11], 1, 0, 0);
    assert_vec(s.P[4], 0, 1, 1);
    for (int t = 0; t < 4; t++) {
        assert_int_equal(s.mesh_tri[t], t);
        assert_int_equal(s.part[t], 0);
    }
    /* The normal at the centroid interpolates the vertex normals. */
    coil_vec3 n = coil_scalp_normal(&s, 0, v3(1.0f / 3, 1.0f / 3, 1.0f / 3));
    coil_vec3 e = v3_normalize(v3(0.6f, 0, 2.8f));
    assert_vec(n, e.x, e.y, e.z);
    coil_vec3 bary;
    assert_int_equal(coil_scalp_closest(&s, v3(0.2f, 0.2f, 0.1f), &bary), 0);
    assert_vec(bary, 0.6f, 0.2f, 0.2f);
    assert_vec(coil_scalp_point(&s, 3, v3(0, 1, 0)), 3, 1, 0);
    coil_scalp_free(&s);
}

static void by_plane_and_cone(void **state)
{
    (void)state;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    sel.use_plane = 1;
    sel.plane_point = v3(0, 0, 0.5f);
    sel.plane_normal = v3(0, 0, 1);
    assert_int_equal(select_mask(&sel), 1 << 1);

    coil_scalp_selection_defaults(&sel);
    sel.use_cone = 1;
    sel.cone_direction = v3(2, 0, 0);
    sel.cone_angle = 89.0f;
    assert_int_equal(select_mask(&sel), 1 << 3);
    sel.cone_angle = 180.0f;
    assert_int_equal(select_mask(&sel), 0xF);
    sel.cone_direction = v3(0, 0, 1);
    sel.cone_angle = 1.0f;
    assert_int_equal(select_mask(&sel), 1 << 0);

    /* From a centre: T2's centroid is 8.1 degrees off +y seen from the origin, T0's 45. */
    sel.cone_mode = COIL_SCALP_CONE_FROM_CENTRE;
    sel.cone_centre = v3(0, 0, 0);
    sel.cone_direction = v3(0, 1, 0);
    sel.cone_angle = 30.0f;
    assert_int_equal(select_mask(&sel), 1 << 2);

    /* Predicates combine: the cone of +x normals and the plane z > 0.5 keep nothing... */
    coil_mesh_data m = quad_mesh();
    coil_scalp s;
    char err[256];
    coil_scalp_selection_defaults(&sel);
    sel.use_cone = 1;
    sel.cone_direction = v3(1, 0, 0);
    sel.cone_angle = 10.0f;
    sel.use_plane = 1;
    sel.plane_point = v3(0, 0, 0.5f);
    sel.plane_normal = v3(0, 0, 1);
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "none"));
    /* ... and with the plane x > 1 keep T3. */
    sel.plane_point = v3(1, 0, 0);
    sel.plane_normal = v3(1, 0, 0);
    assert_int_equal(select_mask(&sel), 1 << 3);
}

static void by_group_material_mask(void **state)
{
    (void)state;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const char *scalp[] = {"scalp"};
    const char *both[] = {"scalp", "skin"};
    const char *hairmat[] = {"hairmat"};
    sel.groups = scalp;
    sel.ngroups = 1;
    assert_int_equal(select_mask(&sel), (1 << 0) | (1 << 3));
    sel.groups = both;
    sel.ngroups = 2;
    assert_int_equal(select_mask(&sel), (1 << 0) | (1 << 2) | (1 << 3));
    sel.materials = hairmat;
    sel.nmaterials = 1;
    assert_int_equal(select_mask(&sel), 1 << 3);

    coil_scalp_selection_defaults(&sel);
    const float mask[4] = {1.0f, 0.0f, 0.2f, 0.9f}; /* row 0 (t = 0): T0 kept, T1 not; row 1: T2 not, T3 kept */
    sel.mask = mask;
    sel.mask_width = 2;
    sel.mask_height = 2;
    assert_int_equal(select_mask(&sel), (1 << 0) | (1 << 3));
}

static void parts(void **state)
{
    (void)state;
    coil_mesh_data m = quad_mesh();
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    sel.part_source = COIL_SCALP_PART_GROUP;
    coil_scalp s;
    char err[256];
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_OK);
    assert_int_equal(s.part[0], 1);
    assert_int_equal(s.part[1], 0);
    assert_int_equal(s.part[2], 2);
    assert_int_equal(s.part[3], 1);
    assert_int_equal(coil_scalp_split_parts(&s, v3(1.5f, 0, 0), v3(1, 0, 0), err, sizeof err), COIL_OK);
    assert_int_equal(s.part[0], 2);
    assert_int_equal(s.part[1], 0);
    assert_int_equal(s.part[2], 4);
    assert_int_equal(s.part[3], 3);
    assert_int_equal(coil_scalp_split_parts(&s, v3(0, 0, 0), v3(0, 0, 0), err, sizeof err), COIL_ERROR_INPUT);
    coil_scalp_free(&s);

    sel.part_source = COIL_SCALP_PART_MATERIAL;
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_OK);
    assert_int_equal(s.part[3], 1);
    assert_int_equal(s.part[0], 0);
    coil_scalp_free(&s);
}

static void bad_input(void **state)
{
    (void)state;
    coil_mesh_data m = quad_mesh();
    coil_scalp_selection sel;
    coil_scalp s;
    char err[256];
    const char *hat[] = {"hat"};
    coil_scalp_selection_defaults(&sel);
    sel.groups = hat;
    sel.ngroups = 1;
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);
    assert_non_null(strstr(err, "\"hat\""));
    assert_null(s.P);

    coil_scalp_selection_defaults(&sel);
    sel.use_cone = 1;
    sel.cone_angle = 200.0f;
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);

    coil_scalp_selection_defaults(&sel);
    sel.use_plane = 1;
    sel.plane_normal = v3(0, 0, 0);
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);

    coil_scalp_selection_defaults(&sel);
    const float mask[1] = {1};
    sel.mask = mask;
    sel.mask_width = 1;
    sel.mask_height = 1;
    coil_mesh_data no_st = m;
    no_st.st = NULL;
    assert_int_equal(coil_scalp_select(&no_st, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);

    coil_scalp_selection_defaults(&sel);
    assert_int_equal(coil_scalp_select(&m, &sel, 100, &s, err, sizeof err), COIL_ERROR_LIMIT);

    int bad_tris[12] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12};
    coil_mesh_data bad = m;
    bad.tris = bad_tris;
    assert_int_equal(coil_scalp_select(&bad, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);
    assert_int_equal(coil_scalp_select(NULL, &sel, LIMIT, &s, err, sizeof err), COIL_ERROR_INPUT);
}

static void sphere_scalp_group(void **state)
{
    (void)state;
    coil_mesh_data m;
    assert_true(hair_test_sphere(1.0f, 16, 24, &m));
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const char *scalp[] = {"scalp"};
    sel.groups = scalp;
    sel.ngroups = 1;
    coil_scalp s;
    char err[256];
    assert_int_equal(coil_scalp_select(&m, &sel, LIMIT, &s, err, sizeof err), COIL_OK);
    int expected = 0;
    for (int t = 0; t < m.ntris; t++) {
        const int *v = m.tris + 3 * t;
        coil_vec3 cr = v3_cross(v3_sub(m.P[v[1]], m.P[v[0]]), v3_sub(m.P[v[2]], m.P[v[0]]));
        expected += m.tri_group[t] == 1 && v3_length(cr) > 0.0f; /* pole triangles have no area */
    }
    assert_int_equal(s.ntris, expected);
    for (int t = 0; t < s.ntris; t++) {
        assert_true(s.centroid[t].y > 0.3f);
        assert_true(v3_dot(s.face_N[t], s.centroid[t]) > 0.9f * v3_length(s.centroid[t]));
        for (int j = 0; j < 3; j++) assert_near(v3_length(s.N[3 * t + j]), 1.0, 1e-5);
    }
    coil_scalp_free(&s);
    hair_test_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(centroids_normals_areas), cmocka_unit_test(by_plane_and_cone),
        cmocka_unit_test(by_group_material_mask),  cmocka_unit_test(parts),
        cmocka_unit_test(bad_input),               cmocka_unit_test(sphere_scalp_group),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
