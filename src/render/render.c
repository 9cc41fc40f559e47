/* The render driver: scene -> top-level patches sorted into buckets ->
 * threads that split, dice, shade and sample each bucket -> filtered pixel
 * rows streamed to the output sinks in order.
 *
 * A patch overlapping several buckets is split in each, and a grid that
 * straddles them is shaded once and kept for the others (a bucket's pieces:
 * piece.c; the kept grids: grid_cache.c). Sample positions depend only on
 * the pixel, each bucket's work is done by one thread, and a kept grid is
 * what its bucket would have shaded, so the image does not depend on the
 * number of threads. Memory stays bounded: only a few rows of
 * buckets are in flight, and finished rows go straight to the files. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/context.h"
#include "filter/filter.h"
#include "hide/blend.h"
#include "hide/hider.h"
#include "image/image.h"
#include "raytrace/raytrace.h"
#include "render/buckets.h"
#include "render/raytrace_hider.h"
#include "render/grid_cache.h"
#include "render/job.h"
#include "render/outputs.h"
#include "render/render.h"
#include "render/tiles.h"
#include "reyes/dice.h"
#include "shade/shading.h"
#include "shadow/make.h"
#include "shadow/shadow.h"
#include "shadow/shadow_file.h"
#include "texture/texture.h"
#include "util/clock.h"
#include "util/mem.h"

void coil_render_settings_init(coil_render_settings *s)
{
    memset(s, 0, sizeof *s);
    s->write_files = 1;
}

void coil_render_job_fail(job *j, const char *msg)
{
    pthread_mutex_lock(&j->lock);
    if (!j->failed) {
        j->failed = 1;
        snprintf(j->error, sizeof j->error, "%s", msg);
    }
    pthread_cond_broadcast(&j->changed);
    pthread_mutex_unlock(&j->lock);
}

static int wait_for_strip(job *j, int row)
{
    if (j->mode != JOB_IMAGE) return 1;
    pthread_mutex_lock(&j->lock);
    while (!j->failed && row >= j->rows_written + STRIPS_IN_FLIGHT) pthread_cond_wait(&j->changed, &j->lock);
    int ok = !j->failed;
    pthread_mutex_unlock(&j->lock);
    return ok;
}

/* Renders bucket b (row-major), the place-th handed out. */
static void render_bucket(worker *w, int b, int place)
{
    job *j = w->job;
    int bxi = b % j->buckets.bx, byi = b / j->buckets.bx;
    int x0 = j->camera.x0 + bxi * j->buckets.size, y0 = j->camera.y0 + byi * j->buckets.size;
    int bw = j->buckets.size, bh = j->buckets.size;
    if (x0 + bw > j->camera.x1) bw = j->camera.x1 - x0;
    if (y0 + bh > j->camera.y1) bh = j->camera.y1 - y0;
    int rx = j->filter.radius_x, ry = j->filter.radius_y;
    w->bucket = place;
    double tb = coil_now_seconds();
    coil_samples_begin(&w->samples, x0 - rx, y0 - ry, bw + 2 * rx, bh + 2 * ry);
    if (j->hider == COIL_HIDER_BLEND) coil_blend_begin(&w->blend, x0, y0, bw, bh);
    w->dicer.region[0] = (float)(x0 - rx);
    w->dicer.region[1] = (float)(y0 - ry);
    w->dicer.region[2] = (float)(x0 + bw + rx);
    w->dicer.region[3] = (float)(y0 + bh + ry);
    uint64_t splits0 = w->dicer.splits, hidden0 = w->dicer.hidden_pieces;
    /* Splitting, bounding and dicing are this loop's time less the shading
     * and sampling timed inside it (two clock reads a grid, not six). */
    double td = coil_now_seconds(), inner0 = w->stats.seconds_shade + w->stats.seconds_sample;
    w->stats.seconds_bucket += td - tb;
    if (j->mode == JOB_IMAGE && j->hider == COIL_HIDER_RAYTRACE) {
        if (!coil_rt_trace_bucket(&w->tracer, &w->samples, &w->env, &w->stats))
            coil_render_job_fail(j, "out of memory tracing a bucket's rays");
        w->stats.seconds_sample += coil_now_seconds() - td;
    } else {
        /* A bucket can take long (a close-up of dense hair): interrupts are
         * looked at between its patches and, in shade_and_sample, its grids. */
        for (size_t k = j->buckets.start[b]; k < j->buckets.start[b + 1]; k++) {
            if (coil_context_cancelled(j->ctx, j->cancel)) break;
            coil_dice_patch(&w->dicer, &j->buckets.patches[j->buckets.items[k]], coil_render_piece, w);
        }
        w->stats.seconds_dice += coil_now_seconds() - td - (w->stats.seconds_shade + w->stats.seconds_sample - inner0);
    }
    if (coil_context_cancelled(j->ctx, j->cancel)) {
        coil_render_job_fail(j, "interrupted");
        return;
    }
    w->stats.splits += w->dicer.splits - splits0;
    w->stats.grids_occluded += w->dicer.hidden_pieces - hidden0;
    w->stats.sample_hits += w->samples.hits;
    w->stats.samples += (uint64_t)(bw * bh) * (uint64_t)w->samples.spp;

    double t0 = coil_now_seconds();
    if (j->mode == JOB_MAP) {
        if (!j->map->store(j->map->user, &w->samples, x0, y0, bw, bh)) coil_render_job_fail(j, j->map->store_failure);
    } else {
        coil_samples_resolve(&w->samples);
        strip *st = &j->strips[byi % STRIPS_IN_FLIGHT];
        int ox = x0 - j->camera.x0;
        coil_samples_filter(&w->samples, &j->filter, x0, y0, bw, bh, st->rgba + (size_t)ox * 4,
                            st->z + ox, j->width);
        if (j->hider == COIL_HIDER_BLEND) {
            w->stats.sample_hits += w->blend.nfrags;
            coil_blend_resolve(&w->blend, &w->samples, st->rgba + (size_t)ox * 4, st->z + ox, j->width);
        }
        pthread_mutex_lock(&j->lock);
        st->done++;
        if (st->done == j->buckets.bx) pthread_cond_broadcast(&j->changed);
        pthread_mutex_unlock(&j->lock);
    }
    w->stats.seconds_filter += coil_now_seconds() - t0;
    if (j->grid_cache) coil_grid_cache_bucket_done(j->grid_cache, place);
}

