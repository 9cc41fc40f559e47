/* LightRig "threepoint": the thesis's scene set-up (ch. 5.1.1) as one
 * request. Three white spotlights aimed from around the camera at the
 * subject: the key (100%, casts shadows, makes highlights) above and to the
 * camera's left, the fill (40%, no shadows, no highlights) low on the
 * right, and the back light (80%, casts shadows, no highlights) behind and
 * above. The subject is everything declared after the request, up to
 * WorldEnd; its bounds are known only then, so the lights are reserved (and
 * switched on) when the request is read and placed at WorldEnd.
 *
 * LightRig is coil's own request: unknown parameters are errors. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "reyes/patch.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "shade/shading.h"

coil_status coil_req_light_rig(coil_parser *p, const coil_request *req)
{
    coil_scene *scene = p->state.scene;
    const char *type = req->args[0].string;
    if (strcmp(type, "threepoint") != 0)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "unknown rig \"%s\" (coil has \"threepoint\")", type);
    if (p->rig.active) return coil_req_error(p, req, COIL_ERROR_INPUT, "one rig per world");
    coil_light_rig *rig = &p->rig;
    memset(rig, 0, sizeof *rig);
    float res = 1024.0f, samples = 16.0f;
    rig->intensity = 1.0f;
    rig->shadows = 1;
    rig->blur = 0.002f;
    const coil_param_spec specs[] = {
        {"intensity", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &rig->intensity},
        {"distance", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &rig->distance},
        {"shadows", COIL_SPEC_FLAG, .dest = &rig->shadows},
        {"shadowmapsize", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 16, .hi = 16384, .dest = &res},
        {"samples", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 1, .hi = 1024, .dest = &samples},
        {"blur", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 0, .hi = 1, .dest = &rig->blur},
    };
    coil_status st = coil_read_params(p, req, type, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE);
    if (st != COIL_OK) return st;
    /* Large enough to overflow the spotlights' intensity (distance squared) or their placement. */
    if (!(rig->intensity < 1e6f))
        return coil_req_param_error(p, req, "intensity", COIL_ERROR_INPUT, "\"intensity\" must be below 1e6");
    if (!(rig->distance < 1e30f))
        return coil_req_param_error(p, req, "distance", COIL_ERROR_INPUT, "\"distance\" must be below 1e30");
    rig->resolution = (int)res;
    rig->samples = (int)samples;
    rig->path = coil_arena_strdup(&p->work, p->path);
    rig->line = req->line;
    rig->col = req->col;
    rig->first_prim = scene->nprims;
    for (int i = 0; i < 3; i++) {
        rig->lights[i] = scene->nlights;
        if (!rig->path || !coil_scene_add_light(scene)) return coil_req_error(p, req, COIL_ERROR_NOMEM,
                                                                              "out of memory");
        st = coil_state_set_light(&p->state, rig->lights[i], 1);
        if (st != COIL_OK) return coil_req_check(p, req, st);
    }
    rig->active = 1;
    return COIL_OK;
}

typedef struct rig_light {
    float azimuth, elevation;   /* degrees: from the subject towards the camera, left +, up + */
    float level;                /* share of the key's illumination at the subject */
    int shadows, highlights;
} rig_light;

/* Thesis ch. 5.1.1: key 100% with shadows and highlights, fill 40% with
 * neither, back 80% with shadows and no highlights. */
static const rig_light rig_lights[3] = {
    {45.0f, 35.0f, 1.0f, 1, 1},
    {-50.0f, 10.0f, 0.4f, 0, 0},
    {160.0f, 50.0f, 0.8f, 1, 0},
};

static coil_param number(coil_arena *a, const char *name, coil_param_type type, int n, const float *v)
{
    float *copy = coil_arena_alloc(a, (size_t)n, sizeof *copy);
    if (copy) memcpy(copy, v, (size_t)n * sizeof *copy);
    coil_param p = {.name = name, .type = type, .storage = COIL_CLASS_UNIFORM, .count = n, .floats = copy};
    return p;
}

