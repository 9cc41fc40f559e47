/* The ray-traced hider: one camera ray per sub-pixel sample of the REYES
 * hider's buffer (the same jittered positions), every semi-transparent
 * layer along it and the opaque surface that ends it, shaded in grids of
 * hits that share a primitive (structure of arrays, so one shader serves
 * both hiders), and stored in the buffer as the REYES hider stores
 * micropolygon samples: the resolve (front-to-back compositing) and the
 * pixel filter are the REYES hider's own. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "util/clock.h"
#include "render/raytrace_hider.h"
#include "shade/shading.h"
#include "util/mem.h"
#include "util/vecmath.h"

int coil_rt_tracer_init(coil_rt_tracer *t, const coil_rt_scene *rt, int grid_size)
{
    memset(t, 0, sizeof *t);
    t->rt = rt;
    t->geom_start = coil_calloc((size_t)coil_rt_scene_geometry_count(rt) + 1, sizeof *t->geom_start);
    t->layers = coil_alloc(COIL_RT_MAX_LAYERS, sizeof *t->layers);
    if (!t->geom_start || !t->layers || !coil_grid_init(&t->batch, grid_size) || !coil_grid_init(&t->eval, 4)) {
        coil_rt_tracer_free(t);
        return 0;
    }
    return 1;
}

void coil_rt_tracer_free(coil_rt_tracer *t)
{
    coil_grid_free(&t->batch);
    coil_grid_free(&t->eval);
    free(t->hits);
    free(t->order);
    free(t->geom_start);
    free(t->layers);
    memset(t, 0, sizeof *t);
}

static int push_hit(coil_rt_tracer *t, const coil_rt_hit *h)
{
    if (t->nhits == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 4096;
        coil_rt_hit *n = coil_realloc(t->hits, cap, sizeof *n);
        if (!n) return 0;
        t->hits = n;
        t->cap = cap;
    }
    t->hits[t->nhits++] = *h;
    return 1;
}

/* Whether a primitive's shader reads textures: its hits are shaded as
 * quads of the hit and its footprint's neighbours (coil_rt_hit_quad), as
 * texture lookups take their filter widths from neighbouring points. */
static int textured(const coil_primitive *p)
{
    const coil_surface_instance *s = p->attr->surface;
    return s && s->desc->texture_params;
}

/* Shades hits order[first .. first+n) (one primitive) as one grid, or
 * with quads one 2 x 2 grid a hit. */
static void shade_batch(coil_rt_tracer *t, const coil_sample_buffer *b, coil_shading_env *env, size_t first,
                        int n, int quads, coil_render_stats *stats)
{
    const coil_rt_scene *rt = t->rt;
    const coil_camera *cam = coil_rt_scene_camera(rt);
    coil_grid *g = &t->batch;
    const coil_primitive *prim = coil_rt_scene_primitive(rt, t->hits[t->order[first]].geom);
    coil_shading_grid sg = coil_grid_for_shading(g, n, n, 1);
    env->attr = prim->attr;
    const coil_surface_instance *surf = prim->attr->surface;
    if (quads) {
        /* one 2 x 2 grid a hit: shaders take filter widths and directions
         * (a cluster's strand direction) from a grid's neighbours and corners */
        sg.count = 4, sg.nu = sg.nv = 2;
        env->shadow_quads = 1; /* one hit: the footprint's corners share its shadow rays */
        for (int k = 0; k < n; k++) {
            coil_rt_hit *h = &t->hits[t->order[first + (size_t)k]];
            coil_vec3 org, dir;
            coil_rt_camera_ray(cam, b->sx[h->sample], b->sy[h->sample], &org, &dir);
            coil_rt_hit_quad(rt, h, org, dir, coil_rt_footprint(rt, h->t), &t->eval, g, 0);
            if (env->aov) coil_aov_begin(env, 4);
            surf->desc->shade(surf->data, &sg, env);
            if (env->aov) coil_aov_resolve(env, &sg); /* an output variable's pass (shade/aov.c) */
            h->ci = g->Ci[0];
            h->oi = g->Oi[0];
        }
        env->shadow_quads = 0;
        stats->grids += (uint64_t)n;
        stats->shaded_points += 4 * (uint64_t)n;
        return;
    }
    for (int k = 0; k < n; k++) {
        const coil_rt_hit *h = &t->hits[t->order[first + (size_t)k]];
        coil_vec3 org, dir;
        coil_rt_camera_ray(cam, b->sx[h->sample], b->sy[h->sample], &org, &dir);
        coil_rt_hit_geometry(rt, h, org, dir, coil_rt_footprint(rt, h->t), &t->eval, g, k);
        g->I[k] = cam->perspective ? g->P[k] : v3(0.0f, 0.0f, g->P[k].z);
    }
    if (env->aov) coil_aov_begin(env, n);
    surf->desc->shade(surf->data, &sg, env);
    if (env->aov) coil_aov_resolve(env, &sg); /* an output variable's pass (shade/aov.c) */
    for (int k = 0; k < n; k++) {
        coil_rt_hit *h = &t->hits[t->order[first + (size_t)k]];
        h->ci = g->Ci[k];
        h->oi = g->Oi[k];
    }
    stats->grids++;
    stats->shaded_points += (uint64_t)n;
}