static int worker_init(worker *w, job *j);
static void worker_free(worker *w);

static void *worker_main(void *arg)
{
    worker *w = arg;
    job *j = w->job;
    /* Each thread sets up its own buffers, so that n threads do not wait
     * for n set-ups one after another before the first bucket (counted
     * with the buckets' starts). */
    double t_init = coil_now_seconds();
    int init_ok = worker_init(w, j);
    w->stats.seconds_bucket += coil_now_seconds() - t_init;
    if (!init_ok) {
        worker_free(w);
        pthread_mutex_lock(&j->lock);
        j->init_failed = 1;
        pthread_mutex_unlock(&j->lock);
        coil_render_job_fail(j, "out of memory for a render thread's buffers");
        return NULL;
    }
    w->ok = 1;
    for (;;) {
        int place = atomic_fetch_add(&j->next_bucket, 1);
        if (place >= j->buckets.count) break;
        if (coil_context_cancelled(j->ctx, j->cancel)) {
            coil_render_job_fail(j, "interrupted");
            break;
        }
        int row = place / j->buckets.bx;
        double t0 = coil_now_seconds();
        int ok = wait_for_strip(j, row);
        w->stats.seconds_wait += coil_now_seconds() - t0;
        if (!ok) break;
        render_bucket(w, row * j->buckets.bx + j->column_order[place % j->buckets.bx], place);
    }
    w->t_end = coil_now_seconds();
    return NULL;
}

/* w comes zeroed (run_job's calloc), its job and thread set. */
static int worker_init(worker *w, job *j)
{
    int max_w = j->buckets.size + 2 * j->filter.radius_x, max_h = j->buckets.size + 2 * j->filter.radius_y;
    if (!coil_dicer_init(&w->dicer, &j->camera, j->grid_size)) return 0;
    if (j->hider != COIL_HIDER_RAYTRACE || j->mode != JOB_IMAGE) {
        w->dicer.hidden = coil_render_piece_hidden;
        w->dicer.hidden_user = w;
    }
    /* Depth is linear across a micropolygon, so shadow maps need no more
     * than one per 2x2 texels. */
    if (j->mode != JOB_IMAGE) w->dicer.rate_scale = 4.0f;
    w->dicer.min_shading_rate = 1.0f / (float)(j->xs * j->ys);
    if (!coil_grid_init(&w->grid, j->grid_size)) return 0;
    if (!coil_samples_init(&w->samples, j->xs, j->ys, max_w, max_h, j->seed, j->camera.near_clip,
                           j->camera.far_clip))
        return 0;
    if (j->mode == JOB_MAP &&
        !coil_samples_depth_mode(&w->samples, j->map->opaque_threshold, j->map->keep_transparent, j->midpoint))
        return 0;
    if (j->mode == JOB_IMAGE && j->midpoint && !coil_samples_depth_mode(&w->samples, 1.0f, 1, 1)) return 0;
    if (j->cull_transparent && !coil_samples_cull_transparent(&w->samples)) return 0;
    /* Where grids are shared, a piece straddling buckets is diced whole
     * once rather than split at each bucket's edge and the parts shaded
     * apart; it is still split at the image's edge. */
    if (j->share_grids) w->dicer.split_region = j->image_region;
    if (!coil_shading_env_init(&w->env, j->scene, j->grid_size)) return 0;
    w->env.shadows = j->shadows;
    w->env.textures = j->ctx->textures;
    w->env.raytrace = j->rt;
    w->env.raytrace_all_shadows = j->raytrace_shadows;
    w->env.unlit = j->mode != JOB_IMAGE; /* depth passes shade opacity without lights */
    if (j->aov) {
        w->env.aov = j->aov->aov;
        w->env.output_name = j->aov->aov == COIL_AOV_OUTPUT ? j->aov->aov_name : NULL;
    }
    if (j->rt) {
        if (!coil_ray_opacity_init(&w->opacity, j->scene, j->ctx->textures)) return 0;
        w->env.rt_opacity = w->opacity.rt;
    }
    if (j->mode == JOB_IMAGE && j->hider == COIL_HIDER_RAYTRACE && !coil_rt_tracer_init(&w->tracer, j->rt, j->grid_size))
        return 0;
    if (j->hider == COIL_HIDER_BLEND &&
        !coil_blend_init(&w->blend, j->buckets.size, j->buckets.size,
                         j->scene->options.blend_order_pixel ? COIL_BLEND_ORDER_PIXEL : COIL_BLEND_ORDER_SEGMENT,
                         j->blend_max_bytes))
        return 0;
    return 1;
}

