/* The ray-traced hider (Hider "raytrace"): the image pass's bucket work
 * when rays find the surfaces (render/raytrace_hider.c over raytrace/). */
#ifndef COIL_RENDER_RAYTRACE_HIDER_H
#define COIL_RENDER_RAYTRACE_HIDER_H

#include "coil/coil.h"
#include "hide/hider.h"
#include "raytrace/raytrace.h"
#include "shade/shading.h"

/* One per rendering thread. */
typedef struct coil_rt_tracer {
    const coil_rt_scene *rt;
    coil_grid batch;            /* the shading grid (structure of arrays) */
    coil_grid eval;             /* 2x2 scratch for one patch evaluation */
    coil_rt_hit *hits;
    size_t nhits, cap;
    uint32_t *order;            /* hits grouped by primitive, for shading */
    size_t order_cap;
    uint32_t *geom_start;       /* per primitive + 1 */
    coil_rt_layer *layers;      /* per-ray scratch: COIL_RT_MAX_LAYERS records */
} coil_rt_tracer;

/* Returns 0 if out of memory. grid_size bounds a shading grid, as for REYES. */
int coil_rt_tracer_init(coil_rt_tracer *t, const coil_rt_scene *rt, int grid_size);
void coil_rt_tracer_free(coil_rt_tracer *t);

/* Traces a ray through every sample of the bucket buffer `b` (after
 * coil_samples_begin), shades the hits in grids of up to grid_size points
 * with the primitives' surface shaders, and stores colour and opacity in
 * `b` as the REYES hider would (opaque depth, transparent fragments), so
 * coil_samples_resolve and coil_samples_filter finish the bucket. Returns 0
 * if out of memory. */
int coil_rt_trace_bucket(coil_rt_tracer *t, coil_sample_buffer *b, coil_shading_env *env,
                         coil_render_stats *stats);

#endif
