/* The pixel filter over a bucket's resolved samples (coil_samples_filter),
 * and the depth each pixel and shadow-map texel gets from its samples. */
#include "hide/hider.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hide/filter_wide.h"
#include "hide/hider_internal.h"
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

/* The nearest depth of the pixel whose samples start at s0. Four running
 * minima side by side, not one chain of dependent compares: the minimum of
 * a set is the same whatever the order, but for the sign of a zero, so a
 * zero is looked up in order. */
static inline float pixel_depth(const coil_sample_buffer *b, int s0)
{
    if (b->zsecond) return depth_in_order(b, s0);
    const float *zs = b->zopaque + s0;
    int k = 0;
    float zmin = INFINITY;
#if defined(__SSE2__)
    /* _mm_min_ps(z, m) is z < m ? z : m, lane by lane */
    __m128 m = _mm_set1_ps(INFINITY);
    for (; k + 4 <= b->spp; k += 4) m = _mm_min_ps(_mm_loadu_ps(zs + k), m);
    m = _mm_min_ps(_mm_movehl_ps(m, m), m);
    m = _mm_min_ps(_mm_shuffle_ps(m, m, 1), m);
    zmin = _mm_cvtss_f32(m);
#endif
    for (; k < b->spp; k++) zmin = zs[k] < zmin ? zs[k] : zmin;
    return zmin == 0.0f ? depth_in_order(b, s0) : zmin;
}

float coil_samples_pixel_depth(const coil_sample_buffer *b, int x, int y)
{
    return pixel_depth(b, ((y - b->py0) * b->pw + (x - b->px0)) * b->spp);
}

/* Separable filters: each sample's 1-D weights towards the 2r+1 pixel
 * columns and rows around its own pixel, looked up by its place in the
 * pixel (coil_filter_table.sub_wx), so gathering is multiply-adds. Laid out
 * per pixel: [pixel][offset][sample], the samples contiguous, for one row
 * of pixels at a time: the 2 ry + 1 rows an output row gathers from are a
 * ring (fwx, fwy), each row made just before the first output row that
 * needs it, so the weights are read back from the nearest cache. */
#define MAX_KERNEL 65 /* 2 radius + 1: filter widths are at most 64 */

/* A pixel's weights along one axis: its offsets rounded up to whole groups
 * of four (as the interleaved tables, sub_wx4), `spp` floats each. */
static inline size_t weights_per_pixel(int offsets, int spp)
{
    return (size_t)((offsets + 3) / 4 * 4) * (size_t)spp;
}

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

#if defined(__SSE2__)
/* Four samples' cell_of. */
static inline __m128 cells4(const float *pos, __m128 origin, __m128 fres, __m128 top)
{
    __m128 f = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(pos), origin), fres);
    /* max(f, 0) gives 0 for a NaN f, min(f, top) keeps f below top */
    return _mm_min_ps(_mm_max_ps(f, _mm_setzero_ps()), top);
}

/* Four samples' weights towards `groups` groups of four neighbours from
 * the interleaved table (sub_wx4): one load a sample gives four offsets, a
 * transpose turns them into four offsets' runs of samples. out: the first
 * sample's weight towards offset 0; a run is `spp` floats on. */
static inline void weights4(float *out, int spp, const float *table4, int res, int groups, __m128 cell)
{
    /* byte offsets of the cells' entries: 16 bytes a cell */
    int c[4];
    _mm_storeu_si128((__m128i *)(void *)c, _mm_slli_epi32(_mm_cvttps_epi32(cell), 4));
    const char *t = (const char *)table4;
    for (int g = 0; g < groups; g++, t += (size_t)res * 4 * sizeof(float), out += 4 * spp) {
        __m128 r0 = _mm_loadu_ps((const float *)(const void *)(t + c[0]));
        __m128 r1 = _mm_loadu_ps((const float *)(const void *)(t + c[1]));
        __m128 r2 = _mm_loadu_ps((const float *)(const void *)(t + c[2]));
        __m128 r3 = _mm_loadu_ps((const float *)(const void *)(t + c[3]));
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        _mm_storeu_ps(out, r0);
        _mm_storeu_ps(out + spp, r1);
        _mm_storeu_ps(out + 2 * spp, r2);
        _mm_storeu_ps(out + 3 * spp, r3);
    }
}
#endif