static void worker_free(worker *w)
{
    if (w->tracer.rt) coil_rt_tracer_free(&w->tracer);
    if (w->opacity.rt) coil_ray_opacity_free(&w->opacity);
    coil_dicer_free(&w->dicer);
    coil_grid_free(&w->grid);
    coil_samples_free(&w->samples);
    coil_blend_free(&w->blend);
    coil_shading_env_free(&w->env);
}

/* ---- outputs (render/outputs.c) ------------------------------------ */

/* The colour pass writes the colour displays and the in-memory image, after
 * Exposure and the imager; an output variable's pass only its display. */
static int write_strip(job *j, outputs *o, const strip *st, int y, int rows)
{
    if (!j->aov) coil_outputs_image_rows(&j->scene->options, st->rgba, (size_t)j->width * (size_t)rows);
    for (int i = 0; i < o->n; i++) {
        if (j->aov ? i != j->aov_sink : o->displays[i].aov != COIL_AOV_NONE) continue;
        if (coil_sink_write_rows(j->ctx, o->sinks[i], rows, st->rgba, st->z) != COIL_OK) {
            coil_render_job_fail(j, coil_context_error(j->ctx));
            return 0;
        }
    }
    if (o->image && !j->aov) {
        size_t px = (size_t)j->width * (size_t)rows;
        memcpy(o->image->rgba + (size_t)y * (size_t)j->width * 4, st->rgba, px * 4 * sizeof(float));
        memcpy(o->image->z + (size_t)y * (size_t)j->width, st->z, px * sizeof(float));
    }
    return 1;
}

/* ---- the entry point --------------------------------------------------- */

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 256 ? 256 : (int)n;
}

/* As MAX_IMAGE_PIXELS in image/sink.c: a 16384 x 16384 render. */
#define MAX_RENDER_PIXELS ((int64_t)1 << 28)

/* Image-pass settings: camera (narrowed to a farm tile), samples, filter, seed. */
static coil_status setup_image(coil_context *ctx, const coil_scene *scene, const coil_render_settings *s, int number,
                               coil_hider hider, job *j)
{
    const coil_options *opt = &scene->options;
    const float *crop = s->has_crop ? s->crop : opt->crop;
    /* One rule with CropWindow (rib/req_options.c): min < max on each axis. */
    if (s->has_crop && !(s->crop[0] < s->crop[1] && s->crop[2] < s->crop[3]))
        return coil_fail(ctx, COIL_ERROR_INPUT, "crop window %g %g %g %g: empty or inverted (want x0 < x1, y0 < y1)",
                         (double)s->crop[0], (double)s->crop[1], (double)s->crop[2], (double)s->crop[3]);
    coil_status st = coil_camera_init(ctx, &j->camera, opt, crop);
    if (st != COIL_OK) return st;
    /* The image sinks' limit (image/sink.c), checked before any shadow map
     * is made: Format allows 65536 a side, but not 65536 x 65536. */
    int64_t pixels = (int64_t)(j->camera.x1 - j->camera.x0) * (int64_t)(j->camera.y1 - j->camera.y0);
    if (pixels > MAX_RENDER_PIXELS)
        return coil_fail(ctx, COIL_ERROR_LIMIT, "an image of %d x %d pixels is over coil's limit of 2^28 pixels "
                         "(use a smaller Format or a CropWindow)", j->camera.x1 - j->camera.x0,
                         j->camera.y1 - j->camera.y0);
    st = coil_tile_setup(ctx, scene, s, &j->camera, &j->tile);
    if (st != COIL_OK) return st;
    j->xs = s->xsamples > 0 ? s->xsamples : opt->xsamples;
    j->ys = s->ysamples > 0 ? s->ysamples : opt->ysamples;
    if (j->xs < 1 || j->ys < 1 || j->xs > 64 || j->ys > 64)
        return coil_fail(ctx, COIL_ERROR_INPUT, "pixel samples %d x %d: each must be 1..64", j->xs, j->ys);
    coil_filter_kind kind = opt->filter;
    float fxw = opt->filter_xwidth, fyw = opt->filter_ywidth;
    if (s->filter) {
        if (!coil_filter_from_name(s->filter, &kind))
            return coil_fail(ctx, COIL_ERROR_INPUT,
                             "unknown filter \"%s\" (box, triangle, catmull-rom, gaussian, sinc)", s->filter);
        fxw = fyw = coil_filter_default_width(kind);
    }
    if (s->filter_xwidth > 0.0f) fxw = s->filter_xwidth;
    if (s->filter_ywidth > 0.0f) fyw = s->filter_ywidth;
    if (!(fxw >= COIL_FILTER_WIDTH_MIN && fxw <= COIL_FILTER_WIDTH_MAX && fyw >= COIL_FILTER_WIDTH_MIN &&
          fyw <= COIL_FILTER_WIDTH_MAX))
        return coil_fail(ctx, COIL_ERROR_INPUT, "filter width %g x %g: each must be %g..%g", fxw, fyw,
                         (double)COIL_FILTER_WIDTH_MIN, (double)COIL_FILTER_WIDTH_MAX);
    if (!coil_filter_table_init(&j->filter, kind, fxw, fyw))
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for the filter table");
    j->seed = coil_mix64(opt->seed) ^ s->seed;
    if (s->tile > 0)
        coil_tile_describe(&j->tile, s, number, j->xs, j->ys, coil_filter_name(kind), fxw, fyw, j->seed, hider);
    /* A depth pass for a zfile honours Hider "hidden" "depthfilter" "midpoint". */
    for (int i = 0; i < opt->ndisplays; i++)
        if (opt->displays[i].zfile && opt->depth_midpoint) j->midpoint = 1;
    return COIL_OK;
}

