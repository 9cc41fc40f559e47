/* Bucket lists (render/buckets.h): a pass's top-level patches, bounded
 * once, and for each bucket the patches whose raster bounds (grown by the
 * filter's reach) touch it, in two passes (count, then fill). */
#include "render/buckets.h"

#include <math.h>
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

typedef struct near_item {
    float z;
    uint32_t patch;
} near_item;

/* Nearest first, then scene order: the same order whatever the threads. */
static int cmp_near(const void *a, const void *b)
{
    const near_item *x = a, *y = b;
    if (x->z != y->z) return x->z < y->z ? -1 : 1;
    return x->patch < y->patch ? -1 : x->patch > y->patch;
}

/* Each bucket's patches nearest first, so that near surfaces are sampled
 * before what they hide and the hidden grids are not shaded
 * (hide/occlusion.h). Returns 0 if out of memory. */
static int sort_nearest_first(coil_buckets *bl, const float *near)
{
    size_t longest = 0;
    for (int b = 0; b < bl->count; b++) {
        size_t len = bl->start[b + 1] - bl->start[b];
        if (len > longest) longest = len;
    }
    near_item *items = coil_alloc(longest ? longest : 1, sizeof *items);
    if (!items) return 0;
    for (int b = 0; b < bl->count; b++) {
        uint32_t *list = bl->items + bl->start[b];
        size_t len = bl->start[b + 1] - bl->start[b];
        for (size_t k = 0; k < len; k++) {
            float z = near[list[k]];
            items[k] = (near_item){z == z ? z : INFINITY, list[k]}; /* NaN last */
        }
        qsort(items, len, sizeof *items, cmp_near);
        for (size_t k = 0; k < len; k++) list[k] = items[k].patch;
    }
    free(items);
    return 1;
}

coil_status coil_buckets_build(coil_context *ctx, const coil_scene *scene, coil_prim_filter pf, coil_vec3 eye,
                              int eye_is_direction, const coil_camera *camera, int size, int margin_x, int margin_y,
                              int nearest_first, coil_buckets *bl)
{
    memset(bl, 0, sizeof *bl);
    bl->size = size;
    bl->bx = (camera->x1 - camera->x0 + size - 1) / size;
    bl->by = (camera->y1 - camera->y0 + size - 1) / size;
    bl->count = bl->bx * bl->by;

    size_t n = count_top_patches(scene, pf);
    coil_status st = coil_check_memory(ctx, (double)n * (double)(sizeof(coil_patch) + 16), "the scene's patches");
    if (st != COIL_OK) return st;
    if (n > UINT32_MAX) return coil_fail(ctx, COIL_ERROR_LIMIT, "more than 2^32 patches in one scene");
    bl->patches = coil_alloc(n ? n : 1, sizeof *bl->patches);
    bl->start = coil_calloc((size_t)bl->count + 1, sizeof *bl->start);
    if (!bl->patches || !bl->start) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for patches");
    fill_top_patches(scene, pf, eye, eye_is_direction, bl->patches);
    bl->npatches = n;

    const int rx = margin_x, ry = margin_y;
    int *ranges = coil_alloc(n ? n : 1, 4 * sizeof(int));
    float *near = coil_alloc(n ? n : 1, sizeof(float));
    if (!ranges || !near) {
        free(ranges);
        free(near);
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory sorting patches");
    }
    double t_bound = coil_now_seconds();
    for (size_t i = 0; i < n; i++) {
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
        for (int y = q[1]; y <= q[3]; y++)
            for (int x = q[0]; x <= q[2]; x++) bl->start[y * bl->bx + x + 1]++;
    }
    bl->seconds_bound = coil_now_seconds() - t_bound;
    for (int b = 0; b < bl->count; b++) bl->start[b + 1] += bl->start[b];
    size_t total = bl->start[bl->count];
    st = coil_check_memory(ctx, (double)total * 4.0, "the bucket lists");
    if (st != COIL_OK) {
        free(ranges);
        free(near);
        return st;
    }
    bl->items = coil_alloc(total ? total : 1, sizeof *bl->items);
    size_t *fill = coil_alloc((size_t)bl->count, sizeof *fill);
    if (!bl->items || !fill) {
        free(ranges);
        free(near);
        free(fill);
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for bucket lists");
    }
    memcpy(fill, bl->start, (size_t)bl->count * sizeof *fill);
    for (size_t i = 0; i < n; i++) {
        const int *q = &ranges[4 * i];
        for (int y = q[1]; y <= q[3]; y++)
            for (int x = q[0]; x <= q[2]; x++) bl->items[fill[y * bl->bx + x]++] = (uint32_t)i;
    }
    free(ranges);
    free(fill);
    if (nearest_first && !sort_nearest_first(bl, near)) {
        free(near);
        return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory sorting patches");
    }
    free(near);
    return COIL_OK;
}

void coil_buckets_free(coil_buckets *bl)
{
    free(bl->patches);
    free(bl->start);
    free(bl->items);
    memset(bl, 0, sizeof *bl);
}
