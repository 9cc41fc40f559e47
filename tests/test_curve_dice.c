/* Curve dicing's fast paths (rows in blocks as arrays, the segment cursor,
 * a polyline piece's bound asked once whether it is wide, a hair ribbon
 * diced packed) against the plain formulas, row by row and segment by
 * segment: the same floats. */
#include "test_common.h"

#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "reyes/patch.h"
#include "util/vecmath.h"

enum { NV = 13, NCURVES = 6 };

typedef struct curve_set {
    coil_vec3 P[NCURVES * NV];
    float width[NCURVES * NV];
    coil_color cs[NCURVES * NV], os[NCURVES * NV];
    coil_vec3 N[NCURVES * NV];
    int nverts[NCURVES], first[NCURVES];
    coil_curves curves;
    coil_attributes attr;
    coil_primitive prim;
} curve_set;

static float next_random(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (float)(*s >> 8) / 16777216.0f;
}

/* Wavy polylines at depth 4 to 6 (a random walk), widths 0.002 to 0.03. */
static void make_curves(curve_set *c, int periodic, int varying, uint32_t seed)
{
    memset(c, 0, sizeof *c);
    for (int k = 0; k < NCURVES; k++) {
        c->nverts[k] = NV;
        c->first[k] = k * NV;
        coil_vec3 q = v3(next_random(&seed) * 2 - 1, next_random(&seed) * 2 - 1, 4 + next_random(&seed));
        for (int i = 0; i < NV; i++) {
            c->P[k * NV + i] = q;
            q = v3_add(q, v3(next_random(&seed) * 0.4f - 0.2f, next_random(&seed) * 0.4f - 0.2f,
                             next_random(&seed) * 0.2f - 0.1f));
            c->width[k * NV + i] = 0.002f + 0.028f * next_random(&seed);
            c->cs[k * NV + i] = rgb(next_random(&seed), next_random(&seed), next_random(&seed));
            c->os[k * NV + i] = rgb(next_random(&seed), next_random(&seed), next_random(&seed));
            c->N[k * NV + i] = v3(next_random(&seed) * 2 - 1, next_random(&seed) * 2 - 1, -1);
        }
    }
    /* linear: one varying value a vertex, periodic or not */
    c->curves = (coil_curves){.ncurves = NCURVES, .periodic = periodic, .vstep = 1, .nverts = c->nverts,
                              .first_vertex = c->first, .first_varying = c->first, .total_verts = NCURVES * NV,
                              .total_varying = NCURVES * NV, .P = c->P, .constant_width = 0.01f};
    if (varying) {
        c->curves.width = c->width;
        c->curves.Cs = c->cs;
        c->curves.Os = c->os;
    }
    c->attr = (coil_attributes){.color = {0.3f, 0.2f, 0.1f}, .opacity = {1, 1, 1}, .shading_rate = 1};
    c->prim = (coil_primitive){.kind = COIL_PRIM_CURVES, .attr = &c->attr, .u.curves = &c->curves};
}

/* The plain formulas, one row at a time. */
static coil_vec3 unit(coil_vec3 a)
{
    float l = sqrtf(a.x * a.x + a.y * a.y + a.z * a.z);
    return l > 0.0f ? v3_scale(a, 1.0f / l) : a;
}

static coil_vec3 direction(const coil_vec3 *P, int n, int k)
{
    return unit(v3_sub(P[(k + 1) % n], P[k % n]));
}

static void check_vec(coil_vec3 a, coil_vec3 b, const char *what, int k)
{
    if (a.x != b.x || a.y != b.y || a.z != b.z)
        fail_msg("%s[%d] = (%.9g %.9g %.9g), plainly (%.9g %.9g %.9g)", what, k, a.x, a.y, a.z, b.x, b.y, b.z);
}

static void check_float(float a, float b, const char *what, int k)
{
    if (a != b) fail_msg("%s[%d] = %.9g, plainly %.9g", what, k, a, b);
}

