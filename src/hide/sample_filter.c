/* The pixel filter over a bucket's resolved samples (coil_samples_filter),
 * and the depth each pixel and shadow-map texel gets from its samples. */
#include "hide/hider.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/array.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* The nearest depth in order, a NaN passed over: the reference the lanes
 * below must equal. */
static float depth_in_order(const coil_sample_buffer *b, int s0)
{
    float zmin = INFINITY;
    for (int s = s0; s < s0 + b->spp; s++) {
        float z = b->zopaque[s];
        if (b->zsecond && z < INFINITY && b->zsecond[s] < INFINITY) z = 0.5f * (z + b->zsecond[s]);
        zmin = z < zmin ? z : zmin; /* a NaN is passed over */
    }
    return zmin;
}

float coil_samples_pixel_depth(const coil_sample_buffer *b, int x, int y)
{
    int s0 = ((y - b->py0) * b->pw + (x - b->px0)) * b->spp;
    if (b->zsecond) return depth_in_order(b, s0);
    /* Four running minima side by side, not one chain of dependent
     * compares: the minimum of a set is the same whatever the order, but
     * for the sign of a zero, so a zero is looked up in order. */
    const float *zs = b->zopaque + s0;
    float m[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
    int k = 0;
    for (; k + 4 <= b->spp; k += 4)
        for (int l = 0; l < 4; l++) m[l] = zs[k + l] < m[l] ? zs[k + l] : m[l];
    for (; k < b->spp; k++) m[0] = zs[k] < m[0] ? zs[k] : m[0];
    float zmin = m[0];
    for (int l = 1; l < 4; l++) zmin = m[l] < zmin ? m[l] : zmin;
    return zmin == 0.0f ? depth_in_order(b, s0) : zmin;
}

/* Separable filters: each sample's 1-D weights towards the 2r+1 pixel
 * columns and rows around its own pixel, looked up by its place in the
 * pixel (coil_filter_table.sub_wx), so gathering is multiply-adds. Laid out
 * per pixel: [pixel][offset][sample], the samples contiguous. Returns 0 if
 * out of memory (then the 2-D path is used). */

/* The gather skips what weighs exactly 0 (see gather_plan), known from the
 * cells the samples of each place in the pixel (sample k of every pixel)
 * fell in: their lowest and highest cell across and down, over the bucket.
 * Kept for up to PLAN_SAMPLES samples a pixel. */
#define PLAN_SAMPLES 256
typedef struct cell_span {
    int valid;
    float xlo[PLAN_SAMPLES], xhi[PLAN_SAMPLES], ylo[PLAN_SAMPLES], yhi[PLAN_SAMPLES];
} cell_span;

/* A sample's cell along one axis: its place in the pixel times the
 * resolution, clamped to the pixel's cells before truncating (which is what
 * a clamp of the truncated value gives, a NaN taking cell 0). Jitter keeps
 * a sample inside its pixel; the clamp guards rounding. */
static inline float cell_of(float pos, float origin, float fres, float top)
{
    float f = (pos - origin) * fres;
    f = f > 0.0f ? f : 0.0f;
    return f < top ? f : top;
}

/* One sample (slot k) the plain way: its weights looked up one by one. */
static void sample_weights(coil_sample_buffer *b, const coil_filter_table *f, cell_span *span, float *wx, float *wy,
                           int s, int k, int px, int py)
{
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp, res = f->resolution;
    const float fres = (float)res, top = (float)(res - 1);
    float fx = cell_of(b->sx[s], (float)px, fres, top), fy = cell_of(b->sy[s], (float)py, fres, top);
    if (span->valid) {
        span->xlo[k] = fx < span->xlo[k] ? fx : span->xlo[k];
        span->xhi[k] = fx > span->xhi[k] ? fx : span->xhi[k];
        span->ylo[k] = fy < span->ylo[k] ? fy : span->ylo[k];
        span->yhi[k] = fy > span->yhi[k] ? fy : span->yhi[k];
    }
    int cx = (int)fx, cy = (int)fy;
    for (int d = 0; d < kx; d++) wx[d * spp + k] = f->sub_wx[d * res + cx];
    for (int d = 0; d < ky; d++) wy[d * spp + k] = f->sub_wy[d * res + cy];
}

#if defined(__SSE2__)
/* Four samples' cells along one axis (cell_of), tracked in lo/hi. */
static inline __m128i cells4(const float *pos, __m128 origin, __m128 fres, __m128 top, float *lo, float *hi,
                             int track)
{
    __m128 f = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(pos), origin), fres);
    /* max(f, 0) gives 0 for a NaN f, min(f, top) keeps f below top */
    f = _mm_min_ps(_mm_max_ps(f, _mm_setzero_ps()), top);
    if (track) {
        _mm_storeu_ps(lo, _mm_min_ps(f, _mm_loadu_ps(lo)));
        _mm_storeu_ps(hi, _mm_max_ps(f, _mm_loadu_ps(hi)));
    }
    return _mm_cvttps_epi32(f);
}

