/* The shading library and the standard shaders, against values worked out
 * by hand from the RenderMan definitions (RI Spec 3.2, Appendix A). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/context.h"
#include "shade/shading.h"

#define MAX_POINTS 8
#define MAX_LIGHTS 8
#define TOL 1e-5

#include "shader_fixture.h"


/* Points the grid's P and I at the same spot, as a perspective camera sees it. */
static void set_point(test_grid *g, int p, coil_vec3 P)
{
    g->P[p] = P;
    g->I[p] = P;
}

static void set_normal(test_grid *g, int p, coil_vec3 N)
{
    g->N[p] = N;
    g->Ng[p] = N;
}

static void shade(fixture *f, const char *surface, const coil_param *params, int nparams,
                  test_grid *g)
{
    coil_param_list list = {params, nparams};
    const coil_surface_instance *inst = NULL;
    coil_status st = coil_surface_instantiate(f->ctx, &f->scene->arena, surface, &list, &inst);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(f->ctx));
    inst->desc->shade(inst->data, &g->grid, &f->env);
}

static void assert_color(coil_color c, double r, double g, double b)
{
    assert_float_equal(c.r, r, TOL);
    assert_float_equal(c.g, g, TOL);
    assert_float_equal(c.b, b, TOL);
}

static void assert_vec(coil_vec3 v, double x, double y, double z)
{
    assert_float_equal(v.x, x, TOL);
    assert_float_equal(v.y, y, TOL);
    assert_float_equal(v.z, z, TOL);
}

static const double SIN60 = 0.86602540378443865;
static const double COS60 = 0.5;

/* ---- lights ----------------------------------------------------------- */

/* A distant light 60 degrees off the grids' normal (0 0 -1), towards -x:
 * L = from - to = (sin60, 0, -cos60). */
static void add_light_60_degrees(fixture *f)
{
    const float to[3] = {(float)-SIN60, 0.0f, (float)COS60};
    coil_param lp[] = {typed_param("to", COIL_PARAM_POINT, to, 3)};
    add_light(f, "distantlight", lp, 1, NULL);
}

/* A distant light 60 degrees off the normal: diffuse = cos 60 = 0.5. */
static void test_matte_distantlight_60_degrees(void **state)
{
    fixture *f = *state;
    /* L = from - to points towards the light: (sin60, 0, -cos60). */
    add_light_60_degrees(f);

    test_grid g;
    grid_init(&g, 4);
    g.Os[1] = rgb(0.5f, 0.5f, 0.5f);
    set_normal(&g, 2, v3(0.0f, 0.0f, 1.0f));  /* back-facing: faceforward flips it */
    set_normal(&g, 3, v3(-1.0f, 0.0f, 0.0f)); /* turned away from the light */
    shade(f, "matte", NULL, 0, &g);

    assert_color(g.Ci[0], 0.5, 0.25, 0.125);
    assert_color(g.Ci[1], 0.25, 0.125, 0.0625); /* Os * Cs * 0.5 */
    assert_color(g.Ci[2], 0.5, 0.25, 0.125);
    assert_color(g.Ci[3], 0.0, 0.0, 0.0);
    assert_color(g.Oi[0], 1.0, 1.0, 1.0);
    assert_color(g.Oi[1], 0.5, 0.5, 0.5);
}

/* from/to are points in shader space: rotated and translated into camera
 * space, the translation cancels out of the direction. */
static void test_distantlight_shader_to_camera(void **state)
{
    fixture *f = *state;
    /* Rows: x -> -z, y -> y, z -> x, then translate by (3, 4, 5). */
    coil_mat4 m = {{{0, 0, -1, 0}, {0, 1, 0, 0}, {1, 0, 0, 0}, {3, 4, 5, 1}}};
    const float intensity = 3.0f;
    const float lightcolor[3] = {1.0f, 0.5f, 0.0f};
    coil_param lp[] = {float_param("intensity", &intensity, 1),
                       typed_param("lightcolor", COIL_PARAM_COLOR, lightcolor, 3)};
    int i = add_light(f, "distantlight", lp, 2, &m);

    test_grid g;
    grid_init(&g, 2);
    set_point(&g, 1, v3(10.0f, -3.0f, 2.0f));
    const coil_vec3 *L;
    const coil_color *Cl;
    unsigned flags = coil_light_eval(&f->env, i, &g.grid, &L, &Cl);
    assert_int_equal(flags, 0);
    /* to - from = (0,0,1) in shader space -> (1,0,0); L = -(1,0,0). */
    for (int p = 0; p < 2; p++) {
        assert_vec(L[p], -1.0, 0.0, 0.0);
        assert_color(Cl[p], 3.0, 1.5, 0.0);
    }
}

