/* The context's texture cache: textures by name, shared by the rendering
 * threads. A texture is read whole, with all its levels, the first time it
 * is named, under the cache's lock; its memory counts against the context's
 * memory limit. Lookups themselves take no lock: a texture never changes
 * once it is in the cache. What is read does not depend on which thread
 * asks first, so images are the same for any thread count. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/context.h"
#include "texture/texture.h"
#include "util/array.h"
#include "util/mem.h"

coil_texture_cache *coil_texture_cache_new(const size_t *limit)
{
    coil_texture_cache *cache = coil_calloc(1, sizeof *cache);
    if (!cache) return NULL;
    if (pthread_mutex_init(&cache->lock, NULL) != 0) {
        free(cache);
        return NULL;
    }
    cache->limit = limit;
    return cache;
}

void coil_texture_cache_free(coil_texture_cache *cache)
{
    if (!cache) return;
    for (int i = 0; i < cache->count; i++) {
        free(cache->entries[i].name);
        coil_texture_free(cache->entries[i].tex);
    }
    free(cache->entries);
    pthread_mutex_destroy(&cache->lock);
    free(cache);
}

static coil_texture_entry *find_entry(coil_texture_cache *cache, const char *name)
{
    for (int i = 0; i < cache->count; i++)
        if (strcmp(cache->entries[i].name, name) == 0) return &cache->entries[i];
    return NULL;
}

static coil_texture_entry *add_entry(coil_texture_cache *cache, const char *name)
{
    if (COIL_ARRAY_RESERVE(cache->entries, &cache->cap, (size_t)cache->count + 1, 0) != COIL_OK) return NULL;
    char *copy = coil_strdup(name);
    if (!copy) return NULL;
    coil_texture_entry *e = &cache->entries[cache->count++];
    e->name = copy;
    e->tex = NULL;
    return e;
}

static double remaining(const coil_texture_cache *cache)
{
    double limit = cache->limit ? (double)*cache->limit : 0.0;
    return limit - (double)cache->bytes;
}

/* With the lock held. `remember_failure`: keep a failed read in the cache so
 * a render does not retry the file on every grid. */
static const coil_texture *get_locked(coil_texture_cache *cache, const char *name, int remember_failure,
                                      coil_status *status, char *err, size_t errlen)
{
    coil_texture_entry *e = find_entry(cache, name);
    if (e && (e->tex || remember_failure)) {
        if (!e->tex) {
            *status = COIL_ERROR_INPUT;
            snprintf(err, errlen, "texture \"%s\" could not be read", name);
        }
        return e->tex;
    }
    coil_texture *tex = NULL;
    *status = coil_texture_read_file(name, remaining(cache), &tex, err, errlen);
    if (*status == COIL_ERROR_LIMIT && cache->limit) {
        size_t n = strlen(err);
        snprintf(err + n, errlen > n ? errlen - n : 0,
                 " (textures already hold %.3g MiB of the memory limit of %.3g MiB; raise it with --max-memory)",
                 (double)cache->bytes / (1024.0 * 1024.0), (double)*cache->limit / (1024.0 * 1024.0));
    }
    if (*status != COIL_OK && !remember_failure) return NULL;
    if (!e) e = add_entry(cache, name);
    if (!e) {
        coil_texture_free(tex);
        *status = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory for texture \"%s\"", name);
        return NULL;
    }
    e->tex = tex;
    if (tex) cache->bytes += tex->bytes;
    return tex;
}

const coil_texture *coil_texture_cache_get(coil_texture_cache *cache, const char *name, coil_status *status,
                                           char *err, size_t errlen)
{
    pthread_mutex_lock(&cache->lock);
    const coil_texture *tex = get_locked(cache, name, 0, status, err, errlen);
    pthread_mutex_unlock(&cache->lock);
    return tex;
}

int coil_texture_cache_take_failure(coil_texture_cache *cache, char *err, size_t errlen)
{
    if (!cache) return 0;
    pthread_mutex_lock(&cache->lock);
    int failed = cache->failed;
    if (failed) snprintf(err, errlen, "%s", cache->error);
    cache->failed = 0;
    /* Forget the failures, so a later render (after the file appears, or
     * with a higher limit) tries again. */
    int kept = 0;
    for (int i = 0; i < cache->count; i++) {
        if (cache->entries[i].tex) cache->entries[kept++] = cache->entries[i];
        else free(cache->entries[i].name);
    }
    cache->count = kept;
    pthread_mutex_unlock(&cache->lock);
    return failed;
}

/* ---- the public API ---------------------------------------------------- */

