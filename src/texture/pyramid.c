/* Mip-map pyramids: level sizes, allocation, and filtering each level from
 * the one above (Williams 1983, "Pyramidal Parametrics"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "filter/filter.h"
#include "texture/texture.h"
#include "util/mem.h"

void coil_pyramid_filter_default(coil_pyramid_filter *f)
{
    f->kind = COIL_FILTER_BOX;
    f->swidth = f->twidth = 1.0f;
}

int coil_texture_level_sizes(int width, int height, int *widths, int *heights)
{
    int n = 0;
    int w = width, h = height;
    for (;;) {
        widths[n] = w;
        heights[n] = h;
        n++;
        if ((w == 1 && h == 1) || n == COIL_TEXTURE_MAX_LEVELS) break;
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
    }
    return n;
}

double coil_texture_pyramid_bytes(int width, int height, int channels)
{
    if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24)) return INFINITY;
    int ws[COIL_TEXTURE_MAX_LEVELS], hs[COIL_TEXTURE_MAX_LEVELS];
    int n = coil_texture_level_sizes(width, height, ws, hs);
    double texels = 0.0;
    for (int l = 0; l < n; l++) texels += (double)ws[l] * (double)hs[l];
    return texels * (double)channels * (double)sizeof(float);
}

void coil_texture_free(coil_texture *tex)
{
    if (!tex) return;
    coil_block_free(tex->levels[0].texels, tex->block_pages); /* every level lies in its block */
    free(tex->name);
    free(tex);
}

coil_texture *coil_texture_alloc(const char *name, int width, int height, int channels, int nlevels)
{
    if (width <= 0 || height <= 0 || channels <= 0 || channels > COIL_TEXTURE_MAX_CHANNELS) return NULL;
    int ws[COIL_TEXTURE_MAX_LEVELS], hs[COIL_TEXTURE_MAX_LEVELS];
    int most = coil_texture_level_sizes(width, height, ws, hs);
    if (nlevels <= 0 || nlevels > most) nlevels = most;
    coil_texture *tex = coil_calloc(1, sizeof *tex);
    if (!tex) return NULL;
    tex->name = coil_strdup(name ? name : "");
    tex->channels = channels;
    tex->swrap = tex->twrap = COIL_WRAP_PERIODIC;
    /* The levels in one block, each on a cache line: in huge pages where a
     * texture is big enough (util/mem.h), as one block a level at a time
     * each faulted in 4 KiB at a time (curly hair's forty maps: most of
     * its load's page faults). Sizes are at most 2^24 a side (callers). */
    size_t offset[COIL_TEXTURE_MAX_LEVELS], block = 0, texel = (size_t)channels * sizeof(float);
    for (int l = 0; l < nlevels; l++) {
        offset[l] = block;
        size_t bytes = (size_t)ws[l] * (size_t)hs[l] * texel;
        if (bytes > SIZE_MAX / 2 - block) {
            coil_texture_free(tex);
            return NULL;
        }
        block += (bytes + 63) / 64 * 64;
        tex->bytes += bytes;
    }
    unsigned char *texels = tex->name ? coil_block_alloc(block, &tex->block_pages) : NULL;
    int ok = texels != NULL;
    for (int l = 0; l < nlevels && ok; l++) {
        tex->levels[l].width = ws[l];
        tex->levels[l].height = hs[l];
        tex->levels[l].texels = (float *)(texels + offset[l]);
        tex->nlevels = l + 1;
    }
    if (!ok) {
        coil_texture_free(tex);
        return NULL;
    }
    return tex;
}

/* The taps of one destination texel along one axis: source texels
 * first..first+n-1 (wrapped) with normalised weights. */
typedef struct taps {
    int first, n;
    float *w;
} taps;

static int wrap_index(int i, int size, coil_texture_wrap wrap)
{
    if (wrap == COIL_WRAP_PERIODIC) {
        i %= size;
        return i < 0 ? i + size : i;
    }
    /* Clamp and black both extend the edge while filtering, so the edge
     * texels of small levels do not darken towards black. */
    return i < 0 ? 0 : i >= size ? size - 1 : i;
}

/* Weights for resampling src texels to dst texels along one axis with a
 * filter `width` destination texels wide. Returns NULL if out of memory. */