/* Inverse square falloff from a light placed at z = 3 by its transform. */
static void test_pointlight_inverse_square(void **state)
{
    fixture *f = *state;
    coil_mat4 m = mat4_translate(0.0f, 0.0f, 3.0f);
    const float intensity = 8.0f;
    coil_param lp[] = {float_param("intensity", &intensity, 1)};
    int i = add_light(f, "pointlight", lp, 1, &m);

    test_grid g;
    grid_init(&g, 4);
    set_point(&g, 0, v3(0.0f, 0.0f, 5.0f));  /* distance 2 */
    set_point(&g, 1, v3(0.0f, 0.0f, 7.0f));  /* distance 4 */
    set_point(&g, 2, v3(3.0f, 0.0f, 7.0f));  /* distance 5, L = (-3,0,-4)/5 */
    set_point(&g, 3, v3(0.0f, 0.0f, 3.0f));  /* at the light itself */
    const coil_vec3 *L;
    const coil_color *Cl;
    coil_light_eval(&f->env, i, &g.grid, &L, &Cl);
    assert_vec(L[0], 0.0, 0.0, -1.0);
    assert_color(Cl[0], 2.0, 2.0, 2.0);     /* 8 / 4 */
    assert_color(Cl[1], 0.5, 0.5, 0.5);     /* 8 / 16 */
    assert_vec(L[2], -0.6, 0.0, -0.8);
    assert_color(Cl[2], 0.32, 0.32, 0.32);  /* 8 / 25 */
    assert_vec(L[3], 0.0, 0.0, 0.0);        /* no direction, no light, no NaN */
    assert_color(Cl[3], 0.0, 0.0, 0.0);

    shade(f, "matte", NULL, 0, &g);
    assert_color(g.Ci[0], 2.0, 1.0, 0.5);
    assert_color(g.Ci[2], 0.32 * 0.8, 0.16 * 0.8, 0.08 * 0.8); /* N . L = 0.8 */
}

/* A point 2 away from the spotlight, `degrees` off its axis (+z). */
static coil_vec3 spot_point(double degrees)
{
    double a = degrees * 3.14159265358979323846 / 180.0;
    return v3((float)(2.0 * sin(a)), 0.0f, (float)(2.0 * cos(a)));
}

static void test_spotlight_cone_and_penumbra(void **state)
{
    fixture *f = *state;
    int i = add_light(f, "spotlight", NULL, 0, NULL); /* cone 30, delta 5, beam 2 */

    test_grid g;
    grid_init(&g, 6);
    set_point(&g, 0, spot_point(0.0));
    set_point(&g, 1, spot_point(20.0));
    set_point(&g, 2, spot_point(27.5));
    set_point(&g, 3, spot_point(40.0));
    set_point(&g, 4, v3(0.0f, 0.0f, -2.0f)); /* behind the light */
    set_point(&g, 5, v3(0.0f, 0.0f, 0.0f));  /* at the light */
    const coil_vec3 *L;
    const coil_color *Cl;
    coil_light_eval(&f->env, i, &g.grid, &L, &Cl);

    /* On the axis: cos^2 / d^2 = 1/4. */
    assert_color(Cl[0], 0.25, 0.25, 0.25);
    assert_vec(L[0], 0.0, 0.0, -1.0);
    /* Inside the full-strength cone (20 < 25 degrees): cos^2(20) / 4. */
    assert_float_equal(Cl[1].r, 0.22075555538987227, TOL);
    /* Penumbra, 27.5 degrees: t = (cos 27.5 - cos 30) / (cos 25 - cos 30)
     * = 0.520958, smoothstep = t^2 (3 - 2t) = 0.531419,
     * Cl = cos^2(27.5) / 4 * 0.531419 = 0.104528. */
    assert_float_equal(Cl[2].r, 0.10452846809376305, TOL);
    assert_float_equal(Cl[2].g, 0.10452846809376305, TOL);
    assert_vec(L[2], -sin(27.5 * 3.14159265358979323846 / 180.0), 0.0,
               -cos(27.5 * 3.14159265358979323846 / 180.0));
    /* Outside the cone and behind the light: nothing. */
    assert_color(Cl[3], 0.0, 0.0, 0.0);
    assert_color(Cl[4], 0.0, 0.0, 0.0);
    assert_color(Cl[5], 0.0, 0.0, 0.0);
}

