/* Bound, split and dice invariants. */
#include "test_common.h"

#include <stdlib.h>
#include <string.h>

#include "reyes/dice.h"

typedef struct check {
    coil_camera cam;
    coil_grid grid;
    int grids, grid_size;
    double area_sum;
    long mps;
    float max_edge;
    int bound_violations;
} check;

static void check_grid(void *user, const coil_patch *p, int nu, int nv, const float raster[4])
{
    (void)raster;
    check *c = user;
    c->grids++;
    assert_true((nu + 1) * (nv + 1) <= c->grid_size);
    coil_patch_dice(p, nu, nv, &c->grid);
    coil_vec3 lo, hi;
    coil_patch_bound(p, &lo, &hi);
    coil_grid *g = &c->grid;
    for (int k = 0; k < g->count; k++) {
        coil_vec3 q = g->P[k];
        float e = 1e-4f * (1.0f + fabsf(q.x) + fabsf(q.y) + fabsf(q.z));
        if (q.x < lo.x - e || q.y < lo.y - e || q.z < lo.z - e || q.x > hi.x + e || q.y > hi.y + e || q.z > hi.z + e)
            c->bound_violations++;
        coil_vec3 r = coil_camera_project(&c->cam, q);
        g->rx[k] = r.x;
        g->ry[k] = r.y;
    }
    for (int j = 0; j < nv; j++)
        for (int i = 0; i < nu; i++) {
            int a = j * (nu + 1) + i, b = a + 1, d = a + nu + 1, e = d + 1;
            float ux = g->rx[b] - g->rx[a], uy = g->ry[b] - g->ry[a];
            float vx = g->rx[d] - g->rx[a], vy = g->ry[d] - g->ry[a];
            float wx = g->rx[e] - g->rx[a], wy = g->ry[e] - g->ry[a];
            /* quad area as two triangles */
            double area = 0.5 * fabs(ux * wy - uy * wx) + 0.5 * fabs(wx * vy - wy * vx);
            c->area_sum += area;
            c->mps++;
            c->max_edge = fmaxf(c->max_edge, fmaxf(hypotf(ux, uy), hypotf(vx, vy)));
        }
}

static void setup_camera(check *c, int perspective)
{
    coil_options opt;
    coil_options_defaults(&opt);
    opt.xres = 320;
    opt.yres = 240;
    opt.projection = perspective ? COIL_PROJECTION_PERSPECTIVE : COIL_PROJECTION_ORTHOGRAPHIC;
    opt.fov = 40;
    coil_context *ctx = coil_context_new();
    assert_int_equal(coil_camera_init(ctx, &c->cam, &opt, opt.crop), COIL_OK);
    coil_context_free(ctx);
    assert_int_equal(coil_grid_init(&c->grid, 4096), 1);
}

static void dice_sphere(float shading_rate, check *c)
{
    memset(c, 0, sizeof *c);
    setup_camera(c, 1);
    coil_attributes attr = {.color = {1, 1, 1}, .opacity = {1, 1, 1}, .shading_rate = shading_rate, .two_sided = 1};
    coil_sphere sphere = {.radius = 1, .zmin = -1, .zmax = 1, .thetamax = 360};
    sphere.to_camera = mat4_translate(0, 0, 5);
    mat4_invert(sphere.to_camera, &sphere.from_camera);
    coil_primitive prim = {.kind = COIL_PRIM_SPHERE, .attr = &attr, .u.sphere = &sphere};
    coil_patch top = {.prim = &prim, .u1 = 1, .v1 = 1};
    coil_dicer d;
    c->grid_size = 256;
    assert_int_equal(coil_dicer_init(&d, &c->cam, c->grid_size), 1);
    d.region[0] = 0;
    d.region[1] = 0;
    d.region[2] = 320;
    d.region[3] = 240;
    assert_int_equal(coil_dice_patch(&d, &top, check_grid, c), 1);
    assert_true(d.splits > 0);
    coil_dicer_free(&d);
    coil_grid_free(&c->grid);
}

