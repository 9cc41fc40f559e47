/* Bucket lists (render/buckets.h): a pass's top-level patches, bounded
 * once, and for each bucket the patches whose raster bounds (grown by the
 * filter's reach) touch it, in two passes (count, then fill). */
#include "render/buckets.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "core/context.h"
#include "core/error.h"
#include "reyes/dice.h"
#include "util/clock.h"
#include "util/mem.h"

/* A primitive's top-level patches: its elements, or a mesh's faces (a quad
 * of two triangles is diced as one patch). */
static int64_t top_patch_count(const coil_primitive *p)
{
    if (p->kind == COIL_PRIM_MESH && p->u.mesh->faces) return p->u.mesh->nfaces;
    return coil_primitive_elements(p);
}

static size_t count_top_patches(const coil_scene *scene, coil_prim_filter f)
{
    size_t n = 0;
    for (int i = 0; i < scene->nprims; i++)
        if (coil_prim_wanted(&scene->prims[i], f)) n += (size_t)top_patch_count(&scene->prims[i]);
    return n;
}

static void fill_top_patches(const coil_scene *scene, coil_prim_filter f, coil_vec3 eye, int eye_is_direction,
                             coil_patch *patches)
{
    size_t n = 0;
    coil_patch base = {0};
    base.u1 = base.v1 = 1.0f;
    base.eye = eye;
    base.eye_is_direction = eye_is_direction;
    for (int i = 0; i < scene->nprims; i++) {
        const coil_primitive *p = &scene->prims[i];
        if (!coil_prim_wanted(p, f)) continue;
        base.prim = p;
        if (p->kind == COIL_PRIM_CURVES) {
            for (int c = 0; c < p->u.curves->ncurves; c++)
                if (coil_curve_segment_count(p->u.curves, c) > 0) {
                    patches[n] = base;
                    patches[n++].element = c;
                }
            continue;
        }
        /* every other kind: elements 0 .. count-1 (meshes: their faces) */
        int64_t count = top_patch_count(p);
        for (int64_t e = 0; e < count; e++) {
            patches[n] = base;
            patches[n].mesh_face = p->kind == COIL_PRIM_MESH && p->u.mesh->faces;
            patches[n++].element = (int)e;
        }
    }
}

/* A nearest depth as an unsigned key that orders as the floats do: NaN
 * as +inf (last), -0 as +0 (a tie, as the floats compare). */
static uint32_t depth_key(float z)
{
    if (z != z) z = INFINITY;
    if (z == 0.0f) z = 0.0f;
    uint32_t u;
    memcpy(&u, &z, sizeof u);
    return u & 0x80000000u ? ~u : u | 0x80000000u;
}

/* The patches' indices nearest first, then in scene order: a stable radix
 * sort of their depth keys, a byte a pass, from scene order, in `sort`
 * (4 n: keys and indices, twice); returns where the indices end up.
 * Filling the buckets in this order makes each bucket's list nearest
 * first, so that near surfaces are sampled before what they hide and the
 * hidden grids are not shaded (hide/occlusion.h); the same order whatever
 * the threads. (A qsort of each bucket's list took 15 ms of the twists'
 * set-up, on 105,000 patches; this takes about 1.) */
static const uint32_t *nearest_order(const float *near, size_t n, uint32_t *sort)
{
    uint32_t *key = sort, *idx = sort + 2 * n;
    for (size_t i = 0; i < n; i++) {
        key[i] = depth_key(near[i]);
        idx[i] = (uint32_t)i;
    }
    uint32_t *ks = key, *is = idx, *kd = key + n, *id = idx + n;
    for (int shift = 0; shift < 32; shift += 8) {
        size_t count[257] = {0};
        for (size_t i = 0; i < n; i++) count[((ks[i] >> shift) & 0xffu) + 1]++;
        for (int d = 0; d < 256; d++) count[d + 1] += count[d];
        for (size_t i = 0; i < n; i++) {
            size_t at = count[(ks[i] >> shift) & 0xffu]++;
            kd[at] = ks[i];
            id[at] = is[i];
        }
        uint32_t *t = ks; ks = kd; kd = t;
        t = is; is = id; id = t;
    }
    return idx; /* four passes: the result is back in the first halves */
}

