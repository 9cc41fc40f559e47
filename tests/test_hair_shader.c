/* The "hair" surface shader: the thesis's hair illumination model (ch. 5.2,
 * 6.3.1), against values worked out by hand from its formula
 *     Ci = Cs Os Ka ambient + sum Cl Fdir (Cs Os Kd (1 - (T.L)^2)^(Kb/2)
 *                                         + Os specularcolor Ks (1 - (T.H)^2)^(1/(2 Kn)))
 *     Fdir = ((1 + kappa)/2) Fr + ((1 - kappa)/2) Ft.
 * Every grid point sits at (0,0,5) in camera space, so V = (0,0,-1), and
 * T x V = (0,1,0) for T = (1,0,0). Distant lights give L = -normalize(to). */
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
#include "shaders.h"

#define MAX_POINTS 8
#define MAX_LIGHTS 8
#define TOL 1e-5

static const double PI = 3.14159265358979323846;
static const double SQRT3_2 = 0.86602540378443865;

#include "shader_fixture.h"


/* A distant light of unit intensity whose unit direction towards the light
 * is L = (x, y, z); extra parameters follow. */
static void add_distant(fixture *f, double x, double y, double z, const coil_param *extra, int nextra)
{
    const float t[3] = {(float)-x, (float)-y, (float)-z}; /* read once, by bind */
    coil_param params[8];
    params[0] = typed_param("to", COIL_PARAM_POINT, t, 3);
    assert_true(nextra < 8);
    for (int k = 0; k < nextra; k++) params[k + 1] = extra[k];
    add_light(f, "distantlight", params, nextra + 1, NULL);
}

static void shade(fixture *f, const coil_param *params, int nparams, test_grid *g)
{
    coil_param_list list = {params, nparams};
    const coil_surface_instance *inst = NULL;
    coil_status st = coil_surface_instantiate(f->ctx, &f->scene->arena, "hair", &list, &inst);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(f->ctx));
    inst->desc->shade(inst->data, &g->grid, &f->env);
}

static void assert_color(coil_color c, double r, double g, double b)
{
    assert_float_equal(c.r, r, TOL);
    assert_float_equal(c.g, g, TOL);
    assert_float_equal(c.b, b, TOL);
}

/* Cs = (1, .5, .25) times s. */
static void assert_cs_times(coil_color c, double s)
{
    assert_color(c, s, 0.5 * s, 0.25 * s);
}

static const float ZERO = 0.0f;

/* ---- diffuse: Kajiya-Kay with Banks' exponent ------------------------- */

/* T perpendicular to L: (1 - 0)^(Kb/2) = 1 for any Kb, Ci = Kd Cs Os Cl. */
static void test_perpendicular_tangent_full_diffuse(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0); /* from the camera: kappa = 1 */
    const float banks = 4.7635f, zero_kb = 0.0f, kd = 0.8f;
    const float *kbs[] = {NULL, &banks, &zero_kb};
    for (int k = 0; k < 3; k++) {
        test_grid g;
        grid_init(&g, 2);
        g.dPdv[1] = v3(0.0f, 3.0f, 0.0f); /* another perpendicular tangent, not unit */
        coil_param sp[] = {float_param("Ks", &ZERO, 1), float_param("Kd", &kd, 1),
                           float_param("Kb", kbs[k] ? kbs[k] : &banks, 1)};
        shade(f, sp, kbs[k] ? 3 : 2, &g);
        assert_cs_times(g.Ci[0], 0.8);
        assert_cs_times(g.Ci[1], 0.8);
        assert_color(g.Oi[0], 1.0, 1.0, 1.0);
    }
}

/* T.L = 0.6: (1 - 0.36)^(Kb/2) = 0.8 for Kb = 1, 0.64^2.38175 = 0.345437
 * for Banks' Kb = 4.7635. Kd defaults to 0.5. */