static void micropolygons_follow_shading_rate(void **state)
{
    (void)state;
    check c1, c4;
    dice_sphere(1.0f, &c1);
    dice_sphere(4.0f, &c4);
    assert_int_equal(c1.bound_violations, 0);
    double mean1 = c1.area_sum / (double)c1.mps, mean4 = c4.area_sum / (double)c4.mps;
    /* Micropolygons are at most the shading rate in area (dicing rounds up)
     * and not much smaller; the front of the sphere dominates. */
    assert_true(mean1 <= 1.05 && mean1 > 0.2);
    assert_true(mean4 <= 4.2 && mean4 > 0.8);
    assert_true(c1.max_edge < 2.5f);
    assert_true(c4.mps < c1.mps / 2);
    /* The sphere's screen disc is the same however it is diced: total area
     * of the front half ~ pi r^2 in pixels (both halves are diced). */
    assert_near(c1.area_sum / c4.area_sum, 1.0, 0.05);
}

static void triangle_patch_is_the_triangle(void **state)
{
    (void)state;
    coil_vec3 P[3] = {{0, 0, 1}, {1, 0, 1}, {0, 1, 2}};
    int tris[3] = {0, 1, 2};
    coil_mesh mesh = {.nverts = 3, .ntris = 1, .P = P, .tris = tris};
    coil_attributes attr = {.color = {1, 0.5f, 0}, .opacity = {1, 1, 1}, .shading_rate = 1};
    coil_primitive prim = {.kind = COIL_PRIM_MESH, .attr = &attr, .u.mesh = &mesh};
    coil_patch p = {.prim = &prim, .u1 = 1, .v1 = 1};
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 64), 1);
    coil_patch_dice(&p, 2, 2, &g);
    assert_int_equal(g.count, 9);
    /* (u, v) = (0.5, 0.5): (1-v)((1-u)A + uB) + vC = (0.25, 0.5, 1.5) */
    assert_near(g.P[4].x, 0.25, 1e-6);
    assert_near(g.P[4].y, 0.5, 1e-6);
    assert_near(g.P[4].z, 1.5, 1e-6);
    /* the whole top row collapses onto C */
    for (int i = 6; i < 9; i++) assert_near(g.P[i].y, 1.0, 1e-6);
    /* faceted: N is the face normal everywhere, perpendicular to both edges */
    assert_near(v3_dot(g.N[0], v3(1, 0, 0)), 0, 1e-6);
    assert_near(v3_dot(g.N[0], v3(0, 1, 1)), 0, 1e-6);
    assert_near(g.Cs[3].g, 0.5, 0);
    coil_vec3 lo, hi;
    coil_patch_bound(&p, &lo, &hi);
    assert_near(lo.z, 1, 0);
    assert_near(hi.z, 2, 0);
    coil_grid_free(&g);
}

static void curve_ribbon_width_and_tangent(void **state)
{
    (void)state;
    /* A linear curve across the view at depth 10, width 0.2. */
    coil_vec3 P[2] = {{-1, 0, 10}, {1, 0, 10}};
    int nverts[1] = {2}, first[1] = {0};
    coil_curves curves = {.ncurves = 1, .nverts = nverts, .first_vertex = first, .first_varying = first,
                          .total_verts = 2, .total_varying = 2, .P = P, .constant_width = 0.2f, .vstep = 1};
    coil_attributes attr = {.color = {1, 1, 1}, .opacity = {1, 1, 1}, .shading_rate = 1};
    coil_primitive prim = {.kind = COIL_PRIM_CURVES, .attr = &attr, .u.curves = &curves};
    assert_int_equal(coil_curve_segment_count(&curves, 0), 1);
    coil_patch p = {.prim = &prim, .u1 = 1, .v1 = 1};
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 64), 1);
    coil_patch_dice(&p, 1, 4, &g);
    for (int j = 0; j <= 4; j++) {
        coil_vec3 a = g.P[j * 2], b = g.P[j * 2 + 1];
        assert_near(v3_length(v3_sub(b, a)), 0.2, 1e-5);
        assert_near(v3_normalize(g.dPdv[j * 2]).x, 1.0, 1e-6);
        /* the normal faces the eye */
        assert_true(v3_dot(g.N[j * 2], g.P[j * 2]) < 0);
    }
    coil_vec3 lo, hi;
    coil_patch_bound(&p, &lo, &hi);
    assert_true(lo.x <= -1.0f && hi.x >= 1.0f && lo.y <= -0.1f && hi.y >= 0.1f);
    coil_grid_free(&g);
}