/* Room in bl's arrays, each group freed and allocated anew when it is too
 * small: what they held need not survive a build. The per-patch arrays
 * and the lists are whole huge pages (util/mem.h): from malloc the twists'
 * first pass faulted them in 4 KiB at a time. For n patches and their
 * scratch, in one block: */
static size_t patch_block_bytes(size_t n)
{
    return n * (sizeof(coil_patch) + 4 * sizeof(int) + sizeof(float) + 4 * sizeof(uint32_t));
}

static int reserve_patches(coil_buckets *bl, size_t n)
{
    if (n <= bl->patch_capacity) return 1;
    coil_pages_free(bl->patches, patch_block_bytes(bl->patch_capacity));
    bl->patch_capacity = 0;
    bl->ranges = NULL;
    bl->near = NULL;
    bl->sort = NULL;
    /* n < 2^32 patches (checked by the caller): no overflow */
    unsigned char *block = coil_pages_alloc(patch_block_bytes(n));
    bl->patches = (coil_patch *)block;
    if (!block) return 0;
    bl->ranges = (int *)(block + n * sizeof(coil_patch));
    bl->near = (float *)(bl->ranges + 4 * n);
    bl->sort = (uint32_t *)(bl->near + n);
    bl->patch_capacity = n;
    return 1;
}

/* for the offsets of buckets - 1 buckets (and their fill counts): */
static int reserve_buckets(coil_buckets *bl, size_t buckets)
{
    if (buckets <= bl->bucket_capacity) return 1;
    free(bl->start);
    free(bl->fill);
    bl->start = coil_alloc(buckets, sizeof *bl->start);
    bl->fill = coil_alloc(buckets, sizeof *bl->fill);
    bl->bucket_capacity = bl->start && bl->fill ? buckets : 0;
    return bl->bucket_capacity != 0;
}

/* for `items` entries of the lists: */
static int reserve_items(coil_buckets *bl, size_t items)
{
    if (items <= bl->item_capacity) return 1;
    coil_pages_free(bl->items, bl->item_capacity * sizeof *bl->items);
    size_t bytes;
    bl->items = coil_mul_size(items, sizeof *bl->items, &bytes) ? coil_pages_alloc(bytes) : NULL;
    bl->item_capacity = bl->items ? items : 0;
    return bl->item_capacity != 0;
}

/* Patches i0 .. i1 - 1 bounded (kept in the patch), their nearest depth
 * and the buckets each touches, as [x0, y0, x1, y1] (empty: x0 > x1). */
static void bound_patches(coil_buckets *bl, const coil_camera *camera, int rx, int ry, float *near, int *ranges,
                          size_t i0, size_t i1)
{
    for (size_t i = i0; i < i1; i++) {
        coil_vec3 lo, hi;
        coil_patch_bound(&bl->patches[i], &lo, &hi);
        bl->patches[i].has_bound = 1; /* reused when each bucket dices it */
        bl->patches[i].bound_lo = lo;
        bl->patches[i].bound_hi = hi;
        near[i] = coil_box_near_depth(camera, lo, hi);
        float r[4];
        int straddles;
        int *q = &ranges[4 * i];
        /* NaN bounds (degenerate geometry or camera) touch no bucket */
        if (!coil_raster_bound(camera, lo, hi, r, &straddles) || !(r[0] <= r[2]) || !(r[1] <= r[3])) {
            q[0] = 1; q[1] = 1; q[2] = 0; q[3] = 0; /* empty */
            continue;
        }
        float bx0 = (r[0] - (float)rx - (float)camera->x0) / (float)bl->size;
        float by0 = (r[1] - (float)ry - (float)camera->y0) / (float)bl->size;
        float bx1 = (r[2] + (float)rx - (float)camera->x0) / (float)bl->size;
        float by1 = (r[3] + (float)ry - (float)camera->y0) / (float)bl->size;
        q[0] = bx0 < 0.0f ? 0 : bx0 >= (float)bl->bx ? bl->bx : (int)bx0;
        q[1] = by0 < 0.0f ? 0 : by0 >= (float)bl->by ? bl->by : (int)by0;
        q[2] = bx1 < 0.0f ? -1 : bx1 >= (float)bl->bx ? bl->bx - 1 : (int)bx1;
        q[3] = by1 < 0.0f ? -1 : by1 >= (float)bl->by ? bl->by - 1 : (int)by1;
    }
}

