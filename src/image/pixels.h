/* Pixel values (image/pixels.c): Exposure, coil's transfer option and
 * Quantize, applied by the integer writers (PNG, TIFF) sample by sample. */
#ifndef COIL_IMAGE_PIXELS_H
#define COIL_IMAGE_PIXELS_H

#include <stdint.h>

#include "image/display.h"
#include "util/random.h"

/* RISpec's defaults: Exposure 1 1, Quantize "rgba" 255 0 255 0.5, linear. */
void coil_pixel_values_default(coil_pixel_values *v);
/* The display's values; for a display the renderer did not fill (given 0):
 * linear, no dither, 0..255 or 0..65535 by its bits. */
coil_pixel_values coil_pixel_values_for(const coil_display *d);
/* The file's bits per sample: 8 or 16 by the quantize maximum, 32 (float) for one 0. */
int coil_pixel_bits(const coil_pixel_values *v);
/* (c * gain) ^ (1 / gamma); values at or below 0 only scaled. */
float coil_pixel_expose(const coil_pixel_values *v, float c);
/* The transfer option: identity, or the sRGB curve (negatives at 0). */
float coil_pixel_transfer(const coil_pixel_values *v, float x);
/* round(one * x + dither * r) clamped to [min, max], r in [-1, 1] drawn
 * for (pixel, channel). NaN counts as 0. */
unsigned coil_pixel_quantize(const coil_pixel_values *v, float x, int px, int py, int channel);
/* coil_pixel_quantize in two steps, for the channels of one pixel: the
 * dither's draw for the pixel once (its costly part), then each channel
 * from it; the values are coil_pixel_quantize's. */
uint64_t coil_pixel_dither_key(const coil_pixel_values *v, int px, int py);
unsigned coil_pixel_quantize_keyed(const coil_pixel_values *v, float x, uint64_t key, int channel);

/* floor(y), exactly, without libm's call (baseline x86-64 has no rounding
 * instruction): doubles of magnitude 2^52 and more, infinities and NaN are
 * their own floor. */
static inline double coil_pixel_floor(double y)
{
    if (!(y > -4503599627370496.0 && y < 4503599627370496.0)) return y;
    double t = (double)(int64_t)y;
    return t - (t > y ? 1.0 : 0.0); /* selects, not a branch: dithered values make it unpredictable */
}

/* coil_pixel_quantize_keyed's body, for the writers' per-sample loops
 * (inlined there; the same operations, so the same values). */
static inline unsigned coil_pixel_quantize_inline(const coil_pixel_values *v, float x, uint64_t key, int channel)
{
    double q = (double)v->zero + ((double)v->one - (double)v->zero) * (x != x ? 0.0 : (double)x);
    if (v->dither != 0.0f) {
        float u = coil_unit_float(coil_mix64(key + (unsigned)channel)); /* = coil_random4(..., channel) */
        q += (double)v->dither * (2.0 * (double)u - 1.0);
    }
    q = coil_pixel_floor(q + 0.5);
    /* as selects (min and max): dithered black and white fall either side
     * of the limits at random, which mispredicted branches paid for */
    q = q < (double)v->qmin ? (double)v->qmin : q;
    q = q > (double)v->qmax ? (double)v->qmax : q;
    return q > 0.0 ? (unsigned)q : 0u;
}

#endif
