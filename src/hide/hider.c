#include "hide/hider.h"
#include "hide/hider_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "util/random.h"
#include "util/array.h"
#include "util/mem.h"

/* Samples are tested CHUNK at a time: CHUNK consecutive sample indices,
 * which are one row of a pixel's strata (4 x 4 samples) or, with one row of
 * samples per pixel (shadow maps: 1 x 1), neighbouring pixels. The sample
 * arrays are padded (COIL_SAMPLE_PAD) so a chunk never reads past them. */
#define CHUNK 4

void coil_sample_position(uint64_t seed, int x, int y, int xs, int ys, int k, float *sx, float *sy)
{
    jittered(pixel_key(seed, x, y), x, y, xs, ys, k, sx, sy);
}

int coil_samples_init(coil_sample_buffer *b, int xs, int ys, int max_w, int max_h, uint64_t seed,
                      float near_clip, float far_clip)
{
    memset(b, 0, sizeof *b);
    b->xs = xs;
    b->ys = ys;
    b->spp = xs * ys;
    b->seed = seed;
    b->near_clip = near_clip;
    b->far_clip = far_clip;
    b->opaque_threshold = 1.0f;
    b->keep_transparent = 1;
    b->opaque_transmittance = COIL_OPAQUE_TRANSMITTANCE;
#ifdef COIL_SAMPLE_WIDE
    b->wide = coil_samples_wide_available();
    b->wide_jitter = b->spp <= COIL_JITTER_WIDE_SPP && coil_samples_wide_jitter_available();
#endif
    size_t n;
    if (!coil_mul_size((size_t)max_w * (size_t)max_h, (size_t)b->spp, &n) || n > (size_t)1 << 30) return 0;
    b->capacity = (int)n;
    /* The per-sample arrays (and the per-pixel ones) in one block of whole
     * huge pages, zeroed, each array padded by a chunk (the sampler reads
     * whole chunks, CHUNK below) and starting on a cache line: as a dozen
     * blocks of a few hundred kilobytes each worker's first bucket faulted
     * in 1,400 pages, and from malloc even one block of several megabytes
     * came in ordinary pages (util/mem.h). The wide sampler keeps zpixel
     * where a pixel's samples are one 16-lane chunk (hider.h);
     * coil_samples_depth_mode drops it for midpoint maps. */
    const int pixel_bound = b->wide && b->spp == 16;
    size_t pixels = (size_t)max_w * (size_t)max_h;
    struct {
        void **array;
        size_t count, element;
    } parts[] = {
        {(void **)&b->sx, n, sizeof(float)},   {(void **)&b->sy, n, sizeof(float)},
        {(void **)&b->zopaque, n, sizeof(float)}, {(void **)&b->zcull, n, sizeof(float)},
        {(void **)&b->head, n, sizeof(int)},
        {(void **)&b->rr, n, sizeof(float)},   {(void **)&b->rg, n, sizeof(float)},
        {(void **)&b->rb, n, sizeof(float)},   {(void **)&b->ra, n, sizeof(float)},
        {(void **)&b->pixel_used, pixels, 1},  {(void **)&b->zpixel, pixel_bound ? pixels : 0, sizeof(float)},
        /* coil_samples_cull_transparent's, here because the block's last
         * huge page has room for them more often than not */
        {(void **)&b->tprod, n, sizeof(float)}, {(void **)&b->zfar, n, sizeof(float)},
    };
    enum { NPARTS = sizeof parts / sizeof parts[0], LINE = 64 };
    size_t offset[NPARTS], total = 0;
    for (int i = 0; i < NPARTS; i++) {
        offset[i] = total;
        total += ((parts[i].count + COIL_SAMPLE_PAD) * parts[i].element + LINE - 1) / LINE * LINE; /* n < 2^30: no overflow */
    }
    b->arrays = coil_pages_alloc(total);
    if (b->arrays) {
        b->arrays_bytes = total;
        for (int i = 0; i < NPARTS; i++) *parts[i].array = parts[i].count ? b->arrays + offset[i] : NULL;
        for (size_t s = 0; s < n; s++) b->head[s] = -1; /* no fragment yet (coil_samples_begin) */
    }
    /* Fragments in whole huge pages too (coil_samples_grow_fragments):
     * untouched, as in opaque scenes, they cost nothing. */
    b->frags_cap = COIL_HUGE_PAGE_BYTES / sizeof(coil_fragment);
    b->frags = coil_pages_alloc(b->frags_cap * sizeof(coil_fragment));
    b->sort_cap = 64;
    b->sort_scratch = coil_alloc(b->sort_cap, sizeof(coil_fragment));
    if (!b->arrays || !b->frags || !b->sort_scratch) {
        coil_samples_free(b);
        return 0;
    }
    return 1;
}