/* The set-up's bounding of the patches, cut into chunks that this thread
 * and helpers take in turn. Every patch's bound depends on it alone, so
 * the lists are the same whoever takes which chunk. A helper the system is
 * slow to start (a busy machine) takes none: this thread does not wait for
 * it to start, only for chunks taken to be finished, and the last one out
 * frees the shared state (helpers are detached). */
typedef struct shared_step {
    coil_buckets *bl;
    const coil_camera *camera;
    int rx, ry;
    float *near;
    int *ranges;
    size_t *bounds;          /* chunk k: patches [bounds[k], bounds[k + 1]) */
    size_t chunks;
    atomic_size_t next;      /* the next chunk to take */
    atomic_int refs;         /* this thread and the helpers still to leave */
    pthread_mutex_t lock;
    pthread_cond_t finished;
    size_t done;             /* chunks finished, under lock */
} shared_step;

/* Takes chunks until none is left. */
static void take_chunks(shared_step *sh)
{
    for (;;) {
        size_t k = atomic_fetch_add(&sh->next, 1);
        if (k >= sh->chunks) return;
        bound_patches(sh->bl, sh->camera, sh->rx, sh->ry, sh->near, sh->ranges, sh->bounds[k], sh->bounds[k + 1]);
        pthread_mutex_lock(&sh->lock);
        if (++sh->done == sh->chunks) pthread_cond_broadcast(&sh->finished);
        pthread_mutex_unlock(&sh->lock);
    }
}

static void leave(shared_step *sh)
{
    if (atomic_fetch_sub(&sh->refs, 1) != 1) return;
    pthread_mutex_destroy(&sh->lock);
    pthread_cond_destroy(&sh->finished);
    free(sh->bounds);
    free(sh);
}

static void *helper(void *arg)
{
    take_chunks(arg);
    leave(arg);
    return NULL;
}

/* Patches a chunk; below two chunks' worth no helper is started. */
#define CHUNK_WORK 1024
#define MAX_HELPERS 15

/* Bounds the patches with up to threads - 1 helpers. */
static void share_out(coil_buckets *bl, const coil_camera *camera, int rx, int ry, float *near, int *ranges,
                      int threads)
{
    size_t items = bl->npatches;
    int helpers = threads - 1 < MAX_HELPERS ? threads - 1 : MAX_HELPERS;
    if (items < 2 * CHUNK_WORK) helpers = 0;
    shared_step *sh = helpers > 0 ? coil_calloc(1, sizeof *sh) : NULL;
    size_t most = items / CHUNK_WORK + 1; /* chunks at most */
    if (sh) sh->bounds = coil_alloc(most + 1, sizeof *sh->bounds);
    if (sh && (!sh->bounds || pthread_mutex_init(&sh->lock, NULL) != 0)) {
        free(sh->bounds);
        free(sh);
        sh = NULL;
    }
    if (sh && pthread_cond_init(&sh->finished, NULL) != 0) {
        pthread_mutex_destroy(&sh->lock);
        free(sh->bounds);
        free(sh);
        sh = NULL;
    }
    if (!sh) { /* alone: one chunk, here */
        bound_patches(bl, camera, rx, ry, near, ranges, 0, bl->npatches);
        return;
    }
    sh->bl = bl;
    sh->camera = camera;
    sh->rx = rx;
    sh->ry = ry;
    sh->near = near;
    sh->ranges = ranges;
    size_t n = 0, at = 0;
    sh->bounds[0] = 0;
    while (at < items && n < most) {
        size_t to = at + CHUNK_WORK < items ? at + CHUNK_WORK : items;
        sh->bounds[++n] = to;
        at = to;
    }
    sh->chunks = n;
    atomic_init(&sh->next, 0);
    atomic_init(&sh->refs, 1 + helpers);
    for (int k = 0; k < helpers; k++) {
        pthread_t t;
        pthread_attr_t attr;
        int started = pthread_attr_init(&attr) == 0;
        if (started) {
            pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
            started = pthread_create(&t, &attr, helper, sh) == 0;
            pthread_attr_destroy(&attr);
        }
        if (!started) atomic_fetch_sub(&sh->refs, 1); /* this thread does its share */
    }
    take_chunks(sh);
    pthread_mutex_lock(&sh->lock);
    while (sh->done < sh->chunks) pthread_cond_wait(&sh->finished, &sh->lock);
    pthread_mutex_unlock(&sh->lock);
    leave(sh);
}