/* A spotlight aimed by from/to, narrower cone without penumbra. */
static void test_spotlight_from_to_hard_edge(void **state)
{
    fixture *f = *state;
    const float from[3] = {0.0f, 10.0f, 5.0f}, to[3] = {0.0f, 0.0f, 5.0f};
    const float cone = (float)(10.0 * 3.14159265358979323846 / 180.0), delta = 0.0f, beam = 1.0f;
    const float intensity = 100.0f;
    coil_param lp[] = {typed_param("from", COIL_PARAM_POINT, from, 3),
                       typed_param("to", COIL_PARAM_POINT, to, 3),
                       float_param("coneangle", &cone, 1),
                       float_param("conedeltaangle", &delta, 1),
                       float_param("beamdistribution", &beam, 1),
                       float_param("intensity", &intensity, 1)};
    int i = add_light(f, "spotlight", lp, 6, NULL);

    test_grid g;
    grid_init(&g, 3);
    set_point(&g, 0, v3(0.0f, 0.0f, 5.0f)); /* straight below: 100 / 100 */
    set_point(&g, 1, v3(1.0f, 0.0f, 5.0f)); /* 5.7 degrees: cos / d^2 = (10/sqrt 101) / 101 * 100 */
    set_point(&g, 2, v3(2.0f, 0.0f, 5.0f)); /* 11.3 degrees: outside */
    const coil_vec3 *L;
    const coil_color *Cl;
    coil_light_eval(&f->env, i, &g.grid, &L, &Cl);
    assert_color(Cl[0], 1.0, 1.0, 1.0);
    assert_vec(L[0], 0.0, 1.0, 0.0);
    assert_float_equal(Cl[1].r, 100.0 * (10.0 / sqrt(101.0)) / 101.0, TOL);
    assert_color(Cl[2], 0.0, 0.0, 0.0);
}

/* __nondiffuse / __nonspecular keep a light out of diffuse() / specular(). */
static void test_nondiffuse_nonspecular_flags(void **state)
{
    fixture *f = *state;
    const float one = 1.0f, two = 2.0f;
    coil_param a[] = {float_param("__nondiffuse", &one, 1)};
    coil_param b[] = {float_param("__nonspecular", &one, 1), float_param("intensity", &two, 1)};
    int ia = add_light(f, "distantlight", a, 1, NULL); /* L = (0,0,-1): at the camera */
    int ib = add_light(f, "distantlight", b, 2, NULL);
    assert_int_equal(coil_light_flags(&f->env, ia), COIL_LIGHT_NONDIFFUSE);
    assert_int_equal(coil_light_flags(&f->env, ib), COIL_LIGHT_NONSPECULAR);

    test_grid g;
    grid_init(&g, 2);
    coil_vec3 Nf[MAX_POINTS], V[MAX_POINTS];
    coil_color diffuse[MAX_POINTS], specular[MAX_POINTS];
    coil_shading_normals(&g.grid, Nf, V);
    coil_diffuse(&f->env, &g.grid, Nf, diffuse);
    coil_specular(&f->env, &g.grid, Nf, V, 0.1f, specular);
    assert_color(diffuse[0], 2.0, 2.0, 2.0);  /* light b only */
    assert_color(specular[0], 1.0, 1.0, 1.0); /* light a only: N . H = 1 */

    /* plastic: Cs * Kd * 2 + Ks * 1. */
    shade(f, "plastic", NULL, 0, &g);
    assert_color(g.Ci[1], 1.0 * 0.5 * 2 + 0.5, 0.5 * 0.5 * 2 + 0.5, 0.25 * 0.5 * 2 + 0.5);
}

/* Two ordinary lights add up. */
static void test_diffuse_sums_lights(void **state)
{
    fixture *f = *state;
    const float half = 0.5f;
    const float to[3] = {(float)-SIN60, 0.0f, (float)COS60};
    coil_param a[] = {float_param("intensity", &half, 1)};
    coil_param b[] = {typed_param("to", COIL_PARAM_POINT, to, 3)};
    add_light(f, "distantlight", a, 1, NULL); /* 0.5 * cos 0 */
    add_light(f, "distantlight", b, 1, NULL); /* 1 * cos 60 */
    test_grid g;
    grid_init(&g, 1);
    coil_vec3 Nf[MAX_POINTS];
    coil_color diffuse[MAX_POINTS];
    coil_shading_normals(&g.grid, Nf, NULL);
    coil_diffuse(&f->env, &g.grid, Nf, diffuse);
    assert_color(diffuse[0], 1.0, 1.0, 1.0);
}

