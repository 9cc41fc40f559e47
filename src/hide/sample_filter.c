/* The pixel filter over a bucket's resolved samples (coil_samples_filter),
 * and the depth each pixel and shadow-map texel gets from its samples. */
#include "hide/hider.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/array.h"

float coil_samples_pixel_depth(const coil_sample_buffer *b, int x, int y)
{
    float zmin = INFINITY;
    int s0 = ((y - b->py0) * b->pw + (x - b->px0)) * b->spp;
    for (int s = s0; s < s0 + b->spp; s++) {
        float z = b->zopaque[s];
        if (b->zsecond && z < INFINITY && b->zsecond[s] < INFINITY) z = 0.5f * (z + b->zsecond[s]);
        zmin = z < zmin ? z : zmin; /* a NaN is passed over */
    }
    return zmin;
}

/* Separable filters: each sample's 1-D weights towards the 2r+1 pixel
 * columns and rows around its own pixel, looked up by its place in the
 * pixel (coil_filter_table.sub_wx), so gathering is multiply-adds. Laid out
 * per pixel: [pixel][offset][sample], the samples contiguous. Returns 0 if
 * out of memory (then the 2-D path is used). A pixel's samples are done
 * WEIGHT_BLOCK at a time. */
#define WEIGHT_BLOCK 64

/* out[k] = table[cell[k]], four at a time: the loop's own steps cost as
 * much as the look-ups. */
static inline void look_up(float *out, const float *table, const int *cell, int n)
{
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        out[k] = table[cell[k]];
        out[k + 1] = table[cell[k + 1]];
        out[k + 2] = table[cell[k + 2]];
        out[k + 3] = table[cell[k + 3]];
    }
    for (; k < n; k++) out[k] = table[cell[k]];
}
static int separable_weights(coil_sample_buffer *b, const coil_filter_table *f)
{
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp, res = f->resolution;
    size_t need = (size_t)b->nsamples * (size_t)(kx > ky ? kx : ky);
    if (COIL_ARRAY_RESERVE(b->fwx, &b->fwx_cap, need, 0) != COIL_OK ||
        COIL_ARRAY_RESERVE(b->fwy, &b->fwy_cap, need, 0) != COIL_OK)
        return 0;
    const float fres = (float)res;
    int p = 0;
    for (int py = b->py0; py < b->py0 + b->ph; py++)
        for (int px = b->px0; px < b->px0 + b->pw; px++, p++) {
            float *wx = b->fwx + (size_t)p * (size_t)(kx * spp), *wy = b->fwy + (size_t)p * (size_t)(ky * spp);
            /* the samples' cells first, WEIGHT_BLOCK at a time, then each
             * row of weights is a run of table look-ups */
            for (int k0 = 0; k0 < spp; k0 += WEIGHT_BLOCK) {
                int n = spp - k0 < WEIGHT_BLOCK ? spp - k0 : WEIGHT_BLOCK, s = p * spp + k0;
                int cx[WEIGHT_BLOCK], cy[WEIGHT_BLOCK];
                for (int k = 0; k < n; k++) {
                    /* jitter keeps a sample inside its pixel; the clamp guards rounding */
                    int ix = (int)((b->sx[s + k] - (float)px) * fres), iy = (int)((b->sy[s + k] - (float)py) * fres);
                    cx[k] = ix < 0 ? 0 : ix >= res ? res - 1 : ix;
                    cy[k] = iy < 0 ? 0 : iy >= res ? res - 1 : iy;
                }
                for (int d = 0; d < kx; d++) look_up(wx + d * spp + k0, f->sub_wx + d * res, cx, n);
                for (int d = 0; d < ky; d++) look_up(wy + d * spp + k0, f->sub_wy + d * res, cy, n);
            }
        }
    return 1;
}

/* Accumulated filter sums of one output pixel. */
typedef struct filter_sum {
    float r, g, b, a, w;
} filter_sum;

/* Partial filter sums in lanes: sample k adds to lane k % LANES, so the
 * gather is a run of independent multiply-adds in vector registers
 * (without reassociating a float sum). GCC and Clang get the lanes as one
 * vector type: left to itself the compiler vectorised across k with
 * shuffles and ran six times slower. */
#define LANES 4
#if defined(__GNUC__)
typedef float lane_vector __attribute__((vector_size(LANES * sizeof(float))));
#else
typedef struct lane_vector {
    float v[LANES];
} lane_vector;
#endif
typedef struct filter_lanes {
    lane_vector r, g, b, a, w;
} filter_lanes;