/* Shared by every pass: the bucket grid and lists (render/buckets.h), and
 * for image passes the rows of pixels in flight. */
static coil_status setup_buckets(coil_context *ctx, const coil_scene *scene, coil_prim_filter pf, coil_vec3 eye,
                                 int eye_is_direction, job *j)
{
    const coil_options *opt = &scene->options;
    j->scene = scene;
    int size = j->mode == JOB_MAP ? j->map->bucket_size : coil_image_bucket_size(opt);
    j->grid_size = opt->grid_size >= 4 && opt->grid_size <= 65536 ? opt->grid_size : 256;
    j->width = j->camera.x1 - j->camera.x0;
    j->height = j->camera.y1 - j->camera.y0;
    /* the last pass's lists, their memory reused */
    if (j->kept_lists) {
        j->buckets = *j->kept_lists;
        memset(j->kept_lists, 0, sizeof *j->kept_lists);
    }
    /* Blended curves are drawn in the order they come; every other hider's
     * result does not depend on it. */
    coil_status st = coil_buckets_build(ctx, scene, pf, eye, eye_is_direction, &j->camera, size, j->filter.radius_x,
                                        j->filter.radius_y, j->hider != COIL_HIDER_BLEND, j->threads, &j->buckets);
    if (st != COIL_OK) return st;
    if (j->mode == JOB_IMAGE) {
        /* One block for all the strips, in huge pages (util/mem.h): a few
         * faults rather than the hundreds that the workers' filters took at
         * once as they first wrote each strip (the frame workload's 2-thread
         * CPU time 5% less, its page faults 4,600 to 3,600). */
        size_t px = (size_t)j->width * (size_t)j->buckets.size, each;
        if (!coil_mul_size(px, 5, &each) || !coil_mul_size(each, STRIPS_IN_FLIGHT * sizeof(float), &j->strip_bytes))
            return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for image strips");
        j->strip_block = coil_pages_alloc(j->strip_bytes);
        if (!j->strip_block) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for image strips");
        for (int i = 0; i < STRIPS_IN_FLIGHT; i++) {
            j->strips[i].rgba = j->strip_block + each * (size_t)i;
            j->strips[i].z = j->strips[i].rgba + px * 4;
        }
    }
    return COIL_OK;
}

static void free_job(job *j)
{
    coil_filter_table_free(&j->filter);
    if (j->kept_lists) { /* for the next pass (what it held unless set-up took it: nothing) */
        coil_buckets held = *j->kept_lists;
        *j->kept_lists = j->buckets;
        j->buckets = held;
    }
    coil_buckets_free(&j->buckets);
    coil_pages_free(j->strip_block, j->strip_bytes);
    j->strip_block = NULL;
}

static void add_stats(coil_render_stats *total, const coil_render_stats *w)
{
    total->splits += w->splits;
    total->grids += w->grids;
    total->micropolygons += w->micropolygons;
    total->shaded_points += w->shaded_points;
    total->samples += w->samples;
    total->sample_hits += w->sample_hits;
    total->seconds_dice += w->seconds_dice;
    total->seconds_shade += w->seconds_shade;
    total->seconds_sample += w->seconds_sample;
    total->seconds_filter += w->seconds_filter;
    total->seconds_bucket += w->seconds_bucket;
    total->seconds_wait += w->seconds_wait;
    total->grids_occluded += w->grids_occluded;
    total->grids_reused += w->grids_reused;
    total->seconds_idle += w->seconds_idle;
}