static void test_ambientlight(void **state)
{
    fixture *f = *state;
    const float half = 0.5f;
    const float color[3] = {1.0f, 0.5f, 0.0f};
    coil_param lp[] = {float_param("intensity", &half, 1),
                       typed_param("lightcolor", COIL_PARAM_COLOR, color, 3)};
    int ia = add_light(f, "ambientlight", lp, 2, NULL);
    add_light(f, "distantlight", NULL, 0, NULL);
    assert_int_equal(coil_light_flags(&f->env, ia), COIL_LIGHT_AMBIENT);

    test_grid g;
    grid_init(&g, 2);
    const coil_vec3 *L;
    const coil_color *Cl;
    coil_light_eval(&f->env, ia, &g.grid, &L, &Cl);
    assert_vec(L[0], 0.0, 0.0, 0.0);
    assert_color(Cl[0], 0.5, 0.25, 0.0);

    coil_vec3 Nf[MAX_POINTS];
    coil_color ambient[MAX_POINTS], diffuse[MAX_POINTS];
    coil_shading_normals(&g.grid, Nf, NULL);
    coil_ambient(&f->env, &g.grid, ambient);
    coil_diffuse(&f->env, &g.grid, Nf, diffuse);
    assert_color(ambient[1], 0.5, 0.25, 0.0);  /* the distant light is not ambient */
    assert_color(diffuse[1], 1.0, 1.0, 1.0);   /* the ambient light is not diffuse */

    /* matte with Ka 2, Kd 0: Cs * 2 * ambient. */
    const float two = 2.0f, zero = 0.0f;
    coil_param sp[] = {float_param("Ka", &two, 1), float_param("Kd", &zero, 1)};
    shade(f, "matte", sp, 2, &g);
    assert_color(g.Ci[0], 1.0, 0.25, 0.0);
}

/* ---- surfaces --------------------------------------------------------- */

/* At the mirror direction N . H = 1: Ci = Cs * Kd * diffuse + Ks * specularcolor * Cl. */
static void test_plastic_highlight(void **state)
{
    fixture *f = *state;
    add_light(f, "distantlight", NULL, 0, NULL); /* shines along +z from the camera */
    test_grid g;
    grid_init(&g, 2);
    g.Os[1] = rgb(0.5f, 0.5f, 0.5f);
    shade(f, "plastic", NULL, 0, &g);
    assert_color(g.Ci[0], 0.5 + 0.5, 0.25 + 0.5, 0.125 + 0.5);
    assert_color(g.Ci[1], 0.5, 0.375, 0.3125);
    assert_color(g.Oi[1], 0.5, 0.5, 0.5);
}

/* Light 60 degrees off the normal, eye on the normal: H is 30 degrees off,
 * so specular = cos(30)^(8/roughness), the PRMan-compatible lobe (BMRT,
 * Aqsis); RISpec's printed 1/roughness would give 0.2373 here. */
static void test_plastic_off_mirror(void **state)
{
    fixture *f = *state;
    add_light_60_degrees(f);
    test_grid g;
    grid_init(&g, 1);
    shade(f, "plastic", NULL, 0, &g);
    /* roughness .1: cos(30)^80 = 0.75^40; diffuse 0.5. */
    double spec = pow(0.75, 40.0) * 0.5;
    assert_color(g.Ci[0], 0.25 + spec, 0.125 + spec, 0.0625 + spec);

    /* roughness .5, red highlight: cos(30)^16 = 0.75^8, Ks .5. */
    const float rough = 0.5f, red[3] = {1.0f, 0.0f, 0.0f};
    coil_param sp[] = {float_param("roughness", &rough, 1),
                       typed_param("specularcolor", COIL_PARAM_COLOR, red, 3)};
    shade(f, "plastic", sp, 2, &g);
    assert_color(g.Ci[0], 0.25 + pow(0.75, 8.0) * 0.5, 0.125, 0.0625);
}

/* phong() and specularbrdf() with the light 60 degrees off the normal and
 * the eye on it: R = N, so phong = cos(60)^size; specularbrdf's H is 30
 * degrees off: cos(30)^(8/roughness). */
static void test_phong_and_specularbrdf(void **state)
{
    fixture *f = *state;
    add_light_60_degrees(f);
    test_grid g;
    grid_init(&g, 1);
    coil_vec3 Nf[MAX_POINTS], V[MAX_POINTS];
    coil_color phong[MAX_POINTS];
    coil_shading_normals(&g.grid, Nf, V);
    coil_phong(&f->env, &g.grid, Nf, V, 4.0f, phong);
    assert_color(phong[0], 0.0625, 0.0625, 0.0625);
    coil_vec3 L = {(float)SIN60, 0.0f, (float)-COS60}; /* towards the light */
    assert_float_equal(coil_specularbrdf(L, Nf[0], V[0], 0.5f), pow(0.75, 8.0), 1e-5);
    assert_float_equal(coil_specularbrdf(L, Nf[0], V[0], 0.0f), 0.0, 0.0);
}