static inline lane_vector load_lanes(const float *p)
{
    lane_vector v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline float lane_sum(lane_vector v)
{
    float f[LANES];
    memcpy(f, &v, sizeof f);
    return f[0] + f[1] + f[2] + f[3];
}

/* One source pixel's samples towards one output pixel: weights wx * wy. */
static inline void gather_separable(const float *wx, const float *wy, const float *cr, const float *cg,
                                    const float *cb, const float *ca, int spp, filter_lanes *acc, filter_sum *tail)
{
    int k = 0;
#if defined(__GNUC__)
    /* a local copy stays in registers: acc might alias the inputs */
    filter_lanes l = *acc;
    for (; k + LANES <= spp; k += LANES) {
        lane_vector wt = load_lanes(wx + k) * load_lanes(wy + k);
        l.r += wt * load_lanes(cr + k);
        l.g += wt * load_lanes(cg + k);
        l.b += wt * load_lanes(cb + k);
        l.a += wt * load_lanes(ca + k);
        l.w += wt;
    }
    *acc = l;
#endif
    for (; k < spp; k++) {
        float wt = wx[k] * wy[k];
        tail->r += wt * cr[k];
        tail->g += wt * cg[k];
        tail->b += wt * cb[k];
        tail->a += wt * ca[k];
        tail->w += wt;
    }
}


static void store_pixel(const filter_sum *f, float *out)
{
    float inv = f->w != 0.0f ? 1.0f / f->w : 0.0f;
    out[0] = f->r * inv;
    out[1] = f->g * inv;
    out[2] = f->b * inv;
    out[3] = f->a * inv;
}

void coil_samples_filter(coil_sample_buffer *b, const coil_filter_table *filter,
                         int x0, int y0, int w, int h, float *rgba, float *z, int stride)
{
    const int rx = filter->radius_x, ry = filter->radius_y, spp = b->spp;
    int separable = filter->separable && separable_weights(b, filter);
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++) {
            float cx = (float)x + 0.5f, cy = (float)y + 0.5f;
            filter_sum f = {0, 0, 0, 0, 0};
            /* Nothing but empty samples around: the pixel is empty, whatever the weights. */
            int used = 0;
            for (int py = y - ry; py <= y + ry && !used; py++)
                for (int px = x - rx; px <= x + rx; px++) used |= b->pixel_used[(py - b->py0) * b->pw + (px - b->px0)];
            if (!used) {
                store_pixel(&f, &rgba[((size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)) * 4]);
                if (z) z[(size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)] = coil_samples_pixel_depth(b, x, y);
                continue;
            }
            filter_lanes lanes;
            memset(&lanes, 0, sizeof lanes);
            for (int py = y - ry; py <= y + ry; py++)
                for (int px = x - rx; px <= x + rx; px++) {
                    int s0 = ((py - b->py0) * b->pw + (px - b->px0)) * spp;
                    const float *cr = b->rr + s0, *cg = b->rg + s0, *cb = b->rb + s0, *ca = b->ra + s0;
                    if (separable) {
                        /* this pixel's entry in the source pixel's weights */
                        int p = (py - b->py0) * b->pw + (px - b->px0);
                        const float *wx = b->fwx + ((size_t)p * (size_t)(2 * rx + 1) + (size_t)(x - px + rx)) * (size_t)spp;
                        const float *wy = b->fwy + ((size_t)p * (size_t)(2 * ry + 1) + (size_t)(y - py + ry)) * (size_t)spp;
                        gather_separable(wx, wy, cr, cg, cb, ca, spp, &lanes, &f);
                    } else {
                        for (int k = 0; k < spp; k++) {
                            float wt = coil_filter_table_lookup(filter, b->sx[s0 + k] - cx, b->sy[s0 + k] - cy);
                            f.r += wt * cr[k];
                            f.g += wt * cg[k];
                            f.b += wt * cb[k];
                            f.a += wt * ca[k];
                            f.w += wt;
                        }
                    }
                }
            f.r += lane_sum(lanes.r);
            f.g += lane_sum(lanes.g);
            f.b += lane_sum(lanes.b);
            f.a += lane_sum(lanes.a);
            f.w += lane_sum(lanes.w);
            store_pixel(&f, &rgba[((size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)) * 4]);
            if (z) z[(size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)] = coil_samples_pixel_depth(b, x, y);
        }
}