/* Whether samples may stop taking surfaces behind transparent layers that
 * already hide them (hide/hider.h: the colour is the same, but the nearest
 * opaque depth behind them is not found). Only in image passes of the
 * stochastic hider whose depth nothing reads: no output of the pass stores
 * z and no in-memory image is asked for. (Blended curves test the depth;
 * maps never keep or keep all transparent fragments.) */
static int depth_unread(const job *j, const outputs *out)
{
    if (j->mode != JOB_IMAGE || j->hider != COIL_HIDER_HIDDEN || j->midpoint || !out || out->image) return 0;
    for (int i = 0; i < out->n; i++) {
        const coil_display *d = &out->displays[i];
        if (j->aov ? i != j->aov_sink : d->aov != COIL_AOV_NONE) continue; /* another pass's */
        if (d->zfile || (d->channels & COIL_CHANNEL_Z)) return 0;
    }
    return 1;
}

/* A row's n columns in the order they are handed out: cut into `threads`
 * spans (each at least two columns), the spans' first columns, then their
 * second ones, and so on; on one thread, left to right. */
static void order_columns(int n, int threads, int *order, int *rank)
{
    int spans = threads < n / 2 ? threads : n / 2;
    if (spans < 1) spans = 1;
    int i = 0;
    for (int k = 0; i < n; k++)
        for (int s = 0; s < spans; s++) {
            int first = (int)((long long)n * s / spans), end = (int)((long long)n * (s + 1) / spans);
            if (first + k < end) order[i++] = first + k;
        }
    for (i = 0; i < n; i++) rank[order[i]] = i;
}

/* Runs a set-up job on nthreads workers. In image passes this thread hands
 * finished strips to `out`, top to bottom. */
