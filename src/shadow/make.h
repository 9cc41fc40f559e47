/* Making shadow maps: the light's camera, which passes each light needs
 * (one depth map, composite scene and hair depth maps, or one deep map), and
 * the texels each pass leaves (depth, or deep visibility steps).
 *
 * A pass is drawn by the same split/dice/shade/sample path as the image.
 * That path belongs to render/, which sits above this folder, so the maker
 * does not call it by name: the renderer hands coil_shadow_make_maps a
 * function that draws one coil_map_pass, and the pass hands the renderer
 * back a store function that turns each finished bucket's samples into
 * texels. */
#ifndef COIL_SHADOW_MAKE_H
#define COIL_SHADOW_MAKE_H

#include <stdint.h>

#include "coil/coil.h"
#include "hide/hider.h"
#include "reyes/camera.h"
#include "reyes/patch.h"
#include "scene/scene.h"
#include "shadow/shadow.h"

/* Which primitives a pass draws: all, only those not marked hair, or only
 * hair (LeBlanc's separate scene and hair shadow maps). */
/* COIL_PRIMS_NONE: buckets without patch lists (the ray-traced hider). */
typedef enum coil_prim_filter { COIL_PRIMS_ALL, COIL_PRIMS_SCENE, COIL_PRIMS_HAIR, COIL_PRIMS_NONE } coil_prim_filter;

static inline int coil_prim_wanted(const coil_primitive *p, coil_prim_filter f)
{
    if (f == COIL_PRIMS_NONE) return 0;
    return f == COIL_PRIMS_ALL || (f == COIL_PRIMS_HAIR) == (p->attr->hair != 0);
}

/* One pass from a light: what to draw and how to sample it. */
typedef struct coil_map_pass {
    coil_camera camera;          /* the light's camera, resolution x resolution texels */
    coil_vec3 eye;               /* where curves face (see coil_patch) */
    int eye_is_direction;
    coil_prim_filter prims;
    int samples;                 /* jittered samples per texel along x and along y */
    uint64_t seed;
    float opaque_threshold;      /* coil_samples_depth_mode */
    int keep_transparent;        /* deep maps keep the transparent fragments */
    int midpoint;                /* Woo's midpoint depth */
    int bucket_size;
    /* Called from the worker threads once per bucket, with the bucket's
     * pixel region; returns 0 when out of memory (the pass then fails with
     * store_failure). Buckets never overlap, so stores need no lock. */
    int (*store)(void *user, const coil_sample_buffer *samples, int x0, int y0, int w, int h);
    void *user;
    const char *store_failure;
} coil_map_pass;

/* Draws one pass; `renderer` is the caller's state (threads, cancel). */
typedef coil_status (*coil_map_pass_fn)(void *renderer, const coil_map_pass *pass, coil_render_stats *stats);

/* Makes the maps of every light whose shadows are "auto" into
 * shadows[light index] (scene->nlights entries, zeroed), drawing each pass
 * with `draw`. Adds the time to stats->seconds_shadow. */
coil_status coil_shadow_make_maps(coil_context *ctx, const coil_scene *scene, coil_map_pass_fn draw,
                                  void *renderer, coil_light_shadows *shadows, coil_render_stats *stats);

#endif