static void check_grid_is_plain(const coil_patch *p, int nu, int nv, const coil_grid *g)
{
    const coil_curves *c = p->prim->u.curves;
    int n = c->nverts[p->element], segs = coil_curve_segment_count(c, p->element);
    int nvar = c->periodic ? segs : segs + 1;
    const coil_vec3 *P = c->P + c->first_vertex[p->element];
    const int base = c->first_varying[p->element];
    const float dv = (p->v1 - p->v0) / (float)nv, du = 1.0f / (float)nu;
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + dv * (float)j;
        /* the last row belongs to the segment before it */
        float pick = (j == nv ? v - 0.5f * dv : v) * (float)segs;
        int k = (int)floorf(pick);
        k = k < 0 ? 0 : k > segs - 1 ? segs - 1 : k;
        float t = (j == nv ? v * (float)segs : pick) - (float)k;
        coil_vec3 p0 = P[k], p1 = P[(k + 1) % n], chord = v3_sub(p1, p0);
        coil_vec3 ctr = v3_add(v3_scale(chord, t), p0);
        coil_vec3 d = direction(P, n, k);
        coil_vec3 prev = k > 0 || c->periodic ? direction(P, n, (k + segs - 1) % segs) : d;
        coil_vec3 next = k + 1 < segs || c->periodic ? direction(P, n, (k + 1) % segs) : d;
        float len = v3_length(chord);
        coil_vec3 T = v3_lerp(v3_scale(unit(v3_add(prev, d)), len), v3_scale(unit(v3_add(d, next)), len), t);
        coil_vec3 view = p->eye_is_direction ? p->eye : v3_sub(ctr, p->eye);
        coil_vec3 side = unit(v3_cross(T, view));
        int i0 = base + k, i1 = base + (k + 1) % nvar;
        float w0 = c->width ? c->width[i0] : c->constant_width, w1 = c->width ? c->width[i1] : c->constant_width;
        float w = w0 + (w1 - w0) * t;
        coil_vec3 dPdu = v3_scale(side, w), dPdv = v3_scale(T, (float)segs);
        coil_vec3 nrm = v3_cross(dPdu, dPdv);
        if (v3_dot(nrm, view) > 0.0f) nrm = v3_neg(nrm);
        coil_color cs0 = c->Cs ? c->Cs[i0] : p->prim->attr->color, cs1 = c->Cs ? c->Cs[i1] : p->prim->attr->color;
        coil_color os0 = c->Os ? c->Os[i0] : p->prim->attr->opacity, os1 = c->Os ? c->Os[i1] : p->prim->attr->opacity;
        coil_color cs = rgb_add(rgb_scale(cs0, 1.0f - t), rgb_scale(cs1, t));
        coil_color os = rgb_add(rgb_scale(os0, 1.0f - t), rgb_scale(os1, t));
        for (int i = 0; i <= nu; i++) {
            int q = j * (nu + 1) + i;
            float u = du * (float)i;
            check_vec(g->P[q], v3_add(ctr, v3_scale(side, (u - 0.5f) * w)), "P", q);
            check_vec(g->dPdu[q], dPdu, "dPdu", q);
            check_vec(g->dPdv[q], dPdv, "dPdv", q);
            check_vec(g->N[q], nrm, "N", q);
            check_vec(g->Ng[q], nrm, "Ng", q);
            check_vec(v3(g->Cs[q].r, g->Cs[q].g, g->Cs[q].b), v3(cs.r, cs.g, cs.b), "Cs", q);
            check_vec(v3(g->Os[q].r, g->Os[q].g, g->Os[q].b), v3(os.r, os.g, os.b), "Os", q);
            check_float(g->u[q], u, "u", q);
            check_float(g->s[q], u, "s", q);
            check_float(g->v[q], v, "v", q);
            check_float(g->t[q], v, "t", q);
            check_float(g->du[q], du, "du", q);
            check_float(g->dv[q], dv, "dv", q);
        }
    }
}

/* Pieces on and between segment boundaries, one to 150 rows (more than one
 * block of rows), one and three micropolygons across, ribbons facing an
 * eye point and a direction. */