int coil_samples_cull_transparent(coil_sample_buffer *b)
{
    b->cull_transparent = b->tprod != NULL;
    return b->cull_transparent;
}

int coil_samples_depth_mode(coil_sample_buffer *b, float opaque_threshold, int keep_transparent, int midpoint)
{
    b->opaque_threshold = opaque_threshold;
    b->keep_transparent = keep_transparent;
    if (midpoint && !b->zsecond) {
        b->zsecond = coil_calloc((size_t)b->capacity + COIL_SAMPLE_PAD, sizeof(float));
        if (!b->zsecond) return 0;
        /* culling then goes by the second depth, which zpixel does not bound */
        b->zpixel = NULL;
    }
    return 1;
}

void coil_samples_free(coil_sample_buffer *b)
{
    free(b->zsecond);
    free(b->fwx);
    free(b->fwy);
    coil_pages_free(b->arrays, b->arrays_bytes);
    coil_pages_free(b->frags, b->frags_cap * sizeof(coil_fragment));
    free(b->sort_scratch);
    memset(b, 0, sizeof *b);
}

void coil_samples_begin(coil_sample_buffer *b, int px0, int py0, int pw, int ph)
{
    b->px0 = px0;
    b->py0 = py0;
    b->pw = pw;
    b->ph = ph;
    /* Heads are -1 from coil_samples_init on, and only fragments set them:
     * after a bucket without any (opaque hair) they need no clearing, a
     * fifth of what a bucket start writes. */
    if (b->nfrags > 0)
        for (int s = 0; s < b->nsamples; s++) b->head[s] = -1;
    b->nsamples = pw * ph * b->spp;
    b->nfrags = 0;
    b->hits = 0;
    for (int s = 0; s < b->nsamples; s++) {
        b->zopaque[s] = INFINITY;
        b->zcull[s] = INFINITY;
    }
    if (b->zpixel)
        for (int p = 0; p < pw * ph; p++) b->zpixel[p] = INFINITY;
    if (b->cull_transparent)
        for (int s = 0; s < b->nsamples; s++) {
            b->tprod[s] = 1.0f;
            b->zfar[s] = -INFINITY;
        }
    if (b->zsecond)
        for (int s = 0; s < b->nsamples; s++) b->zsecond[s] = INFINITY;
#ifdef COIL_SAMPLE_WIDE
    if (b->wide_jitter) {
        coil_samples_jitter_wide(b);
        return;
    }
#endif
    int s = 0;
    for (int y = py0; y < py0 + ph; y++)
        for (int x = px0; x < px0 + pw; x++) {
            uint64_t key = pixel_key(b->seed, x, y);
            for (int k = 0; k < b->spp; k++, s++) jittered(key, x, y, b->xs, b->ys, k, &b->sx[s], &b->sy[s]);
        }
}

/* Doubles the fragment pool in huge pages (util/mem.h), so the tens of
 * megabytes a bucket of twenty curly layers fills fault in a few dozen
 * times, not thousands (realloc's moved pages are ordinary ones), and the
 * pages it holds are moved, not copied into fresh ones. */
