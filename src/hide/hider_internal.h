/* The pieces of micropolygon sampling that the portable sampler (hider.c)
 * and the 16-lane one (sample_wide.c) share, so that both test, weigh and
 * store a sample with the same arithmetic: which sampler ran never shows
 * in the image. Internal to src/hide/. */
#ifndef COIL_HIDE_HIDER_INTERNAL_H
#define COIL_HIDE_HIDER_INTERNAL_H

#include <float.h>
#include <math.h>

#include "hide/hider.h"
#include "util/random.h"
#include "util/vecmath.h"

/* The per-sample arrays (sx .. ra, zsecond) run this many elements past
 * the buffer's capacity, zeroed, so that the 16-lane sampler reads and
 * writes whole chunks (and the portable one chunks of 4). */
#define COIL_SAMPLE_PAD 15

/* The hash of a pixel, shared by its samples. */
static inline uint64_t pixel_key(uint64_t seed, int x, int y)
{
    return coil_mix64(seed ^ coil_mix64(((uint64_t)(uint32_t)x << 32) ^ (uint64_t)(uint32_t)y));
}

/* One 64-bit hash per sample gives both jitters (24 bits each). */
static inline void jittered(uint64_t key, int x, int y, int xs, int ys, int k, float *sx, float *sy)
{
    uint64_t h = coil_mix64(key + (uint64_t)(uint32_t)k * 0xD6E8FEB86659FD93ull);
    int i = k % xs, j = k / xs;
    float jx = (float)(h >> 40) * (1.0f / 16777216.0f);
    float jy = (float)((h >> 16) & 0xFFFFFFu) * (1.0f / 16777216.0f);
    *sx = (float)x + ((float)i + jx) / (float)xs;
    *sy = (float)y + ((float)j + jy) / (float)ys;
}

/* Doubles the fragment pool (hider.c). Returns 0 if out of memory. */
int coil_samples_grow_fragments(coil_sample_buffer *b);

/* One edge of a micropolygon's triangle as a function of the sample:
 * e(s) = a sx' + b sy' + c, positive inside, in coordinates relative to the
 * quad's corner (o) to keep float precision at large raster positions.
 * The coefficients are worked out from the edge's lexicographically first
 * end point and then given the edge's sign, so the two triangles sharing an
 * edge compute exactly opposite values: a sample on it is in one of them,
 * never both or neither. */
typedef struct raster_edge {
    float a, b, c;
    /* Inside is e(s) > above: 0, or for an edge whose points are inside
     * the smallest negative float, so e(s) = 0 (+0 or -0) is inside too
     * with one compare (and NaN is not). */
    float above;
} raster_edge;

static inline void edge_setup(raster_edge *e, float ax, float ay, float bx, float by, float ox, float oy)
{
    /* A point on an edge belongs to one side only: the rule picks the edge
     * by its direction, and the neighbour sees it reversed. */
    float dx = bx - ax, dy = by - ay;
    int owns_zero = dy > 0.0f || (dy == 0.0f && dx > 0.0f);
    e->above = owns_zero ? -0x1p-149f : 0.0f;
    int flip = ax > bx || (ax == bx && ay > by);
    float px = (flip ? bx : ax) - ox, py = (flip ? by : ay) - oy;
    float cdx = flip ? -dx : dx, cdy = flip ? -dy : dy, sign = flip ? -1.0f : 1.0f;
    /* cdx (y - py) - cdy (x - px) */
    e->a = sign * -cdy;
    e->b = sign * cdx;
    e->c = sign * (cdy * px - cdx * py);
}

static inline int edge_inside(const raster_edge *e, float x, float y, float *value)
{
    float v = e->a * x + e->b * y + e->c;
    *value = v;
    return v > e->above;
}

/* A triangle in raster space, set up for point tests with edge functions. */
typedef struct raster_triangle {
    raster_edge ab, bc, ca;
    float inv_area;
    int va, vb, vc;         /* grid vertex indices */
} raster_triangle;

static inline int setup_triangle(raster_triangle *t, const coil_grid *g, int a, int b, int c, float ox, float oy)
{
    float ax = g->rx[a], ay = g->ry[a], bx = g->rx[b], by = g->ry[b], cx = g->rx[c], cy = g->ry[c];
    float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (!(fabsf(area) > 1e-12f)) return 0;
    if (area < 0.0f) { /* make it counter-clockwise in raster terms */
        int ti = b; b = c; c = ti;
        float tx = bx; bx = cx; cx = tx;
        float ty = by; by = cy; cy = ty;
        area = -area;
    }
    edge_setup(&t->ab, ax, ay, bx, by, ox, oy);
    edge_setup(&t->bc, bx, by, cx, cy, ox, oy);
    edge_setup(&t->ca, cx, cy, ax, ay, ox, oy);
    t->inv_area = 1.0f / area;
    t->va = a; t->vb = b; t->vc = c;
    return 1;
}