coil_status coil_buckets_build(coil_context *ctx, const coil_scene *scene, coil_prim_filter pf, coil_vec3 eye,
                              int eye_is_direction, const coil_camera *camera, int size, int margin_x, int margin_y,
                              int nearest_first, int threads, coil_buckets *bl)
{
    bl->size = size;
    bl->bx = (camera->x1 - camera->x0 + size - 1) / size;
    bl->by = (camera->y1 - camera->y0 + size - 1) / size;
    bl->count = bl->bx * bl->by;
    bl->npatches = 0;
    bl->seconds_bound = 0.0;

    size_t n = count_top_patches(scene, pf);
    /* Room for the scene's every pass: its shadow maps take some of its
     * patches, its image all (the ray-traced hider's none, and it makes
     * no room for others). */
    size_t room = pf == COIL_PRIMS_ALL || pf == COIL_PRIMS_NONE ? n : count_top_patches(scene, COIL_PRIMS_ALL);
    if (room < n) room = n;
    /* a patch, its bucket range and depth, and the sort's two keys and indices */
    coil_status st = coil_check_memory(ctx, (double)room * (double)(sizeof(coil_patch) + 36), "the scene's patches");
    if (st != COIL_OK) return st;
    if (room > UINT32_MAX) return coil_fail(ctx, COIL_ERROR_LIMIT, "more than 2^32 patches in one scene");
    if (!reserve_patches(bl, room ? room : 1) || !reserve_buckets(bl, (size_t)bl->count + 1))
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for patches");
    fill_top_patches(scene, pf, eye, eye_is_direction, bl->patches);
    bl->npatches = n;
    memset(bl->start, 0, ((size_t)bl->count + 1) * sizeof *bl->start);

    const int rx = margin_x, ry = margin_y;
    const int *ranges = bl->ranges;
    double t_bound = coil_now_seconds();
    share_out(bl, camera, rx, ry, bl->near, bl->ranges, threads);
    for (size_t i = 0; i < n; i++) {
        const int *q = &ranges[4 * i];
        for (int y = q[1]; y <= q[3]; y++)
            for (int x = q[0]; x <= q[2]; x++) bl->start[y * bl->bx + x + 1]++;
    }
    bl->seconds_bound = coil_now_seconds() - t_bound;
    for (int b = 0; b < bl->count; b++) bl->start[b + 1] += bl->start[b];
    size_t total = bl->start[bl->count];
    st = coil_check_memory(ctx, (double)total * 4.0, "the bucket lists");
    if (st != COIL_OK) return st;
    if (!reserve_items(bl, total ? total : 1)) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for bucket lists");
    /* nearest first (the blend hider keeps the scene order) */
    const uint32_t *order = nearest_first ? nearest_order(bl->near, n, bl->sort) : NULL;
    size_t *fill = bl->fill;
    memcpy(fill, bl->start, (size_t)bl->count * sizeof *fill);
    for (size_t k = 0; k < n; k++) {
        uint32_t i = order ? order[k] : (uint32_t)k;
        const int *q = &ranges[4 * (size_t)i];
        for (int y = q[1]; y <= q[3]; y++)
            for (int x = q[0]; x <= q[2]; x++) bl->items[fill[y * bl->bx + x]++] = i;
    }
    return COIL_OK;
}

void coil_buckets_free(coil_buckets *bl)
{
    coil_pages_free(bl->patches, patch_block_bytes(bl->patch_capacity));
    coil_pages_free(bl->items, bl->item_capacity * sizeof *bl->items);
    free(bl->start);
    free(bl->fill);
    memset(bl, 0, sizeof *bl);
}
