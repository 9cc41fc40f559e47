#include "state/curly_maps.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "coil/shader.h"
#include "hair/layers.h"
#include "util/parallel.h"
#include "image/image.h"
#include "util/mem.h"

int coil_curly_map_name(char *buf, size_t size, const char *prefix, coil_curly_map_kind kind, int k, int file)
{
    int n = snprintf(buf, size, "%s.%s.%02d%s", prefix, kind == COIL_CURLY_OPACITY ? "opacity" : "tangent", k,
                     file ? ".exr" : "");
    return n >= 0 && (size_t)n < size;
}

/* One layer's maps: called for k = 1..n with the slice's pixels. */
typedef coil_status (*layer_fn)(void *user, int k, int res, const float *opacity, const float *tangent, char *err,
                                size_t errlen);

/* Layers first .. first + count - 1 sliced side by side, layer first + i
 * into buffer i: slices only read the tile, so any thread count gives the
 * same pixels. */
typedef struct slice_job {
    const coil_curly_tile *tile;
    int first, nlayers;
    float **opacity, **tangent;
} slice_job;

static int slice_some(void *user, int begin, int end)
{
    const slice_job *job = user;
    for (int i = begin; i < end; i++)
        coil_curly_slice(job->tile, (float)(job->first + i) / (float)job->nlayers, job->opacity[i], job->tangent[i]);
    return 1;
}

/* Checks, builds the tile and slices it at k / n for every layer, a batch
 * of `threads` layers at a time, handing them to fn in order. The maps'
 * memory (with a third more for mip-map pyramids) and the batch's buffers
 * must fit. */