int coil_samples_grow_fragments(coil_sample_buffer *b)
{
    if (b->nfrags == INT_MAX || b->frags_cap > SIZE_MAX / 2 / sizeof(coil_fragment)) return 0;
    size_t cap = b->frags_cap * 2;
    coil_fragment *f = coil_pages_grow(b->frags, b->frags_cap * sizeof *f, cap * sizeof *f);
    if (!f) return 0;
    b->frags = f;
    b->frags_cap = cap;
    return 1;
}

void coil_samples_store(coil_sample_buffer *b, int s, float z, coil_color c, coil_color o)
{
    store_sample(b, s, z, c, o);
}

/* A micropolygon set up for sample tests: its two triangles (n of them not
 * degenerate) and the origin of their edge functions; with SSE2 also the
 * edge coefficients in every lane, broadcast once rather than per chunk. */
#if defined(__SSE2__)
typedef struct edge_lanes {
    __m128 a, b, c, above;
} edge_lanes;
#endif

typedef struct quad_cover {
    raster_triangle tri[2];
    int n;
    float ox, oy, zmin;
#if defined(__SSE2__)
    edge_lanes edge[2][3];
    __m128 ox4, oy4, zmin4;
#endif
} quad_cover;

/* The edge values of a chunk's samples, [triangle][edge][lane]. */
typedef struct chunk_edges {
    float e[2][3][CHUNK];
} chunk_edges;

/* The lanes (bit l: sample s + l) among `live` whose sample is nearer than
 * zmin allows and lies in triangle 0 (*in0) or else triangle 1, with the
 * edge values for their weights. The same arithmetic per lane as a scalar
 * test, so the choice of path never shows in the image. */
#if defined(__SSE2__)
static inline void cover_begin(quad_cover *q)
{
    q->ox4 = _mm_set1_ps(q->ox);
    q->oy4 = _mm_set1_ps(q->oy);
    q->zmin4 = _mm_set1_ps(q->zmin);
}

static void cover_lanes_setup(quad_cover *q)
{
    for (int t = 0; t < q->n; t++) {
        const raster_edge *e[3] = {&q->tri[t].ab, &q->tri[t].bc, &q->tri[t].ca};
        for (int k = 0; k < 3; k++) {
            q->edge[t][k].a = _mm_set1_ps(e[k]->a);
            q->edge[t][k].b = _mm_set1_ps(e[k]->b);
            q->edge[t][k].c = _mm_set1_ps(e[k]->c);
            q->edge[t][k].above = _mm_set1_ps(e[k]->above);
        }
    }
}

/* edge_inside for a chunk */
static inline __m128 edge_inside4(const edge_lanes *e, __m128 x, __m128 y, float *values)
{
    __m128 v = _mm_add_ps(_mm_add_ps(_mm_mul_ps(e->a, x), _mm_mul_ps(e->b, y)), e->c);
    _mm_storeu_ps(values, v);
    return _mm_cmpgt_ps(v, e->above);
}

static inline unsigned triangle_lanes(const edge_lanes e[3], __m128 x, __m128 y, float values[3][CHUNK])
{
    __m128 in = _mm_and_ps(_mm_and_ps(edge_inside4(&e[0], x, y, values[0]), edge_inside4(&e[1], x, y, values[1])),
                           edge_inside4(&e[2], x, y, values[2]));
    return (unsigned)_mm_movemask_ps(in);
}

static inline unsigned nearer_lanes(const quad_cover *q, const float *zlimit, int s)
{
    return (unsigned)_mm_movemask_ps(_mm_cmplt_ps(q->zmin4, _mm_loadu_ps(zlimit + s)));
}

