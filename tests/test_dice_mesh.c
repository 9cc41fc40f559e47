/* Mesh faces diced row by row against the direct bilinear formula; the
 * size estimate from a piece's edges against the 5x5 lattice it replaces;
 * raster bounds and near depths against corner-by-corner projection. */
#include "test_common.h"

#include <stdlib.h>
#include <string.h>

#include "reyes/dice.h"

/* A quad (0 1 2 3) and a triangle (4 5 6), non-planar enough that the
 * bilinear terms matter, with vertex N, st, Cs and Os. */
static const coil_vec3 mesh_P[7] = {{-1.0f, -0.8f, 4.0f}, {1.2f, -1.0f, 4.5f}, {0.9f, 1.1f, 6.0f},
                                    {-1.1f, 0.7f, 5.0f},  {0.3f, -0.2f, 3.0f}, {2.0f, 0.4f, 3.5f},
                                    {0.1f, 1.5f, 4.2f}};
static const coil_vec3 mesh_N[7] = {{0, 0, -1}, {0.2f, 0, -1}, {0.1f, 0.3f, -1}, {-0.3f, 0.1f, -1},
                                    {0, 0.2f, -1}, {0.4f, 0, -1}, {0, -0.5f, -1}};
static const float mesh_st[14] = {0.0f, 0.0f, 1.0f, 0.1f, 0.9f, 1.0f, 0.1f, 0.8f, 0.2f, 0.3f, 0.7f, 0.2f, 0.4f, 0.9f};
static const coil_color mesh_Cs[7] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0.5f, 0.2f, 0.1f},
                                      {0.1f, 0.9f, 0.3f}, {0.6f, 0.6f, 0.6f}};
static const coil_color mesh_Os[7] = {{1, 1, 1}, {0.5f, 0.5f, 0.5f}, {0.2f, 0.3f, 0.4f}, {0.9f, 0.8f, 0.7f},
                                      {0.3f, 0.3f, 0.3f}, {1, 0.5f, 0.2f}, {0.7f, 0.7f, 0.1f}};
static const int mesh_tris[9] = {0, 1, 2, 0, 2, 3, 4, 5, 6};
/* the quad again, wound from its far edge: its longest row is its last */
static const int mesh_faces_ix[12] = {0, 1, 2, 3, 4, 5, 6, -1, 3, 2, 1, 0};

typedef struct scene {
    coil_mesh mesh;
    coil_attributes attr;
    coil_primitive prim;
} scene;

static void make_scene(scene *s, int with_data)
{
    memset(s, 0, sizeof *s);
    s->mesh = (coil_mesh){.nverts = 7, .ntris = 3, .P = mesh_P, .tris = mesh_tris, .nfaces = 3, .faces = mesh_faces_ix};
    if (with_data) {
        s->mesh.N = mesh_N;
        s->mesh.st = mesh_st;
        s->mesh.Cs = mesh_Cs;
        s->mesh.Os = mesh_Os;
    }
    s->attr = (coil_attributes){.color = {0.3f, 0.6f, 0.9f}, .opacity = {1, 0.5f, 0.25f}, .shading_rate = 1};
    s->prim = (coil_primitive){.kind = COIL_PRIM_MESH, .attr = &s->attr, .u.mesh = &s->mesh};
}

/* The face's corner weights at (u, v), in double: the quad's four, or the
 * triangle's (1-v)(1-u), (1-v)u, v. */
static void weights(int quad, double u, double v, double w[4])
{
    if (quad) {
        w[0] = (1 - u) * (1 - v);
        w[1] = u * (1 - v);
        w[2] = u * v;
        w[3] = (1 - u) * v;
    } else {
        w[0] = (1 - v) * (1 - u);
        w[1] = (1 - v) * u;
        w[2] = v;
        w[3] = 0;
    }
}

/* One component of vertex data x (stride floats a vertex) at the weights. */
static double mix(const float *x, int stride, int c, const int *idx, const double w[4])
{
    double r = 0;
    for (int k = 0; k < 4; k++)
        if (idx[k] >= 0) r += w[k] * (double)x[stride * idx[k] + c];
    return r;
}

static double comp(coil_vec3 v, int c) { return c == 0 ? v.x : c == 1 ? v.y : v.z; }
static double ccomp(coil_color v, int c) { return c == 0 ? v.r : c == 1 ? v.g : v.b; }

