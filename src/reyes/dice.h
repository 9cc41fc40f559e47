/* Split and dice: takes a patch, splits it until its pieces are small enough
 * on screen, and dices each piece into a grid whose micropolygons have about
 * ShadingRate pixels of area (RI spec 3.2, ShadingRate; Cook, Carpenter and
 * Catmull 1987). Pieces outside the current region are culled. */
#ifndef COIL_REYES_DICE_H
#define COIL_REYES_DICE_H

#include "reyes/camera.h"
#include "reyes/patch.h"

/* Called for every diceable piece with its grid resolution and its raster
 * bound (minx, miny, maxx, maxy: the box around its bound in space, so the
 * diced grid lies inside it). */
typedef void (*coil_dice_fn)(void *user, const coil_patch *patch, int nu, int nv, const float raster[4]);

typedef struct coil_dicer {
    const coil_camera *camera;
    int grid_size;              /* max vertices per grid */
    float rate_scale;           /* multiplies every ShadingRate (shadow passes dice coarser) */
    float min_shading_rate;     /* floor of the scaled rate: one sample's area (0: none) */
    float region[4];            /* raster region of interest: x0 y0 x1 y1 */
    /* Pieces reaching far outside this region are split and the outside
     * culled rather than diced whole: the region itself (NULL, the
     * default), or one fixed for all regions (the whole image when grids
     * straddling regions are shared, render/grid_cache.h), so that the
     * pieces do not depend on the region. */
    const float *split_region;
    coil_patch *stack;
    int stack_cap;
    uint64_t splits, culled;
    /* When set, asked before a piece is diced: 1 if nothing of a piece
     * inside raster bound r and no nearer than znear can be seen, so it is
     * culled undiced (the renderer asks its sample buffer). */
    int (*hidden)(void *user, const coil_patch *piece, const float r[4], float znear);
    void *hidden_user;
    uint64_t hidden_pieces;
} coil_dicer;

int coil_dicer_init(coil_dicer *d, const coil_camera *camera, int grid_size);
void coil_dicer_free(coil_dicer *d);

/* Raster bound of a camera-space box. Returns 0 if the box is wholly outside
 * the clipping range; sets *straddles if (perspective) it reaches the eye
 * plane, in which case *r is the whole screen and the box must be split. */
int coil_raster_bound(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, float r[4], int *straddles);
/* The nearest depth of a camera-space box in the camera's own view. */
float coil_box_near_depth(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi);

/* Splits and dices `patch`, calling emit for every piece overlapping the
 * region. Returns 0 if out of memory. */
int coil_dice_patch(coil_dicer *d, const coil_patch *patch, coil_dice_fn emit, void *user);

/* The grid resolution for a patch whose raster extent along u and v is
 * lu and lv pixels: micropolygon sides of sqrt(shading rate). */
void coil_dice_rates(float lu, float lv, float shading_rate, int *nu, int *nv);

#endif