static inline unsigned cover_chunk(const quad_cover *q, const float *sx, const float *sy, int s, unsigned live,
                                   unsigned *in0, chunk_edges *ev)
{
    __m128 x = _mm_sub_ps(_mm_loadu_ps(sx + s), q->ox4);
    __m128 y = _mm_sub_ps(_mm_loadu_ps(sy + s), q->oy4);
    unsigned m0 = triangle_lanes(q->edge[0], x, y, ev->e[0]) & live;
    unsigned m1 = q->n > 1 ? triangle_lanes(q->edge[1], x, y, ev->e[1]) & live & ~m0 : 0;
    *in0 = m0;
    return m0 | m1;
}
#else
static inline void cover_begin(quad_cover *q)
{
    (void)q;
}

static void cover_lanes_setup(quad_cover *q)
{
    (void)q;
}

static inline unsigned triangle_lane(const raster_triangle *t, float x, float y, float e[3][CHUNK], int l)
{
    return (unsigned)(edge_inside(&t->ab, x, y, &e[0][l]) & edge_inside(&t->bc, x, y, &e[1][l]) &
                      edge_inside(&t->ca, x, y, &e[2][l]));
}

static inline unsigned nearer_lanes(const quad_cover *q, const float *zlimit, int s)
{
    unsigned m = 0;
    for (int l = 0; l < CHUNK; l++) m |= (unsigned)(q->zmin < zlimit[s + l]) << l;
    return m;
}

static inline unsigned cover_chunk(const quad_cover *q, const float *sx, const float *sy, int s, unsigned live,
                                   unsigned *in0, chunk_edges *ev)
{
    unsigned m0 = 0, m1 = 0;
    for (int l = 0; l < CHUNK; l++) {
        float x = sx[s + l] - q->ox, y = sy[s + l] - q->oy;
        m0 |= triangle_lane(&q->tri[0], x, y, ev->e[0], l) << l;
        if (q->n > 1) m1 |= triangle_lane(&q->tri[1], x, y, ev->e[1], l) << l;
    }
    m0 &= live;
    *in0 = m0;
    return m0 | (m1 & live & ~m0);
}
#endif

/* Stores sample s inside triangle t (edge values e[edge][l]) if it is in
 * front and between the clipping planes. */
static inline void shade_sample(coil_sample_buffer *b, const coil_grid *g, const raster_triangle *t,
                                const float e[3][CHUNK], int l, int s, const float *zlimit, int smooth, int a)
{
    shade_sample_at(b, g, t, e[0][l], e[1][l], e[2][l], s, zlimit, smooth, a);
}

/* The samples a micropolygon covers, stored once its scan is done (or the
 * queue is full), in scan order: deciding per sample whether to store it
 * while scanning costs a mispredicted branch in most chunks. */
#define QUEUE_CHUNKS 16
_Static_assert(CHUNK == 4 && QUEUE_CHUNKS * CHUNK <= 256, "a chunk's queue entries are four bytes");

typedef struct hit_queue {
    chunk_edges edges[QUEUE_CHUNKS];
    int first[QUEUE_CHUNKS];              /* the chunk's first sample */
    unsigned in0[QUEUE_CHUNKS];           /* its lanes inside triangle 0 */
    unsigned char hit[QUEUE_CHUNKS * CHUNK + CHUNK]; /* chunk * CHUNK + lane, and slack */
    int chunks, hits;
} hit_queue;

static void store_hits(coil_sample_buffer *b, const coil_grid *g, const quad_cover *q, hit_queue *hq,
                       const float *zlimit, int smooth, int a)
{
    for (int k = 0; k < hq->hits; k++) {
        unsigned chunk = hq->hit[k] / CHUNK, l = hq->hit[k] % CHUNK;
        int t = !(hq->in0[chunk] >> l & 1u);
        shade_sample(b, g, &q->tri[t], (const float(*)[CHUNK])hq->edges[chunk].e[t], l, hq->first[chunk] + l,
                     zlimit, smooth, a);
    }
    hq->chunks = hq->hits = 0;
}