/* The cells a sample can fall in, by its place k in the pixel: sample k
 * lies in the stratum (k % xs, k / xs) of its pixel (the hider's jitter,
 * coil_sample_position), so in that stratum's cells or, where rounding puts
 * a sample at the stratum's top edge, the next cell up. As cell_of gives
 * them: from lo to below hi. The gather's plan (gather_plan) rests on
 * these; row_weights checks every sample against them, and one outside
 * ends the plan for the output rows still to come, which then take every
 * term. Kept for up to PLAN_SAMPLES samples a pixel. */
#define PLAN_SAMPLES 256
typedef struct cell_span {
    float xlo[PLAN_SAMPLES], xhi[PLAN_SAMPLES], ylo[PLAN_SAMPLES], yhi[PLAN_SAMPLES];
    int check_x, check_y; /* whether the plan rests on the spans across, down */
} cell_span;

static void stratum_spans(const coil_sample_buffer *b, int res, cell_span *span)
{
    for (int k = 0; k < b->spp; k++) {
        int i = k % b->xs, j = k / b->xs;
        int xtop = (i + 1) * res / b->xs + 1, ytop = (j + 1) * res / b->ys + 1;
        span->xlo[k] = (float)(i * res / b->xs);
        span->ylo[k] = (float)(j * res / b->ys);
        span->xhi[k] = (float)(xtop < res ? xtop : res);
        span->yhi[k] = (float)(ytop < res ? ytop : res);
    }
}

/* The weights of the source row py: wx, wy its first pixel's. Returns 0 if
 * check is given and a sample is outside it. gx, gy: the groups of four
 * offsets across and down (row_weights passes them as constants for the
 * common radius). */
static inline int row_weights_groups(const coil_sample_buffer *b, const coil_filter_table *f, int py, float *wx,
                                     float *wy, const cell_span *check, int check_x, int check_y, int gx, int gy)
{
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp, res = f->resolution;
    const size_t wxs = weights_per_pixel(kx, spp), wys = weights_per_pixel(ky, spp);
    const float fres = (float)res, top = (float)(res - 1);
    const float *sx = b->sx + (size_t)(py - b->py0) * (size_t)b->pw * (size_t)spp, *sy = b->sy + (sx - b->sx);
    const float *tx = f->sub_wx, *ty = f->sub_wy;
    int inside = 1;
#if defined(__SSE2__)
    const float *tx4 = f->sub_wx4, *ty4 = f->sub_wy4;
    const __m128 fres4 = _mm_set1_ps(fres), top4 = _mm_set1_ps(top), oy = _mm_set1_ps((float)py);
    __m128 outside = _mm_setzero_ps();
#endif
    for (int px = b->px0; px < b->px0 + b->pw; px++, wx += wxs, wy += wys, sx += spp, sy += spp) {
        int k = 0;
#if defined(__SSE2__)
        const __m128 ox = _mm_set1_ps((float)px);
        for (; k + 4 <= spp; k += 4) {
            __m128 cx = cells4(sx + k, ox, fres4, top4), cy = cells4(sy + k, oy, fres4, top4);
            if (check_x)
                outside = _mm_or_ps(outside, _mm_or_ps(_mm_cmplt_ps(cx, _mm_loadu_ps(check->xlo + k)),
                                                       _mm_cmpge_ps(cx, _mm_loadu_ps(check->xhi + k))));
            if (check_y)
                outside = _mm_or_ps(outside, _mm_or_ps(_mm_cmplt_ps(cy, _mm_loadu_ps(check->ylo + k)),
                                                       _mm_cmpge_ps(cy, _mm_loadu_ps(check->yhi + k))));
            weights4(wx + k, spp, tx4, res, gx, cx);
            weights4(wy + k, spp, ty4, res, gy, cy);
        }
#endif
        for (; k < spp; k++) {
            float fx = cell_of(sx[k], (float)px, fres, top), fy = cell_of(sy[k], (float)py, fres, top);
            if ((check_x && !(fx >= check->xlo[k] && fx < check->xhi[k])) ||
                (check_y && !(fy >= check->ylo[k] && fy < check->yhi[k])))
                inside = 0;
            int cx = (int)fx, cy = (int)fy;
            for (int d = 0; d < kx; d++) wx[d * spp + k] = tx[d * res + cx];
            for (int d = 0; d < ky; d++) wy[d * spp + k] = ty[d * res + cy];
        }
    }
#if defined(__SSE2__)
    if (_mm_movemask_ps(outside)) inside = 0;
#else
    (void)gx, (void)gy;
#endif
    return inside;
}