const coil_texture *coil_texture_cache_render_get(coil_texture_cache *cache, const char *name)
{
    if (!cache || !name || !name[0]) return NULL;
    pthread_mutex_lock(&cache->lock);
    coil_status st = COIL_OK;
    char err[sizeof cache->error];
    err[0] = '\0';
    const coil_texture *tex = get_locked(cache, name, 1, &st, err, sizeof err);
    if (!tex && !cache->failed) {
        cache->failed = 1;
        snprintf(cache->error, sizeof cache->error, "%s", err[0] ? err : "texture could not be read");
    }
    pthread_mutex_unlock(&cache->lock);
    return tex;
}

coil_status coil_texture_open(coil_context *ctx, const char *name, const coil_texture **out)
{
    if (out) *out = NULL;
    if (!ctx) return COIL_ERROR_INPUT;
    if (!name || !name[0]) return coil_fail(ctx, COIL_ERROR_INPUT, "empty texture name");
    if (!ctx->textures) return coil_fail(ctx, COIL_ERROR_NOMEM, "no texture cache");
    coil_status st = COIL_OK;
    char err[COIL_ERROR_MAX] = "";
    const coil_texture *tex = coil_texture_cache_get(ctx->textures, name, &st, err, sizeof err);
    if (!tex) return coil_fail(ctx, st == COIL_OK ? COIL_ERROR_INPUT : st, "%s", err);
    if (out) *out = tex;
    return COIL_OK;
}

coil_status coil_texture_register(coil_context *ctx, const char *name, int width, int height, int channels,
                                  const float *pixels, coil_texture_wrap swrap, coil_texture_wrap twrap)
{
    if (!ctx) return COIL_ERROR_INPUT;
    if (!name || !name[0]) return coil_fail(ctx, COIL_ERROR_INPUT, "empty texture name");
    if (!ctx->textures) return coil_fail(ctx, COIL_ERROR_NOMEM, "no texture cache");
    if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24) || !pixels)
        return coil_fail(ctx, COIL_ERROR_INPUT, "texture \"%s\": %d x %d pixels is not an image", name, width,
                         height);
    if (channels < 1 || channels > COIL_TEXTURE_MAX_CHANNELS)
        return coil_fail(ctx, COIL_ERROR_INPUT, "texture \"%s\": %d channels (1..%d)", name, channels,
                         COIL_TEXTURE_MAX_CHANNELS);
    coil_texture_cache *cache = ctx->textures;
    pthread_mutex_lock(&cache->lock);
    coil_texture_entry *e = find_entry(cache, name);
    double held = (double)cache->bytes - (e && e->tex ? (double)e->tex->bytes : 0.0);
    double need = coil_texture_pyramid_bytes(width, height, channels);
    pthread_mutex_unlock(&cache->lock);
    coil_status st = coil_check_memory(ctx, held + need, "the texture cache");
    if (st != COIL_OK) return st;

    coil_texture *tex = coil_texture_alloc(name, width, height, channels, 0);
    if (!tex) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for texture \"%s\"", name);
    tex->swrap = swrap == COIL_WRAP_DEFAULT ? COIL_WRAP_PERIODIC : swrap;
    tex->twrap = twrap == COIL_WRAP_DEFAULT ? COIL_WRAP_PERIODIC : twrap;
    memcpy(tex->levels[0].texels, pixels, (size_t)width * (size_t)height * (size_t)channels * sizeof(float));
    coil_texture_build_levels(tex, NULL);

    pthread_mutex_lock(&cache->lock);
    e = find_entry(cache, name);
    if (!e) e = add_entry(cache, name);
    if (!e) {
        pthread_mutex_unlock(&cache->lock);
        coil_texture_free(tex);
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for texture \"%s\"", name);
    }
    if (e->tex) {
        cache->bytes -= e->tex->bytes;
        coil_texture_free(e->tex);
    }
    e->tex = tex;
    cache->bytes += tex->bytes;
    pthread_mutex_unlock(&cache->lock);
    return COIL_OK;
}

void coil_texture_info(const coil_texture *tex, int *width, int *height, int *channels, int *levels)
{
    if (width) *width = tex ? tex->levels[0].width : 0;
    if (height) *height = tex ? tex->levels[0].height : 0;
    if (channels) *channels = tex ? tex->channels : 0;
    if (levels) *levels = tex ? tex->nlevels : 0;
}

size_t coil_texture_memory(const coil_context *ctx)
{
    if (!ctx || !ctx->textures) return 0;
    pthread_mutex_lock(&ctx->textures->lock);
    size_t bytes = ctx->textures->bytes;
    pthread_mutex_unlock(&ctx->textures->lock);
    return bytes;
}