static coil_status run_job(coil_context *ctx, job *j, int nthreads, outputs *out,
                           const coil_render_settings *settings, coil_render_stats *stats)
{
    if (nthreads > j->buckets.count) nthreads = j->buckets.count > 0 ? j->buckets.count : 1;
    /* Each worker holds a sample buffer for a bucket and its filter margin
     * (hider.c: at most about 60 bytes a sample) and grid-sized shading arrays
     * (grid.c, env.c: about 400 bytes a point). Big buckets times many
     * samples can exceed the limit: use fewer threads, or refuse. */
    double per_worker = (double)(j->buckets.size + 2 * j->filter.radius_x) *
                            (double)(j->buckets.size + 2 * j->filter.radius_y) * (double)j->xs * (double)j->ys * 60.0 +
                        (double)j->grid_size * 400.0;
    coil_status lim = coil_check_memory(ctx, per_worker, "a render thread (its sample and grid buffers)");
    if (lim != COIL_OK) return lim;
    double fit = (double)ctx->memory_limit / per_worker;
    if (fit < (double)nthreads) {
        coil_warn(ctx, "warning: the sample buffers of %d threads would exceed the memory limit; using %d",
                  nthreads, (int)fit);
        nthreads = (int)fit;
    }
    /* Blend fragments (hide/blend.h) may take half of each worker's share. */
    j->blend_max_bytes = ctx->memory_limit / (size_t)nthreads / 2;
    j->cull_transparent = depth_unread(j, out);
    worker *workers = coil_calloc((size_t)nthreads, sizeof *workers);
    j->column_order = coil_alloc((size_t)(j->buckets.bx > 0 ? j->buckets.bx : 1), 2 * sizeof(int));
    if (!workers || !j->column_order) {
        free(workers);
        free(j->column_order);
        j->column_order = NULL;
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for threads");
    }
    j->column_rank = j->column_order + (j->buckets.bx > 0 ? j->buckets.bx : 1);
    order_columns(j->buckets.bx, nthreads, j->column_order, j->column_rank);
    /* Grids that straddle buckets are shaded once (render/grid_cache.h);
     * without the memory for it each bucket shades its own. The blend
     * hider's curves and the ray tracer do not dice into buckets' grids. */
    j->grid_cache = NULL;
    j->share_grids = !(j->mode == JOB_IMAGE && j->hider != COIL_HIDER_HIDDEN);
    /* the whole frame's, not a crop window's or a farm tile's: their pieces
     * are then the whole image's, and so are their pixels */
    j->image_region[0] = (float)-j->filter.radius_x;
    j->image_region[1] = (float)-j->filter.radius_y;
    j->image_region[2] = (float)(j->camera.xres + j->filter.radius_x);
    j->image_region[3] = (float)(j->camera.yres + j->filter.radius_y);
    if (j->share_grids && j->buckets.count > 1) {
        size_t cap = ctx->memory_limit / 16;
        j->grid_cache = coil_grid_cache_new(j->buckets.count, j->grid_size, cap < GRID_CACHE_BYTES ? cap : GRID_CACHE_BYTES);
    }
    /* each worker sets up its buffers in its own thread (worker_main) */
    coil_status st = COIL_OK;
    int started = 0;
    pthread_mutex_init(&j->lock, NULL);
    pthread_cond_init(&j->changed, NULL);
    atomic_init(&j->next_bucket, 0);
    for (int i = 0; i < nthreads; i++) {
        workers[i].job = j;
        if (pthread_create(&workers[i].thread, NULL, worker_main, &workers[i]) != 0) {
            coil_render_job_fail(j, "could not start a render thread");
            break;
        }
        started++;
    }
    for (int row = 0; j->mode == JOB_IMAGE && row < j->buckets.by; row++) {
        strip *sp = &j->strips[row % STRIPS_IN_FLIGHT];
        pthread_mutex_lock(&j->lock);
        while (!j->failed && sp->done < j->buckets.bx) pthread_cond_wait(&j->changed, &j->lock);
        int failed = j->failed;
        pthread_mutex_unlock(&j->lock);
        if (failed) break;
        int y = row * j->buckets.size;
        int rows = j->buckets.size;
        if (y + rows > j->height) rows = j->height - y;
        double t0 = coil_now_seconds();
        if (!write_strip(j, out, sp, y, rows)) break;
        double t_write = coil_now_seconds() - t0;
        stats->seconds_output += t_write;
        /* every bucket is done once the last strip is: its writing is a serial tail */
        if (row == j->buckets.by - 1) stats->seconds_output_tail += t_write;
        pthread_mutex_lock(&j->lock);
        sp->done = 0;
        j->rows_written = row + 1;
        pthread_cond_broadcast(&j->changed);
        pthread_mutex_unlock(&j->lock);
        if (settings && settings->progress)
            settings->progress(settings->progress_user, (double)(row + 1) / (double)j->buckets.by);
    }
    for (int i = 0; i < started; i++) pthread_join(workers[i].thread, NULL);
    /* a worker out of buckets waits for the others: time the stages do not hold */
    double last_end = 0.0;
    for (int i = 0; i < started; i++)
        if (workers[i].ok && workers[i].t_end > last_end) last_end = workers[i].t_end;
    for (int i = 0; i < started; i++)
        if (workers[i].ok) workers[i].stats.seconds_idle += last_end - workers[i].t_end;
    pthread_mutex_destroy(&j->lock);
    pthread_cond_destroy(&j->changed);
    if (j->failed) st = coil_fail(ctx, j->init_failed ? COIL_ERROR_NOMEM : COIL_ERROR_RENDER, "%s", j->error);
    for (int i = 0; i < nthreads; i++) {
        if (!workers[i].ok) continue;
        add_stats(stats, &workers[i].stats);
        worker_free(&workers[i]);
    }
    free(workers);
    free(j->column_order);
    j->column_order = j->column_rank = NULL;
    stats->grids_reused += coil_grid_cache_hits(j->grid_cache);
    coil_grid_cache_free(j->grid_cache);
    j->grid_cache = NULL;
    if (stats->threads < started) stats->threads = started;
    return st;
}

/* ---- passes from lights (shadow/make.c decides what they are) ---------- */

/* What a map pass needs from the renderer besides the pass itself. */
typedef struct map_renderer {
    coil_context *ctx;
    const coil_scene *scene;
    int threads;
    const volatile sig_atomic_t *cancel;
    coil_buckets *lists; /* the render's bucket lists, built anew each pass */
} map_renderer;

static coil_status draw_map_pass(void *renderer, const coil_map_pass *pass, coil_render_stats *stats)
{
    const map_renderer *r = renderer;
    coil_context *ctx = r->ctx;
    job *j = coil_calloc(1, sizeof *j);
    if (!j) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for a shadow map");
    j->ctx = ctx;
    j->mode = JOB_MAP;
    j->map = pass;
    j->cancel = r->cancel; /* a big shadow map takes long too: SIGINT stops it */
    j->camera = pass->camera;
    j->xs = j->ys = pass->samples;
    j->seed = pass->seed;
    j->midpoint = pass->midpoint;
    coil_status st = COIL_OK;
    if (!coil_filter_table_init(&j->filter, COIL_FILTER_BOX, 1.0f, 1.0f))
        st = coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for a shadow map");
    j->threads = r->threads;
    j->kept_lists = r->lists;
    if (st == COIL_OK) st = setup_buckets(ctx, r->scene, pass->prims, pass->eye, pass->eye_is_direction, j);
    if (st == COIL_OK) st = run_job(ctx, j, r->threads, NULL, NULL, stats);
    free_job(j);
    free(j);
    return st;
}

static coil_status shadow_maps(coil_context *ctx, const coil_scene *scene, int threads, coil_light_shadows *shadows,
                               const volatile sig_atomic_t *cancel, coil_buckets *lists, coil_render_stats *stats)
{
    map_renderer r = {ctx, scene, threads, cancel, lists};
    return coil_shadow_make_maps(ctx, scene, draw_map_pass, &r, shadows, stats);
}