static int row_weights(const coil_sample_buffer *b, const coil_filter_table *f, int py, float *wx, float *wy,
                       const cell_span *check)
{
    int gx = (2 * f->radius_x + 4) / 4, gy = (2 * f->radius_y + 4) / 4;
    int cx = check && check->check_x, cy = check && check->check_y;
    /* radius 0 or 1: one group each way; the checks the plan needs */
    if (gx == 1 && gy == 1) {
        if (cx && cy) return row_weights_groups(b, f, py, wx, wy, check, 1, 1, 1, 1);
        if (cy) return row_weights_groups(b, f, py, wx, wy, check, 0, 1, 1, 1);
        if (!cx) return row_weights_groups(b, f, py, wx, wy, check, 0, 0, 1, 1);
    }
    return row_weights_groups(b, f, py, wx, wy, check, cx, cy, gx, gy);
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

/* The terms an output pixel gathers, in order: row by row of source
 * pixels, pixel by pixel, the lane vectors that hold a sample whose weight
 * can be non-zero; then, in the same order, such samples past the last
 * whole vector (they add to other sums than the lanes). Each tap is its
 * place in the colours (c) and weights (wx, wy) from its row's first
 * source pixel (x - rx). A filter's support is narrower than the
 * pixels it reaches (gaussian 2: a pixel's neighbour takes half its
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
    int nvec, ntail;              /* taps[0, nvec): lane vectors; then ntail single samples */
    unsigned char row[PLAN_TAPS]; /* each tap's source row, 0 .. 2 ry */
    gather_tap taps[PLAN_TAPS];
    /* The taps of the output row being filtered: from the first source
     * row's first source pixel, the others' weights being elsewhere in the
     * ring (set by plan_rows). */
    gather_tap here[PLAN_TAPS];
} gather_plan;

/* live[d * spp + k]: whether sample k of some pixel fell in a cell where
 * the 1-D weights at offset d (table: sub_wx or sub_wy) are not 0. */
static void live_samples(unsigned char *live, const float *table, int res, int offsets, const float *lo,
                         const float *hi, int spp)
{
    for (int d = 0; d < offsets; d++)
        for (int k = 0; k < spp; k++) {
            int any = 0;
            for (int c = (int)lo[k]; c < (int)hi[k] && !any; c++) any = table[d * res + c] != 0.0f;
            live[d * spp + k] = (unsigned char)any;
        }
}

/* The plan's taps from the samples' liveness across (xlive) and down
 * (ylive); with plan NULL only counted. Returns the number of taps. */
