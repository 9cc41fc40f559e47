/* Scenes built by hand for the shadow and ray-tracing tests: a context, a
 * scene with one matte attribute set, squares and spheres in camera space. */
#ifndef COIL_TEST_SCENE_FIXTURE_H
#define COIL_TEST_SCENE_FIXTURE_H

#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "scene/scene.h"
#include "shade/shading.h"
#include "util/vecmath.h"

typedef struct fixture {
    coil_context *ctx;
    coil_scene *scene;
    coil_attributes *attr;
} fixture;

static inline coil_param fparam(const char *name, int n, const float *v)
{
    coil_param p = {.name = name, .type = n == 3 ? COIL_PARAM_POINT : COIL_PARAM_FLOAT, .count = n, .floats = v};
    return p;
}

static inline fixture *make_fixture(void)
{
    fixture *f = calloc(1, sizeof *f);
    f->ctx = coil_context_new();
    f->scene = coil_scene_alloc();
    f->scene->options.projection = COIL_PROJECTION_PERSPECTIVE;
    f->attr = coil_arena_alloc(&f->scene->arena, 1, sizeof *f->attr);
    f->attr->color = rgb(1, 1, 1);
    f->attr->opacity = rgb(1, 1, 1);
    f->attr->shading_rate = 1;
    f->attr->two_sided = 1;
    const coil_param_list none = {0};
    assert_int_equal(coil_surface_instantiate(f->ctx, &f->scene->arena, "matte", &none, &f->attr->surface), COIL_OK);
    return f;
}

static inline void free_fixture(fixture *f)
{
    coil_scene_free(f->scene);
    coil_context_free(f->ctx);
    free(f);
}

/* A square in the plane y = height, side 2*half, centred on (0, height, 10). */
static inline void add_square(fixture *f, float height, float half, const coil_attributes *attr)
{
    coil_vec3 *P = coil_arena_alloc(&f->scene->arena, 4, sizeof *P);
    int *tris = coil_arena_alloc(&f->scene->arena, 6, sizeof *tris);
    coil_mesh *m = coil_arena_alloc(&f->scene->arena, 1, sizeof *m);
    P[0] = v3(-half, height, 10 - half);
    P[1] = v3(half, height, 10 - half);
    P[2] = v3(half, height, 10 + half);
    P[3] = v3(-half, height, 10 + half);
    int t[6] = {0, 1, 2, 0, 2, 3};
    memcpy(tris, t, sizeof t);
    m->nverts = 4;
    m->ntris = 2;
    m->P = P;
    m->tris = tris;
    coil_primitive *p = coil_scene_add_primitive(f->scene);
    p->kind = COIL_PRIM_MESH;
    p->attr = attr;
    p->u.mesh = m;
}

static inline void add_sphere(fixture *f, coil_vec3 centre, float radius)
{
    coil_sphere *s = coil_arena_alloc(&f->scene->arena, 1, sizeof *s);
    s->radius = radius;
    s->zmin = -radius;
    s->zmax = radius;
    s->thetamax = 360;
    s->to_camera = mat4_translate(centre.x, centre.y, centre.z);
    mat4_invert(s->to_camera, &s->from_camera);
    coil_primitive *p = coil_scene_add_primitive(f->scene);
    p->kind = COIL_PRIM_SPHERE;
    p->attr = f->attr;
    p->u.sphere = s;
}

#endif