static void test_diffuse_banks_exponent(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0);
    test_grid g;
    grid_init(&g, 2);
    g.dPdv[0] = v3(0.8f, 0.0f, -0.6f);
    g.dPdv[1] = v3(-1.6f, 0.0f, -1.2f); /* T.L = -0.6 after normalising: same */
    coil_param plain[] = {float_param("Ks", &ZERO, 1)};
    shade(f, plain, 1, &g);
    assert_cs_times(g.Ci[0], 0.5 * 0.8);
    assert_cs_times(g.Ci[1], 0.5 * 0.8);

    const float banks = 4.7635f;
    coil_param banks_params[] = {float_param("Ks", &ZERO, 1), float_param("Kb", &banks, 1)};
    shade(f, banks_params, 2, &g);
    assert_cs_times(g.Ci[0], 0.5 * 0.3454372384014608);
    assert_cs_times(g.Ci[1], 0.5 * 0.3454372384014608);
}

/* Kb = 1 is plain Kajiya-Kay: the diffuse term is sin(T, L). */
static void test_kb_one_is_kajiya_kay(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0);
    test_grid g;
    grid_init(&g, 8);
    double angles[8];
    for (int p = 0; p < 8; p++) {
        angles[p] = (10.0 + 20.0 * p) * PI / 180.0; /* 10 .. 150 degrees from L */
        g.dPdv[p] = v3((float)sin(angles[p]), 0.0f, (float)-cos(angles[p]));
    }
    const float one = 1.0f;
    coil_param sp[] = {float_param("Ks", &ZERO, 1), float_param("Kd", &one, 1),
                       float_param("Kb", &one, 1)};
    shade(f, sp, 3, &g);
    for (int p = 0; p < 8; p++) assert_cs_times(g.Ci[p], sin(angles[p]));
}

/* ---- specular --------------------------------------------------------- */

/* L = (0.6, 0, -0.8), V = (0,0,-1): H = (0.6, 0, -1.8)/sqrt(3.6), so with
 * T = (1,0,0) T.H = 0.316228, 1 - (T.H)^2 = 0.9, and the specular is
 * 0.9^(1/(2 Kn)): 0.9^5 = 0.59049 for Kn 0.1, 0.9^10 = 0.348678 for Kn 0.05.
 * T.L = 0.6 gives the diffuse 0.8; TxL = (0, .8, 0) so kappa = 1. */
static void test_specular_at_chosen_half_vector(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.6, 0.0, -0.8, NULL, 0);
    test_grid g;
    grid_init(&g, 1);
    shade(f, NULL, 0, &g); /* Kd = Ks = 0.5 */
    assert_color(g.Ci[0], 0.5 * 0.8 + 0.5 * 0.59049, 0.25 * 0.8 + 0.5 * 0.59049,
                 0.125 * 0.8 + 0.5 * 0.59049);

    const float kn = 0.05f;
    coil_param sp[] = {float_param("Kd", &ZERO, 1), float_param("Kn", &kn, 1)};
    shade(f, sp, 2, &g);
    assert_color(g.Ci[0], 0.5 * 0.3486784401, 0.5 * 0.3486784401, 0.5 * 0.3486784401);
}

/* Black hair keeps its highlight: the specular leaves Cs out (fig 6.23).
 * L = V: H = (0,0,-1), T.H = 0.6 for T = (.8, 0, -.6): 0.64^5 = 0.107374. */
static void test_black_hair_keeps_highlight(void **state)
{
    fixture *f = *state;
    const float two = 2.0f, lightcolor[3] = {1.0f, 0.5f, 0.25f};
    coil_param lp[] = {float_param("intensity", &two, 1),
                       typed_param("lightcolor", COIL_PARAM_COLOR, lightcolor, 3)};
    add_distant(f, 0.0, 0.0, -1.0, lp, 2); /* Cl = (2, 1, .5) */
    test_grid g;
    grid_init(&g, 2);
    for (int p = 0; p < 2; p++) {
        g.Cs[p] = rgb(0.0f, 0.0f, 0.0f);
        g.dPdv[p] = v3(0.8f, 0.0f, -0.6f);
    }
    g.Os[1] = rgb(0.5f, 0.5f, 0.5f);
    shade(f, NULL, 0, &g);
    const double spec = 0.1073741824;
    assert_color(g.Ci[0], 0.5 * 2.0 * spec, 0.5 * 1.0 * spec, 0.5 * 0.5 * spec); /* Os Ks Cl spec */
    assert_color(g.Ci[1], 0.25 * 2.0 * spec, 0.25 * 1.0 * spec, 0.25 * 0.5 * spec);
    assert_true(g.Ci[0].r > 0.1f);
}