/* faceforward(normalize(N), I) with Ng as the reference; V = -normalize(I). */
static void test_shading_normals_faceforward(void **state)
{
    (void)state;
    test_grid g;
    grid_init(&g, 4);
    g.N[0] = v3(0.0f, 0.0f, 2.0f);   /* seen from behind: flipped */
    g.Ng[0] = v3(0.0f, 0.0f, 1.0f);
    g.N[1] = v3(0.0f, 0.0f, -3.0f);  /* front: kept */
    g.Ng[1] = v3(0.0f, 0.0f, -1.0f);
    g.N[2] = v3(0.0f, 0.0f, -1.0f);  /* Ng, not N, decides: flipped */
    g.Ng[2] = v3(0.0f, 0.0f, 1.0f);
    set_point(&g, 3, v3(3.0f, 0.0f, 4.0f));
    g.N[3] = v3(1.0f, 0.0f, 0.0f);   /* I . Ng = 3 > 0: flipped */
    g.Ng[3] = v3(1.0f, 0.0f, 0.0f);
    coil_vec3 Nf[MAX_POINTS], V[MAX_POINTS];
    coil_shading_normals(&g.grid, Nf, V);
    assert_vec(Nf[0], 0.0, 0.0, -1.0);
    assert_vec(Nf[1], 0.0, 0.0, -1.0);
    assert_vec(Nf[2], 0.0, 0.0, 1.0);
    assert_vec(Nf[3], -1.0, 0.0, 0.0);
    assert_vec(V[0], 0.0, 0.0, -1.0);
    assert_vec(V[3], -0.6, 0.0, -0.8);
}

static void test_constant(void **state)
{
    fixture *f = *state;
    add_light(f, "distantlight", NULL, 0, NULL); /* ignored */
    test_grid g;
    grid_init(&g, 2);
    g.Os[1] = rgb(0.5f, 0.5f, 1.0f);
    shade(f, "constant", NULL, 0, &g);
    assert_color(g.Ci[0], 1.0, 0.5, 0.25);
    assert_color(g.Ci[1], 0.5, 0.25, 0.25);
    assert_color(g.Oi[1], 0.5, 0.5, 1.0);
}

/* Ci = Os * Cs * (Ka + Kd * |normalize(I) . normalize(N)|), Kd .8, Ka .2. */
static void test_defaultsurface(void **state)
{
    fixture *f = *state;
    test_grid g;
    grid_init(&g, 4);
    g.N[1] = v3((float)(3 * SIN60), 0.0f, (float)(-3 * COS60)); /* 60 degrees, length 3 */
    g.N[2] = v3(0.0f, 0.0f, 1.0f);                              /* back: abs() */
    g.Os[3] = rgb(0.5f, 0.5f, 0.5f);
    shade(f, "defaultsurface", NULL, 0, &g);
    assert_color(g.Ci[0], 1.0, 0.5, 0.25); /* Cs * (0.8 + 0.2) */
    assert_color(g.Ci[1], 0.6, 0.3, 0.15); /* Cs * (0.8 * 0.5 + 0.2) */
    assert_color(g.Ci[2], 1.0, 0.5, 0.25);
    assert_color(g.Ci[3], 0.5, 0.25, 0.125);
    assert_color(g.Oi[3], 0.5, 0.5, 0.5);
}

static void test_null_is_black_and_keeps_opacity(void **state)
{
    fixture *f = *state;
    test_grid g;
    grid_init(&g, 3);
    shade(f, "null", NULL, 0, &g);
    for (int p = 0; p < 3; p++) {
        assert_color(g.Ci[p], 0.0, 0.0, 0.0);
        assert_color(g.Oi[p], g.Os[p].r, g.Os[p].g, g.Os[p].b);
    }
    assert_float_equal(g.Ci[3].r, -7.0, 0.0); /* nothing past the grid */
}

/* ---- binding ---------------------------------------------------------- */

static coil_status bind_surface(fixture *f, const char *name, const coil_param *params, int n)
{
    coil_param_list list = {params, n};
    const coil_surface_instance *inst = NULL;
    return coil_surface_instantiate(f->ctx, &f->scene->arena, name, &list, &inst);
}

static coil_status bind_light(fixture *f, const char *name, const coil_param *params, int n)
{
    coil_param_list list = {params, n};
    coil_mat4 identity = mat4_identity();
    coil_light light;
    return coil_light_instantiate(f->ctx, &f->scene->arena, name, &list, &identity, &light);
}

static void assert_error_contains(fixture *f, const char *text)
{
    const char *message = coil_context_error(f->ctx);
    if (!strstr(message, text)) fail_msg("error \"%s\" lacks \"%s\"", message, text);
}