static coil_status each_layer(const coil_curly_params *p, int nlayers, size_t memory_limit, int threads, layer_fn fn,
                              void *user, char *err, size_t errlen)
{
    if (nlayers < 1 || nlayers > COIL_HAIR_LAYERS_MAX) {
        snprintf(err, errlen, "%d layers: the count must be from 1 to %d", nlayers, COIL_HAIR_LAYERS_MAX);
        return nlayers > COIL_HAIR_LAYERS_MAX ? COIL_ERROR_LIMIT : COIL_ERROR_INPUT;
    }
    coil_status st = coil_curly_params_check(p, err, errlen);
    if (st != COIL_OK) return st;
    size_t npix = (size_t)p->resolution * (size_t)p->resolution;
    int batch = coil_parallel_thread_count(threads);
    if (batch > nlayers) batch = nlayers;
    if (batch > 64) batch = 64;
    size_t bytes = coil_curly_maps_bytes(p, nlayers);
    double buffers = (double)batch * (double)npix * 4.0 * sizeof(float);
    if (bytes == 0 || (double)bytes + buffers > (double)(memory_limit / 4 * 3)) {
        snprintf(err, errlen, "the curly maps of %d layers at %dx%d are over the memory limit of %zu bytes", nlayers,
                 p->resolution, p->resolution, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    if (coil_curly_work(p, nlayers) > COIL_CURLY_MAX_WORK) {
        snprintf(err, errlen,
                 "curly maps of %d layers, %d splines at %dx%d with strand radius %g are over coil's work limit "
                 "(fewer layers, splines, pixels or a thinner strand)",
                 nlayers, p->density, p->resolution, p->resolution, (double)p->strand_radius);
        return COIL_ERROR_LIMIT;
    }
    coil_curly_tile tile;
    st = coil_curly_tile_build(p, memory_limit, &tile, err, errlen);
    if (st != COIL_OK) return st;
    float *opacity[64] = {0}, *tangent[64] = {0};
    for (int i = 0; i < batch && st == COIL_OK; i++) {
        opacity[i] = coil_alloc(npix, sizeof **opacity);
        tangent[i] = coil_alloc(npix, 3 * sizeof **tangent);
        if (!opacity[i] || !tangent[i]) {
            snprintf(err, errlen, "out of memory for the curly maps");
            st = COIL_ERROR_NOMEM;
        }
    }
    for (int first = 1; first <= nlayers && st == COIL_OK; first += batch) {
        int count = nlayers - first + 1 < batch ? nlayers - first + 1 : batch;
        slice_job job = {&tile, first, nlayers, opacity, tangent};
        (void)coil_parallel(count, batch, 1, slice_some, &job); /* slices cannot fail */
        for (int i = 0; i < count && st == COIL_OK; i++) st = fn(user, first + i, p->resolution, opacity[i], tangent[i], err, errlen);
    }
    for (int i = 0; i < batch; i++) {
        free(opacity[i]);
        free(tangent[i]);
    }
    coil_curly_tile_free(&tile);
    return st;
}

typedef struct register_job {
    coil_context *ctx;
    const char *prefix;
} register_job;

static coil_status register_layer(void *user, int k, int res, const float *opacity, const float *tangent, char *err,
                                  size_t errlen)
{
    register_job *job = user;
    char name[1024];
    for (int kind = 0; kind < 2; kind++) {
        if (!coil_curly_map_name(name, sizeof name, job->prefix, (coil_curly_map_kind)kind, k, 0)) {
            snprintf(err, errlen, "curly map name \"%s\" is too long", job->prefix);
            return COIL_ERROR_INPUT;
        }
        coil_status st = coil_texture_register(job->ctx, name, res, res, kind == COIL_CURLY_OPACITY ? 1 : 3,
                                               kind == COIL_CURLY_OPACITY ? opacity : tangent, COIL_WRAP_PERIODIC,
                                               COIL_WRAP_PERIODIC);
        if (st != COIL_OK) {
            snprintf(err, errlen, "curly map \"%s\": %s", name, coil_context_error(job->ctx));
            return st;
        }
    }
    return COIL_OK;
}

coil_status coil_curly_maps_register(coil_context *ctx, const char *prefix, const coil_curly_params *params,
                                     int nlayers, char *err, size_t errlen)
{
    register_job job = {ctx, prefix};
    return each_layer(params, nlayers, coil_context_memory_limit(ctx), coil_context_threads(ctx), register_layer, &job,
                      err, errlen);
}

typedef struct write_job {
    coil_context *ctx;
    const char *prefix;
    float *rgba;
} write_job;

static coil_status write_exr(coil_context *ctx, const char *path, int res, const float *rgba, char *err,
                             size_t errlen)
{
    coil_display d;
    memset(&d, 0, sizeof d);
    d.path = path;
    d.format = COIL_DISPLAY_EXR;
    d.channels = COIL_CHANNEL_RGB;
    d.bits = 16;
    coil_image_sink *sink = NULL;
    coil_status st = coil_sink_open(ctx, &d, res, res, &sink);
    if (st == COIL_OK) {
        st = coil_sink_write_rows(ctx, sink, res, rgba, NULL);
        if (st == COIL_OK) st = coil_sink_finish(ctx, sink);
        else coil_sink_abort(sink);
    }
    if (st != COIL_OK) snprintf(err, errlen, "%s", coil_context_error(ctx));
    return st;
}

static coil_status write_layer(void *user, int k, int res, const float *opacity, const float *tangent, char *err,
                               size_t errlen)
{
    write_job *job = user;
    size_t npix = (size_t)res * (size_t)res;
    char path[1024];
    for (int kind = 0; kind < 2; kind++) {
        if (!coil_curly_map_name(path, sizeof path, job->prefix, (coil_curly_map_kind)kind, k, 1)) {
            snprintf(err, errlen, "curly map name \"%s\" is too long", job->prefix);
            return COIL_ERROR_INPUT;
        }
        for (size_t i = 0; i < npix; i++) {
            float *q = job->rgba + 4 * i;
            for (int c = 0; c < 3; c++) q[c] = kind == COIL_CURLY_OPACITY ? opacity[i] : tangent[3 * i + c];
            q[3] = 1.0f;
        }
        char why[512] = "";
        coil_status st = write_exr(job->ctx, path, res, job->rgba, why, sizeof why);
        if (st != COIL_OK) {
            snprintf(err, errlen, "cannot write '%s': %s", path, why);
            return st;
        }
    }
    return COIL_OK;
}

coil_status coil_curly_maps_write(coil_context *ctx, const char *prefix, const coil_curly_params *params,
                                  int nlayers, char *err, size_t errlen)
{
    size_t npix;
    if (!coil_mul_size((size_t)params->resolution, (size_t)params->resolution, &npix) || params->resolution < 1) {
        snprintf(err, errlen, "bad curly map resolution %d", params->resolution);
        return COIL_ERROR_INPUT;
    }
    write_job job = {ctx, prefix, NULL};
    coil_status st = coil_curly_params_check(params, err, errlen);
    if (st != COIL_OK) return st;
    job.rgba = coil_alloc(npix, 4 * sizeof *job.rgba);
    if (!job.rgba) {
        snprintf(err, errlen, "out of memory for the curly maps");
        return COIL_ERROR_NOMEM;
    }
    st = each_layer(params, nlayers, coil_context_memory_limit(ctx), coil_context_threads(ctx), write_layer, &job, err,
                    errlen);
    free(job.rgba);
    return st;
}