coil_status coil_rig_resolve(coil_parser *p)
{
    coil_scene *scene = p->state.scene;
    coil_light_rig *rig = &p->rig;
    if (!rig->active) return COIL_OK;
    rig->active = 0;
    coil_vec3 lo, hi;
    /* The subject's bound is the renderer's own (reyes/patch.h): curves count
     * with their width, as they are drawn. */
    if (!coil_scene_bound(scene, rig->first_prim, &lo, &hi) && !coil_scene_bound(scene, 0, &lo, &hi))
        return coil_fail_at(p->ctx, COIL_ERROR_INPUT, rig->path, rig->line, rig->col,
                            "LightRig: nothing in the world to light");
    coil_vec3 centre = v3_scale(v3_add(lo, hi), 0.5f);
    float radius = 0.5f * v3_length(v3_sub(hi, lo));
    if (!(radius > 0.0f)) radius = 1.0f;
    float dist = rig->distance > 0.0f ? rig->distance : 4.0f * radius;
    /* A frame at the subject: f towards the camera (at the origin), u up. */
    coil_vec3 f = v3_length(centre) > 0.0f ? v3_normalize(v3_neg(centre)) : v3(0, 0, -1);
    coil_vec3 up = fabsf(f.y) < 0.99f ? v3(0, 1, 0) : v3(0, 0, 1);
    coil_vec3 r = v3_normalize(v3_cross(up, f)); /* to the camera's left */
    coil_vec3 u = v3_cross(f, r);
    if (u.y < 0.0f) u = v3_neg(u);
    coil_arena *a = &scene->arena;
    for (int i = 0; i < 3; i++) {
        const rig_light *rl = &rig_lights[i];
        float az = rl->azimuth * COIL_PI / 180.0f, el = rl->elevation * COIL_PI / 180.0f;
        coil_vec3 dir = v3_add(v3_add(v3_scale(f, cosf(el) * cosf(az)), v3_scale(r, cosf(el) * sinf(az))),
                               v3_scale(u, sinf(el)));
        coil_vec3 from = v3_add(centre, v3_scale(v3_normalize(dir), dist));
        float cone = atanf(1.25f * radius / dist);
        /* Spotlights fall off with the square of distance: this gives the
         * level's share of the key's light at the subject. */
        float intensity = rl->level * rig->intensity * dist * dist;
        float vfrom[3] = {from.x, from.y, from.z}, vto[3] = {centre.x, centre.y, centre.z};
        float vint[1] = {intensity}, vcone[1] = {cone}, vdelta[1] = {0.3f * cone}, one[1] = {1.0f};
        float vres[1] = {(float)rig->resolution}, vsamples[1] = {(float)rig->samples}, vblur[1] = {rig->blur};
        coil_param items[10];
        int n = 0;
        items[n++] = number(a, "from", COIL_PARAM_POINT, 3, vfrom);
        items[n++] = number(a, "to", COIL_PARAM_POINT, 3, vto);
        items[n++] = number(a, "intensity", COIL_PARAM_FLOAT, 1, vint);
        items[n++] = number(a, "coneangle", COIL_PARAM_FLOAT, 1, vcone);
        items[n++] = number(a, "conedeltaangle", COIL_PARAM_FLOAT, 1, vdelta);
        if (!rl->highlights) items[n++] = number(a, "__nonspecular", COIL_PARAM_FLOAT, 1, one);
        if (rl->shadows && rig->shadows) {
            static const char *const auto_name[1] = {"auto"};
            coil_param sn = {.name = "shadowname", .type = COIL_PARAM_STRING, .storage = COIL_CLASS_UNIFORM,
                             .count = 1, .strings = auto_name};
            items[n++] = sn;
            items[n++] = number(a, "shadowmapsize", COIL_PARAM_FLOAT, 1, vres);
            items[n++] = number(a, "samples", COIL_PARAM_FLOAT, 1, vsamples);
            items[n++] = number(a, "blur", COIL_PARAM_FLOAT, 1, vblur);
        }
        for (int k = 0; k < n; k++)
            if (items[k].type != COIL_PARAM_STRING && !items[k].floats)
                return coil_fail_nomem(p->ctx, NULL);
        coil_param_list list = {items, n};
        coil_mat4 id = mat4_identity(); /* placed in camera space already */
        coil_light *light = &scene->lights[rig->lights[i]];
        coil_status st = coil_light_instantiate(p->ctx, a, "spotlight", &list, &id, light);
        if (st != COIL_OK) return coil_fail_locate(p->ctx, st, rig->path, rig->line, rig->col, "LightRig");
        light->handle = -1;
    }
    return COIL_OK;
}