/* A micropolygon being scanned. */
typedef struct quad_scan {
    coil_sample_buffer *b;
    const coil_grid *g;
    int a, bb, c, d, smooth;
    const float *zlimit;
    quad_cover q;
    hit_queue hq;
} quad_scan;

/* Sets the triangles up when a first sample passes the depth test: a
 * micropolygon hidden everywhere costs no more than its bound. Returns 0
 * if both are degenerate (found once, not per sample). */
static int quad_setup(quad_scan *qs)
{
    quad_cover *q = &qs->q;
    q->n = 0;
    if (setup_triangle(&q->tri[q->n], qs->g, qs->a, qs->bb, qs->d, q->ox, q->oy)) q->n++;
    if (setup_triangle(&q->tri[q->n], qs->g, qs->a, qs->d, qs->c, q->ox, q->oy)) q->n++;
    cover_lanes_setup(q);
    return q->n > 0;
}

/* The scan's innermost step, called from several loops: inlined into each
 * (a call per chunk costs as much as its tests). */
#if defined(__GNUC__)
#define SCAN_INLINE inline __attribute__((always_inline))
#else
#define SCAN_INLINE inline
#endif

/* Tests the `live` lanes of the chunk at sample s and queues those inside.
 * Returns 0 if the micropolygon turns out degenerate. */