static inline float interpolate_in_range(const float w[3], float a, float b, float c)
{
    float v = w[0] * a + w[1] * b + w[2] * c;
    float lo = coil_minf(a, coil_minf(b, c)), hi = coil_maxf(a, coil_maxf(b, c));
    return v < lo ? lo : v > hi ? hi : v;
}

static inline void store_sample(coil_sample_buffer *b, int s, float z, coil_color c, coil_color o)
{
    if (coil_minf(o.r, coil_minf(o.g, o.b)) >= b->opaque_threshold) {
        if (b->zsecond) { /* keep the two nearest opaque depths */
            if (z < b->zopaque[s]) {
                b->zsecond[s] = b->zopaque[s];
            } else {
                if (z < b->zsecond[s]) b->zsecond[s] = z;
                return;
            }
        } else if (!(z < b->zopaque[s])) {
            return;
        }
        b->zopaque[s] = z;
        if (z < b->zcull[s]) b->zcull[s] = z;
        /* the opaque colour waits in the resolved arrays (resolve.c) */
        b->rr[s] = c.r;
        b->rg[s] = c.g;
        b->rb[s] = c.b;
        b->hits++;
        return;
    }
    if (!b->keep_transparent || !(z < b->zcull[s])) return;
    if ((size_t)b->nfrags == b->frags_cap && !coil_samples_grow_fragments(b)) return; /* out of memory: drop the fragment */
    coil_fragment *f = &b->frags[b->nfrags];
    f->z = z;
    f->c = c;
    f->o = o;
    f->next = b->head[s];
    b->head[s] = b->nfrags++;
    b->hits++;
    if (!b->cull_transparent) return;
    /* Each channel's transmittance is at most the product of the largest;
     * half the cutoff covers the product's rounding in another order. An
     * opacity outside 0..1 breaks that bound (a negative factor squared
     * can grow), so such a sample is never culled. */
    if (o.r >= 0.0f && o.r <= 1.0f && o.g >= 0.0f && o.g <= 1.0f && o.b >= 0.0f && o.b <= 1.0f)
        b->tprod[s] *= coil_maxf(1.0f - o.r, coil_maxf(1.0f - o.g, 1.0f - o.b));
    else
        b->tprod[s] = INFINITY;
    if (z > b->zfar[s]) b->zfar[s] = z;
    if (b->tprod[s] < 0.5f * b->opaque_transmittance) {
        float past = nextafterf(b->zfar[s], INFINITY);
        if (past < b->zcull[s]) b->zcull[s] = past;
    }
}

/* The pixel of stratum X: the filter margin left of and above the image
 * has negative strata, which C's division put in pixel 0's samples, so
 * the margin was never sampled and the image's first row and column came
 * out darker. */
static inline int floor_div(int X, int n)
{
    return X >= 0 ? X / n : -((-X + n - 1) / n);
}

/* A micropolygon's raster bound and nearest depth. */
typedef struct quad_bound {
    float minx, maxx, miny, maxy, zmin;
} quad_bound;

/* One boundary segment of a micropolygon, lower end first, for clipping a
 * row of strata to the quad's x-extent in that row. */
typedef struct span_segment {
    float x0, y0, x1, y1, slope;
} span_segment;

static inline void span_segment_setup(span_segment *e, float x0, float y0, float x1, float y1)
{
    if (y0 > y1) {
        float t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
    }
    e->x0 = x0; e->y0 = y0; e->x1 = x1; e->y1 = y1;
    e->slope = y1 > y0 ? (x1 - x0) / (y1 - y0) : 0.0f;
}

/* Widens [*lo, *hi] by the x-extent of the segment clipped to the band
 * y0b <= y <= y1b. */
static inline void band_span(const span_segment *e, float y0b, float y1b, float *lo, float *hi)
{
    if (e->y1 < y0b || e->y0 > y1b) return;
    float xa = e->x0, xb = e->x1;
    if (e->y1 > e->y0) {
        if (e->y0 < y0b) xa = e->x0 + (y0b - e->y0) * e->slope;
        if (e->y1 > y1b) xb = e->x0 + (y1b - e->y0) * e->slope;
    }
    *lo = coil_minf(*lo, coil_minf(xa, xb));
    *hi = coil_maxf(*hi, coil_maxf(xa, xb));
}

/* The strata columns [*XL, *XR] within [X0, X1] that the quad's boundary
 * (sides) reaches in the band y0b <= y <= y1b, widened by pad raster pixels;
 * 0 where it reaches none. A huge micropolygon's span can overflow to an
 * infinity or NaN: compared in float first, so no conversion is out of range. */
static inline int band_strata(const span_segment sides[5], float y0b, float y1b, float pad, float fxs, int X0,
                              int X1, int *XL, int *XR)
{
    float lo = INFINITY, hi = -INFINITY;
    for (int e = 0; e < 5; e++) band_span(&sides[e], y0b, y1b, &lo, &hi);
    float left = floorf((lo - pad) * fxs), right = floorf((hi + pad) * fxs);
    if (!(lo <= hi && left <= (float)X1 && right >= (float)X0 && left <= right)) return 0;
    *XL = left > (float)X0 ? (int)left : X0;
    *XR = right < (float)X1 ? (int)right : X1;
    return 1;
}