static int plan_taps(gather_plan *plan, const coil_sample_buffer *b, int kx, int ky, const unsigned char *xlive,
                     const unsigned char *ylive)
{
    const int spp = b->spp, nvec = spp / LANES;
    const int wxs = (int)weights_per_pixel(kx, spp), wys = (int)weights_per_pixel(ky, spp);
    int nv = 0, nt = 0;
    /* the vectors of every row first, then the single samples, so that
     * each sum still adds its terms row by row */
    for (int tail = 0; tail < 2; tail++)
        for (int row = 0; row < ky; row++)
            for (int col = 0; col < kx; col++) {
                /* the source pixel (x - rx + col, y - ry + row) is ox, oy
                 * offsets from the output pixel in its weights */
                int ox = kx - 1 - col, oy = ky - 1 - row;
                const unsigned char *lx = xlive + ox * spp, *ly = ylive + oy * spp;
                for (int k = tail ? nvec * LANES : 0; k < (tail ? spp : nvec * LANES); k += tail ? 1 : LANES) {
                    int live = 0;
                    for (int i = k; i < (tail ? k + 1 : k + LANES); i++) live |= lx[i] & ly[i];
                    if (!live) continue;
                    if (plan) {
                        plan->row[nv + nt] = (unsigned char)row;
                        plan->taps[nv + nt] =
                            (gather_tap){col * spp + k, col * wxs + ox * spp + k, col * wys + oy * spp + k};
                    }
                    if (tail)
                        nt++;
                    else
                        nv++;
                }
            }
    if (plan) plan->nvec = nv, plan->ntail = nt;
    return nv + nt;
}