/* specularcolor tints the highlight and only the highlight. */
static void test_specularcolor_tints_highlight(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0);
    test_grid g;
    grid_init(&g, 2);
    g.dPdv[0] = v3(0.8f, 0.0f, -0.6f);
    g.dPdv[1] = v3(0.8f, 0.0f, -0.6f);
    g.Cs[1] = rgb(0.0f, 0.0f, 0.0f);
    const float tint[3] = {1.0f, 0.5f, 0.0f};
    coil_param sp[] = {typed_param("specularcolor", COIL_PARAM_COLOR, tint, 3)};
    shade(f, sp, 1, &g);
    const double spec = 0.5 * 0.1073741824; /* Ks * 0.64^5 */
    assert_color(g.Ci[1], spec, 0.5 * spec, 0.0);
    /* plus the untinted diffuse Cs * Kd * 0.8 */
    assert_color(g.Ci[0], 0.4 + spec, 0.2 + 0.5 * spec, 0.1);
}

/* ---- Goldman's directional attenuation -------------------------------- */

/* The light behind the hair (kappa = -1) still lights it, scaled by Ft: no
 * hemisphere test. L = (0.6, 0, 0.8): TxL = (0, -.8, 0) against TxV = (0,1,0).
 * T.L = 0.6 (diffuse 0.8); H = (0.6, 0, -0.2)/sqrt(.4), T.H = 0.948683,
 * 1 - (T.H)^2 = 0.1, and with Kn = 0.5 the specular is 0.1. */
static void test_fdir_back_lit_is_ft(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.6, 0.0, 0.8, NULL, 0);
    test_grid g;
    grid_init(&g, 1);
    const float ft = 0.25f, kn = 0.5f, fr = 0.9f;
    coil_param sp[] = {float_param("Ft", &ft, 1), float_param("Kn", &kn, 1),
                       float_param("Fr", &fr, 1)};
    shade(f, sp, 3, &g);
    assert_color(g.Ci[0], 0.25 * (0.4 + 0.05), 0.25 * (0.2 + 0.05), 0.25 * (0.1 + 0.05));

    /* Opaque black African hair, Ft = 0 (fig 6.25 B): nothing from behind. */
    coil_param opaque[] = {float_param("Ft", &ZERO, 1)};
    shade(f, opaque, 1, &g);
    assert_color(g.Ci[0], 0.0, 0.0, 0.0);
}

/* Front-lit (kappa = 1): Fdir = Fr, whatever Ft is. */
static void test_fdir_front_lit_is_fr(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.6, 0.0, -0.8, NULL, 0); /* as in the specular test */
    test_grid g;
    grid_init(&g, 1);
    const float fr = 0.5f;
    coil_param sp[] = {float_param("Fr", &fr, 1), float_param("Ft", &ZERO, 1)};
    shade(f, sp, 2, &g);
    assert_color(g.Ci[0], 0.5 * (0.4 + 0.5 * 0.59049), 0.5 * (0.2 + 0.5 * 0.59049),
                 0.5 * (0.1 + 0.5 * 0.59049));
}

/* Mixed: L = (0.6, 0.8 sqrt(3)/2, -/+0.4) has TxL = (0, +/-0.4, 0.69282),
 * |TxL| = 0.8, so kappa = +/-0.5 and Fdir = 0.75 Fr + 0.25 Ft or
 * 0.25 Fr + 0.75 Ft. With Fr 1, Ft 0.2: 0.8 and 0.4; T.L = 0.6 in both. */
