/* Shared by the shader tests: a context, a scene with lights and a shading
 * environment, and small helpers to build parameters and lights. */
#ifndef COIL_TEST_SHADER_FIXTURE_H
#define COIL_TEST_SHADER_FIXTURE_H

#include "core/context.h"
#include "shade/shading.h"

#ifndef MAX_POINTS
#define MAX_POINTS 8
#endif
#ifndef MAX_LIGHTS
#define MAX_LIGHTS 8
#endif

/* ---- fixture: a context, a scene with lights, an env ------------------ */

typedef struct fixture {
    coil_context *ctx;
    coil_scene *scene;
    int light_indices[MAX_LIGHTS];
    coil_attributes attr;
    coil_shading_env env;
} fixture;

static int setup(void **state)
{
    fixture *f = test_calloc(1, sizeof *f);
    if (!f) return -1;
    f->ctx = coil_context_new();
    f->scene = coil_scene_alloc();
    if (!f->ctx || !f->scene || !coil_shading_env_init(&f->env, f->scene, MAX_POINTS)) return -1;
    f->attr.lights = f->light_indices;
    f->env.attr = &f->attr;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    coil_shading_env_free(&f->env);
    coil_scene_free(f->scene);
    coil_context_free(f->ctx);
    test_free(f);
    return 0;
}

static coil_param float_param(const char *name, const float *values, int count)
{
    coil_param p = {name, COIL_PARAM_FLOAT, COIL_CLASS_UNIFORM, count, values, NULL};
    return p;
}

static coil_param typed_param(const char *name, coil_param_type type, const float *values, int count)
{
    coil_param p = {name, type, COIL_CLASS_UNIFORM, count, values, NULL};
    return p;
}

/* Adds light `name` to the scene and turns it on for the grid; returns its
 * index among the grid's lights. */
static int add_light(fixture *f, const char *name, const coil_param *params, int nparams,
                     const coil_mat4 *to_camera)
{
    coil_param_list list = {params, nparams};
    coil_mat4 identity = mat4_identity();
    coil_light *light = coil_scene_add_light(f->scene);
    assert_non_null(light);
    coil_status st = coil_light_instantiate(f->ctx, &f->scene->arena, name, &list,
                                            to_camera ? to_camera : &identity, light);
    if (st != COIL_OK) fail_msg("%s", coil_context_error(f->ctx));
    assert_true(f->attr.nlights < MAX_LIGHTS);
    f->light_indices[f->attr.nlights] = f->scene->nlights - 1;
    return f->attr.nlights++;
}

/* ---- grids ------------------------------------------------------------ */

typedef struct test_grid {
    coil_vec3 P[MAX_POINTS], N[MAX_POINTS], Ng[MAX_POINTS], I[MAX_POINTS];
    coil_vec3 dPdu[MAX_POINTS], dPdv[MAX_POINTS];
    float uv[MAX_POINTS];
    coil_color Cs[MAX_POINTS], Os[MAX_POINTS], Ci[MAX_POINTS], Oi[MAX_POINTS];
    coil_shading_grid grid;
} test_grid;

/* `count` points at (0,0,5) facing the camera, tangent dPdv = (1,0,0),
 * Cs = (1, .5, .25), Os = 1. */
static void grid_init(test_grid *g, int count)
{
    memset(g, 0, sizeof *g);
    for (int p = 0; p < MAX_POINTS; p++) {
        g->P[p] = v3(0.0f, 0.0f, 5.0f);
        g->I[p] = g->P[p];
        g->N[p] = v3(0.0f, 0.0f, -1.0f);
        g->Ng[p] = g->N[p];
        g->dPdu[p] = v3(0.0f, 1.0f, 0.0f);
        g->dPdv[p] = v3(1.0f, 0.0f, 0.0f);
        g->Cs[p] = rgb(1.0f, 0.5f, 0.25f);
        g->Os[p] = rgb(1.0f, 1.0f, 1.0f);
        g->Ci[p] = rgb(-7.0f, -7.0f, -7.0f); /* so unwritten outputs show */
        g->Oi[p] = rgb(-7.0f, -7.0f, -7.0f);
    }
    coil_shading_grid *s = &g->grid;
    s->count = count;
    s->nu = count;
    s->nv = 1;
    s->P = g->P;
    s->N = g->N;
    s->Ng = g->Ng;
    s->I = g->I;
    s->dPdu = g->dPdu;
    s->dPdv = g->dPdv;
    s->u = s->v = s->s = s->t = s->du = s->dv = g->uv;
    s->Cs = g->Cs;
    s->Os = g->Os;
    s->Ci = g->Ci;
    s->Oi = g->Oi;
}

#endif