static void test_bind_errors(void **state)
{
    fixture *f = *state;
    const float negative = -1.0f, zero = 0.0f, nan = NAN, two[2] = {1.0f, 2.0f};
    const char *words[] = {"shiny"};
    coil_param string_kd = {"Kd", COIL_PARAM_STRING, COIL_CLASS_UNIFORM, 1, NULL, words};
    coil_param string_intensity = {"intensity", COIL_PARAM_STRING, COIL_CLASS_UNIFORM, 1, NULL, words};

    const float *bad_roughness[] = {&negative, &zero, &nan};
    for (int k = 0; k < 3; k++) {
        coil_param p = float_param("roughness", bad_roughness[k], 1);
        assert_int_equal(bind_surface(f, "plastic", &p, 1), COIL_ERROR_INPUT);
        assert_error_contains(f, "roughness must be positive");
        assert_error_contains(f, "plastic");
    }

    assert_int_equal(bind_surface(f, "matte", &string_kd, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"Kd\"");
    assert_error_contains(f, "must be a float, not a string");

    coil_param nan_ka = float_param("Ka", &nan, 1);
    assert_int_equal(bind_surface(f, "matte", &nan_ka, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"Ka\" must be a finite number");

    coil_param short_color = typed_param("specularcolor", COIL_PARAM_COLOR, two, 2);
    assert_int_equal(bind_surface(f, "plastic", &short_color, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"specularcolor\" needs 3 values, not 2");

    assert_int_equal(bind_light(f, "pointlight", &string_intensity, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "light shader \"pointlight\": parameter \"intensity\"");

    coil_param short_from = float_param("from", two, 2);
    assert_int_equal(bind_light(f, "spotlight", &short_from, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"from\"");

    const float same[3] = {0.0f, 0.0f, 1.0f};
    coil_param from = typed_param("from", COIL_PARAM_POINT, same, 3);
    assert_int_equal(bind_light(f, "distantlight", &from, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "distinct");
    assert_int_equal(bind_light(f, "spotlight", &from, 1), COIL_ERROR_INPUT);

    assert_int_equal(bind_surface(f, "no_such_shader", NULL, 0), COIL_ERROR_INPUT);
    assert_error_contains(f, "unknown surface shader \"no_such_shader\"");

    /* Accepted: an integer for a float, one float for a grey colour,
     * unknown parameters (ignored, as RenderMan does). */
    const float one = 1.0f;
    coil_param fine[] = {typed_param("Kd", COIL_PARAM_INTEGER, &one, 1),
                         float_param("specularcolor", &one, 1), float_param("whatever", &one, 1)};
    assert_int_equal(bind_surface(f, "plastic", fine, 3), COIL_OK);
}

/* ---- registration ----------------------------------------------------- */

typedef struct flat_params {
    float gain;
} flat_params;

static coil_status flat_bind(void *instance, const coil_param_list *params, char *err,
                             size_t errlen)
{
    flat_params *m = instance;
    m->gain = coil_param_float(params, "gain", 1.0f);
    if (m->gain < 0.0f) {
        snprintf(err, errlen, "gain must not be negative");
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

static void flat_shade(const void *instance, const coil_shading_grid *grid,
                       const coil_shading_env *env)
{
    const flat_params *m = instance;
    (void)env;
    for (int p = 0; p < grid->count; p++) {
        grid->Ci[p] = rgb(m->gain, 0.0f, 0.0f);
        grid->Oi[p] = rgb(1.0f, 1.0f, 1.0f);
    }
}

/* A light at the eye: L = -P, unit intensity times `gain`. */
typedef struct headlight_params {
    float gain;
} headlight_params;

static coil_status headlight_bind(void *instance, const coil_param_list *params,
                                  const float shader_to_camera[4][4], unsigned *flags,
                                  char *err, size_t errlen)
{
    headlight_params *light = instance;
    (void)shader_to_camera;
    (void)err;
    (void)errlen;
    *flags = 0;
    light->gain = coil_param_float(params, "gain", 0.5f);
    return COIL_OK;
}

static void headlight_illuminate(const void *instance, int count, const coil_vec3 *P,
                                 coil_vec3 *L, coil_color *Cl)
{
    const headlight_params *light = instance;
    for (int p = 0; p < count; p++) {
        L[p] = v3_neg(P[p]);
        Cl[p] = rgb(light->gain, light->gain, light->gain);
    }
}

static void test_register_user_shader(void **state)
{
    fixture *f = *state;
    static const coil_surface_shader_desc flat = {"flat", sizeof(flat_params), flat_bind, flat_shade, NULL, NULL};
    static const coil_surface_shader_desc flat2 = {"flat", 0, NULL, flat_shade, NULL, NULL};
    assert_null(coil_find_surface_shader(f->ctx, "flat"));
    assert_int_equal(coil_register_surface_shader(f->ctx, &flat), COIL_OK);
    assert_ptr_equal(coil_find_surface_shader(f->ctx, "flat"), &flat);

    const float gain = 3.0f, bad = -1.0f;
    coil_param p = float_param("gain", &gain, 1);
    test_grid g;
    grid_init(&g, 2);
    shade(f, "flat", &p, 1, &g);
    assert_color(g.Ci[1], 3.0, 0.0, 0.0);
    coil_param q = float_param("gain", &bad, 1);
    assert_int_equal(bind_surface(f, "flat", &q, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "surface shader \"flat\": gain must not be negative");

    /* A later registration of the same name replaces the earlier one. */
    assert_int_equal(coil_register_surface_shader(f->ctx, &flat2), COIL_OK);
    assert_ptr_equal(coil_find_surface_shader(f->ctx, "flat"), &flat2);

    static const coil_surface_shader_desc nameless = {NULL, 0, NULL, flat_shade, NULL, NULL};
    assert_int_equal(coil_register_surface_shader(f->ctx, &nameless), COIL_ERROR_INPUT);

    /* A user light through the public API, found by name and used. */
    static const coil_light_shader_desc headlight = {"headlight", sizeof(headlight_params),
                                                     headlight_bind, headlight_illuminate};
    assert_int_equal(coil_register_light_shader(f->ctx, &headlight), COIL_OK);
    assert_ptr_equal(coil_find_light_shader(f->ctx, "headlight"), &headlight);
    const float one = 1.0f;
    coil_param lp[] = {float_param("__nonspecular", &one, 1)};
    int i = add_light(f, "headlight", lp, 1, NULL);
    assert_int_equal(coil_light_flags(&f->env, i), COIL_LIGHT_NONSPECULAR);
    grid_init(&g, 2);
    set_point(&g, 1, v3(0.0f, 3.0f, 4.0f));
    set_normal(&g, 1, v3(0.0f, 0.0f, -1.0f));
    shade(f, "matte", NULL, 0, &g);
    assert_color(g.Ci[0], 0.5, 0.25, 0.125);        /* 0.5 * Cs * cos 0 */
    assert_color(g.Ci[1], 0.4, 0.2, 0.1);           /* 0.5 * Cs * 0.8 */
}

static void test_context_registers_builtins(void **state)
{
    fixture *f = *state;
    const char *surfaces[] = {"constant", "matte", "plastic", "defaultsurface", "null"};
    const char *lights[] = {"ambientlight", "distantlight", "pointlight", "spotlight"};
    for (int k = 0; k < 5; k++) {
        const coil_surface_shader_desc *d = coil_find_surface_shader(f->ctx, surfaces[k]);
        assert_non_null(d);
        assert_string_equal(d->name, surfaces[k]);
        assert_non_null(d->shade);
    }
    for (int k = 0; k < 4; k++) {
        const coil_light_shader_desc *d = coil_find_light_shader(f->ctx, lights[k]);
        assert_non_null(d);
        assert_string_equal(d->name, lights[k]);
        assert_non_null(d->illuminate);
    }
    assert_null(coil_find_light_shader(f->ctx, "matte"));
}

/* ---- the env ---------------------------------------------------------- */

static void test_env_buffers_and_bounds(void **state)
{
    fixture *f = *state;
    coil_shading_env bad;
    assert_int_equal(coil_shading_env_init(&bad, f->scene, 0), 0);
    assert_int_equal(coil_shading_env_init(&bad, f->scene, -5), 0);

    for (int s = 0; s < COIL_SCRATCH_SLOTS; s++) {
        assert_non_null(coil_scratch_vec3(&f->env, s));
        assert_non_null(coil_scratch_color(&f->env, s));
        assert_non_null(coil_scratch_float(&f->env, s));
        for (int t = 0; t < s; t++) {
            assert_ptr_not_equal(coil_scratch_vec3(&f->env, s), coil_scratch_vec3(&f->env, t));
            assert_ptr_not_equal(coil_scratch_color(&f->env, s), coil_scratch_color(&f->env, t));
            assert_ptr_not_equal(coil_scratch_float(&f->env, s), coil_scratch_float(&f->env, t));
        }
    }
    assert_null(coil_scratch_vec3(&f->env, COIL_SCRATCH_SLOTS));
    assert_null(coil_scratch_color(&f->env, -1));

    assert_int_equal(coil_light_count(&f->env), 0);
    add_light(f, "distantlight", NULL, 0, NULL);
    assert_int_equal(coil_light_count(&f->env), 1);

    /* An index out of range gives no light, not a crash. */
    test_grid g;
    grid_init(&g, 2);
    const coil_vec3 *L;
    const coil_color *Cl;
    assert_int_equal(coil_light_eval(&f->env, 5, &g.grid, &L, &Cl), 0);
    assert_color(Cl[0], 0.0, 0.0, 0.0);
    f->light_indices[0] = 42; /* not a scene light */
    assert_int_equal(coil_light_flags(&f->env, 0), 0);
    coil_light_eval(&f->env, 0, &g.grid, &L, &Cl);
    assert_color(Cl[1], 0.0, 0.0, 0.0);

    /* A grid larger than the env: only the env's capacity is lit, and
     * nothing is written past its buffers (ASan checks this). */
    f->light_indices[0] = 0;
    coil_shading_env small;
    assert_int_equal(coil_shading_env_init(&small, f->scene, 2), 1);
    small.attr = &f->attr;
    grid_init(&g, MAX_POINTS);
    coil_vec3 Nf[MAX_POINTS];
    coil_color diffuse[MAX_POINTS];
    for (int p = 0; p < MAX_POINTS; p++) diffuse[p] = rgb(-1.0f, -1.0f, -1.0f);
    coil_shading_normals(&g.grid, Nf, NULL);
    coil_diffuse(&small, &g.grid, Nf, diffuse);
    assert_color(diffuse[1], 1.0, 1.0, 1.0);
    assert_color(diffuse[2], -1.0, -1.0, -1.0);
    coil_shading_env_free(&small);

    /* No attributes: no lights. */
    f->env.attr = NULL;
    assert_int_equal(coil_light_count(&f->env), 0);
}

/* coil_pow_array (a pass per bit of the exponent, for vectorised shaders)
 * gives coil_pow's floats to the bit, across its blocks of 64 points, for
 * whole, fractional, out-of-range and NaN exponents. */
static void test_pow_array_matches_pow(void **state)
{
    (void)state;
    const float exponents[] = {0.0f, 1.0f, 2.0f, 3.0f, 5.0f, 7.0f, 10.0f, 16.0f, 0.5f, 2.5f, 17.0f, 1e30f, -1.0f, NAN};
    enum { N = 200 };
    for (size_t e = 0; e < sizeof exponents / sizeof exponents[0]; e++) {
        float x[N], want[N];
        uint32_t seed = 12345u + (uint32_t)e;
        for (int p = 0; p < N; p++) {
            seed = seed * 1664525u + 1013904223u;
            x[p] = p == 0 ? 0.0f : p == 1 ? 1.0f : 1.5f * (float)(seed >> 8) / 16777216.0f;
            want[p] = coil_pow(x[p], exponents[e]);
        }
        coil_pow_array(x, N, exponents[e]);
        for (int p = 0; p < N; p++)
            if (memcmp(&x[p], &want[p], sizeof x[p]) != 0 && !(isnan(x[p]) && isnan(want[p])))
                fail_msg("exponent %g, point %d: %.9g against coil_pow's %.9g", (double)exponents[e], p,
                         (double)x[p], (double)want[p]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_matte_distantlight_60_degrees, setup, teardown),
        cmocka_unit_test_setup_teardown(test_distantlight_shader_to_camera, setup, teardown),
        cmocka_unit_test_setup_teardown(test_pointlight_inverse_square, setup, teardown),
        cmocka_unit_test_setup_teardown(test_spotlight_cone_and_penumbra, setup, teardown),
        cmocka_unit_test_setup_teardown(test_spotlight_from_to_hard_edge, setup, teardown),
        cmocka_unit_test_setup_teardown(test_nondiffuse_nonspecular_flags, setup, teardown),
        cmocka_unit_test_setup_teardown(test_phong_and_specularbrdf, setup, teardown),
        cmocka_unit_test_setup_teardown(test_diffuse_sums_lights, setup, teardown),
        cmocka_unit_test_setup_teardown(test_ambientlight, setup, teardown),
        cmocka_unit_test_setup_teardown(test_plastic_highlight, setup, teardown),
        cmocka_unit_test_setup_teardown(test_plastic_off_mirror, setup, teardown),
        cmocka_unit_test_setup_teardown(test_shading_normals_faceforward, setup, teardown),
        cmocka_unit_test_setup_teardown(test_constant, setup, teardown),
        cmocka_unit_test_setup_teardown(test_defaultsurface, setup, teardown),
        cmocka_unit_test_setup_teardown(test_null_is_black_and_keeps_opacity, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bind_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_register_user_shader, setup, teardown),
        cmocka_unit_test_setup_teardown(test_context_registers_builtins, setup, teardown),
        cmocka_unit_test_setup_teardown(test_env_buffers_and_bounds, setup, teardown),
        cmocka_unit_test(test_pow_array_matches_pow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
