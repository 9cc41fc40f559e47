/* The pixel filter's gather 16 lanes at a time, on processors with
 * AVX-512 (filter_wide.c): four output pixels side by side, each in the
 * four lanes the portable gather (sample_filter.c) gives it. */
#ifndef COIL_HIDE_FILTER_WIDE_H
#define COIL_HIDE_FILTER_WIDE_H

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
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

/* The row's pixels as the portable gather and store_pixel give them:
 * each lane's terms in order, the lanes summed 0 + 1 + 2 + 3, then divided
 * by the summed weight (0 where it is 0); 0 where no source pixel is used.
 * Only where coil_samples_wide_available() says so. */
void coil_filter_wide_gather_row(const coil_filter_wide_row *r);
#endif

#endif