static int plan_gather(const coil_sample_buffer *b, const coil_filter_table *f, cell_span *span, gather_plan *plan)
{
#if !defined(__GNUC__)
    /* without lane vectors the gather is one sum in k: no plan */
    (void)b, (void)f, (void)span, (void)plan;
    return 0;
#else
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1, spp = b->spp, nvec = spp / LANES;
    /* the plan fits, and every place a tap names fits in an int */
    if (spp > PLAN_SAMPLES || kx * spp > PLAN_TAPS || ky * spp > PLAN_TAPS ||
        kx * ky * (nvec + spp % LANES) > PLAN_TAPS)
        return 0;
    stratum_spans(b, f->resolution, span);
    unsigned char xlive[PLAN_TAPS], ylive[PLAN_TAPS], every[PLAN_TAPS];
    live_samples(xlive, f->sub_wx, f->resolution, kx, span->xlo, span->xhi, spp);
    live_samples(ylive, f->sub_wy, f->resolution, ky, span->ylo, span->yhi, spp);
    int n = plan_taps(plan, b, kx, ky, xlive, ylive);
    /* An axis whose liveness leaves no vector out (at 4x4 a vector is a
     * stratum row, so across nothing is ever left out) needs no check. */
    memset(every, 1, sizeof every);
    span->check_x = plan_taps(NULL, b, kx, ky, every, ylive) != n;
    span->check_y = plan_taps(NULL, b, kx, ky, xlive, every) != n;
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
/* The taps for the output row whose source rows' weights are wxr, wyr,
 * from the first source row's (differences within one ring, which fit in
 * an int as the ring fits in memory). */
static void plan_rows(gather_plan *plan, const coil_sample_buffer *b, const float *const *wxr,
                      const float *const *wyr)
{
    const int row_step = b->pw * b->spp;
    for (int n = 0; n < plan->nvec + plan->ntail; n++) {
        int row = plan->row[n];
        plan->here[n].c = plan->taps[n].c + row * row_step;
        plan->here[n].wx = plan->taps[n].wx + (int)(wxr[row] - wxr[0]);
        plan->here[n].wy = plan->taps[n].wy + (int)(wyr[row] - wyr[0]);
    }
}

/* Every term of the plan towards one output pixel, its sums in f. c0: its
 * first source pixel's first sample; wx, wy: that pixel's weights. */
static inline void gather_planned(const gather_plan *plan, const coil_sample_buffer *b, size_t c0, const float *wx,
                                  const float *wy, filter_sum *f)
{
    const float *cr = b->rr + c0, *cg = b->rg + c0, *cb = b->rb + c0, *ca = b->ra + c0;
    const gather_tap *t = plan->here, *end = t + plan->nvec;
    filter_lanes l;
    memset(&l, 0, sizeof l);
    for (; t < end; t++) {
        lane_vector wt = load_lanes(wx + t->wx) * load_lanes(wy + t->wy);
        l.r += wt * load_lanes(cr + t->c);
        l.g += wt * load_lanes(cg + t->c);
        l.b += wt * load_lanes(cb + t->c);
        l.a += wt * load_lanes(ca + t->c);
        l.w += wt;
    }
    filter_sum tail = {0, 0, 0, 0, 0};
    for (end += plan->ntail; t < end; t++) {
        float wt = wx[t->wx] * wy[t->wy];
        tail.r += wt * cr[t->c];
        tail.g += wt * cg[t->c];
        tail.b += wt * cb[t->c];
        tail.a += wt * ca[t->c];
        tail.w += wt;
    }
#if defined(__SSE2__)
    /* the four channels' lane sums side by side: transposed, lane 0 + lane
     * 1 + lane 2 + lane 3 is each channel's lane_sum */
    __m128 r = l.r, g = l.g, bl = l.b, a = l.a;
    _MM_TRANSPOSE4_PS(r, g, bl, a);
    float sum[4];
    _mm_storeu_ps(sum, _mm_add_ps(_mm_add_ps(_mm_add_ps(r, g), bl), a));
    f->r = tail.r + sum[0];
    f->g = tail.g + sum[1];
    f->b = tail.b + sum[2];
    f->a = tail.a + sum[3];
#else
    f->r = tail.r + lane_sum(l.r);
    f->g = tail.g + lane_sum(l.g);
    f->b = tail.b + lane_sum(l.b);
    f->a = tail.a + lane_sum(l.a);
#endif
    f->w = tail.w + lane_sum(l.w);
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

#define USED_COLUMNS 4096

/* used[c] for each column c of the region, the output row y's: any used
 * pixel among the kx by ky around (rows y - ry .. y + ry). */
static void used_columns(const coil_sample_buffer *b, int rx, int ry, int y, unsigned char *used)
{
    const int kx = 2 * rx + 1, ky = 2 * ry + 1;
    const unsigned char *u = b->pixel_used + (size_t)(y - ry - b->py0) * (size_t)b->pw;
    memcpy(used, u, (size_t)b->pw);
    for (int row = 1; row < ky; row++)
        for (int c = 0; c < b->pw; c++) used[c] |= u[(size_t)row * (size_t)b->pw + (size_t)c];
    /* then at column c: any in the columns c - rx .. c + rx */
    for (int c = 0; c + kx <= b->pw; c++)
        for (int col = 1; col < kx; col++) used[c] |= used[c + col];
    memmove(used + rx, used, (size_t)(b->pw - 2 * rx));
}

#ifdef COIL_FILTER_WIDE
/* Floats read past a ring by the last output pixels of a row
 * (filter_wide.h: up to 3 pixels of 4). */
#define WIDE_PAD 16

/* The 16-lane gather's rings, as the portable one's a ring of the 2 ry + 1
 * source rows an output row reads, each row made just before the first
 * output row that needs it: the weights (a row's kx offsets across in fwx,
 * ky down in fwy), then in fwx the four colours, regrouped. */
typedef struct wide_rings {
    size_t slot_x, slot_y, slot_c; /* floats a ring row */
    float *wx, *wy, *c[4];
} wide_rings;

static size_t wide_rings_at(const coil_sample_buffer *b, int kx, int ky, wide_rings *r)
{
    r->slot_x = (size_t)kx * (size_t)b->spp * (size_t)b->pw;
    r->slot_y = (size_t)ky * (size_t)b->spp * (size_t)b->pw;
    r->slot_c = (size_t)b->spp * (size_t)b->pw;
    r->wx = b->fwx;
    r->wy = b->fwy;
    size_t ring_c = (size_t)ky * r->slot_c + WIDE_PAD;
    for (int ch = 0; ch < 4; ch++) r->c[ch] = b->fwx + (size_t)ky * r->slot_x + WIDE_PAD + (size_t)ch * ring_c;
    return (size_t)ky * r->slot_x + WIDE_PAD + 4 * ring_c; /* floats in fwx */
}

/* Whether the region is filtered 16 lanes at a time (filter_wide.c): on
 * processors with AVX-512 (b->wide, as the sampler), with a plan, whole
 * groups of four samples and 64 cells a pixel; reserves the rings, their
 * padding zeroed. */
static int wide_filter(coil_sample_buffer *b, const coil_filter_table *filter, int planned, wide_rings *r)
{
    const int kx = 2 * filter->radius_x + 1, ky = 2 * filter->radius_y + 1;
    if (!(b->wide && planned && b->spp % 4 == 0 && b->pw <= USED_COLUMNS && filter->resolution == 64)) return 0;
    size_t nx = wide_rings_at(b, kx, ky, r), ny = (size_t)ky * r->slot_y + WIDE_PAD;
    /* the taps' places in the rings are ints */
    if (nx > INT_MAX || ny > INT_MAX || COIL_ARRAY_RESERVE(b->fwx, &b->fwx_cap, nx, 0) != COIL_OK ||
        COIL_ARRAY_RESERVE(b->fwy, &b->fwy_cap, ny, 0) != COIL_OK)
        return 0;
    wide_rings_at(b, kx, ky, r); /* where the arrays are now */
    memset(r->wx + (size_t)ky * r->slot_x, 0, WIDE_PAD * sizeof(float));
    memset(r->wy + (size_t)ky * r->slot_y, 0, WIDE_PAD * sizeof(float));
    for (int ch = 0; ch < 4; ch++) memset(r->c[ch] + (size_t)ky * r->slot_c, 0, WIDE_PAD * sizeof(float));
    return 1;
}

/* coil_samples_filter 16 lanes at a time: the weights and colours in
 * filter_wide.h's layouts, and each output row's taps those of the plan,
 * which is the portable gather's. */
static void filter_wide(coil_sample_buffer *b, const coil_filter_table *filter, gather_plan *plan, cell_span *span,
                        const wide_rings *rings, int x0, int y0, int w, int h, float *rgba, float *z, int stride)
{
    const int rx = filter->radius_x, ry = filter->radius_y, spp = b->spp, kx = 2 * rx + 1, ky = 2 * ry + 1;
    const int groups = spp / 4, pw = b->pw;
    const float *colours[4] = {b->rr, b->rg, b->rb, b->ra};
    int planned = 1, taps_c[PLAN_TAPS], taps_wx[PLAN_TAPS], taps_wy[PLAN_TAPS];
    int next_row = y0 - ry;
    unsigned char used[USED_COLUMNS];
    const size_t first = (size_t)(x0 - rx - b->px0) * 4; /* the first output pixel's first source pixel */
    for (int y = y0; y < y0 + h; y++) {
        used_columns(b, rx, ry, y, used);
        for (; next_row <= y + ry; next_row++) {
            size_t slot = (size_t)((next_row - b->py0) % ky);
            size_t first_sample = (size_t)(next_row - b->py0) * (size_t)pw * (size_t)spp;
            for (int ch = 0; ch < 4; ch++)
                coil_filter_wide_regroup(colours[ch] + first_sample, rings->c[ch] + slot * rings->slot_c, pw, 1, spp);
            coil_filter_wide_weights wr = {b->sx + first_sample, b->sy + first_sample, pw, spp, b->px0, next_row,
                                           filter->sub_wx, filter->sub_wy, kx, ky,
                                           rings->wx + slot * rings->slot_x, rings->wy + slot * rings->slot_y,
                                           span->xlo, span->xhi, span->ylo, span->yhi,
                                           planned && span->check_x, planned && span->check_y};
            if (!coil_filter_wide_row_weights(&wr) && planned) {
                /* a sample outside its stratum: every term from now on,
                 * which is the portable unplanned gather's order */
                unsigned char every[PLAN_TAPS];
                memset(every, 1, sizeof every);
                plan_taps(plan, b, kx, ky, every, every);
                planned = 0;
            }
        }
        for (int n = 0; n < plan->nvec; n++) {
            int row = plan->row[n], col = plan->taps[n].c / spp, g = plan->taps[n].c % spp / 4;
            int slot = (y - ry + row - b->py0) % ky, ox = kx - 1 - col, oy = ky - 1 - row;
            taps_c[n] = (int)((size_t)slot * rings->slot_c) + (g * pw + col) * 4;
            taps_wx[n] = (int)((size_t)slot * rings->slot_x) + ((ox * groups + g) * pw + col) * 4;
            taps_wy[n] = (int)((size_t)slot * rings->slot_y) + ((oy * groups + g) * pw + col) * 4;
        }
        coil_filter_wide_row r = {rings->c[0] + first,
                                  rings->c[1] + first,
                                  rings->c[2] + first,
                                  rings->c[3] + first,
                                  rings->wx + first,
                                  rings->wy + first,
                                  taps_c,
                                  taps_wx,
                                  taps_wy,
                                  plan->nvec,
                                  used + (x0 - b->px0),
                                  w,
                                  rgba + (size_t)(y - y0) * (size_t)stride * 4};
        coil_filter_wide_gather_row(&r);
        if (!z) continue;
        float *zrow = z + (size_t)(y - y0) * (size_t)stride;
        const int s0 = ((y - b->py0) * pw + (x0 - b->px0)) * spp;
        if (spp == 16 && !b->zsecond) {
            coil_filter_wide_depth(b->zopaque + s0, w, zrow);
            for (int i = 0; i < w; i++)
                if (zrow[i] == 0.0f) zrow[i] = depth_in_order(b, s0 + i * spp);
        } else
            for (int i = 0; i < w; i++) zrow[i] = pixel_depth(b, s0 + i * spp);
    }
}
#endif

void coil_samples_filter(coil_sample_buffer *b, const coil_filter_table *filter,
                         int x0, int y0, int w, int h, float *rgba, float *z, int stride)
{
    const int rx = filter->radius_x, ry = filter->radius_y, spp = b->spp, kx = 2 * rx + 1, ky = 2 * ry + 1;
    /* a source pixel's weights towards every offset, a ring row's */
    const size_t wxs = weights_per_pixel(kx, spp), wys = weights_per_pixel(ky, spp);
    const size_t ring_x = (size_t)b->pw * wxs, ring_y = (size_t)b->pw * wys;
    int separable = filter->separable && kx <= MAX_KERNEL && ky <= MAX_KERNEL &&
                    COIL_ARRAY_RESERVE(b->fwx, &b->fwx_cap, (size_t)ky * ring_x, 0) == COIL_OK &&
                    COIL_ARRAY_RESERVE(b->fwy, &b->fwy_cap, (size_t)ky * ring_y, 0) == COIL_OK;
    gather_plan plan;
    cell_span span;
    int planned = separable && plan_gather(b, filter, &span, &plan);
#ifdef COIL_FILTER_WIDE
    wide_rings rings;
    if (separable && wide_filter(b, filter, planned, &rings)) {
        filter_wide(b, filter, &plan, &span, &rings, x0, y0, w, h, rgba, z, stride);
        return;
    }
#endif
    int next_row = y0 - ry; /* the next source row whose weights are made */
    /* per column of the region: any used pixel among the kx by ky around
     * (in the rows y - ry .. y + ry) */
    unsigned char used_column[USED_COLUMNS];
    int columns_used = b->pw <= USED_COLUMNS;
    for (int y = y0; y < y0 + h; y++) {
        if (columns_used) used_columns(b, rx, ry, y, used_column);
        /* the rows y - ry .. y + ry: their weights in the ring */
        const float *wxr[MAX_KERNEL], *wyr[MAX_KERNEL];
        if (separable) {
            for (; next_row <= y + ry; next_row++) {
                size_t slot = (size_t)((next_row - b->py0) % ky);
                if (!row_weights(b, filter, next_row, b->fwx + slot * ring_x, b->fwy + slot * ring_y,
                                 planned ? &span : NULL))
                    planned = 0;
            }
            for (int row = 0; row < ky; row++) {
                size_t slot = (size_t)((y - ry + row - b->py0) % ky);
                wxr[row] = b->fwx + slot * ring_x + (size_t)(x0 - rx - b->px0) * wxs;
                wyr[row] = b->fwy + slot * ring_y + (size_t)(x0 - rx - b->px0) * wys;
            }
#if defined(__GNUC__)
            if (planned) plan_rows(&plan, b, wxr, wyr);
#endif
        }
        for (int x = x0; x < x0 + w; x++) {
            float cx = (float)x + 0.5f, cy = (float)y + 0.5f;
            filter_sum f = {0, 0, 0, 0, 0};
            /* the first source pixel, (x - rx, y - ry) */
            size_t p0 = (size_t)(y - ry - b->py0) * (size_t)b->pw + (size_t)(x - rx - b->px0);
            /* Nothing but empty samples around: the pixel is empty, whatever the weights. */
            int used = 0;
            if (columns_used)
                used = used_column[x - b->px0];
            else
                for (int row = 0; row < ky; row++) {
                    const unsigned char *u = b->pixel_used + p0 + (size_t)row * (size_t)b->pw;
                    for (int col = 0; col < kx; col++) used |= u[col];
                }
            if (!used) {
                /* the sums stay 0 */
            }
#if defined(__GNUC__)
            else if (planned)
                gather_planned(&plan, b, p0 * (size_t)spp, wxr[0], wyr[0], &f);
#endif
            else {
                filter_lanes lanes;
                memset(&lanes, 0, sizeof lanes);
                for (int row = 0; row < ky; row++) {
                    size_t s0 = (p0 + (size_t)row * (size_t)b->pw) * (size_t)spp;
                    if (separable) {
                        const float *cr = b->rr + s0, *cg = b->rg + s0, *cb = b->rb + s0, *ca = b->ra + s0;
                        /* from the row's first source pixel, kx - 1 offsets across */
                        const float *wx = wxr[row] + (size_t)(kx - 1) * (size_t)spp;
                        const float *wy = wyr[row] + (size_t)(ky - 1 - row) * (size_t)spp;
                        for (int col = 0; col < kx; col++) {
                            gather_separable(wx, wy, cr, cg, cb, ca, spp, &lanes, &f);
                            cr += spp, cg += spp, cb += spp, ca += spp;
                            wx += wxs - (size_t)spp; /* the next pixel, one offset less */
                            wy += wys;
                        }
                    } else {
                        for (size_t s = s0; s < s0 + (size_t)kx * (size_t)spp; s++) {
                            float wt = coil_filter_table_lookup(filter, b->sx[s] - cx, b->sy[s] - cy);
                            f.r += wt * b->rr[s];
                            f.g += wt * b->rg[s];
                            f.b += wt * b->rb[s];
                            f.a += wt * b->ra[s];
                            f.w += wt;
                        }
                    }
                }
                f.r += lane_sum(lanes.r);
                f.g += lane_sum(lanes.g);
                f.b += lane_sum(lanes.b);
                f.a += lane_sum(lanes.a);
                f.w += lane_sum(lanes.w);
            }
            store_pixel(&f, &rgba[((size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)) * 4]);
            if (z) z[(size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)] = pixel_depth(b, (int)(p0 + (size_t)ry * (size_t)b->pw + (size_t)rx) * spp);
            if (separable)
                for (int row = 0; row < ky; row++) {
                    wxr[row] += wxs;
                    wyr[row] += wys;
                }
        }
    }
}