static void dice_equals_plain_rows(void **state)
{
    (void)state;
    static const float ranges[][2] = {{0, 1}, {0, 0.5f}, {0.25f, 0.75f}, {0.1f, 0.37f}, {0.9f, 1}, {0.5f, 0.5625f}};
    static const int rows[] = {1, 12, 24, 63, 64, 65, 150};
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 4 * 151), 1);
    curve_set *c = malloc(sizeof *c);
    assert_non_null(c);
    for (int variant = 0; variant < 4; variant++) {
        make_curves(c, variant & 1, variant & 2, 17u + (uint32_t)variant);
        for (int e = 0; e < 2; e++)
            for (int curve = 0; curve < NCURVES; curve++)
                for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++)
                    for (size_t m = 0; m < sizeof rows / sizeof rows[0]; m++)
                        for (int nu = 1; nu <= 3; nu += 2) {
                            coil_patch p = {.prim = &c->prim, .element = curve, .u1 = 1,
                                            .v0 = ranges[r][0], .v1 = ranges[r][1]};
                            p.eye = e ? v3(0.1f, -0.2f, 1.0f) : v3(0, 0, 0);
                            p.eye_is_direction = e;
                            coil_patch_dice(&p, nu, rows[m], &g);
                            check_grid_is_plain(&p, nu, rows[m], &g);
                        }
    }
    free(c);
    coil_grid_free(&g);
}

/* The grid's per-point arrays: what poison fills and the ribbon test
 * compares (all but I, which the renderer sets after dicing). */
typedef struct grid_array {
    const char *name;
    size_t offset, size;
} grid_array;
#define GRID_ARRAY(field, type) {#field, offsetof(coil_grid, field), sizeof(type)}
static const grid_array grid_arrays[] = {
    GRID_ARRAY(P, coil_vec3),  GRID_ARRAY(N, coil_vec3),  GRID_ARRAY(Ng, coil_vec3), GRID_ARRAY(dPdu, coil_vec3),
    GRID_ARRAY(dPdv, coil_vec3), GRID_ARRAY(u, float),    GRID_ARRAY(s, float),      GRID_ARRAY(v, float),
    GRID_ARRAY(t, float),      GRID_ARRAY(du, float),     GRID_ARRAY(dv, float),     GRID_ARRAY(Cs, coil_color),
    GRID_ARRAY(Os, coil_color), GRID_ARRAY(I, coil_vec3),
};
enum { COMPARED_ARRAYS = sizeof grid_arrays / sizeof grid_arrays[0] - 1 };

static unsigned char *array_of(const coil_grid *g, const grid_array *a)
{
    unsigned char *p;
    memcpy(&p, (const unsigned char *)g + a->offset, sizeof p);
    return p;
}

/* Every array of the grid filled with NaN bits, so that a value the dicer
 * leaves out cannot pass for the one before it. */
static void poison(coil_grid *g)
{
    for (size_t i = 0; i < sizeof grid_arrays / sizeof grid_arrays[0]; i++)
        memset(array_of(g, &grid_arrays[i]), 0xff, (size_t)g->capacity * grid_arrays[i].size);
}

/* The renderer's packing of a full two-column ribbon into its centre line
 * before ribbons were diced packed: row j's inputs from vertex 2j, P the
 * edges' midpoint, u = s = 0.5. */
static void pack_full(coil_grid *g)
{
    for (int j = 0; j <= g->nv; j++) {
        int a = 2 * j, b = 2 * j + 1;
        g->P[j] = v3_scale(v3_add(g->P[a], g->P[b]), 0.5f);
        g->N[j] = g->N[a];
        g->Ng[j] = g->Ng[a];
        g->dPdu[j] = g->dPdu[a];
        g->dPdv[j] = g->dPdv[a];
        g->u[j] = g->s[j] = 0.5f;
        g->v[j] = g->v[a];
        g->t[j] = g->t[a];
        g->du[j] = g->du[a];
        g->dv[j] = g->dv[a];
        g->Cs[j] = g->Cs[a];
        g->Os[j] = g->Os[a];
    }
}

/* What the renderer packs of a ribbon diced packed: P. */
static void pack_ribbon(coil_grid *g)
{
    for (int j = 0; j <= g->nv; j++) g->P[j] = v3_scale(v3_add(g->P[2 * j], g->P[2 * j + 1]), 0.5f);
}

static void check_bits(const void *a, const void *b, size_t size, int n, const char *what)
{
    const unsigned char *x = a, *y = b;
    for (int k = 0; k < n; k++)
        if (memcmp(x + (size_t)k * size, y + (size_t)k * size, size) != 0)
            fail_msg("%s[%d] differs from the full dice's", what, k);
}

/* One ribbon piece both ways: its P columns as diced (the projection's),
 * then every compared array of the centre line after packing. */
