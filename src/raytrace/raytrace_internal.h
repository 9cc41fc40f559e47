/* What the ray tracer's files share: the Embree scene and the per-ray
 * contexts its filters read. */
#ifndef COIL_RAYTRACE_INTERNAL_H
#define COIL_RAYTRACE_INTERNAL_H

#include <embree3/rtcore.h>
#include <pthread.h>

#include "raytrace/raytrace.h"
#include "reyes/patch.h"
#include "util/embree.h"

/* Embree primitive of a curves geometry: curve and segment. */
typedef struct coil_rt_segment {
    int curve, k, nsegs;
} coil_rt_segment;

/* One Embree geometry per coil primitive (geomID = primitive index). */
typedef struct coil_rt_geom {
    const coil_primitive *prim;
    const struct coil_rt_scene *rt; /* the scene it is in (points face its camera) */
    int transparent;            /* Os may be below 1 somewhere, or the shader makes its opacity */
    int shader_opacity;         /* the surface shader makes its opacity (an opacity map) */
    int one_sided;              /* Sides 1: back faces are culled */
    int nu, nv;                 /* tessellated kinds: quads per element */
    coil_rt_segment *segments;  /* curves: per Embree primitive */
    float joint_depth;          /* curves: hits of one strand this close are one crossing */
} coil_rt_geom;

struct coil_rt_scene {
    coil_embree rtc;            /* Embree's functions, opened for this scene */
    RTCDevice device;
    RTCScene scene;
    const coil_scene *source;
    coil_rt_curves curves;
    coil_camera camera;
    int has_camera;
    int ngeoms;
    coil_rt_geom *geoms;
    float epsilon;              /* shadow rays start this far out, relative to |P| + 1 */
    double bytes;               /* geometry and BVH so far, for the memory limit */
    pthread_mutex_t error_lock;
    enum RTCError error_code;
    char error[COIL_ERROR_MAX];
};

/* The intersect context of a primary ray (Embree passes it to the
 * filters; the base must come first). */
typedef struct coil_rt_ray_context {
    struct RTCIntersectContext base;
    const coil_rt_scene *rt;
    coil_rt_layer *layers;      /* COIL_RT_MAX_LAYERS */
    int n;
} coil_rt_ray_context;

#define COIL_RT_SHADOW_SEEN 64

typedef struct coil_rt_shadow_context {
    struct RTCIntersectContext base;
    const coil_rt_scene *rt;
    coil_rt_opacity *op;        /* NULL: Os everywhere */
    coil_color *target;         /* what the shaded hits multiply */
    coil_color trans;
    int nseen;
    coil_rt_layer seen[COIL_RT_SHADOW_SEEN];
} coil_rt_shadow_context;

/* The patch and patch parameters of a hit; returns 1 for curves. */
int coil_rt_hit_patch(const coil_rt_scene *rt, const coil_rt_hit *hit, coil_vec3 org, coil_vec3 dir, coil_patch *p,
                      float *pu, float *pv);
/* Point k of g: the shading inputs of patch p at (pu, pv), with du, dv the
 * footprint `width` over |dPdu|, |dPdv|. */
void coil_rt_patch_point(coil_patch *p, float pu, float pv, int curve, float width, coil_grid *eval, coil_grid *g,
                         int k);

/* Shader opacity for shadow rays (rt_opacity.c): a hit on a geometry with
 * shader_opacity joins the batch (shaded when the batch is full, *target
 * multiplied by 1 - Oi); flush shades the rest; discard drops the pending
 * hits of one target (a ray that met an opaque surface). The product does
 * not depend on the order of the hits. */
void coil_rt_opacity_push(coil_rt_opacity *op, const coil_rt_scene *rt, unsigned geom, unsigned prim, float t, float u,
                          float v, coil_vec3 org, coil_vec3 dir, coil_color *target);
void coil_rt_opacity_flush(coil_rt_opacity *op, const coil_rt_scene *rt);
void coil_rt_opacity_discard(coil_rt_opacity *op, const coil_color *target);

/* As coil_rt_transmittance; with `into` (one ray only: no radius), the
 * shaded hits' 1 - Oi multiply *into at the next flush instead, so the
 * rays of a grid share shader calls. */
coil_color coil_rt_transmittance_into(const coil_rt_scene *rt, coil_rt_opacity *op, coil_vec3 P, coil_vec3 target,
                                      int is_direction, float radius, int samples, uint64_t key, coil_color *into);

/* Opacity of geometry g at Embree hit (primID, u, v). */
coil_color coil_rt_hit_opacity(const coil_rt_geom *g, unsigned primID, float u, float v);

#endif