static SCAN_INLINE int scan_chunk(quad_scan *qs, int s, unsigned live)
{
    /* the covered lanes of each mask, in order, and how many */
    static const unsigned char lanes_of[16][CHUNK] = {
        {0}, {0}, {1}, {0, 1}, {2}, {0, 2}, {1, 2}, {0, 1, 2},
        {3}, {0, 3}, {1, 3}, {0, 1, 3}, {2, 3}, {0, 2, 3}, {1, 2, 3}, {0, 1, 2, 3},
    };
    static const unsigned char count[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
    live &= nearer_lanes(&qs->q, qs->zlimit, s);
    if (!live) return 1; /* hidden behind what the samples already have */
    if (qs->q.n < 0 && !quad_setup(qs)) return 0;
    /* queued without a branch per sample: the chunk's entries (chunk *
     * CHUNK + lane, one byte each) written at once, the covered ones kept */
    hit_queue *hq = &qs->hq;
    int chunk = hq->chunks;
    unsigned m = cover_chunk(&qs->q, qs->b->sx, qs->b->sy, s, live, &hq->in0[chunk], &hq->edges[chunk]);
    hq->first[chunk] = s;
    uint32_t entries;
    memcpy(&entries, lanes_of[m], sizeof entries);
    entries += (uint32_t)(chunk * CHUNK) * 0x01010101u; /* to each byte: no carries, entries < 256 */
    memcpy(hq->hit + hq->hits, &entries, sizeof entries);
    hq->hits += count[m];
    hq->chunks = chunk + (m != 0);
    if (hq->chunks == QUEUE_CHUNKS) store_hits(qs->b, qs->g, &qs->q, hq, qs->zlimit, qs->smooth, qs->a);
    return 1;
}

/* Scans the samples base + lo .. base + hi, a chunk at a time from base.
 * Returns 0 if the micropolygon turns out degenerate. */
static inline int scan_run(quad_scan *qs, int base, int lo, int hi)
{
    for (int c = lo & ~(CHUNK - 1); c <= hi; c += CHUNK) {
        /* lanes lo - c .. hi - c of the chunk */
        unsigned live = hi - c >= CHUNK - 1 ? (1u << CHUNK) - 1 : (2u << (hi - c)) - 1;
        if (lo > c) live &= ~((1u << (lo - c)) - 1);
        if (!scan_chunk(qs, base + c, live)) return 0;
    }
    return 1;
}

/* Samples one micropolygon: the quad a, b, c, d (grid order) as the two
 * triangles (a, b, d) and (a, d, c) sharing the diagonal. Sample (i, j) of
 * pixel (x, y) lies in the stratum [x + i/xs, x + (i+1)/xs) x [y + j/ys,
 * ...), so the quad is scanned a row of strata at a time; a bound at least
 * two pixels wide has each row clipped to the quad's extent in it, so a
 * thin diagonal hair micropolygon touches few of the strata in its bound.
 * The samples of a row are tested a chunk at a time, against their nearest
 * opaque depth first (the early out), then the triangles; only the samples
 * inside are interpolated and stored. */
static void sample_quad(coil_sample_buffer *b, const coil_grid *g, int a, int bb, int c, int d, int smooth,
                        const quad_bound *qb)
{
    quad_scan qs; /* triangles not set up yet (quad_setup) */
    qs.b = b;
    qs.g = g;
    qs.a = a;
    qs.bb = bb;
    qs.c = c;
    qs.d = d;
    qs.smooth = smooth;
    qs.hq.chunks = qs.hq.hits = 0;
    qs.q.n = -1;
    qs.q.ox = g->rx[a];
    qs.q.oy = g->ry[a];
    qs.q.zmin = qb->zmin;
    cover_begin(&qs.q);
    const float *rx = g->rx, *ry = g->ry;
    /* global stratum coordinates X = x*xs + i, Y = y*ys + j, clamped to the
     * buffer in floating point first: huge coordinates would overflow an int */
    const int xs = b->xs, ys = b->ys;
    const float fxs = (float)xs, fys = (float)ys;
    float lox = (float)(b->px0 * xs), hix = (float)((b->px0 + b->pw) * xs - 1);
    float loy = (float)(b->py0 * ys), hiy = (float)((b->py0 + b->ph) * ys - 1);
    /* One stratum more on each side: a sample jittered near the top of
     * the stratum before can round onto the next stratum's edge (x + (i +
     * jx) / xs giving the whole number), and if that is the quad's own edge
     * the quad must take it: its neighbour does not own the edge, and the
     * sample would be a hole. The edge functions decide; the rest of the
     * extra strata they reject. */
    int X0 = (int)coil_maxf(lox, coil_minf(hix + 1.0f, floorf(qb->minx * fxs) - 1.0f));
    int X1 = (int)coil_minf(hix, coil_maxf(lox - 1.0f, floorf(qb->maxx * fxs) + 1.0f));
    int Y0 = (int)coil_maxf(loy, coil_minf(hiy + 1.0f, floorf(qb->miny * fys) - 1.0f));
    int Y1 = (int)coil_minf(hiy, coil_maxf(loy - 1.0f, floorf(qb->maxy * fys) + 1.0f));
    if (X0 > X1) return;
    qs.zlimit = b->zsecond ? b->zsecond : b->zcull;
    const float pad = 1e-3f; /* raster pixels: rounding in the span never loses a sample */
    /* A narrow bound is cheaper to scan whole than to clip row by row. */
    const int clip_rows = X1 - X0 >= 2 * xs + 2; /* two pixels wide, less the extra strata */
    span_segment sides[5];
    if (clip_rows) { /* the boundary of both triangles: the quad's four sides and the diagonal */
        const int ends[5][2] = {{a, bb}, {bb, d}, {d, c}, {c, a}, {a, d}};
        for (int e = 0; e < 5; e++)
            span_segment_setup(&sides[e], rx[ends[e][0]], ry[ends[e][0]], rx[ends[e][1]], ry[ends[e][1]]);
    }
    /* in locals: stores to the samples could alias the buffer's fields */
    const int spp = b->spp, px0 = b->px0, py0 = b->py0, pw = b->pw;
    /* stratum X0 is sample i0 of pixel column p0, row Y0 sample j of pixel row py */
    const int p0 = floor_div(X0, xs), i0 = X0 - p0 * xs;
    int py = floor_div(Y0, ys), j = Y0 - py * ys;
    for (int Y = Y0; Y <= Y1; Y++, j++) {
        if (j == ys) {
            j = 0;
            py++;
        }
        int XL = X0, XR = X1;
        if (clip_rows) {
            float band0 = (float)Y / fys - pad, band1 = (float)(Y + 1) / fys + pad;
            if (!band_strata(sides, band0, band1, pad, fxs, X0, X1, &XL, &XR)) continue;
        }
        /* the pixel columns and samples of XL and XR, stepped from X0's:
         * a few steps, no division */
        int pxl = p0, il = i0 + XL - X0;
        while (il >= xs) {
            il -= xs;
            pxl++;
        }
        int pxr = pxl, ir = il + XR - XL;
        while (ir >= xs) {
            ir -= xs;
            pxr++;
        }
        /* The row's part of each pixel, or the whole row at once when a
         * pixel has one row of samples (its samples are consecutive);
         * base: the row's first sample in pixel pxl, the next pixel's is
         * spp on. */
        int base = ((py - py0) * pw + pxl - px0) * spp + j * xs;
        if (ys == 1) {
            if (!scan_run(&qs, base, il, (pxr - pxl) * spp + ir)) return;
            continue;
        }
        if (xs <= CHUNK) { /* a chunk a pixel: lanes il .. in the first, .. ir in the last */
            const unsigned first = ~((1u << il) - 1), last = (2u << ir) - 1, all = (1u << xs) - 1;
            for (int px = pxl; px <= pxr; px++, base += spp)
                if (!scan_chunk(&qs, base, all & (px == pxl ? first : all) & (px == pxr ? last : all))) return;
        } else {
            for (int px = pxl; px <= pxr; px++, base += spp)
                if (!scan_run(&qs, base, px == pxl ? il : 0, px == pxr ? ir : xs - 1)) return;
        }
    }
    store_hits(b, g, &qs.q, &qs.hq, qs.zlimit, smooth, a);
}

uint64_t coil_samples_add_grid(coil_sample_buffer *b, const coil_grid *g, int smooth, int cull_back)
{
#ifdef COIL_SAMPLE_WIDE
    if (b->wide) return coil_samples_add_grid_wide(b, g, smooth, cull_back);
#endif
    const float rx0 = (float)b->px0, ry0 = (float)b->py0;
    const float rx1 = (float)(b->px0 + b->pw), ry1 = (float)(b->py0 + b->ph);
    const int row = g->nu + 1;
    const float *rx = g->rx, *ry = g->ry, *rz = g->rz;
    uint64_t reached = 0;
    for (int j = 0; j < g->nv; j++)
        for (int i = 0; i < g->nu; i++) {
            int a = j * row + i, bb = a + 1, c = a + row, d = c + 1;
            /* A depth map keeps no sample below its threshold, and each
             * channel of a sample lies within its corners' (curly layers'
             * gaps: over half their micropolygons in a light's view). */
            if (!b->keep_transparent && !corner_reaches(g->Oi, a, bb, c, d, b->opaque_threshold)) continue;
            quad_bound q;
            q.minx = coil_minf(coil_minf(rx[a], rx[bb]), coil_minf(rx[c], rx[d]));
            q.maxx = coil_maxf(coil_maxf(rx[a], rx[bb]), coil_maxf(rx[c], rx[d]));
            q.miny = coil_minf(coil_minf(ry[a], ry[bb]), coil_minf(ry[c], ry[d]));
            q.maxy = coil_maxf(coil_maxf(ry[a], ry[bb]), coil_maxf(ry[c], ry[d]));
            if (q.maxx < rx0 || q.minx >= rx1 || q.maxy < ry0 || q.miny >= ry1) continue;
            if (!(q.minx <= q.maxx && q.miny <= q.maxy)) continue; /* NaN corners */
            if (cull_back && v3_dot(g->Ng[a], g->I[a]) > 0.0f) continue;
            q.zmin = coil_minf(coil_minf(rz[a], rz[bb]), coil_minf(rz[c], rz[d]));
            reached++;
            sample_quad(b, g, a, bb, c, d, smooth, &q);
        }
    return reached;
}