static void check_ribbon(const coil_patch *p, int nv, coil_grid *full, coil_grid *packed)
{
    poison(full);
    poison(packed);
    coil_patch_dice(p, 1, nv, full);
    coil_curve_dice_ribbon(p, nv, packed);
    assert_int_equal(packed->nu, 1);
    assert_int_equal(packed->nv, nv);
    assert_int_equal(packed->count, full->count);
    check_bits(packed->P, full->P, sizeof(coil_vec3), full->count, "P");
    pack_full(full);
    pack_ribbon(packed);
    for (int i = 0; i < COMPARED_ARRAYS; i++)
        check_bits(array_of(packed, &grid_arrays[i]), array_of(full, &grid_arrays[i]), grid_arrays[i].size, nv + 1,
                   grid_arrays[i].name);
}

/* The ribbon dicer's grid, packed, against the full dice packed as before,
 * bit for bit: both P columns before packing (the projection's) and every
 * shading input of the centre line (v too, which the blend hider reads).
 * Linear and cubic curves, periodic or not, with and without normals,
 * constant or varying widths and colours, seen from a point and along a
 * direction, over several spans and row counts. */
static void ribbon_dice_equals_full_dice_packed(void **state)
{
    (void)state;
    static const struct { int cubic, basis, vstep, periodic; } kinds[] = {
        {0, 0, 1, 0}, {0, 0, 1, 1}, {1, COIL_BASIS_BEZIER, 3, 0}, {1, COIL_BASIS_BSPLINE, 1, 0},
        {1, COIL_BASIS_BSPLINE, 1, 1}, {1, COIL_BASIS_CATMULL_ROM, 1, 0},
    };
    static const float ranges[][2] = {{0, 1}, {0.25f, 0.75f}, {0.1f, 0.37f}, {0.9f, 1}};
    static const int rows[] = {1, 12, 63, 64, 65, 150};
    coil_grid full, packed;
    assert_int_equal(coil_grid_init(&full, 2 * 151), 1);
    assert_int_equal(coil_grid_init(&packed, 2 * 151), 1);
    curve_set *c = malloc(sizeof *c);
    assert_non_null(c);
    for (size_t kind = 0; kind < sizeof kinds / sizeof kinds[0]; kind++)
        for (int variant = 0; variant < 4; variant++) {
            make_curves(c, kinds[kind].periodic, variant & 1, 41u + 7u * (uint32_t)kind + (uint32_t)variant);
            c->curves.cubic = kinds[kind].cubic;
            c->curves.basis = (coil_curve_basis)kinds[kind].basis;
            c->curves.vstep = kinds[kind].vstep;
            if (variant & 2) c->curves.N = c->N;
            for (int e = 0; e < 2; e++)
                for (int curve = 0; curve < NCURVES; curve += 2)
                    for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++)
                        for (size_t m = 0; m < sizeof rows / sizeof rows[0]; m++) {
                            coil_patch p = {.prim = &c->prim, .element = curve, .u1 = 1,
                                            .v0 = ranges[r][0], .v1 = ranges[r][1]};
                            p.eye = e ? v3(0.1f, -0.2f, 1.0f) : v3(0, 0, 0);
                            p.eye_is_direction = e;
                            check_ribbon(&p, rows[m], &full, &packed);
                        }
        }
    free(c);
    coil_grid_free(&full);
    coil_grid_free(&packed);
}

/* A polyline piece's bound: the union of its segments' end-cut boxes, each
 * grown by its own half-width (none of these is wide for its distance). */