/* Appends the layers of one ray of sample s, from tnear on. */
static int trace_sample(coil_rt_tracer *t, const coil_sample_buffer *b, int s, float tnear)
{
    const coil_camera *cam = coil_rt_scene_camera(t->rt);
    coil_vec3 org, dir;
    coil_rt_camera_ray(cam, b->sx[s], b->sy[s], &org, &dir);
    int opaque;
    int n = coil_rt_trace_layers(t->rt, org, dir, tnear, cam->far_clip, t->layers, &opaque);
    for (int k = 0; k < n; k++) {
        const coil_rt_layer *l = &t->layers[k];
        coil_rt_hit h = {.sample = s, .geom = (int)l->geom, .primID = l->primID, .t = l->t, .u = l->u, .v = l->v,
                         .ends_ray = opaque && k == n - 1};
        if (!push_hit(t, &h)) return 0;
    }
    return 1;
}

/* Shades hits [from, nhits), grouped by primitive (a counting sort keeps
 * sample order within each) in grids of up to the grid size. */
static int shade_hits(coil_rt_tracer *t, const coil_sample_buffer *b, coil_shading_env *env, size_t from,
                      coil_render_stats *stats)
{
    int ngeoms = coil_rt_scene_geometry_count(t->rt);
    size_t n = t->nhits - from;
    if (n > t->order_cap) {
        uint32_t *o = coil_realloc(t->order, n, sizeof *o);
        if (!o) return 0;
        t->order = o;
        t->order_cap = n;
    }
    memset(t->geom_start, 0, ((size_t)ngeoms + 1) * sizeof *t->geom_start);
    for (size_t k = from; k < t->nhits; k++) t->geom_start[t->hits[k].geom + 1]++;
    for (int g = 0; g < ngeoms; g++) t->geom_start[g + 1] += t->geom_start[g];
    for (size_t k = from; k < t->nhits; k++) t->order[t->geom_start[t->hits[k].geom]++] = (uint32_t)k;
    /* geom_start[g] now ends primitive g's run */
    size_t first = 0;
    int cap = t->batch.capacity < env->capacity ? t->batch.capacity : env->capacity;
    for (int g = 0; g < ngeoms; g++) {
        size_t end = t->geom_start[g];
        int quads = cap >= 4 && textured(coil_rt_scene_primitive(t->rt, g));
        int most = cap;
        while (first < end) {
            int m = end - first > (size_t)most ? most : (int)(end - first);
            shade_batch(t, b, env, first, m, quads, stats);
            first += (size_t)m;
        }
    }
    return 1;
}

/* Rounds of continued rays: a surface opaque by its Os that its shader
 * made see-through (an opacity map, the null shader) lets the ray go on
 * behind it. */
#define CONTINUATIONS 8

int coil_rt_trace_bucket(coil_rt_tracer *t, coil_sample_buffer *b, coil_shading_env *env, coil_render_stats *stats)
{
    t->nhits = 0;
    for (int s = 0; s < b->nsamples; s++)
        if (!trace_sample(t, b, s, coil_rt_scene_camera(t->rt)->near_clip)) return 0;
    size_t from = 0;
    for (int round = 0;; round++) {
        double t0 = coil_now_seconds();
        if (!shade_hits(t, b, env, from, stats)) return 0;
        /* the caller counts this bucket's time as sampling: shading is apart */
        double shading = coil_now_seconds() - t0;
        stats->seconds_shade += shading;
        stats->seconds_sample -= shading;
        size_t end = t->nhits;
        for (size_t k = from; k < end && round < CONTINUATIONS; k++) {
            coil_rt_hit h = t->hits[k];
            if (!h.ends_ray || coil_minf(h.oi.r, coil_minf(h.oi.g, h.oi.b)) >= 1.0f) continue;
            t->hits[k].ends_ray = 0;
            if (!trace_sample(t, b, h.sample, h.t + 1e-5f * (h.t + 1.0f))) return 0;
        }
        if (t->nhits == end) break;
        from = end;
    }
    for (size_t k = 0; k < t->nhits; k++) {
        const coil_rt_hit *h = &t->hits[k];
        coil_samples_store(b, h->sample, h->t, h->ci, h->oi);
    }
    stats->micropolygons += t->nhits;
    return 1;
}