static taps *make_taps(const coil_pyramid_filter *f, float width, int src, int dst, int *max_n)
{
    float scale = (float)src / (float)dst;   /* source texels per destination texel */
    float radius = 0.5f * width * scale;
    if (radius < 0.5f * scale) radius = 0.5f * scale;
    int n = (int)ceilf(2.0f * radius) + 2;
    taps *t = coil_calloc((size_t)dst, sizeof *t);
    float *w = t ? coil_calloc((size_t)dst * (size_t)n, sizeof *w) : NULL;
    if (!t || !w) {
        free(t);
        free(w);
        return NULL;
    }
    for (int i = 0; i < dst; i++) {
        float centre = ((float)i + 0.5f) * scale;
        int first = (int)floorf(centre - radius);
        t[i].first = first;
        t[i].n = n;
        t[i].w = w + (size_t)i * (size_t)n;
        float sum = 0.0f;
        for (int k = 0; k < n; k++) {
            float offset = ((float)(first + k) + 0.5f - centre) / scale; /* destination texels */
            float wk = coil_filter_eval(f->kind, width, width, offset, 0.0f);
            t[i].w[k] = wk;
            sum += wk;
        }
        /* A filter can miss every tap (a narrow box): fall back to the
         * nearest source texel. */
        if (!(sum != 0.0f)) {
            memset(t[i].w, 0, (size_t)n * sizeof(float));
            int nearest = (int)floorf(centre) - first;
            t[i].w[nearest < 0 ? 0 : nearest >= n ? n - 1 : nearest] = 1.0f;
            sum = 1.0f;
        }
        for (int k = 0; k < n; k++) t[i].w[k] /= sum;
    }
    *max_n = n;
    return t;
}

static void free_taps(taps *t)
{
    if (t) free(t[0].w);
    free(t);
}

/* One level from the one above: along s into `tmp` (dst width x src
 * height), then along t. Returns 0 if out of memory (the level is then a
 * point-sampled copy, so the texture stays usable). */
static int filter_level(const coil_texture *tex, const coil_pyramid_filter *f, int l)
{
    const coil_texture_level *src = &tex->levels[l - 1];
    const coil_texture_level *dst = &tex->levels[l];
    int c = tex->channels;
    int ns = 0, nt = 0;
    taps *ts = make_taps(f, f->swidth, src->width, dst->width, &ns);
    taps *tt = make_taps(f, f->twidth, src->height, dst->height, &nt);
    float *tmp = coil_alloc((size_t)dst->width * (size_t)src->height, (size_t)c * sizeof(float));
    if (!ts || !tt || !tmp) {
        for (int y = 0; y < dst->height; y++)
            for (int x = 0; x < dst->width; x++) {
                int sx = x * src->width / dst->width, sy = y * src->height / dst->height;
                memcpy(dst->texels + ((size_t)y * (size_t)dst->width + (size_t)x) * (size_t)c,
                       src->texels + ((size_t)sy * (size_t)src->width + (size_t)sx) * (size_t)c,
                       (size_t)c * sizeof(float));
            }
        free_taps(ts);
        free_taps(tt);
        free(tmp);
        return 0;
    }
    for (int y = 0; y < src->height; y++) {
        const float *row = src->texels + (size_t)y * (size_t)src->width * (size_t)c;
        for (int x = 0; x < dst->width; x++) {
            float *out = tmp + ((size_t)y * (size_t)dst->width + (size_t)x) * (size_t)c;
            for (int ch = 0; ch < c; ch++) out[ch] = 0.0f;
            for (int k = 0; k < ts[x].n; k++) {
                float w = ts[x].w[k];
                if (w == 0.0f) continue;
                const float *in = row + (size_t)wrap_index(ts[x].first + k, src->width, tex->swrap) * (size_t)c;
                for (int ch = 0; ch < c; ch++) out[ch] += w * in[ch];
            }
        }
    }
    size_t row_len = (size_t)dst->width * (size_t)c;
    for (int y = 0; y < dst->height; y++) {
        float *out = dst->texels + (size_t)y * row_len;
        memset(out, 0, row_len * sizeof(float));
        for (int k = 0; k < tt[y].n; k++) {
            float w = tt[y].w[k];
            if (w == 0.0f) continue;
            const float *in = tmp + (size_t)wrap_index(tt[y].first + k, src->height, tex->twrap) * row_len;
            for (size_t i = 0; i < row_len; i++) out[i] += w * in[i];
        }
    }
    free_taps(ts);
    free_taps(tt);
    free(tmp);
    return 1;
}

void coil_texture_build_levels(coil_texture *tex, const coil_pyramid_filter *filter)
{
    coil_pyramid_filter box;
    if (!filter) {
        coil_pyramid_filter_default(&box);
        filter = &box;
    }
    for (int l = 1; l < tex->nlevels; l++) filter_level(tex, filter, l);
}

int coil_texture_wrap_from_name(const char *name, coil_texture_wrap *out)
{
    if (!name) return 0;
    if (strcmp(name, "periodic") == 0) *out = COIL_WRAP_PERIODIC;
    else if (strcmp(name, "clamp") == 0) *out = COIL_WRAP_CLAMP;
    else if (strcmp(name, "black") == 0) *out = COIL_WRAP_BLACK;
    else return 0;
    return 1;
}

const char *coil_texture_wrap_name(coil_texture_wrap wrap)
{
    switch (wrap) {
    case COIL_WRAP_CLAMP: return "clamp";
    case COIL_WRAP_BLACK: return "black";
    case COIL_WRAP_PERIODIC:
    case COIL_WRAP_DEFAULT: break;
    }
    return "periodic";
}