static void test_fdir_mixed(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.6, 0.8 * SQRT3_2, -0.4, NULL, 0);
    const float ft = 0.2f;
    coil_param sp[] = {float_param("Ks", &ZERO, 1), float_param("Ft", &ft, 1)};
    test_grid g;
    grid_init(&g, 1);
    shade(f, sp, 2, &g);
    assert_cs_times(g.Ci[0], 0.8 * 0.5 * 0.8);

    f->attr.nlights = 0;
    add_distant(f, 0.6, 0.8 * SQRT3_2, 0.4, NULL, 0);
    shade(f, sp, 2, &g);
    assert_cs_times(g.Ci[0], 0.4 * 0.5 * 0.8);

    /* kappa = 0 halfway: L = (0.6, 0.8, 0), Fdir = (Fr + Ft) / 2 = 0.6. */
    f->attr.nlights = 0;
    add_distant(f, 0.6, 0.8, 0.0, NULL, 0);
    shade(f, sp, 2, &g);
    assert_cs_times(g.Ci[0], 0.6 * 0.5 * 0.8);
}

/* T parallel to L or V: T x L or T x V has no direction, kappa is 0 and
 * Fdir (Fr+Ft)/2.
 * With Kb = 0 the diffuse term is 0^0 = 1, which shows Fdir. */
static void test_fdir_degenerate_tangent_parallel_to_light(void **state)
{
    fixture *f = *state;
    add_distant(f, 1.0, 0.0, 0.0, NULL, 0); /* along T = (1,0,0) */
    test_grid g;
    grid_init(&g, 1);
    const float one = 1.0f;
    coil_param sp[] = {float_param("Kb", &ZERO, 1), float_param("Kd", &one, 1),
                       float_param("Ft", &ZERO, 1)};
    shade(f, sp, 3, &g);
    /* Specular: H = normalize(1, 0, -1), T.H = 1/sqrt 2, 0.5^5 = 1/32. */
    const double spec = 0.5 * 0.5 * (1.0 / 32.0);
    assert_color(g.Ci[0], 0.5 + spec, 0.25 + spec, 0.125 + spec);

    /* T along the line of sight, (0,0,3): T x V has no direction either.
     * L = (0.6, 0, -0.8): the diffuse is Fdir Kd Cs 0^0 = 0.5 Cs, and the
     * specular Fdir Ks 0.1^5 (T.H = -0.948683) adds 2.5e-6. */
    f->attr.nlights = 0;
    add_distant(f, 0.6, 0.0, -0.8, NULL, 0);
    g.dPdv[0] = v3(0.0f, 0.0f, 3.0f);
    shade(f, sp, 3, &g);
    assert_color(g.Ci[0], 0.5 + 2.5e-6, 0.25 + 2.5e-6, 0.125 + 2.5e-6);
}

/* The light straight behind the hair, L = -V: H = normalize(0) has no
 * direction and gives no highlight; the diffuse is Ft Kd Cs (kappa = -1). */
static void test_light_straight_behind(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, 1.0, NULL, 0);
    test_grid g;
    grid_init(&g, 1);
    const float ft = 0.5f;
    coil_param sp[] = {float_param("Ft", &ft, 1)};
    shade(f, sp, 1, &g);
    assert_cs_times(g.Ci[0], 0.5 * 0.5);
}

/* ---- light flags, ambient, opacity ------------------------------------ */

/* __nondiffuse drops the diffuse term, __nonspecular the specular; a light
 * with both adds nothing. T.L = T.H = 0.6 for every light (all at the eye). */