static double vec_at(const coil_vec3 *x, int c, const int *idx, const double w[4])
{
    double r = 0;
    for (int k = 0; k < 4; k++)
        if (idx[k] >= 0) r += w[k] * comp(x[idx[k]], c);
    return r;
}

static double color_at(const coil_color *x, int c, const int *idx, const double w[4])
{
    coil_vec3 v[7];
    for (int k = 0; k < 7; k++) v[k] = v3(x[k].r, x[k].g, x[k].b);
    return vec_at(v, c, idx, w);
}

#define TOL 2e-6

/* Every grid point of one piece against the formula at its (u, v). */
static void check_piece(const scene *s, int face, float u0, float u1, float v0, float v1, int nu, int nv)
{
    coil_patch p = {.prim = &s->prim, .element = face, .mesh_face = 1, .u0 = u0, .u1 = u1, .v0 = v0, .v1 = v1};
    const int *idx = mesh_faces_ix + 4 * face;
    const int quad = idx[3] >= 0;
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, (nu + 1) * (nv + 1)), 1);
    coil_patch_dice(&p, nu, nv, &g);
    assert_int_equal(g.count, (nu + 1) * (nv + 1));
    coil_vec3 *pos = malloc((size_t)g.count * sizeof *pos);
    assert_non_null(pos);
    coil_patch_positions(&p, nu, nv, pos);
    coil_vec3 lo, hi;
    coil_patch_bound(&p, &lo, &hi);
    const coil_vec3 A = mesh_P[idx[0]], B = mesh_P[idx[1]], C = mesh_P[idx[2]], D = quad ? mesh_P[idx[3]] : C;
    for (int j = 0; j <= nv; j++)
        for (int i = 0; i <= nu; i++) {
            int k = j * (nu + 1) + i;
            double u = u0 + (u1 - u0) * (double)i / nu, v = v0 + (v1 - v0) * (double)j / nv;
            assert_near(g.u[k], u, TOL);
            assert_near(g.v[k], v, TOL);
            assert_near(g.du[k], (u1 - u0) / nu, TOL);
            assert_near(g.dv[k], (v1 - v0) / nv, TOL);
            double w[4];
            weights(quad, g.u[k], g.v[k], w);
            for (int c = 0; c < 3; c++) {
                double P = vec_at(mesh_P, c, idx, w);
                assert_near(comp(g.P[k], c), P, TOL);
                assert_near(comp(pos[k], c), P, TOL);
                assert_true(comp(pos[k], c) >= comp(lo, c) - TOL && comp(pos[k], c) <= comp(hi, c) + TOL);
                /* dP/du = (1-v)(B-A) + v(C-D), dP/dv = (1-u)(D-A) + u(C-B) */
                double uu = g.u[k], vv = g.v[k];
                assert_near(comp(g.dPdu[k], c), (1 - vv) * (comp(B, c) - comp(A, c)) + vv * (comp(C, c) - comp(D, c)), TOL);
                assert_near(comp(g.dPdv[k], c), (1 - uu) * (comp(D, c) - comp(A, c)) + uu * (comp(C, c) - comp(B, c)), TOL);
                if (s->mesh.N) {
                    assert_near(comp(g.N[k], c), vec_at(mesh_N, c, idx, w), TOL);
                    assert_near(ccomp(g.Cs[k], c), color_at(mesh_Cs, c, idx, w), TOL);
                    assert_near(ccomp(g.Os[k], c), color_at(mesh_Os, c, idx, w), TOL);
                } else {
                    assert_near(comp(g.N[k], c), comp(g.Ng[k], c), 0);
                    assert_near(ccomp(g.Cs[k], c), ccomp(s->attr.color, c), 0);
                    assert_near(ccomp(g.Os[k], c), ccomp(s->attr.opacity, c), 0);
                }
                assert_near(comp(g.Ng[k], c), comp(g.Ng[0], c), 0);
            }
            if (s->mesh.st) {
                assert_near(g.s[k], mix(mesh_st, 2, 0, idx, w), TOL);
                assert_near(g.t[k], mix(mesh_st, 2, 1, idx, w), TOL);
            } else {
                assert_near(g.s[k], g.u[k], 0);
                assert_near(g.t[k], g.v[k], 0);
            }
        }
    /* Ng is the face's normal, on the side of the shading normals */
    coil_vec3 e1 = v3_sub(B, A), e2 = quad ? v3_sub(D, A) : v3_sub(C, A);
    coil_vec3 n = v3_cross(e1, e2);
    assert_near(fabs(v3_dot(g.Ng[0], n)), v3_length(g.Ng[0]) * v3_length(n), 1e-5);
    if (s->mesh.N) assert_true(v3_dot(g.Ng[0], g.N[0]) > 0);
    /* the bound is the piece's four corners' box */
    coil_vec3 c[4];
    coil_triangle_corners(&p, c);
    const float cu[4] = {u0, u1, u0, u1}, cv[4] = {v0, v0, v1, v1};
    for (int q = 0; q < 4; q++) {
        double w[4];
        weights(quad, cu[q], cv[q], w);
        for (int a = 0; a < 3; a++) {
            assert_near(comp(c[q], a), vec_at(mesh_P, a, idx, w), TOL);
            assert_true(comp(c[q], a) >= comp(lo, a) && comp(c[q], a) <= comp(hi, a));
        }
    }
    free(pos);
    coil_grid_free(&g);
}

