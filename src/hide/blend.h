/* LeBlanc pixel blending (LeBlanc, Turner and Thalmann 1991; thesis ch.
 * 2.3.5.3): the `Hider "blend"` hider's hair pass. The REYES hider renders
 * everything but curves into a bucket's background B; then each curve
 * segment is drawn as an anti-aliased line: for each pixel it touches, P_n
 * is the exact fraction of the pixel's square its ribbon covers, and
 *     I_n = (1 - P_n) I_(n-1) + P_n H_n,   I_0 = B,
 * taking the segments back to front. One blend per segment per pixel
 * replaces many samples per pixel.
 *
 * A blend buffer covers one bucket's pixels (no filter margin: the hair is
 * box-filtered by its exact coverage). Curve grids are added as they are
 * shaded; the bucket's fragments (one per segment per pixel) are sorted
 * and blended once the background is filtered. Buckets are independent, so
 * each thread owns one buffer, and memory is bounded by one bucket's hair. */
#ifndef COIL_HIDE_BLEND_H
#define COIL_HIDE_BLEND_H

#include <stddef.h>
#include <stdint.h>

#include "hide/hider.h"
#include "reyes/grid.h"

typedef enum coil_blend_order {
    COIL_BLEND_ORDER_SEGMENT,  /* LeBlanc: whole segments back to front by their mean depth */
    COIL_BLEND_ORDER_PIXEL     /* each pixel's fragments back to front by their depth there */
} coil_blend_order;

/* One segment's part of one pixel. */
typedef struct coil_blend_fragment {
    float key;                 /* sort key: larger (farther) blends first */
    float z;                   /* depth at the covered part's centroid */
    float cx, cy;              /* that centroid (raster) */
    float cover;               /* P_n: fraction of the pixel's square, 0..1 */
    coil_color c, o;           /* premultiplied colour and opacity of the covered part */
    int pixel;                 /* index in the bucket, row major */
    uint32_t seq;              /* creation order: ties keep it */
} coil_blend_fragment;

typedef struct coil_blend_buffer {
    int x0, y0, w, h;          /* the bucket's pixels */
    int max_w, max_h;
    coil_blend_order order;
    coil_blend_fragment *frags, *sorted;
    size_t nfrags, cap;
    size_t *pixel_start;       /* w*h+1: each pixel's run in `sorted` */
    float *zmin;               /* (w+2)*(h+2): the background's nearest depth per pixel */
    size_t max_frags;          /* the memory bound for one bucket */
    uint32_t seq;
    /* one segment's coverage per pixel, summed over its ribbon quads */
    float *acc_cover, *acc_z, *acc_x, *acc_y;
    coil_color *acc_c, *acc_o;
    int *touched;
    int ntouched;
    uint64_t quads;            /* ribbon quads drawn (statistics) */
} coil_blend_buffer;

/* Sets up a buffer for buckets of at most max_w x max_h pixels holding at
 * most max_bytes of fragments. Returns 0 if out of memory. */
int coil_blend_init(coil_blend_buffer *b, int max_w, int max_h, coil_blend_order order, size_t max_bytes);
void coil_blend_free(coil_blend_buffer *b);
/* Starts a bucket: pixels [x0, x0+w) x [y0, y0+h). */
void coil_blend_begin(coil_blend_buffer *b, int x0, int y0, int w, int h);

/* Adds the ribbon quads of a shaded curve grid (nu = 1; rx, ry, rz, Ci, Oi
 * at both vertices of a row; v[j] row j's curve parameter, once a row, as
 * the shaded centre line has it; `segments` the curve's segment count), one
 * fragment per curve segment per pixel. smooth: colour interpolated along
 * the ribbon, else each quad takes its first row's. Quads with a vertex
 * outside [near_clip, far_clip] are left out. Returns 0 when the bucket's
 * fragments would pass the memory bound. */
int coil_blend_add_grid(coil_blend_buffer *b, const coil_grid *g, int segments, int smooth, float near_clip,
                        float far_clip);

/* Blends the bucket's fragments into the background: rgba (4 floats a
 * pixel, premultiplied) and z of the bucket's pixels, row stride `stride`
 * pixels, as coil_samples_filter wrote them. Each fragment is depth-tested
 * against the opaque depths of its pixel's background samples in `bg`
 * (NULL: none), each carried along the background's slope to the
 * fragment's centroid: P_n is scaled by the fraction of them behind it. z becomes the nearest of
 * the background and every fragment drawn. */
void coil_blend_resolve(coil_blend_buffer *b, const coil_sample_buffer *bg, float *rgba, float *z, int stride);

/* The area of polygon (x[i], y[i]), i < n <= 4, inside the unit square at
 * [px, px+1] x [py, py+1], and the centroid of that part (cx, cy; the
 * square's centre when the area is 0). Exact up to rounding: the polygon
 * is clipped to the square (Sutherland and Hodgman 1974). */
double coil_blend_pixel_coverage(const float *x, const float *y, int n, int px, int py, double *cx, double *cy);

#endif
