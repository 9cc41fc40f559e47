/* Textures inside coil: mip-map pyramids, the context's texture cache, and
 * tiled mip-mapped OpenEXR files. The shader-facing API is coil/texture.h.
 *
 * Dependency order: shade/ and shaders_c/ use this stage; it uses image/
 * (reading plain PNG and EXR) and filter/ (the pyramid's filters). */
#ifndef COIL_TEXTURE_TEXTURE_H
#define COIL_TEXTURE_TEXTURE_H

#include <pthread.h>
#include <stddef.h>

#include "coil/texture.h"
#include "scene/scene.h"

/* 2^24 texels on a side at most (image/ refuses larger), so 25 levels. */
#define COIL_TEXTURE_MAX_LEVELS 25
#define COIL_TEXTURE_MAX_CHANNELS 16

typedef struct coil_texture_level {
    int width, height;
    float *texels;             /* width * height * channels, rows from the top */
} coil_texture_level;

struct coil_texture {
    char *name;
    int channels;
    int nlevels;
    coil_texture_wrap swrap, twrap;   /* never COIL_WRAP_DEFAULT */
    size_t bytes;                     /* texel memory of every level */
    size_t block_pages;               /* the levels' block (at levels[0]): its pages, or 0 (util/mem.h) */
    coil_texture_level levels[COIL_TEXTURE_MAX_LEVELS];
};

/* How a pyramid's levels are filtered from the level above. */
typedef struct coil_pyramid_filter {
    coil_filter_kind kind;
    float swidth, twidth;             /* in texels of the level made */
} coil_pyramid_filter;

/* The box filter of width 1: each texel the mean of the 2x2 above it. */
void coil_pyramid_filter_default(coil_pyramid_filter *f);

/* Level sizes of OpenEXR's mip-map mode rounding down (Technical
 * Introduction to OpenEXR, "Mip-Maps"): level k is max(1, floor(w / 2^k)),
 * down to 1 x 1. Returns the number of levels and fills widths/heights. */
int coil_texture_level_sizes(int width, int height, int *widths, int *heights);
/* Bytes of texels of a pyramid of that size (a double, so absurd sizes
 * compare against the memory limit without overflowing). */
double coil_texture_pyramid_bytes(int width, int height, int channels);

/* A texture with its levels allocated (texels uninitialised). NULL if out
 * of memory. */
coil_texture *coil_texture_alloc(const char *name, int width, int height, int channels, int nlevels);
void coil_texture_free(coil_texture *tex);
/* Fills levels 1.. from level 0. */
void coil_texture_build_levels(coil_texture *tex, const coil_pyramid_filter *filter);

/* Reads a texture file: a tiled mip-mapped OpenEXR (its own levels), or a
 * plain scanline EXR or PNG (its pyramid built here). `limit` bounds the
 * bytes it may allocate; beyond it the call fails with COIL_ERROR_LIMIT.
 * Errors name the file. */
coil_status coil_texture_read_file(const char *path, double limit, coil_texture **out, char *err,
                                   size_t errlen);
/* Writes all levels as a tiled, mip-mapped OpenEXR (64x64 tiles, ZIP,
 * FLOAT channels: Y for 1 channel, Y A for 2, R G B for 3, R G B A for 4;
 * the wrap modes in the "wrapmodes" string attribute, OpenImageIO's
 * convention). Written to a temporary name beside path and renamed. */
coil_status coil_texture_write_exr(const coil_texture *tex, const char *path, char *err, size_t errlen);

/* Points first..first+n-1 of the grid: the change of s and t to the next
 * point along u and along v (from the previous one at the last column or
 * row; zero across a single column or row). */
void coil_texture_grid_footprint(const coil_shading_grid *grid, const float *s, const float *t, int first,
                                 int n, float *dsu, float *dtu, float *dsv, float *dtv);

/* "periodic", "clamp", "black" (RenderMan also says "black" for its default
 * and OpenImageIO "periodic"); returns 0 if the name is unknown. */
int coil_texture_wrap_from_name(const char *name, coil_texture_wrap *out);
const char *coil_texture_wrap_name(coil_texture_wrap wrap);

/* ---- the cache --------------------------------------------------------- */

typedef struct coil_texture_entry {
    char *name;
    coil_texture *tex;         /* NULL: reading it failed (not retried) */
} coil_texture_entry;

/* Shared by the rendering threads: every access holds `lock`. Entries are
 * only added while rendering, never removed, so the textures handed out stay
 * valid until the cache is freed or a texture is replaced between renders. */
typedef struct coil_texture_cache {
    pthread_mutex_t lock;
    const size_t *limit;       /* the context's memory limit */
    coil_texture_entry *entries;
    int count;
    size_t cap;
    size_t bytes;              /* texels held */
    int failed;                /* a lookup during a render could not read its file */
    char error[1024];          /* the first such failure */
} coil_texture_cache;

coil_texture_cache *coil_texture_cache_new(const size_t *limit);
void coil_texture_cache_free(coil_texture_cache *cache);
/* The texture named `name`, reading the file on first use. NULL with a
 * message (and COIL_ERROR_*) in *status/err on failure. */
const coil_texture *coil_texture_cache_get(coil_texture_cache *cache, const char *name,
                                           coil_status *status, char *err, size_t errlen);
/* During a render (coil_texture_find): as coil_texture_cache_get, and a
 * failure is remembered (not retried) and recorded for
 * coil_texture_cache_take_failure. */
const coil_texture *coil_texture_cache_render_get(coil_texture_cache *cache, const char *name);
/* After a render: 1 and the message if a file named during it could not be
 * read; clears the flag. */
int coil_texture_cache_take_failure(coil_texture_cache *cache, char *err, size_t errlen);

#endif
