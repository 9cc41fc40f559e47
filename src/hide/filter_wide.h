/* The pixel filter's gather 16 lanes at a time, on processors with
 * AVX-512 (filter_wide.c): four output pixels side by side, each in the
 * four lanes the portable gather (sample_filter.c) gives it. */
#ifndef COIL_HIDE_FILTER_WIDE_H
#define COIL_HIDE_FILTER_WIDE_H

#include "hide/hider_internal.h"

#ifdef COIL_SAMPLE_WIDE /* where the 16-lane sampler is built, and on the same processors */
#define COIL_FILTER_WIDE 1

/* One output row. The colours and weights are laid out by groups of four
 * samples: [group][source pixel][4] in each row of a colour plane, and
 * [offset][group][source pixel][4] in each ring row of the weights, so the
 * same four samples of four neighbouring source pixels are 16 consecutive
 * floats. Tap t of output pixel i reads 16 floats from tap_c[t] + 4 i in
 * each colour plane and from tap_wx[t] + 4 i, tap_wy[t] + 4 i in the
 * weights; the taps are the portable gather's vectors, in its order. Up
 * to 3 pixels past the row's last are read (and not used). */
typedef struct coil_filter_wide_row {
    const float *cr, *cg, *cb, *ca, *wx, *wy;
    const int *tap_c, *tap_wx, *tap_wy;
    int ntaps;
    const unsigned char *used; /* per output pixel: any used source pixel */
    int w;                     /* output pixels */
    float *rgba;               /* 4 floats an output pixel */
} coil_filter_wide_row;

/* A colour plane regrouped: from [row][pixel][sample] (src) to each
 * row's [group of 4 samples][pixel][4] (dst), pw x ph pixels of spp
 * samples, spp a multiple of 4. */
void coil_filter_wide_regroup(const float *src, float *dst, int pw, int ph, int spp);

/* The nearest depth of each of n pixels of 16 samples (from z), a NaN
 * passed over, as pixel_depth (sample_filter.c) gives it but for the sign
 * of a zero: a 0 is to be looked up in order. */
void coil_filter_wide_depth(const float *z, int n, float *out);

/* One source row's weights in the gather's layout: what the portable
 * row_weights (sample_filter.c) looks up, 16 samples at a time (four
 * pixels' same four samples) from tables of 64 cells an offset. */
typedef struct coil_filter_wide_weights {
    const float *sx, *sy; /* the row's sample positions, [pixel][sample] */
    int pw, spp, px0, py; /* pixels in the row, samples a pixel, the row's first pixel */
    const float *tx, *ty; /* coil_filter_table's sub_wx, sub_wy */
    int kx, ky;           /* offsets across and down */
    float *wx, *wy;       /* the ring row */
    /* With check_x (check_y): each sample k's cells across (down) from
     * xlo[k] to below xhi[k] (ylo, yhi). */
    const float *xlo, *xhi, *ylo, *yhi;
    int check_x, check_y;
} coil_filter_wide_weights;

/* Returns 0 if a checked sample lies outside its cells, else 1. */
int coil_filter_wide_row_weights(const coil_filter_wide_weights *a);

/* The row's pixels as the portable gather and store_pixel give them:
 * each lane's terms in order, the lanes summed 0 + 1 + 2 + 3, then divided
 * by the summed weight (0 where it is 0); 0 where no source pixel is used.
 * Only where coil_samples_wide_available() says so. */
void coil_filter_wide_gather_row(const coil_filter_wide_row *r);
#endif

#endif