static void test_nondiffuse_nonspecular_lights(void **state)
{
    fixture *f = *state;
    const float one = 1.0f, two = 2.0f, four = 4.0f;
    coil_param a[] = {float_param("__nondiffuse", &one, 1)};
    coil_param b[] = {float_param("__nonspecular", &one, 1), float_param("intensity", &two, 1)};
    coil_param c[] = {float_param("__nonspecular", &one, 1), float_param("__nondiffuse", &one, 1),
                      float_param("intensity", &four, 1)};
    add_distant(f, 0.0, 0.0, -1.0, a, 1);
    add_distant(f, 0.0, 0.0, -1.0, b, 2);
    add_distant(f, 0.0, 0.0, -1.0, c, 3);
    test_grid g;
    grid_init(&g, 1);
    g.dPdv[0] = v3(0.8f, 0.0f, -0.6f);
    shade(f, NULL, 0, &g);
    const double spec = 0.5 * 1.0 * 0.1073741824;  /* Ks, light a only */
    const double diffuse = 0.5 * 2.0 * 0.8;         /* Kd, light b only */
    assert_color(g.Ci[0], diffuse + spec, 0.5 * diffuse + spec, 0.25 * diffuse + spec);
}

/* Ambient lights add Cs Os Ka ambient, and nothing to diffuse or specular. */
static void test_ambient_with_ka(void **state)
{
    fixture *f = *state;
    const float half = 0.5f, color[3] = {1.0f, 0.5f, 0.0f};
    coil_param lp[] = {float_param("intensity", &half, 1),
                       typed_param("lightcolor", COIL_PARAM_COLOR, color, 3)};
    add_light(f, "ambientlight", lp, 2, NULL); /* ambient = (.5, .25, 0) */
    test_grid g;
    grid_init(&g, 2);
    g.Os[1] = rgb(0.5f, 0.5f, 0.5f);
    shade(f, NULL, 0, &g); /* the thesis's Ka = 0 */
    assert_color(g.Ci[0], 0.0, 0.0, 0.0);

    const float two = 2.0f;
    coil_param sp[] = {float_param("Ka", &two, 1)};
    shade(f, sp, 1, &g);
    assert_color(g.Ci[0], 1.0, 0.25, 0.0);   /* Cs * 2 * ambient */
    assert_color(g.Ci[1], 0.5, 0.125, 0.0);  /* times Os */

    add_distant(f, 0.0, 0.0, -1.0, NULL, 0); /* T perpendicular, T.H = 0 */
    shade(f, sp, 1, &g);
    assert_color(g.Ci[0], 1.0 + 0.5 + 0.5, 0.25 + 0.25 + 0.5, 0.0 + 0.125 + 0.5);
}

/* Oi = Os, and Ci scales with Os channel by channel. */
static void test_opacity(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.6, 0.0, -0.8, NULL, 0);
    test_grid g;
    grid_init(&g, 2);
    g.Os[1] = rgb(0.5f, 0.25f, 0.0f);
    shade(f, NULL, 0, &g);
    const double r = 0.4 + 0.5 * 0.59049, gr = 0.2 + 0.5 * 0.59049, b = 0.1 + 0.5 * 0.59049;
    assert_color(g.Ci[0], r, gr, b);
    assert_color(g.Ci[1], 0.5 * r, 0.25 * gr, 0.0);
    assert_color(g.Oi[0], 1.0, 1.0, 1.0);
    assert_color(g.Oi[1], 0.5, 0.25, 0.0);
}

/* Lights sum; every point's result is its own (no cross-talk in the loops). */
static void test_lights_sum_per_point(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0);
    add_distant(f, 0.6, 0.0, -0.8, NULL, 0);
    const float one = 1.0f;
    coil_param sp[] = {float_param("Ks", &ZERO, 1), float_param("Kd", &one, 1)};
    test_grid g;
    grid_init(&g, 3);
    g.dPdv[1] = v3(0.0f, 1.0f, 0.0f); /* perpendicular to both lights */
    g.dPdv[2] = v3(0.0f, 0.0f, 0.0f); /* no tangent: counts as perpendicular */
    shade(f, sp, 2, &g);
    assert_cs_times(g.Ci[0], 1.0 + 0.8); /* T.L = 0 and 0.6 */
    /* T = (0,1,0): T.L = 0 for both; kappa 1 and 0.8, but Fr = Ft makes Fdir 1. */
    assert_cs_times(g.Ci[1], 2.0);
    assert_cs_times(g.Ci[2], 2.0); /* kappa 0: Fdir = (1 + 1) / 2 */
}