static void cubic_bezier_passes_end_points(void **state)
{
    (void)state;
    coil_vec3 P[4] = {{0, 0, 5}, {1, 2, 5}, {2, 2, 5}, {3, 0, 5}};
    int nverts[1] = {4}, first[1] = {0};
    coil_curves curves = {.ncurves = 1, .cubic = 1, .basis = COIL_BASIS_BEZIER, .vstep = 3, .nverts = nverts,
                          .first_vertex = first, .first_varying = first, .total_verts = 4, .total_varying = 2,
                          .P = P, .constant_width = 0.01f};
    coil_attributes attr = {.color = {1, 1, 1}, .opacity = {1, 1, 1}, .shading_rate = 1};
    coil_primitive prim = {.kind = COIL_PRIM_CURVES, .attr = &attr, .u.curves = &curves};
    coil_patch p = {.prim = &prim, .u1 = 1, .v1 = 1};
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 64), 1);
    coil_patch_dice(&p, 1, 2, &g);
    /* midpoint of this Bezier: (0 + 3*1 + 3*2 + 3)/8 = 1.5, (0 + 6 + 6 + 0)/8 = 1.5 */
    coil_vec3 mid = v3_scale(v3_add(g.P[2], g.P[3]), 0.5f);
    assert_near(mid.x, 1.5, 1e-5);
    assert_near(mid.y, 1.5, 1e-5);
    coil_vec3 end = v3_scale(v3_add(g.P[4], g.P[5]), 0.5f);
    assert_near(end.x, 3, 1e-5);
    /* sub-range bound contains the sub-curve */
    p.v0 = 0.25f;
    p.v1 = 0.5f;
    coil_vec3 lo, hi;
    coil_patch_bound(&p, &lo, &hi);
    coil_patch_dice(&p, 1, 8, &g);
    for (int k = 0; k < g.count; k++) {
        assert_true(g.P[k].x >= lo.x - 1e-5f && g.P[k].x <= hi.x + 1e-5f);
        assert_true(g.P[k].y >= lo.y - 1e-5f && g.P[k].y <= hi.y + 1e-5f);
    }
    coil_grid_free(&g);
}

static void dice_rates_round_up(void **state)
{
    (void)state;
    int nu, nv;
    coil_dice_rates(10.0f, 3.2f, 1.0f, &nu, &nv);
    assert_int_equal(nu, 10);
    assert_int_equal(nv, 4);
    coil_dice_rates(10.0f, 0.1f, 4.0f, &nu, &nv);
    assert_int_equal(nu, 5);
    assert_int_equal(nv, 1);
}

static void boxes_behind_the_eye_are_culled(void **state)
{
    (void)state;
    check c;
    memset(&c, 0, sizeof c);
    setup_camera(&c, 1);
    float r[4];
    int straddles;
    assert_int_equal(coil_raster_bound(&c.cam, v3(-1, -1, -5), v3(1, 1, -1), r, &straddles), 0);
    assert_int_equal(coil_raster_bound(&c.cam, v3(-1, -1, -1), v3(1, 1, 1), r, &straddles), 1);
    assert_int_equal(straddles, 1);
    assert_int_equal(coil_raster_bound(&c.cam, v3(-1, -1, 4), v3(1, 1, 6), r, &straddles), 1);
    assert_int_equal(straddles, 0);
    /* centred on the screen */
    assert_near(0.5f * (r[0] + r[2]), 160, 1e-3);
    assert_near(0.5f * (r[1] + r[3]), 120, 1e-3);
    coil_grid_free(&c.grid);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(micropolygons_follow_shading_rate),
        cmocka_unit_test(triangle_patch_is_the_triangle),
        cmocka_unit_test(curve_ribbon_width_and_tangent),
        cmocka_unit_test(cubic_bezier_passes_end_points),
        cmocka_unit_test(dice_rates_round_up),
        cmocka_unit_test(boxes_behind_the_eye_are_culled),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
