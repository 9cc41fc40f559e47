/* A pass's bucket lists: its top-level patches (a mesh's faces, a curve set's
 * curves, every other primitive's elements), bounded once and kept with
 * their bounds, and for each bucket of the camera's raster region the
 * patches whose raster bounds, grown by the filter's reach, touch it. */
#ifndef COIL_RENDER_BUCKETS_H
#define COIL_RENDER_BUCKETS_H

#include <stddef.h>
#include <stdint.h>

#include "reyes/camera.h"
#include "reyes/patch.h"
#include "scene/scene.h"
#include "shadow/make.h" /* coil_prim_filter */

typedef struct coil_buckets {
    int size;                   /* pixels a side */
    int bx, by, count;          /* the grid of buckets, row-major */
    coil_patch *patches;
    size_t npatches;
    size_t *start;              /* count + 1 offsets into items */
    uint32_t *items;            /* patch indices, bucket by bucket */
    double seconds_bound;       /* bounding the patches */
    /* The memory a build leaves for the next build into the same lists:
     * the arrays above as allocated, and the build's own scratch (each
     * patch's bucket range, nearest depth and sort keys; the buckets' fill
     * counts). A render builds each pass's lists into the last pass's
     * (render.c): built in fresh memory, the twists' three passes of
     * 104,000 patches each faulted in about 12 MB again. */
    size_t patch_capacity, item_capacity, bucket_capacity;
    /* patches, ranges, near and sort: one block of pages, at patches */
    int *ranges;
    float *near;
    uint32_t *sort;
    size_t *fill;
} coil_buckets;

/* Builds the lists for `camera`'s region in buckets of `size` pixels, each
 * bucket reaching margin_x, margin_y pixels further (the pixel filter's
 * radius). nearest_first sorts each bucket's patches by their bounds'
 * nearest depth, then scene order (hide/occlusion.h); otherwise they stay
 * in scene order. Bounding is shared out over `threads` threads, sorting
 * is one radix sort on this thread (the lists are the same for any number).
 * The helpers are detached: one may still be leaving the shared state for
 * a moment after this returns (it touches nothing of the caller's), so a
 * program that unloads the library must not do so straight after a render.
 * `out` is zeroed, or lists built before, whose memory the new lists reuse
 * where it is large enough; on failure it is still the caller's to free. */
coil_status coil_buckets_build(coil_context *ctx, const coil_scene *scene, coil_prim_filter pf, coil_vec3 eye,
                              int eye_is_direction, const coil_camera *camera, int size, int margin_x, int margin_y,
                              int nearest_first, int threads, coil_buckets *out);
void coil_buckets_free(coil_buckets *b);

#endif