/* A grid larger than the env's buffers: the points the env holds are shaded,
 * the rest left invisible, and nothing is written past a buffer (ASan). */
static void test_grid_larger_than_env(void **state)
{
    fixture *f = *state;
    add_distant(f, 0.0, 0.0, -1.0, NULL, 0);
    coil_shading_env small;
    assert_int_equal(coil_shading_env_init(&small, f->scene, 2), 1);
    small.attr = &f->attr;
    coil_hair_model model;
    char err[128];
    assert_int_equal(coil_hair_model_bind(&model, NULL, err, sizeof err), COIL_OK);
    test_grid g;
    grid_init(&g, 5);
    coil_hair_model_shade(&model, &g.grid, &small, g.dPdv);
    /* Kd Cs + Ks: T.L = T.H = 0. */
    assert_color(g.Ci[0], 1.0, 0.75, 0.625);
    assert_color(g.Ci[1], 1.0, 0.75, 0.625);
    assert_color(g.Ci[2], 0.0, 0.0, 0.0);
    assert_color(g.Oi[4], 0.0, 0.0, 0.0);
    assert_float_equal(g.Ci[5].r, -7.0, 0.0); /* nothing past the grid */
    coil_shading_env_free(&small);
}

/* ---- binding ---------------------------------------------------------- */

static void test_defaults(void **state)
{
    (void)state;
    coil_hair_model m;
    memset(&m, 0xff, sizeof m);
    char err[128] = "";
    coil_param_list empty = {NULL, 0};
    assert_int_equal(coil_hair_model_bind(&m, &empty, err, sizeof err), COIL_OK);
    assert_float_equal(m.Ka, 0.0, 0.0);
    assert_float_equal(m.Kd, 0.5, 0.0);
    assert_float_equal(m.Ks, 0.5, 0.0);
    assert_float_equal(m.Kn, 0.1, 1e-7);
    assert_float_equal(m.Kb, 1.0, 0.0);
    assert_float_equal(m.Fr, 1.0, 0.0);
    assert_float_equal(m.Ft, 1.0, 0.0);
    assert_color(m.specularcolor, 1.0, 1.0, 1.0);
}

static coil_status bind_hair(fixture *f, const coil_param *params, int n)
{
    coil_param_list list = {params, n};
    const coil_surface_instance *inst = NULL;
    return coil_surface_instantiate(f->ctx, &f->scene->arena, "hair", &list, &inst);
}

static void assert_error_contains(fixture *f, const char *text)
{
    const char *message = coil_context_error(f->ctx);
    if (!strstr(message, text)) fail_msg("error \"%s\" lacks \"%s\"", message, text);
}

