#include "hide/occlusion.h"

#include <math.h>

/* The pixel range [lo, hi] of a raster interval, clipped to [first, end).
 * A little wider than the interval: the hider finds its strata by
 * floor(x * xs), which rounding can carry past floor(x). */
static int pixel_span(float a, float b, int first, int end, int *lo, int *hi)
{
    const float pad = 1.0f / 64.0f;
    float fa = floorf(a - pad), fb = floorf(b + pad);
    if (!(fa <= fb) || fb < (float)first || fa >= (float)end) return 0;
    *lo = fa < (float)first ? first : (int)fa;
    *hi = fb >= (float)end ? end - 1 : (int)fb;
    return 1;
}

int coil_samples_occluded(const coil_sample_buffer *b, float minx, float miny, float maxx, float maxy, float zmin)
{
    if (!(zmin == zmin)) return 0;
    int x0, x1, y0, y1;
    if (!pixel_span(minx, maxx, b->px0, b->px0 + b->pw, &x0, &x1) ||
        !pixel_span(miny, maxy, b->py0, b->py0 + b->ph, &y0, &y1))
        return 0;
    const float *limit = b->zsecond ? b->zsecond : b->zcull;
    /* the wide sampler's bound on each pixel's zcull, where it keeps one
     * (hider.h): a pixel whose bound is at or nearer than zmin has every
     * sample so */
    const float *bound = b->zpixel;
    const int spp = b->spp, run = (x1 - x0 + 1) * spp;
    for (int y = y0; y <= y1; y++) {
        size_t row = (size_t)(y - b->py0) * (size_t)b->pw + (size_t)(x0 - b->px0);
        if (!bound) { /* the row's samples in one run, as they lie */
            const float *z = limit + row * (size_t)spp;
            for (int k = 0; k < run; k++)
                if (zmin < z[k]) return 0;
            continue;
        }
        for (int x = 0; x <= x1 - x0; x++) {
            if (!(zmin < bound[row + (size_t)x])) continue;
            /* the hider's own early out, `!(zmin < limit)`, for every
             * sample of the pixel (a whole pixel at a time: it vectorises) */
            const float *z = limit + (row + (size_t)x) * (size_t)spp;
            int nearer = 0;
            for (int k = 0; k < spp; k++) nearer |= zmin < z[k];
            if (nearer) return 0;
        }
    }
    return 1;
}
