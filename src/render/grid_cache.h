/* Shaded grids kept for the neighbouring buckets that dice the same piece.
 *
 * Buckets are diced independently: a piece whose grid straddles a bucket
 * edge is reached, diced and shaded again in every bucket it touches. The
 * piece is the same each time (the split tree below a top-level patch does
 * not depend on the bucket unless the bucket made it split, and then the
 * keys differ), so its shaded grid is too: the first bucket to shade it
 * keeps what the hider reads (raster positions, Ci, Oi unless every
 * vertex is opaque, and Ng and I for back-face culling) under the piece's key, and the others sample that.
 * Shading is a pure function of the piece, so a hit gives exactly what the
 * bucket would have computed: images do not change, with or without hits,
 * whatever the threads do.
 *
 * An entry is dropped once the last bucket it reaches, and every bucket
 * before that one, is finished; the cache never holds more than its byte
 * limit (past it, buckets shade for themselves). Safe to use from the
 * render's threads at once. Buckets are numbered in the order they are
 * handed out. */
#ifndef COIL_RENDER_GRID_CACHE_H
#define COIL_RENDER_GRID_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "reyes/grid.h"
#include "reyes/patch.h"

typedef struct coil_grid_cache coil_grid_cache;

/* A kept grid: read-only to its users. For back-face culling it keeps
 * each vertex's Ng.I, the only use the hider has for them, as Ng = (Ng.I,
 * 0, 0) against I = (1, 0, 0): the same dot product to the bit. */
typedef struct coil_cached_grid {
    coil_grid grid;                 /* nu, nv, count; rx, ry, rz, Ci, Oi, Ng, I (the rest NULL) */
    float minx, miny, maxx, maxy, zmin; /* its raster bound and nearest depth */
} coil_cached_grid;

/* A cache for a pass of `buckets` buckets holding at most max_bytes of
 * grids of at most max_points vertices. NULL if out of memory. */
coil_grid_cache *coil_grid_cache_new(int buckets, int max_points, size_t max_bytes);
void coil_grid_cache_free(coil_grid_cache *c);

/* The grid kept for (patch, nu, nv), or NULL, for `bucket`. It stays valid
 * until that bucket is finished (coil_grid_cache_bucket_done). */
const coil_cached_grid *coil_grid_cache_find(coil_grid_cache *c, const coil_patch *patch, int nu, int nv, int bucket);

/* Keeps a copy of shaded grid g for (patch, nu, nv), for the buckets up to
 * last_bucket; with_facing: its vertices' Ng.I too. A piece kept already,
 * one whose buckets are done, or no room under the limit keeps nothing. */
void coil_grid_cache_keep(coil_grid_cache *c, const coil_patch *patch, int nu, int nv, const coil_grid *g,
                          int with_facing, float minx, float miny, float maxx, float maxy, float zmin, int last_bucket);

/* The bytes an entry of a grid of `points` vertices takes (with_facing:
 * with its Ng.I; opaque: every Oi exactly 1, which it does not copy), and
 * the block the cache holds it in (0: too big to keep). */
size_t coil_grid_cache_entry_bytes(int points, int with_facing, int opaque);
size_t coil_grid_cache_block_bytes(size_t entry_bytes);

/* `bucket` is finished. */
void coil_grid_cache_bucket_done(coil_grid_cache *c, int bucket);

/* Grids found (statistics). */
uint64_t coil_grid_cache_hits(const coil_grid_cache *c);

#endif