/* Four samples' weights towards `offsets` neighbours from the interleaved
 * table (sub_wx4): one load a sample gives four offsets, a transpose turns
 * them into four offsets' runs of samples. out: the first sample's weight
 * towards offset 0; a run is `spp` floats on. */
static inline void weights4(float *out, int spp, const float *table4, int res, int offsets, __m128i cells)
{
    int c[4];
    _mm_storeu_si128((__m128i *)(void *)c, cells);
    for (int g = 0; g < offsets; g += 4) {
        const float *t = table4 + (size_t)g * (size_t)res;
        __m128 r0 = _mm_loadu_ps(t + 4 * c[0]), r1 = _mm_loadu_ps(t + 4 * c[1]);
        __m128 r2 = _mm_loadu_ps(t + 4 * c[2]), r3 = _mm_loadu_ps(t + 4 * c[3]);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        float *o = out + (size_t)g * (size_t)spp;
        _mm_storeu_ps(o, r0);
        if (g + 1 < offsets) _mm_storeu_ps(o + spp, r1);
        if (g + 2 < offsets) _mm_storeu_ps(o + 2 * spp, r2);
        if (g + 3 < offsets) _mm_storeu_ps(o + 3 * spp, r3);
    }
}
#endif

static int separable_weights(coil_sample_buffer *b, const coil_filter_table *f, cell_span *span)
{
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp;
    size_t need = (size_t)b->nsamples * (size_t)(kx > ky ? kx : ky);
    if (COIL_ARRAY_RESERVE(b->fwx, &b->fwx_cap, need, 0) != COIL_OK ||
        COIL_ARRAY_RESERVE(b->fwy, &b->fwy_cap, need, 0) != COIL_OK)
        return 0;
    span->valid = spp <= PLAN_SAMPLES;
    if (span->valid)
        for (int k = 0; k < spp; k++) {
            span->xlo[k] = span->ylo[k] = INFINITY;
            span->xhi[k] = span->yhi[k] = -INFINITY;
        }
    int vectors = 0;
#if defined(__SSE2__)
    vectors = spp / 4;
    const int res = f->resolution;
    const __m128 fres = _mm_set1_ps((float)res), top = _mm_set1_ps((float)(res - 1));
#endif
    int p = 0;
    for (int py = b->py0; py < b->py0 + b->ph; py++)
        for (int px = b->px0; px < b->px0 + b->pw; px++, p++) {
            float *wx = b->fwx + (size_t)p * (size_t)(kx * spp), *wy = b->fwy + (size_t)p * (size_t)(ky * spp);
            int s = p * spp, k = 0;
#if defined(__SSE2__)
            const __m128 ox = _mm_set1_ps((float)px), oy = _mm_set1_ps((float)py);
            for (; k < 4 * vectors; k += 4) {
                __m128i cx = cells4(b->sx + s + k, ox, fres, top, span->xlo + k, span->xhi + k, span->valid);
                __m128i cy = cells4(b->sy + s + k, oy, fres, top, span->ylo + k, span->yhi + k, span->valid);
                weights4(wx + k, spp, f->sub_wx4, res, kx, cx);
                weights4(wy + k, spp, f->sub_wy4, res, ky, cy);
            }
#endif
            for (; k < spp; k++) sample_weights(b, f, span, wx, wy, s + k, k, px, py);
        }
    (void)vectors;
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

/* The terms an output pixel gathers, in order: per source pixel (rows,
 * then columns) the lane vectors that hold a sample whose weight can be
 * non-zero, then such samples past the last whole vector; each as its
 * place in the colours (c) and weights (wx, wy) from the output pixel's
 * first source pixel (x - rx, y - ry). A filter's support is narrower than
 * the pixels it reaches (gaussian 2: a pixel's neighbour takes half its
 * strata, a corner a quarter), and what the plan leaves out are terms
 * w * c with w = +0 or -0: a sum started at +0 never becomes -0, so adding
 * them changes nothing while c is finite. Each lane still adds the same
 * terms in the same order, so the sums are the same floats. (An Inf or NaN
 * colour in a skipped sample no longer turns the pixels it does not reach
 * into NaN through 0 * Inf.) Kept while it fits in PLAN_TAPS. */
#define PLAN_TAPS 1024
typedef struct gather_tap {
    int c, wx, wy;
} gather_tap;
typedef struct gather_plan {
    int nvec, ntail;  /* taps[0, nvec): lane vectors; then ntail single samples */
    gather_tap taps[PLAN_TAPS];
} gather_plan;

/* live[d * spp + k]: whether sample k of some pixel fell in a cell where
 * the 1-D weights at offset d (table: sub_wx or sub_wy) are not 0. */
static void live_samples(unsigned char *live, const float *table, int res, int offsets, const float *lo,
                         const float *hi, int spp)
{
    for (int d = 0; d < offsets; d++)
        for (int k = 0; k < spp; k++) {
            /* truncation keeps order: every cell the slot took is in [lo, hi] */
            int any = 0;
            if (lo[k] <= hi[k])
                for (int c = (int)lo[k]; c <= (int)hi[k] && !any; c++) any = table[d * res + c] != 0.0f;
            live[d * spp + k] = (unsigned char)any;
        }
}

static int plan_gather(const coil_sample_buffer *b, const coil_filter_table *f, const cell_span *span,
                       gather_plan *plan)
{
#if !defined(__GNUC__)
    /* without lane vectors the gather is one sum in k: no plan */
    (void)b, (void)f, (void)span, (void)plan;
    return 0;
#else
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp, nvec = spp / LANES;
    /* the plan's sizes and every place it names fit in an int */
    if (!span->valid || kx * spp > PLAN_TAPS || ky * spp > PLAN_TAPS || kx * ky > PLAN_TAPS ||
        (size_t)kx * (size_t)ky * (size_t)(nvec + spp % LANES) > PLAN_TAPS ||
        (size_t)b->pw * (size_t)ky * (size_t)(kx > ky ? kx : ky) * (size_t)spp > (size_t)1 << 30)
        return 0;
    unsigned char xlive[PLAN_TAPS], ylive[PLAN_TAPS];
    live_samples(xlive, f->sub_wx, f->resolution, kx, span->xlo, span->xhi, spp);
    live_samples(ylive, f->sub_wy, f->resolution, ky, span->ylo, span->yhi, spp);
    gather_tap tails[PLAN_TAPS];
    plan->nvec = plan->ntail = 0;
    for (int row = 0; row < ky; row++)
        for (int col = 0; col < kx; col++) {
            /* the source pixel (x - rx + col, y - ry + row) is ox, oy offsets
             * from the output pixel in its weights */
            int ox = kx - 1 - col, oy = ky - 1 - row, src = row * b->pw + col;
            const unsigned char *lx = xlive + ox * spp, *ly = ylive + oy * spp;
            for (int k = 0; k < spp; k++) {
                int v = k < nvec * LANES;
                if (v && k % LANES != 0) continue;
                int live = 0;
                for (int i = k; i < (v ? k + LANES : k + 1); i++) live |= lx[i] & ly[i];
                if (!live) continue;
                gather_tap t = {src * spp + k, (src * kx + ox) * spp + k, (src * ky + oy) * spp + k};
                if (v)
                    plan->taps[plan->nvec++] = t;
                else
                    tails[plan->ntail++] = t;
            }
        }
    memcpy(plan->taps + plan->nvec, tails, (size_t)plan->ntail * sizeof *tails);
    return 1;
#endif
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

#if defined(__GNUC__)
/* Every term of the plan towards one output pixel; c0, wx0, wy0: its first
 * source pixel's colours and weights. */
static inline void gather_planned(const gather_plan *plan, const coil_sample_buffer *b, size_t c0, size_t wx0,
                                  size_t wy0, filter_lanes *acc, filter_sum *tail)
{
    const float *cr = b->rr + c0, *cg = b->rg + c0, *cb = b->rb + c0, *ca = b->ra + c0;
    const float *wx = b->fwx + wx0, *wy = b->fwy + wy0;
    filter_lanes l = *acc;
    for (int n = 0; n < plan->nvec; n++) {
        const gather_tap *t = &plan->taps[n];
        lane_vector wt = load_lanes(wx + t->wx) * load_lanes(wy + t->wy);
        l.r += wt * load_lanes(cr + t->c);
        l.g += wt * load_lanes(cg + t->c);
        l.b += wt * load_lanes(cb + t->c);
        l.a += wt * load_lanes(ca + t->c);
        l.w += wt;
    }
    *acc = l;
    for (int n = plan->nvec; n < plan->nvec + plan->ntail; n++) {
        const gather_tap *t = &plan->taps[n];
        float wt = wx[t->wx] * wy[t->wy];
        tail->r += wt * cr[t->c];
        tail->g += wt * cg[t->c];
        tail->b += wt * cb[t->c];
        tail->a += wt * ca[t->c];
        tail->w += wt;
    }
}
#endif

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
    const int rx = filter->radius_x, ry = filter->radius_y, spp = b->spp, kx = 2 * rx + 1, ky = 2 * ry + 1;
    cell_span span;
    gather_plan plan;
    int separable = filter->separable && separable_weights(b, filter, &span);
    int planned = separable && plan_gather(b, filter, &span, &plan);
    /* a source pixel's weights towards every offset */
    const size_t wxs = (size_t)kx * (size_t)spp, wys = (size_t)ky * (size_t)spp;
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++) {
            float cx = (float)x + 0.5f, cy = (float)y + 0.5f;
            filter_sum f = {0, 0, 0, 0, 0};
            /* the first source pixel, (x - rx, y - ry) */
            size_t p0 = (size_t)(y - ry - b->py0) * (size_t)b->pw + (size_t)(x - rx - b->px0);
            /* Nothing but empty samples around: the pixel is empty, whatever the weights. */
            int used = 0;
            for (int row = 0; row < ky; row++)
                for (int col = 0; col < kx; col++) used |= b->pixel_used[p0 + (size_t)row * (size_t)b->pw + (size_t)col];
            filter_lanes lanes;
            memset(&lanes, 0, sizeof lanes);
            if (!used) {
                /* the sums stay 0 */
            }
#if defined(__GNUC__)
            else if (planned)
                gather_planned(&plan, b, p0 * (size_t)spp, p0 * wxs, p0 * wys, &lanes, &f);
#endif
            else
                for (int row = 0; row < ky; row++) {
                    size_t p = p0 + (size_t)row * (size_t)b->pw;
                    const float *cr = b->rr + p * (size_t)spp, *cg = b->rg + p * (size_t)spp;
                    const float *cb = b->rb + p * (size_t)spp, *ca = b->ra + p * (size_t)spp;
                    if (separable) {
                        /* from the row's first source pixel, kx - 1 offsets across */
                        const float *wx = b->fwx + p * wxs + (size_t)(kx - 1) * (size_t)spp;
                        const float *wy = b->fwy + p * wys + (size_t)(ky - 1 - row) * (size_t)spp;
                        for (int col = 0; col < kx; col++) {
                            gather_separable(wx, wy, cr, cg, cb, ca, spp, &lanes, &f);
                            cr += spp, cg += spp, cb += spp, ca += spp;
                            wx += wxs - (size_t)spp; /* the next pixel, one offset less */
                            wy += wys;
                        }
                    } else {
                        for (size_t s0 = p * (size_t)spp; s0 < (p + (size_t)kx) * (size_t)spp; s0 += (size_t)spp)
                            for (int k = 0; k < spp; k++) {
                                float wt = coil_filter_table_lookup(filter, b->sx[s0 + k] - cx, b->sy[s0 + k] - cy);
                                f.r += wt * b->rr[s0 + k];
                                f.g += wt * b->rg[s0 + k];
                                f.b += wt * b->rb[s0 + k];
                                f.a += wt * b->ra[s0 + k];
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
