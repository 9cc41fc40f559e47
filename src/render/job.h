/* The render job that render.c's threads share, and each thread's worker:
 * internal to src/render/ (render.c drives buckets and passes, piece.c
 * dices, shades and samples the pieces of a bucket). */
#ifndef COIL_RENDER_JOB_H
#define COIL_RENDER_JOB_H

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>

#include "core/context.h"
#include "filter/filter.h"
#include "hide/blend.h"
#include "hide/hider.h"
#include "raytrace/raytrace.h"
#include "render/buckets.h"
#include "render/grid_cache.h"
#include "render/raytrace_hider.h"
#include "render/render.h"
#include "render/tiles.h"
#include "reyes/dice.h"
#include "shade/shading.h"
#include "shadow/make.h"
#include "shadow/shadow.h"

#define STRIPS_IN_FLIGHT 3

typedef struct strip {
    float *rgba, *z;            /* bucket_size rows of the image width */
    int done;                   /* buckets finished in this strip */
} strip;

/* The most the grids kept for neighbouring buckets may take (and at most a
 * sixteenth of the memory limit): a row of buckets' straddling grids. */
#define GRID_CACHE_BYTES ((size_t)32 << 20)

/* What a pass makes: the image, or a map from a light (shadow/make.c). */
typedef enum job_mode { JOB_IMAGE, JOB_MAP } job_mode;

typedef struct job {
    coil_context *ctx;
    const coil_scene *scene;
    job_mode mode;
    const coil_light_shadows *shadows; /* image passes: per scene light, or NULL */
    const volatile sig_atomic_t *cancel;
    const coil_map_pass *map;   /* map passes: what to draw, where texels go */
    int midpoint;
    coil_camera camera;
    coil_filter_table filter;
    int xs, ys;
    uint64_t seed;
    int grid_size;
    int width, height;          /* output image (crop region) */
    int threads;                /* the render's threads (setting up the buckets shares out over them) */
    coil_buckets buckets;       /* the bucket grid and each bucket's patches */
    coil_buckets *kept_lists;   /* NULL, or where the lists' memory waits for the render's next pass */
    atomic_int next_bucket;
    pthread_mutex_t lock;
    pthread_cond_t changed;
    int rows_written;           /* strips handed to the sinks */
    int failed;
    int init_failed;            /* a worker could not allocate its buffers */
    char error[COIL_ERROR_MAX];
    strip strips[STRIPS_IN_FLIGHT];
    float *strip_block;         /* the strips' memory, in one block of pages (util/mem.h) */
    size_t strip_bytes;
    coil_hider hider;           /* image passes: COIL_HIDER_BLEND blends curves (hide/blend.h),
                                 * COIL_HIDER_RAYTRACE traces the samples */
    coil_rt_scene *rt;          /* the Embree scene, for that hider and ray-traced shadows */
    int raytrace_shadows;       /* settings: all shadows by rays */
    size_t blend_max_bytes;     /* each worker's bound on one bucket's blend fragments */
    const coil_display *aov;    /* an output variable's pass (shade/aov.c), or NULL: colour */
    int aov_sink;               /* its sink in the outputs */
    coil_frame_tile tile;       /* image passes of a farm tile (render/tiles.c) */
    int cull_transparent;       /* samples stop taking what transparent layers hide (hide/hider.h) */
    int share_grids;            /* REYES dicing: pieces do not depend on the bucket, so grids can be shared */
    float image_region[4];      /* the frame's raster region with the filter's margin */
    coil_grid_cache *grid_cache; /* shaded grids for the next buckets (render/grid_cache.h), or NULL */
    /* Buckets are handed out a row at a time; with several threads each
     * row is cut into as many spans, taken in turn, so that the buckets in
     * work at once are a span apart, not neighbours that would both shade
     * the grids they share. column_order[i]: the i-th column of a row
     * handed out; column_rank[c]: column c's place among them. A bucket's
     * place in the whole order, row * bx + column_rank[column], numbers it
     * for the grid cache. */
    int *column_order, *column_rank;
} job;

typedef struct worker {
    job *job;
    pthread_t thread;
    coil_dicer dicer;
    coil_grid grid;
    coil_sample_buffer samples;
    coil_blend_buffer blend;    /* Hider "blend" only */
    coil_shading_env env;
    coil_render_stats stats;
    coil_rt_tracer tracer;      /* the ray-traced hider's per-thread buffers */
    coil_ray_opacity opacity;   /* shader opacity at shadow-ray hits (with an Embree scene) */
    int bucket;                 /* the bucket being rendered */
    int ok;
    double t_end;               /* when it took no more buckets */
    /* Workers lie side by side in one array: a cache line apart, one's
     * statistics (written a grid at a time) and the next one's dicer and
     * buffers (read all the time) are never in the same line. */
    unsigned char gap[64];
} worker;

/* Fails the job with msg (the first failure is the one kept) and wakes
 * whoever waits on it. */
void coil_render_job_fail(job *j, const char *msg);

/* The dicer's callback: dices, shades and samples one piece in the
 * worker's bucket (or samples the grid a neighbouring bucket kept). */
void coil_render_piece(void *worker, const coil_patch *patch, int nu, int nv, const float raster[4]);

/* The dicer's question before it dices a piece: is all of its bound
 * already covered, nearer, in the worker's samples? */
int coil_render_piece_hidden(void *worker, const coil_patch *piece, const float r[4], float znear);

#endif