static void polyline_bound_equals_plain_union(void **state)
{
    (void)state;
    static const float ranges[][2] = {{0, 1}, {0, 0.5f}, {0.1f, 0.37f}, {0.9f, 1}, {0.5f, 0.53f}};
    curve_set *c = malloc(sizeof *c);
    assert_non_null(c);
    for (int variant = 0; variant < 4; variant++) {
        make_curves(c, variant & 1, variant & 2, 99u + (uint32_t)variant);
        const coil_curves *cv = &c->curves;
        for (int curve = 0; curve < NCURVES; curve++)
            for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
                coil_patch p = {.prim = &c->prim, .element = curve, .u1 = 1, .v0 = ranges[r][0], .v1 = ranges[r][1]};
                coil_vec3 lo, hi;
                coil_patch_bound(&p, &lo, &hi);
                int segs = coil_curve_segment_count(cv, curve), nvar = cv->periodic ? segs : segs + 1;
                const coil_vec3 *P = cv->P + cv->first_vertex[curve];
                const float *width = cv->width ? cv->width + cv->first_varying[curve] : NULL;
                float t0 = p.v0 * (float)segs, t1 = p.v1 * (float)segs;
                int k0 = (int)floorf(t0), k1 = (int)ceilf(t1) - 1;
                k1 = k1 > segs - 1 ? segs - 1 : k1 < k0 ? k0 : k1;
                coil_vec3 plo = v3(INFINITY, INFINITY, INFINITY), phi = v3(-INFINITY, -INFINITY, -INFINITY);
                for (int k = k0; k <= k1; k++) {
                    float a0 = fmaxf(0.0f, t0 - (float)k), a1 = fminf(1.0f, t1 - (float)k);
                    coil_vec3 a = v3_lerp(P[k], P[(k + 1) % NV], a0), d = v3_lerp(P[k], P[(k + 1) % NV], a1);
                    float w0 = width ? width[k] : cv->constant_width;
                    float w1 = width ? width[(k + 1) % nvar] : cv->constant_width;
                    float rr = 0.5f * fmaxf(fabsf(w0 + (w1 - w0) * a0), fabsf(w0 + (w1 - w0) * a1));
                    plo = v3_min(plo, v3_sub(v3_min(a, d), v3(rr, rr, rr)));
                    phi = v3_max(phi, v3_add(v3_max(a, d), v3(rr, rr, rr)));
                }
                check_vec(lo, plo, "lo", curve);
                check_vec(hi, phi, "hi", curve);
            }
    }
    free(c);
}

/* A ribbon wide for its distance (half-width 0.45 at depth 0.5) is bounded
 * by its own edges, not the cube around its centre line: the box's near
 * side stays in front of the eye, and every diced point is inside it. */
static void wide_near_ribbon_bounded_by_its_edges(void **state)
{
    (void)state;
    curve_set *c = malloc(sizeof *c);
    assert_non_null(c);
    make_curves(c, 0, 0, 5u);
    for (int i = 0; i < NV; i++) c->P[i] = v3(-0.3f + 0.05f * (float)i, 0.02f * (float)(i % 3), 0.5f);
    c->curves.constant_width = 0.9f;
    coil_patch p = {.prim = &c->prim, .element = 0, .u1 = 1, .v0 = 0.2f, .v1 = 0.9f};
    coil_vec3 lo, hi;
    coil_patch_bound(&p, &lo, &hi);
    assert_true(lo.z > 0.25f); /* the cube around the centre line: 0.05 */
    coil_grid g;
    assert_int_equal(coil_grid_init(&g, 2 * 65), 1);
    coil_patch_dice(&p, 1, 64, &g);
    for (int k = 0; k < g.count; k++) {
        coil_vec3 q = g.P[k];
        assert_true(q.x >= lo.x && q.y >= lo.y && q.z >= lo.z && q.x <= hi.x && q.y <= hi.y && q.z <= hi.z);
    }
    coil_grid_free(&g);
    free(c);
}

/* The size estimate's centre line: the polyline's lerp at v0 + (v1 - v0) j / nv. */
static void centre_line_equals_plain_lerp(void **state)
{
    (void)state;
    curve_set *c = malloc(sizeof *c);
    assert_non_null(c);
    make_curves(c, 0, 0, 3u);
    static const int counts[] = {1, 3, 4, 7, 8};
    coil_vec3 out[9];
    for (size_t m = 0; m < sizeof counts / sizeof counts[0]; m++) {
        int nv = counts[m], segs = NV - 1;
        coil_patch p = {.prim = &c->prim, .element = 2, .u1 = 1, .v0 = 0.13f, .v1 = 0.71f};
        coil_curve_centre_positions(&p, nv, out);
        for (int j = 0; j <= nv; j++) {
            float v = p.v0 + (p.v1 - p.v0) * (float)j / (float)nv, t = v * (float)segs;
            int k = (int)floorf(t);
            const coil_vec3 *P = c->P + 2 * NV;
            check_vec(out[j], v3_lerp(P[k], P[k + 1], t - (float)k), "centre", j);
        }
    }
    free(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(dice_equals_plain_rows),
        cmocka_unit_test(ribbon_dice_equals_full_dice_packed),
        cmocka_unit_test(polyline_bound_equals_plain_union),
        cmocka_unit_test(wide_near_ribbon_bounded_by_its_edges),
        cmocka_unit_test(centre_line_equals_plain_lerp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