coil_status coil_render_shadow_maps(coil_context *ctx, const coil_scene *scene, int threads,
                                    coil_light_shadows *shadows, coil_render_stats *stats)
{
    coil_buckets lists;
    memset(&lists, 0, sizeof lists);
    coil_status st = shadow_maps(ctx, scene, threads, shadows, NULL, &lists, stats);
    coil_buckets_free(&lists);
    return st;
}

/* ---- the entry point --------------------------------------------------- */

/* The hider of a frame: the settings' (--hider), else the scene's Hider,
 * else REYES's "hidden". */
static coil_hider frame_hider(const coil_scene *scene, const coil_render_settings *settings)
{
    if (settings->hider != COIL_HIDER_DEFAULT) return settings->hider;
    if (scene->options.hider != COIL_HIDER_DEFAULT) return scene->options.hider;
    return COIL_HIDER_HIDDEN;
}

/* The hider dispatch point: after the shadow maps, "hidden" (REYES) sorts
 * every primitive into the buckets and samples them; another hider
 * (src/hide/) takes the image pass over here, writing the same strips to
 * the same outputs. */
static coil_status image_pass(coil_context *ctx, const coil_scene *scene, coil_hider hider, job *j, int nthreads,
                              outputs *out, const coil_render_settings *settings, double t_start,
                              coil_render_stats *stats)
{
    coil_status st = COIL_OK;
    j->hider = hider;
    j->threads = nthreads;
    /* The Embree scene serves the ray-traced hider and ray-traced shadows
     * under any hider (src/raytrace/). */
    if (hider == COIL_HIDER_RAYTRACE || coil_rt_shadows_wanted(scene, j->raytrace_shadows))
        st = coil_rt_scene_build(ctx, scene, &j->camera, scene->options.round_curves ? COIL_RT_CURVES_ROUND : COIL_RT_CURVES_FLAT,
                                 nthreads, NULL, &j->rt);
    switch (hider) {
    default: /* the ray-traced hider uses the buckets but not their patch lists */
        if (st == COIL_OK)
            st = setup_buckets(ctx, scene, hider == COIL_HIDER_RAYTRACE ? COIL_PRIMS_NONE : COIL_PRIMS_ALL,
                               v3(0, 0, j->camera.perspective ? 0.0f : 1.0f), !j->camera.perspective, j);
        break;
    }
    if (st == COIL_OK && settings->tile > 0)
        st = coil_tile_outputs_open(ctx, settings, &j->tile, j->width, j->height, out);
    else if (st == COIL_OK)
        st = coil_outputs_open(ctx, scene, settings, &j->camera, j->width, j->height, out);
    stats->seconds_setup = coil_now_seconds() - t_start - stats->seconds_shadow;
    stats->seconds_bound = j->buckets.seconds_bound;
    if (st == COIL_OK) st = run_job(ctx, j, nthreads, out, settings, stats);
    /* Each output variable's display: the same buckets again, its variable
     * in place of colour (docs/scene-format.md, "Arbitrary output variables"). */
    for (int i = 0; st == COIL_OK && i < out->n; i++) {
        if (out->displays[i].aov == COIL_AOV_NONE) continue;
        j->aov = &out->displays[i];
        j->aov_sink = i;
        j->rows_written = 0;
        st = run_job(ctx, j, nthreads, out, settings, stats);
    }
    j->aov = NULL;
    if (st == COIL_OK && j->rt) st = coil_rt_scene_check(ctx, j->rt);
    coil_rt_scene_free(j->rt);
    j->rt = NULL;
    return st;
}