static void faces_diced_row_by_row_match_the_formula(void **state)
{
    (void)state;
    for (int with_data = 0; with_data < 2; with_data++) {
        scene s;
        make_scene(&s, with_data);
        for (int face = 0; face < 3; face++) {
            check_piece(&s, face, 0, 1, 0, 1, 7, 5);
            check_piece(&s, face, 0.25f, 0.625f, 0.5f, 1.0f, 3, 9);
            check_piece(&s, face, 0.1f, 0.35f, 0.0f, 0.2f, 1, 1);
            check_piece(&s, face, 0.0f, 1.0f, 0.75f, 1.0f, 16, 1);
        }
    }
}

/* A triangle patch (mesh_face 0) is the same surface as its face. */
static void triangle_element_matches_the_formula(void **state)
{
    (void)state;
    scene s;
    make_scene(&s, 1);
    coil_patch p = {.prim = &s.prim, .element = 2, .u0 = 0.2f, .u1 = 0.9f, .v0 = 0.1f, .v1 = 0.6f};
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 64), 1);
    coil_patch_dice(&p, 4, 3, &g);
    const int idx[4] = {4, 5, 6, -1};
    for (int k = 0; k < g.count; k++) {
        double w[4];
        weights(0, g.u[k], g.v[k], w);
        for (int c = 0; c < 3; c++) {
            assert_near(comp(g.P[k], c), vec_at(mesh_P, c, idx, w), TOL);
            assert_near(ccomp(g.Cs[k], c), color_at(mesh_Cs, c, idx, w), TOL);
        }
        assert_near(g.s[k], mix(mesh_st, 2, 0, idx, w), TOL);
    }
    coil_grid_free(&g);
}

/* The raster length of the longest lattice row and column (5 x 5 points),
 * as polylines: what the dicer estimated before it used the edges. */
static void lattice_extent(const coil_camera *cam, const coil_patch *p, float *lu, float *lv)
{
    enum { N = 4 };
    coil_vec3 P[(N + 1) * (N + 1)], R[(N + 1) * (N + 1)];
    coil_patch_positions(p, N, N, P);
    for (int k = 0; k < (N + 1) * (N + 1); k++) R[k] = coil_camera_project(cam, P[k]);
    double bu = 0, bv = 0;
    for (int j = 0; j <= N; j++) {
        double a = 0, b = 0;
        for (int i = 0; i < N; i++) {
            coil_vec3 x = R[j * (N + 1) + i], y = R[j * (N + 1) + i + 1];
            a += hypot(y.x - x.x, y.y - x.y);
            x = R[i * (N + 1) + j];
            y = R[(i + 1) * (N + 1) + j];
            b += hypot(y.x - x.x, y.y - x.y);
        }
        bu = fmax(bu, a);
        bv = fmax(bv, b);
    }
    *lu = (float)bu;
    *lv = (float)bv;
}

typedef struct emitted {
    int count, nu, nv;
} emitted;

static void record(void *user, const coil_patch *piece, int nu, int nv, const float raster[4])
{
    (void)raster;
    (void)piece;
    emitted *e = user;
    e->count++;
    e->nu = nu;
    e->nv = nv;
}

/* The grid resolution the dicer gives one unsplit piece, against the
 * lattice's, over shading rates that put the estimate near many integer
 * steps. */
