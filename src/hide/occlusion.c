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
    const int spp = b->spp, run = (x1 - x0 + 1) * spp;
    for (int y = y0; y <= y1; y++) {
        const float *z = limit + ((size_t)(y - b->py0) * (size_t)b->pw + (size_t)(x0 - b->px0)) * (size_t)spp;
        /* the hider's own early out, `!(zmin < limit)`, for every sample */
        for (int k = 0; k < run; k++)
            if (zmin < z[k]) return 0;
    }
    return 1;
}