static coil_status render_frame(coil_context *ctx, const coil_scene *scene, const coil_render_settings *settings,
                                int number, coil_render_stats *stats_out)
{
    double t_start = coil_now_seconds();
    coil_render_stats stats;
    memset(&stats, 0, sizeof stats);
    stats.primitives = (uint64_t)scene->nprims;
    int nthreads = settings->threads > 0 ? settings->threads : default_threads();

    coil_light_shadows *shadows = coil_calloc((size_t)(scene->nlights ? scene->nlights : 1), sizeof *shadows);
    job *j = coil_calloc(1, sizeof *j);
    if (!j || !shadows) {
        free(j);
        free(shadows);
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory starting the render");
    }
    j->ctx = ctx;
    j->mode = JOB_IMAGE;
    j->shadows = shadows;
    j->cancel = settings->cancel;
    /* the shadow passes' and the image's bucket lists, one after another in the same memory */
    coil_buckets lists;
    memset(&lists, 0, sizeof lists);
    j->kept_lists = &lists;
    outputs out;
    memset(&out, 0, sizeof out);
    coil_hider hider = frame_hider(scene, settings);
    coil_status st = setup_image(ctx, scene, settings, number, hider, j);
    /* with --raytrace-shadows no map is read or made: rays replace them */
    j->raytrace_shadows = settings->raytrace_shadows;
    if (st == COIL_OK && !j->raytrace_shadows) st = coil_load_shadow_files(ctx, scene, shadows);
    if (st == COIL_OK && !j->raytrace_shadows) st = shadow_maps(ctx, scene, nthreads, shadows, settings->cancel, &lists, &stats);
    if (st == COIL_OK) st = image_pass(ctx, scene, hider, j, nthreads, &out, settings, t_start, &stats);
    /* A texture a shader named could not be read: no image is written. */
    char texture_error[COIL_ERROR_MAX];
    if (coil_texture_cache_take_failure(ctx->textures, texture_error, sizeof texture_error) && st == COIL_OK)
        st = coil_fail(ctx, COIL_ERROR_INPUT, "%s", texture_error);
    if (st == COIL_OK) {
        double t0 = coil_now_seconds();
        st = coil_outputs_finish(ctx, &out, settings);
        double t_finish = coil_now_seconds() - t0;
        stats.seconds_output += t_finish;
        stats.seconds_output_tail += t_finish;
    } else {
        coil_outputs_abort(&out);
    }
    free_job(j);
    free(j);
    coil_buckets_free(&lists);
    for (int i = 0; i < scene->nlights; i++) coil_light_shadows_free(&shadows[i]);
    free(shadows);
    stats.seconds_total = coil_now_seconds() - t_start;
    if (stats_out) *stats_out = stats;
    return st;
}

static coil_status run_make_shadow(coil_context *ctx, const coil_make_shadow_step *steps, int n)
{
    for (int i = 0; i < n; i++) {
        coil_status st = coil_make_shadow(ctx, steps[i].zfile, steps[i].map);
        if (st != COIL_OK && steps[i].path)
            return coil_fail_locate(ctx, st, steps[i].path, steps[i].line, steps[i].col, "MakeShadow");
        if (st != COIL_OK) return st;
    }
    return COIL_OK;
}

static void sum_stats(coil_render_stats *total, const coil_render_stats *frame)
{
    add_stats(total, frame);
    total->primitives += frame->primitives;
    total->seconds_setup += frame->seconds_setup;
    total->seconds_bound += frame->seconds_bound;
    total->seconds_shadow += frame->seconds_shadow;
    total->seconds_output += frame->seconds_output;
    total->seconds_output_tail += frame->seconds_output_tail;
    if (frame->threads > total->threads) total->threads = frame->threads;
}

/* Renders every frame in order, running MakeShadow requests where they
 * stand between frames; the output override and the in-memory image
 * concern the last frame, the default output every frame without a Display. */
coil_status coil_render(coil_context *ctx, const coil_scene *scene, const coil_render_settings *settings,
                        coil_render_stats *stats_out)
{
    double t_start = coil_now_seconds();
    coil_render_settings defaults;
    if (!settings) {
        coil_render_settings_init(&defaults);
        settings = &defaults;
    }
    if (settings->image_out) *settings->image_out = NULL;
    coil_render_stats total;
    memset(&total, 0, sizeof total);
    ctx->error[0] = '\0'; /* a success leaves no earlier failure's message */
    coil_status st = coil_frames_check(ctx, settings, scene);
    if (st == COIL_OK) st = coil_outputs_check(ctx, scene, settings);
    const coil_scene *last = coil_frame_last_wanted(settings, scene);
    int number = 0;
    for (const coil_scene *frame = scene; frame && st == COIL_OK; frame = frame->next_frame) {
        coil_render_settings s = *settings;
        if (frame != last) {
            s.output = NULL;
            s.image_out = NULL;
            s.progress = NULL;
        }
        if (coil_frame_writes_only_zfiles(&frame->options)) s.tile = 0; /* a tile is of the image, not a depth map */
        char buf[4096];
        int wanted = coil_frame_wanted(settings, frame, ++number);
        int make_shadow = coil_frame_runs_make_shadow(settings, frame, number);
        const char *fallback = coil_frame_default_output(settings, frame, number, frame == last, buf, sizeof buf);
        if (fallback) s.output = fallback;
        /* Frames already finished stay written; the rest are not started. */
        if (coil_context_cancelled(ctx, settings->cancel)) {
            st = coil_fail(ctx, COIL_ERROR_RENDER, "interrupted");
            break;
        }
        if (make_shadow) st = run_make_shadow(ctx, frame->before, frame->nbefore);
        coil_render_stats stats;
        memset(&stats, 0, sizeof stats);
        if (st == COIL_OK && wanted) st = render_frame(ctx, frame, &s, number, &stats);
        sum_stats(&total, &stats);
        if (st == COIL_OK && make_shadow) st = run_make_shadow(ctx, frame->after, frame->nafter);
    }
    atomic_store(&ctx->cancel_requested, 0);
    total.seconds_total = coil_now_seconds() - t_start;
    if (stats_out) *stats_out = total;
    return st;
}