static void check_rates(const coil_camera *cam, const coil_patch *p)
{
    float lu, lv;
    lattice_extent(cam, p, &lu, &lv);
    assert_true(lu > 2.0f && lv > 2.0f);
    for (int step = 0; step < 40; step++) {
        coil_attributes attr = *p->prim->attr;
        attr.shading_rate = 0.3f + 0.37f * (float)step;
        coil_primitive prim = *p->prim;
        prim.attr = &attr;
        coil_patch piece = *p;
        piece.prim = &prim;
        coil_dicer d;
        assert_int_equal(coil_dicer_init(&d, cam, 1 << 22), 1);
        /* the whole raster and beyond: the piece is diced as it is */
        d.region[0] = -1e6f;
        d.region[1] = -1e6f;
        d.region[2] = 1e6f;
        d.region[3] = 1e6f;
        emitted e = {0, 0, 0};
        assert_int_equal(coil_dice_patch(&d, &piece, record, &e), 1);
        coil_dicer_free(&d);
        assert_int_equal(e.count, 1);
        int nu, nv;
        coil_dice_rates(lu, lv, attr.shading_rate, &nu, &nv);
        /* the same resolution unless the lattice's estimate sits within
         * float rounding of a step */
        float side = sqrtf(attr.shading_rate);
        if (fabsf(lu / side - rintf(lu / side)) > 1e-4f * (lu / side)) assert_int_equal(e.nu, nu);
        if (fabsf(lv / side - rintf(lv / side)) > 1e-4f * (lv / side)) assert_int_equal(e.nv, nv);
    }
}

static void screen_camera(coil_camera *cam, int perspective);

static void light_camera(coil_camera *cam, int perspective)
{
    /* a light up and to the side, looking back at the mesh */
    coil_mat4 view = mat4_mul(mat4_translate(-0.5f, -2.0f, 1.0f), mat4_rotate(25.0f, 1, 0.2f, 0));
    coil_camera_init_view(cam, &view, perspective, 50.0f, 3.0f, 256, 256, 0.01f, 1000.0f);
}

/* A view with a homogeneous divide (w = 1 + z/20): the dicer's general
 * paths, not its affine shortcuts. */
static void projective_camera(coil_camera *cam)
{
    coil_mat4 view = mat4_translate(0.2f, -0.1f, 0.5f);
    view.m[2][3] = 0.05f;
    coil_camera_init_view(cam, &view, 1, 50.0f, 3.0f, 256, 256, 0.01f, 1000.0f);
}

/* The cameras the checks run under: the render's own (orthographic,
 * perspective), a light's (orthographic, perspective), a projective view. */
enum { CAMERA_KINDS = 5 };
static void camera_of_kind(coil_camera *cam, int kind)
{
    if (kind < 2) screen_camera(cam, kind);
    else if (kind < 4) light_camera(cam, kind - 2);
    else projective_camera(cam);
}

/* The render's camera, off-centre (a ScreenWindow not about the axis), so
 * that raster offsets are not the image centre. */
static void screen_camera(coil_camera *cam, int perspective)
{
    coil_options opt;
    coil_options_defaults(&opt);
    opt.projection = perspective ? COIL_PROJECTION_PERSPECTIVE : COIL_PROJECTION_ORTHOGRAPHIC;
    opt.xres = 400;
    opt.yres = 300;
    opt.fov = 35;
    opt.has_screen_window = 1;
    const float window[4] = {-1.2f, 1.5f, -0.9f, 1.1f};
    memcpy(opt.screen_window, window, sizeof window);
    coil_context *ctx = coil_context_new();
    assert_int_equal(coil_camera_init(ctx, cam, &opt, opt.crop), COIL_OK);
    coil_context_free(ctx);
}

static void edge_estimate_gives_the_lattice_rates(void **state)
{
    (void)state;
    scene s;
    make_scene(&s, 0);
    for (int kind = 0; kind < CAMERA_KINDS; kind++) {
        coil_camera cam;
        camera_of_kind(&cam, kind);
        for (int face = 0; face < 3; face++) {
            coil_patch whole = {.prim = &s.prim, .element = face, .mesh_face = 1, .u1 = 1, .v1 = 1};
            coil_patch part = {.prim = &s.prim, .element = face, .mesh_face = 1, .u0 = 0.3f, .u1 = 0.8f, .v0 = 0.1f, .v1 = 0.7f};
            check_rates(&cam, &whole);
            check_rates(&cam, &part);
        }
    }
}