static void test_parameter_errors(void **state)
{
    fixture *f = *state;
    const float negative = -1.0f, nan = NAN, inf = INFINITY, two[2] = {1.0f, 2.0f};

    const float *bad_kn[] = {&negative, &ZERO, &nan};
    for (int k = 0; k < 3; k++) {
        coil_param p = float_param("Kn", bad_kn[k], 1);
        assert_int_equal(bind_hair(f, &p, 1), COIL_ERROR_INPUT);
        assert_error_contains(f, "surface shader \"hair\": Kn must be positive");
    }
    coil_param inf_kn = float_param("Kn", &inf, 1);
    assert_int_equal(bind_hair(f, &inf_kn, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"Kn\" must be a finite number");

    const char *names[] = {"Kb", "Fr", "Ft"};
    for (int k = 0; k < 3; k++) {
        coil_param p = float_param(names[k], &negative, 1);
        assert_int_equal(bind_hair(f, &p, 1), COIL_ERROR_INPUT);
        char want[64];
        snprintf(want, sizeof want, "%s must not be negative", names[k]);
        assert_error_contains(f, want);
        coil_param q = float_param(names[k], &nan, 1);
        assert_int_equal(bind_hair(f, &q, 1), COIL_ERROR_INPUT);
        snprintf(want, sizeof want, "\"%s\" must be a finite number", names[k]);
        assert_error_contains(f, want);
    }

    const char *finite_names[] = {"Ka", "Kd", "Ks"};
    for (int k = 0; k < 3; k++) {
        coil_param p = float_param(finite_names[k], &inf, 1);
        assert_int_equal(bind_hair(f, &p, 1), COIL_ERROR_INPUT);
        char want[64];
        snprintf(want, sizeof want, "\"%s\" must be a finite number", finite_names[k]);
        assert_error_contains(f, want);
    }

    const char *words[] = {"shiny"};
    coil_param string_ks = {"Ks", COIL_PARAM_STRING, COIL_CLASS_UNIFORM, 1, NULL, words};
    assert_int_equal(bind_hair(f, &string_ks, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"Ks\" must be a float, not a string");

    coil_param pair_kd = float_param("Kd", two, 2);
    assert_int_equal(bind_hair(f, &pair_kd, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"Kd\" needs 1 value, not 2");

    coil_param short_color = typed_param("specularcolor", COIL_PARAM_COLOR, two, 2);
    assert_int_equal(bind_hair(f, &short_color, 1), COIL_ERROR_INPUT);
    assert_error_contains(f, "\"specularcolor\" needs 3 values, not 2");

    /* Accepted: zero Kb, Fr, Ft; an integer Kn; a grey specularcolor;
     * unknown parameters (ignored). */
    const float one = 1.0f;
    coil_param fine[] = {float_param("Kb", &ZERO, 1), float_param("Fr", &ZERO, 1),
                         float_param("Ft", &ZERO, 1), typed_param("Kn", COIL_PARAM_INTEGER, &one, 1),
                         float_param("specularcolor", &one, 1), float_param("whatever", &one, 1)};
    assert_int_equal(bind_hair(f, fine, 6), COIL_OK);
}

static void test_registered_as_builtin(void **state)
{
    fixture *f = *state;
    const coil_surface_shader_desc *d = coil_find_surface_shader(f->ctx, "hair");
    assert_ptr_equal(d, &coil_hair_shader);
    assert_int_equal(d->instance_size, sizeof(coil_hair_model));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_perpendicular_tangent_full_diffuse, setup, teardown),
        cmocka_unit_test_setup_teardown(test_diffuse_banks_exponent, setup, teardown),
        cmocka_unit_test_setup_teardown(test_kb_one_is_kajiya_kay, setup, teardown),
        cmocka_unit_test_setup_teardown(test_specular_at_chosen_half_vector, setup, teardown),
        cmocka_unit_test_setup_teardown(test_black_hair_keeps_highlight, setup, teardown),
        cmocka_unit_test_setup_teardown(test_specularcolor_tints_highlight, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fdir_back_lit_is_ft, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fdir_front_lit_is_fr, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fdir_mixed, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fdir_degenerate_tangent_parallel_to_light, setup, teardown),
        cmocka_unit_test_setup_teardown(test_light_straight_behind, setup, teardown),
        cmocka_unit_test_setup_teardown(test_nondiffuse_nonspecular_lights, setup, teardown),
        cmocka_unit_test_setup_teardown(test_ambient_with_ka, setup, teardown),
        cmocka_unit_test_setup_teardown(test_opacity, setup, teardown),
        cmocka_unit_test_setup_teardown(test_lights_sum_per_point, setup, teardown),
        cmocka_unit_test_setup_teardown(test_grid_larger_than_env, setup, teardown),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test_setup_teardown(test_parameter_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_registered_as_builtin, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