/* Stores sample s, whose edge values in triangle t are e_ab, e_bc, e_ca,
 * if it is in front and between the clipping planes. */
static inline void shade_sample_at(coil_sample_buffer *b, const coil_grid *g, const raster_triangle *t, float e_ab,
                                   float e_bc, float e_ca, int s, const float *zlimit, int smooth, int a)
{
    const float *rz = g->rz;
    float w[3];
    w[0] = e_bc * t->inv_area; /* weight of a: the edge opposite it */
    w[1] = e_ca * t->inv_area;
    w[2] = e_ab * t->inv_area;
    float z = w[0] * rz[t->va] + w[1] * rz[t->vb] + w[2] * rz[t->vc];
    if (z < b->near_clip || z > b->far_clip || !(z < zlimit[s])) return;
    const coil_color *ci = g->Ci, *oi = g->Oi;
    coil_color col, op;
    if (smooth) {
        col = rgb(w[0] * ci[t->va].r + w[1] * ci[t->vb].r + w[2] * ci[t->vc].r,
                  w[0] * ci[t->va].g + w[1] * ci[t->vb].g + w[2] * ci[t->vc].g,
                  w[0] * ci[t->va].b + w[1] * ci[t->vb].b + w[2] * ci[t->vc].b);
        /* Kept within the corners' range: rounding must not make
         * three opaque corners a 0.99999994 fragment that hides
         * nothing behind it (zopaque). */
        op = rgb(interpolate_in_range(w, oi[t->va].r, oi[t->vb].r, oi[t->vc].r),
                 interpolate_in_range(w, oi[t->va].g, oi[t->vb].g, oi[t->vc].g),
                 interpolate_in_range(w, oi[t->va].b, oi[t->vb].b, oi[t->vc].b));
    } else {
        col = ci[a];
        op = oi[a];
    }
    store_sample(b, s, z, col, op);
}

/* Whether a sample of the micropolygon can be opaque enough to be kept:
 * each channel is at most its largest corner's, so the least channel is at
 * most the least of those. */
static inline int corner_reaches(const coil_color *o, int a, int b, int c, int d, float threshold)
{
    float r = coil_maxf(coil_maxf(o[a].r, o[b].r), coil_maxf(o[c].r, o[d].r));
    float g = coil_maxf(coil_maxf(o[a].g, o[b].g), coil_maxf(o[c].g, o[d].g));
    float bl = coil_maxf(coil_maxf(o[a].b, o[b].b), coil_maxf(o[c].b, o[d].b));
    return !(coil_minf(r, coil_minf(g, bl)) < threshold);
}

/* Whether every sample of the micropolygon a, b, c, d is opaque enough to
 * be stored as its sample's opaque surface, as store_sample decides it:
 * constant shading takes corner a's opacity; smooth shading keeps each
 * channel within its corners' range, so all four corners at or above the
 * threshold (none NaN or infinite) will do. */
static inline int quad_all_opaque(const coil_color *o, int a, int b, int c, int d, int smooth, float threshold)
{
    if (!smooth) return coil_minf(o[a].r, coil_minf(o[a].g, o[a].b)) >= threshold;
    const int v[4] = {a, b, c, d};
    /* finite too: an infinite corner weighed 0 gives NaN, which is no opaque sample */
    for (int k = 0; k < 4; k++)
        if (!(o[v[k]].r >= threshold && o[v[k]].g >= threshold && o[v[k]].b >= threshold && o[v[k]].r <= FLT_MAX &&
              o[v[k]].g <= FLT_MAX && o[v[k]].b <= FLT_MAX))
            return 0;
    return 1;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
/* The 16-lane sampler (sample_wide.c), built where the compiler can target
 * AVX-512 for one function. */
#define COIL_SAMPLE_WIDE 1
#define COIL_WIDE_TARGET __attribute__((target("avx512f")))

/* Whether this processor runs it. */
int coil_samples_wide_available(void);

/* Whether it can make sample positions too (AVX-512DQ's 64-bit products). */
int coil_samples_wide_jitter_available(void);

/* coil_samples_begin's sample positions for the bucket set in b, 8 lanes
 * at a time: the same hashes and arithmetic as jittered(). For at most
 * COIL_JITTER_WIDE_SPP samples a pixel. */
#define COIL_JITTER_WIDE_SPP 256
void coil_samples_jitter_wide(coil_sample_buffer *b);

/* coil_samples_add_grid 16 lanes at a time: the same micropolygons
 * reached, the same samples, values and stores. */
uint64_t coil_samples_add_grid_wide(coil_sample_buffer *b, const coil_grid *g, int smooth, int cull_back);
#endif

#endif