/* The box's eight corners projected one by one, as the bound was made. */
static void corner_bound(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, float r[4], float *znear)
{
    r[0] = r[1] = INFINITY;
    r[2] = r[3] = -INFINITY;
    *znear = INFINITY;
    coil_camera local = *cam;
    local.has_view = 0;
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        coil_vec3 v = cam->has_view ? mat4_point(&cam->view, q) : q;
        *znear = fminf(*znear, v.z);
    }
    /* the view box, then its corners projected */
    coil_vec3 vlo = v3(INFINITY, INFINITY, INFINITY), vhi = v3(-INFINITY, -INFINITY, -INFINITY);
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        coil_vec3 v = cam->has_view ? mat4_point(&cam->view, q) : q;
        vlo = v3_min(vlo, v);
        vhi = v3_max(vhi, v);
    }
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? vhi.x : vlo.x, (c & 2) ? vhi.y : vlo.y, (c & 4) ? vhi.z : vlo.z);
        coil_vec3 s = coil_camera_project(&local, q);
        r[0] = fminf(r[0], s.x);
        r[1] = fminf(r[1], s.y);
        r[2] = fmaxf(r[2], s.x);
        r[3] = fmaxf(r[3], s.y);
    }
}

/* The same floats, not just close: culling and splitting decisions rest on them. */
static void raster_bounds_equal_corner_projection(void **state)
{
    (void)state;
    const coil_vec3 boxes[4][2] = {{{-1, -0.5f, 3}, {1.5f, 0.7f, 6}},
                                   {{0.1f, 0.2f, 2}, {0.11f, 0.25f, 2.01f}},
                                   {{-3, -2, 10}, {-2.5f, 4, 40}},
                                   {{-0.7f, -0.3f, 4.5f}, {0.2f, 1.3f, 5.5f}}};
    for (int kind = 0; kind < CAMERA_KINDS; kind++) {
        coil_camera cam;
        camera_of_kind(&cam, kind);
        for (int b = 0; b < 4; b++) {
            float r[4], want[4], znear;
            int straddles;
            corner_bound(&cam, boxes[b][0], boxes[b][1], want, &znear);
            assert_int_equal(coil_raster_bound(&cam, boxes[b][0], boxes[b][1], r, &straddles), 1);
            assert_int_equal(straddles, 0);
            for (int k = 0; k < 4; k++) assert_true(r[k] == want[k]);
            assert_true(coil_box_near_depth(&cam, boxes[b][0], boxes[b][1]) == znear);
        }
    }
}

/* Shadow cameras project through the inline view transform: the same
 * floats as mat4_point. */
static void view_point_equals_mat4_point(void **state)
{
    (void)state;
    for (int kind = 2; kind < CAMERA_KINDS; kind++) {
        coil_camera cam;
        camera_of_kind(&cam, kind);
        for (int k = 0; k < 7; k++) {
            coil_vec3 a = coil_camera_view_point(&cam, mesh_P[k]), b = mat4_point(&cam.view, mesh_P[k]);
            assert_true(a.x == b.x && a.y == b.y && a.z == b.z);
        }
    }
}

/* coil_dice_rates rounds up without libm: the rates ceilf gives, at and
 * either side of whole numbers, for huge, infinite, NaN and negative sizes. */
static void dice_rates_equal_ceilf(void **state)
{
    (void)state;
    const float rates[3] = {1.0f, 0.25f, 3.0f};
    const float special[8] = {0.0f, -0.0f, -3.5f, 1e7f, 3e9f, INFINITY, -INFINITY, NAN};
    for (int r = 0; r < 3; r++) {
        float side = sqrtf(rates[r]);
        for (int k = 0; k < 3000 + 8; k++) {
            float x = k < 3000 ? (float)(k / 3) * side : special[k - 3000];
            if (k < 3000 && k % 3 == 1) x = nextafterf(x, INFINITY);
            if (k < 3000 && k % 3 == 2) x = nextafterf(x, -INFINITY);
            int nu, nv;
            coil_dice_rates(x, 0.5f * x, rates[r], &nu, &nv);
            float fu = ceilf(x / side), fv = ceilf(0.5f * x / side);
            int want_u = !(fu >= 1.0f) ? 1 : fu > 1e6f ? 1000000 : (int)fu;
            int want_v = !(fv >= 1.0f) ? 1 : fv > 1e6f ? 1000000 : (int)fv;
            assert_int_equal(nu, want_u);
            assert_int_equal(nv, want_v);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(faces_diced_row_by_row_match_the_formula),
        cmocka_unit_test(triangle_element_matches_the_formula),
        cmocka_unit_test(edge_estimate_gives_the_lattice_rates),
        cmocka_unit_test(raster_bounds_equal_corner_projection),
        cmocka_unit_test(view_point_equals_mat4_point),
        cmocka_unit_test(dice_rates_equal_ceilf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
