/* Micropolygon sampling 16 lanes at a time, on processors with AVX-512.
 *
 * The portable sampler (hider.c) clips each row of strata to the
 * micropolygon and tests four samples at a time; on frame-filling hair that
 * clipping and the per-sample stores were most of the render. Here a pixel
 * row of the micropolygon's bound is clipped once and its samples, which
 * are consecutive, are tested sixteen at a time (one pixel at 4x4), and a
 * micropolygon opaque everywhere is stored with masked vector stores.
 *
 * The arithmetic is the portable sampler's, lane for lane (the same edge
 * functions, the same depth early-out, the same weights and depth, no
 * fused multiply-adds), so the two store the same values and the image
 * does not depend on the processor; tests/test_sample_wide.c compares
 * them. */
#include "hide/hider_internal.h"

#ifdef COIL_SAMPLE_WIDE
#include <immintrin.h>
#include <stdint.h>

#define WIDE COIL_WIDE_TARGET

int coil_samples_wide_available(void)
{
    return __builtin_cpu_supports("avx512f") != 0;
}

/* LANES micropolygons of a grid row, set up side by side: their bounds,
 * and their two triangles as setup_triangle makes them (slot 0 the first
 * of (a, b, d) and (a, d, c) that is not degenerate, slot 1 the other, or
 * slot 0 again so that it never gets a lane), edges ab, bc, ca. A chunk
 * reads one micropolygon's coefficients as plain floats, broadcast where
 * they are used ({1to16} operands). */
#define LANES 16

typedef struct quad_lanes {
    float minx[LANES], maxx[LANES], miny[LANES], maxy[LANES], zmin[LANES];
    /* sample_quad's bound in strata, clamped to the buffer, and the pixel
     * columns and rows of its ends */
    int X0[LANES], X1[LANES], Y0[LANES], Y1[LANES], P0[LANES], P1[LANES], R0[LANES], R1[LANES];
    int n[LANES];                                    /* triangles not degenerate */
    float a[2][3][LANES], b[2][3][LANES], c[2][3][LANES], above[2][3][LANES];
    float inv_area[2][LANES], z[2][3][LANES];
    int v[2][3][LANES];                              /* the corners' vertex indices */
} quad_lanes;

WIDE static inline __m512 negate(__m512 v)
{
    return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(v), _mm512_set1_epi32(INT32_MIN)));
}

/* edge_setup for every lane. */
WIDE static inline void edge_lanes(quad_lanes *q, int t, int k, __m512 ax, __m512 ay, __m512 bx, __m512 by, __m512 ox,
                                   __m512 oy)
{
    const __m512 zero = _mm512_setzero_ps();
    __m512 dx = _mm512_sub_ps(bx, ax), dy = _mm512_sub_ps(by, ay);
    __mmask16 owns_zero = _mm512_cmp_ps_mask(dy, zero, _CMP_GT_OQ) |
                          (_mm512_cmp_ps_mask(dy, zero, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(dx, zero, _CMP_GT_OQ));
    __mmask16 flip = _mm512_cmp_ps_mask(ax, bx, _CMP_GT_OQ) |
                     (_mm512_cmp_ps_mask(ax, bx, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(ay, by, _CMP_GT_OQ));
    __m512 px = _mm512_sub_ps(_mm512_mask_blend_ps(flip, ax, bx), ox);
    __m512 py = _mm512_sub_ps(_mm512_mask_blend_ps(flip, ay, by), oy);
    __m512 cdx = _mm512_mask_blend_ps(flip, dx, negate(dx)), cdy = _mm512_mask_blend_ps(flip, dy, negate(dy));
    __m512 sign = _mm512_mask_blend_ps(flip, _mm512_set1_ps(1.0f), _mm512_set1_ps(-1.0f));
    _mm512_storeu_ps(q->above[t][k], _mm512_mask_blend_ps(owns_zero, zero, _mm512_set1_ps(-0x1p-149f)));
    _mm512_storeu_ps(q->a[t][k], _mm512_mul_ps(sign, negate(cdy)));
    _mm512_storeu_ps(q->b[t][k], _mm512_mul_ps(sign, cdx));
    _mm512_storeu_ps(q->c[t][k], _mm512_mul_ps(sign, _mm512_sub_ps(_mm512_mul_ps(cdy, px), _mm512_mul_ps(cdx, py))));
}

/* One corner of every lane's quad: position, depth, vertex index. */
typedef struct corner_lanes {
    __m512 x, y, z;
    __m512i v;
} corner_lanes;

WIDE static inline corner_lanes pick_corner(__mmask16 first, corner_lanes p, corner_lanes q)
{
    corner_lanes r = {_mm512_mask_blend_ps(first, q.x, p.x), _mm512_mask_blend_ps(first, q.y, p.y),
                      _mm512_mask_blend_ps(first, q.z, p.z), _mm512_mask_blend_epi32(first, q.v, p.v)};
    return r;
}

/* The triangle area setup_triangle tests: (b - a) x (c - a). */
WIDE static inline __m512 doubled_area(corner_lanes a, corner_lanes b, corner_lanes c)
{
    return _mm512_sub_ps(_mm512_mul_ps(_mm512_sub_ps(b.x, a.x), _mm512_sub_ps(c.y, a.y)),
                         _mm512_mul_ps(_mm512_sub_ps(b.y, a.y), _mm512_sub_ps(c.x, a.x)));
}

/* setup_triangle's triangle (a, b, c) of area `area` into slot t. */
WIDE static inline void triangle_lanes(quad_lanes *q, int t, corner_lanes a, corner_lanes b, corner_lanes c,
                                       __m512 area)
{
    __mmask16 clockwise = _mm512_cmp_ps_mask(area, _mm512_setzero_ps(), _CMP_LT_OQ);
    corner_lanes b1 = pick_corner(clockwise, c, b), c1 = pick_corner(clockwise, b, c);
    area = _mm512_mask_blend_ps(clockwise, area, negate(area));
    edge_lanes(q, t, 0, a.x, a.y, b1.x, b1.y, a.x, a.y);
    edge_lanes(q, t, 1, b1.x, b1.y, c1.x, c1.y, a.x, a.y);
    edge_lanes(q, t, 2, c1.x, c1.y, a.x, a.y, a.x, a.y);
    _mm512_storeu_ps(q->inv_area[t], _mm512_div_ps(_mm512_set1_ps(1.0f), area));
    _mm512_storeu_ps(q->z[t][0], a.z);
    _mm512_storeu_ps(q->z[t][1], b1.z);
    _mm512_storeu_ps(q->z[t][2], c1.z);
    _mm512_storeu_si512(q->v[t][0], a.v);
    _mm512_storeu_si512(q->v[t][1], b1.v);
    _mm512_storeu_si512(q->v[t][2], c1.v);
}

/* X0 = max(lo, min(hi + 1, floor(minx * xs) - 1)), X1 = min(hi, max(lo -
 * 1, floor(maxx * xs) + 1)) as sample_quad's scalar code makes them (MINPS and
 * MAXPS are coil_minf and coil_maxf), and the pixel of each, floor(X / xs):
 * X is a whole number of a few million at most, so the quotient's rounding
 * never crosses a whole number. */
WIDE static inline void strata_axis(__m512 lo_edge, __m512 hi_edge, int first, int count, int per_pixel, int *X0,
                                    int *X1, int *P0, int *P1)
{
    const __m512 n = _mm512_set1_ps((float)per_pixel), one = _mm512_set1_ps(1.0f);
    const __m512 lo = _mm512_set1_ps((float)(first * per_pixel));
    const __m512 hi = _mm512_set1_ps((float)((first + count) * per_pixel - 1));
    /* one stratum more on each side, as sample_quad's bound */
    __m512 f0 = _mm512_sub_ps(_mm512_roundscale_ps(_mm512_mul_ps(lo_edge, n), _MM_FROUND_TO_NEG_INF), one);
    __m512 f1 = _mm512_add_ps(_mm512_roundscale_ps(_mm512_mul_ps(hi_edge, n), _MM_FROUND_TO_NEG_INF), one);
    __m512 x0 = _mm512_max_ps(lo, _mm512_min_ps(_mm512_add_ps(hi, one), f0));
    __m512 x1 = _mm512_min_ps(hi, _mm512_max_ps(_mm512_sub_ps(lo, one), f1));
    _mm512_storeu_si512(X0, _mm512_cvttps_epi32(x0));
    _mm512_storeu_si512(X1, _mm512_cvttps_epi32(x1));
    /* The pixels: those of the strata, less the extra stratum's pixel
     * unless the bound comes within a thousandth of a pixel of that pixel
     * (a sample inside lies within the bound, or on it rounded up from the
     * pixel before; rounding reaches far less than the margin), so the
     * extra stratum costs a pixel only where a bound sits on a pixel edge. */
    const __m512 margin = _mm512_set1_ps(1e-3f);
    __m512 p0 = _mm512_roundscale_ps(_mm512_div_ps(x0, n), _MM_FROUND_TO_NEG_INF);
    __m512 p1 = _mm512_roundscale_ps(_mm512_div_ps(x1, n), _MM_FROUND_TO_NEG_INF);
    p0 = _mm512_max_ps(p0, _mm512_roundscale_ps(_mm512_sub_ps(lo_edge, margin), _MM_FROUND_TO_NEG_INF));
    p1 = _mm512_min_ps(p1, _mm512_roundscale_ps(_mm512_add_ps(hi_edge, margin), _MM_FROUND_TO_NEG_INF));
    _mm512_storeu_si512(P0, _mm512_cvttps_epi32(p0));
    _mm512_storeu_si512(P1, _mm512_cvttps_epi32(p1));
}

WIDE static inline void strata_lanes(quad_lanes *q, const coil_sample_buffer *b, __m512 minx, __m512 maxx, __m512 miny,
                                     __m512 maxy)
{
    strata_axis(minx, maxx, b->px0, b->pw, b->xs, q->X0, q->X1, q->P0, q->P1);
    strata_axis(miny, maxy, b->py0, b->ph, b->ys, q->Y0, q->Y1, q->R0, q->R1);
}

/* Every other float from p: p[0], p[2] .. p[30], reading only p[0 ..
 * avail - 1] (zeros past them). */
WIDE static inline __m512 every_other(const float *p, int avail)
{
    const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    __mmask16 m0 = (__mmask16)(avail >= 16 ? 0xFFFF : avail > 0 ? (1u << avail) - 1 : 0);
    __mmask16 m1 = (__mmask16)(avail >= 32 ? 0xFFFF : avail > 16 ? (1u << (avail - 16)) - 1 : 0);
    return _mm512_permutex2var_ps(_mm512_maskz_loadu_ps(m0, p), even, _mm512_maskz_loadu_ps(m1, p + 16));
}

/* Corner `offset` (0, 1, row, row + 1) of the micropolygons whose first
 * vertices are v: gathered (any grid), read in a row (lanes along a grid
 * row: v runs on by 1) or as every other vertex (grids one micropolygon
 * across, as hair is: v runs on by 2). */
enum lane_layout { LANES_GATHERED, LANES_IN_A_ROW, LANES_ONE_ACROSS };

WIDE static inline corner_lanes load_corner(const coil_grid *g, enum lane_layout layout, __m512i v, int first,
                                            int offset, __mmask16 lanes)
{
    corner_lanes r;
    r.v = _mm512_add_epi32(v, _mm512_set1_epi32(offset));
    if (layout == LANES_IN_A_ROW) {
        r.x = _mm512_maskz_loadu_ps(lanes, g->rx + first + offset);
        r.y = _mm512_maskz_loadu_ps(lanes, g->ry + first + offset);
        r.z = _mm512_maskz_loadu_ps(lanes, g->rz + first + offset);
    } else if (layout == LANES_ONE_ACROSS) {
        int avail = g->count - first - offset;
        r.x = every_other(g->rx + first + offset, avail);
        r.y = every_other(g->ry + first + offset, avail);
        r.z = every_other(g->rz + first + offset, avail);
    } else {
        r.x = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), lanes, r.v, g->rx, 4);
        r.y = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), lanes, r.v, g->ry, 4);
        r.z = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), lanes, r.v, g->rz, 4);
    }
    return r;
}

/* Sets up `count` micropolygons whose first vertices are first[0 ..];
 * returns the lanes whose bound reaches the buffer's region (NaN corners
 * never do). */
WIDE static __mmask16 setup_lanes(quad_lanes *q, const coil_sample_buffer *b, const coil_grid *g,
                                  enum lane_layout layout, const int *first, int count)
{
    const int row = g->nu + 1;
    const __mmask16 lanes = (__mmask16)(count >= LANES ? 0xFFFF : (1u << count) - 1);
    __m512i v = _mm512_maskz_loadu_epi32(lanes, first);
    corner_lanes ca = load_corner(g, layout, v, first[0], 0, lanes), cb = load_corner(g, layout, v, first[0], 1, lanes);
    corner_lanes cc = load_corner(g, layout, v, first[0], row, lanes);
    corner_lanes cd = load_corner(g, layout, v, first[0], row + 1, lanes);
    /* coil_minf and coil_maxf are MINPS and MAXPS, NaN and signed zeros alike */
    __m512 minx = _mm512_min_ps(_mm512_min_ps(ca.x, cb.x), _mm512_min_ps(cc.x, cd.x));
    __m512 maxx = _mm512_max_ps(_mm512_max_ps(ca.x, cb.x), _mm512_max_ps(cc.x, cd.x));
    __m512 miny = _mm512_min_ps(_mm512_min_ps(ca.y, cb.y), _mm512_min_ps(cc.y, cd.y));
    __m512 maxy = _mm512_max_ps(_mm512_max_ps(ca.y, cb.y), _mm512_max_ps(cc.y, cd.y));
    __mmask16 reach = lanes & _mm512_cmp_ps_mask(maxx, _mm512_set1_ps((float)b->px0), _CMP_NLT_UQ) &
                      _mm512_cmp_ps_mask(minx, _mm512_set1_ps((float)(b->px0 + b->pw)), _CMP_NGE_UQ) &
                      _mm512_cmp_ps_mask(maxy, _mm512_set1_ps((float)b->py0), _CMP_NLT_UQ) &
                      _mm512_cmp_ps_mask(miny, _mm512_set1_ps((float)(b->py0 + b->ph)), _CMP_NGE_UQ) &
                      _mm512_cmp_ps_mask(minx, maxx, _CMP_LE_OQ) & _mm512_cmp_ps_mask(miny, maxy, _CMP_LE_OQ);
    if (!reach) return 0;
    _mm512_storeu_ps(q->minx, minx);
    _mm512_storeu_ps(q->maxx, maxx);
    _mm512_storeu_ps(q->miny, miny);
    _mm512_storeu_ps(q->maxy, maxy);
    _mm512_storeu_ps(q->zmin, _mm512_min_ps(_mm512_min_ps(ca.z, cb.z), _mm512_min_ps(cc.z, cd.z)));
    strata_lanes(q, b, minx, maxx, miny, maxy);
    /* the triangles (a, b, d) and (a, d, c), degenerate unless |area| > 1e-12 */
    __m512 area_abd = doubled_area(ca, cb, cd), area_adc = doubled_area(ca, cd, cc);
    const __m512 tiny = _mm512_set1_ps(1e-12f);
    __mmask16 has_abd = _mm512_cmp_ps_mask(_mm512_abs_ps(area_abd), tiny, _CMP_GT_OQ);
    __mmask16 has_adc = _mm512_cmp_ps_mask(_mm512_abs_ps(area_adc), tiny, _CMP_GT_OQ);
    _mm512_storeu_si512(q->n, _mm512_add_epi32(_mm512_maskz_set1_epi32(has_abd, 1), _mm512_maskz_set1_epi32(has_adc, 1)));
    /* slot 0: (a, b, d) if it is a triangle, else (a, d, c); slot 1: (a, d, c) after (a, b, d), else slot 0 */
    triangle_lanes(q, 0, ca, pick_corner(has_abd, cb, cd), pick_corner(has_abd, cd, cc),
                   _mm512_mask_blend_ps(has_abd, area_adc, area_abd));
    __mmask16 both = has_abd & has_adc;
    triangle_lanes(q, 1, ca, pick_corner(both, cd, pick_corner(has_abd, cb, cd)),
                   pick_corner(both, cc, pick_corner(has_abd, cd, cc)), _mm512_mask_blend_ps(both,
                   _mm512_mask_blend_ps(has_abd, area_adc, area_abd), area_adc));
    return reach;
}

/* edge_inside's value, (a x + b y) + c as the scalar computes it */
WIDE static inline __m512 edge_value(const quad_lanes *q, int l, int t, int k, __m512 x, __m512 y)
{
    return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(q->a[t][k][l]), x),
                                       _mm512_mul_ps(_mm512_set1_ps(q->b[t][k][l]), y)),
                         _mm512_set1_ps(q->c[t][k][l]));
}

/* The three corners' values weighed: (w0 va + w1 vb) + w2 vc. */
WIDE static inline __m512 weigh(__m512 w0, __m512 w1, __m512 w2, __m512 va, __m512 vb, __m512 vc)
{
    return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(w0, va), _mm512_mul_ps(w1, vb)), _mm512_mul_ps(w2, vc));
}

/* Per lane: triangle 0's value where in0, else triangle 1's. */
WIDE static inline __m512 pick(__mmask16 in0, float v0, float v1)
{
    return _mm512_mask_blend_ps(in0, _mm512_set1_ps(v1), _mm512_set1_ps(v0));
}

/* A colour channel (0 red, 1 green, 2 blue) of corner k, weighed. */
WIDE static inline __m512 smooth_channel(const coil_grid *g, const quad_lanes *q, int l, __mmask16 in0, int ch,
                                         __m512 w0, __m512 w1, __m512 w2)
{
    __m512 c[3];
    for (int k = 0; k < 3; k++) {
        const coil_color *c0 = &g->Ci[q->v[0][k][l]], *c1 = &g->Ci[q->v[1][k][l]];
        c[k] = ch == 0 ? pick(in0, c0->r, c1->r) : ch == 1 ? pick(in0, c0->g, c1->g) : pick(in0, c0->b, c1->b);
    }
    return weigh(w0, w1, w2, c[0], c[1], c[2]);
}

/* Tests and stores the `live` lanes of the 16 samples from s for
 * micropolygon l of q: shade_sample_at for each. */
WIDE static inline void wide_chunk(coil_sample_buffer *b, const coil_grid *g, const quad_lanes *q, int l, int smooth,
                                   int opaque, const float *zlimit, __m512 zmin, __m512 ox, __m512 oy, int first,
                                   int s, __mmask16 live, float *zpixel)
{
    /* whole vectors: the arrays are padded (COIL_SAMPLE_PAD), and a
     * masked load of what a masked store just wrote waits for the store */
    __m512 zl = _mm512_loadu_ps(zlimit + s);
    __mmask16 m = _mm512_mask_cmp_ps_mask(live, zmin, zl, _CMP_LT_OQ);
    /* An opaque micropolygon's chunk runs through without a branch (every
     * store is masked): whether its samples are hidden is hard to predict
     * and known only once their depths arrive from memory, and without the
     * branch the next chunks' loads go ahead meanwhile. */
    if (!opaque && !m) return; /* hidden behind what the samples already have */
    __m512 x = _mm512_sub_ps(_mm512_loadu_ps(b->sx + s), ox);
    __m512 y = _mm512_sub_ps(_mm512_loadu_ps(b->sy + s), oy);
    __m512 e0[3], e1[3];
    __mmask16 i0[3], i1[3];
    for (int k = 0; k < 3; k++) {
        e0[k] = edge_value(q, l, 0, k, x, y);
        e1[k] = edge_value(q, l, 1, k, x, y);
        i0[k] = _mm512_cmp_ps_mask(e0[k], _mm512_set1_ps(q->above[0][k][l]), _CMP_GT_OQ);
        i1[k] = _mm512_cmp_ps_mask(e1[k], _mm512_set1_ps(q->above[1][k][l]), _CMP_GT_OQ);
    }
    __mmask16 in0 = m & i0[0] & i0[1] & i0[2];
    __mmask16 in1 = m & (__mmask16)~in0 & i1[0] & i1[1] & i1[2];
    __mmask16 covered = in0 | in1;
    /* shade_sample_at's weights and depth */
    __m512 e_ab = _mm512_mask_blend_ps(in0, e1[0], e0[0]), e_bc = _mm512_mask_blend_ps(in0, e1[1], e0[1]);
    __m512 e_ca = _mm512_mask_blend_ps(in0, e1[2], e0[2]);
    __m512 inv = pick(in0, q->inv_area[0][l], q->inv_area[1][l]);
    __m512 w0 = _mm512_mul_ps(e_bc, inv), w1 = _mm512_mul_ps(e_ca, inv), w2 = _mm512_mul_ps(e_ab, inv);
    __m512 z = weigh(w0, w1, w2, pick(in0, q->z[0][0][l], q->z[1][0][l]), pick(in0, q->z[0][1][l], q->z[1][1][l]),
                     pick(in0, q->z[0][2][l], q->z[1][2][l]));
    __mmask16 ok = covered & _mm512_cmp_ps_mask(z, _mm512_set1_ps(b->near_clip), _CMP_NLT_UQ) &
                   _mm512_cmp_ps_mask(z, _mm512_set1_ps(b->far_clip), _CMP_NGT_UQ) & _mm512_cmp_ps_mask(z, zl, _CMP_LT_OQ);
    if (opaque) {
        /* store_sample's opaque surface: nearer than zopaque, as zcull,
         * which z passed, is never farther (it starts as zopaque does and
         * only ever comes nearer); then zopaque and zcull are z */
        __m512 r, gg, bl;
        if (smooth) {
            r = smooth_channel(g, q, l, in0, 0, w0, w1, w2);
            gg = smooth_channel(g, q, l, in0, 1, w0, w1, w2);
            bl = smooth_channel(g, q, l, in0, 2, w0, w1, w2);
        } else {
            r = _mm512_set1_ps(g->Ci[first].r);
            gg = _mm512_set1_ps(g->Ci[first].g);
            bl = _mm512_set1_ps(g->Ci[first].b);
        }
        /* the depths are read back by the next micropolygons: whole
         * stores, which a whole load can take straight from the store */
        _mm512_mask_storeu_ps(b->zopaque + s, ok, z);
        __m512 zcull = _mm512_mask_blend_ps(ok, zl, z);
        _mm512_storeu_ps(b->zcull + s, zcull);
        if (zpixel) *zpixel = _mm512_reduce_max_ps(zcull); /* the chunk is the pixel */
        _mm512_mask_storeu_ps(b->rr + s, ok, r);
        _mm512_mask_storeu_ps(b->rg + s, ok, gg);
        _mm512_mask_storeu_ps(b->rb + s, ok, bl);
        b->hits += (uint64_t)__builtin_popcount((unsigned)ok);
        return;
    }
    if (!ok) return;
    /* Transparent or mixed: each stored as the portable sampler stores it,
     * from the same edge values. */
    float ab[LANES], bc[LANES], ca[LANES];
    _mm512_storeu_ps(ab, e_ab);
    _mm512_storeu_ps(bc, e_bc);
    _mm512_storeu_ps(ca, e_ca);
    for (unsigned left = ok; left; left &= left - 1) {
        int lane = __builtin_ctz(left), t = (in0 >> lane & 1u) ? 0 : 1;
        raster_triangle tri; /* what shade_sample_at reads of it */
        tri.inv_area = q->inv_area[t][l];
        tri.va = q->v[t][0][l];
        tri.vb = q->v[t][1][l];
        tri.vc = q->v[t][2][l];
        shade_sample_at(b, g, &tri, ab[lane], bc[lane], ca[lane], s + lane, zlimit, smooth, first);
    }
}

/* Samples micropolygon l of q (first vertex a): sample_quad's strata, a
 * pixel row at a time. */
WIDE static void sample_lane(coil_sample_buffer *b, const coil_grid *g, const quad_lanes *q, int l, int a, int smooth)
{
    const int row = g->nu + 1, bb = a + 1, c = a + row, d = c + 1;
    const float *rx = g->rx, *ry = g->ry;
    const int xs = b->xs, spp = b->spp;
    const float fxs = (float)xs;
    const int X0 = q->X0[l], X1 = q->X1[l];
    if (X0 > X1 || q->Y0[l] > q->Y1[l]) return;
    const float *zlimit = b->zsecond ? b->zsecond : b->zcull;
    const int opaque = !b->zsecond && quad_all_opaque(g->Oi, a, bb, c, d, smooth, b->opaque_threshold);
    const float pad = 1e-3f; /* raster pixels: rounding in the span never loses a sample */
    const int clip_rows = X1 - X0 >= 2 * xs + 2; /* two pixels wide, less the extra strata */
    span_segment sides[5];
    if (clip_rows) {
        const int ends[5][2] = {{a, bb}, {bb, d}, {d, c}, {c, a}, {a, d}};
        for (int e = 0; e < 5; e++)
            span_segment_setup(&sides[e], rx[ends[e][0]], ry[ends[e][0]], rx[ends[e][1]], ry[ends[e][1]]);
    }
    const __m512 zmin = _mm512_set1_ps(q->zmin[l]), ox = _mm512_set1_ps(rx[a]), oy = _mm512_set1_ps(ry[a]);
    const float zmin_lane = q->zmin[l];
    /* the per-pixel bound, where a chunk is a pixel and zcull the limit */
    float *pixels = b->zpixel; /* kept only at LANES samples a pixel, without midpoint depths (hider.c) */
    const int px0 = b->px0, py0 = b->py0, pw = b->pw;
    const int P0 = q->P0[l], P1 = q->P1[l];
    for (int py = q->R0[l], last = q->R1[l]; py <= last; py++) {
        int pxl = P0, pxr = P1;
        if (clip_rows) { /* the pixel row's part of the quad */
            float band0 = (float)py - pad, band1 = (float)(py + 1) + pad;
            int XL, XR;
            if (!band_strata(sides, band0, band1, pad, fxs, X0, X1, &XL, &XR)) continue;
            pxl = floor_div(XL, xs);
            pxr = floor_div(XR, xs);
        }
        /* the row's pixels pxl .. pxr: consecutive samples */
        int pixel = (py - py0) * pw + pxl - px0, base = pixel * spp, n = (pxr - pxl + 1) * spp;
        if (pixels) { /* a chunk a pixel: those no nearer than their farthest sample are passed over */
            for (int p = pixel; p <= pixel + pxr - pxl; p++)
                if (zmin_lane < pixels[p])
                    wide_chunk(b, g, q, l, smooth, opaque, zlimit, zmin, ox, oy, a, p * LANES, 0xFFFF, pixels + p);
            continue;
        }
        for (int o = 0; o < n; o += LANES) {
            __mmask16 live = n - o >= LANES ? (__mmask16)0xFFFF : (__mmask16)((1u << (n - o)) - 1);
            wide_chunk(b, g, q, l, smooth, opaque, zlimit, zmin, ox, oy, a, base + o, live, NULL);
        }
    }
}

WIDE uint64_t coil_samples_add_grid_wide(coil_sample_buffer *b, const coil_grid *g, int smooth, int cull_back)
{
    const int row = g->nu + 1;
    /* Lanes run along a row where rows are long, along the grid where it
     * is one micropolygon across, and are gathered otherwise. */
    const enum lane_layout layout = g->nu >= 8 ? LANES_IN_A_ROW : g->nu == 1 ? LANES_ONE_ACROSS : LANES_GATHERED;
    uint64_t reached = 0;
    quad_lanes q;
    int first[LANES], count = 0;
    for (int j = 0; j < g->nv; j++)
        for (int i = 0; i < g->nu; i++) {
            first[count++] = j * row + i;
            int row_ends = layout == LANES_IN_A_ROW && i == g->nu - 1;
            if (count < LANES && !row_ends && !(j == g->nv - 1 && i == g->nu - 1)) continue;
            unsigned reach = setup_lanes(&q, b, g, layout, first, count);
            count = 0;
            for (; reach; reach &= reach - 1) {
                int l = __builtin_ctz(reach), a = first[l];
                /* coil_samples_add_grid's other tests */
                if (!b->keep_transparent && !corner_reaches(g->Oi, a, a + 1, a + row, a + row + 1, b->opaque_threshold))
                    continue;
                if (cull_back && v3_dot(g->Ng[a], g->I[a]) > 0.0f) continue;
                reached++;
                if (q.n[l] > 0) sample_lane(b, g, &q, l, a, smooth);
            }
        }
    return reached;
}

int coil_samples_wide_jitter_available(void)
{
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
}

__attribute__((target("avx512f,avx512dq,avx512vl"))) static inline __m512i mix64_lanes(__m512i x)
{
    x = _mm512_add_epi64(x, _mm512_set1_epi64((long long)0x9E3779B97F4A7C15ull));
    x = _mm512_mullo_epi64(_mm512_xor_si512(x, _mm512_srli_epi64(x, 30)), _mm512_set1_epi64((long long)0xBF58476D1CE4E5B9ull));
    x = _mm512_mullo_epi64(_mm512_xor_si512(x, _mm512_srli_epi64(x, 27)), _mm512_set1_epi64((long long)0x94D049BB133111EBull));
    return _mm512_xor_si512(x, _mm512_srli_epi64(x, 31));
}

__attribute__((target("avx512f,avx512dq,avx512vl"))) void coil_samples_jitter_wide(coil_sample_buffer *b)
{
    const int xs = b->xs, ys = b->ys, spp = b->spp;
    const __m256 fxs = _mm256_set1_ps((float)xs), fys = _mm256_set1_ps((float)ys), unit = _mm256_set1_ps(1.0f / 16777216.0f);
    const __m512i step = _mm512_set1_epi64((long long)0xD6E8FEB86659FD93ull);
    /* each sample's stratum, i = k % xs and j = k / xs, as floats */
    float fi[COIL_JITTER_WIDE_SPP + 8], fj[COIL_JITTER_WIDE_SPP + 8];
    for (int k = 0; k < spp + 8 && k < COIL_JITTER_WIDE_SPP + 8; k++) {
        fi[k] = (float)(k % xs);
        fj[k] = (float)(k / xs);
    }
    int s = 0;
    for (int y = b->py0; y < b->py0 + b->ph; y++)
        for (int x = b->px0; x < b->px0 + b->pw; x++, s += spp) {
            const __m512i key = _mm512_set1_epi64((long long)pixel_key(b->seed, x, y));
            const __m256 fx = _mm256_set1_ps((float)x), fy = _mm256_set1_ps((float)y);
            for (int k = 0; k < spp; k += 8) {
                __m256i kk = _mm256_add_epi32(_mm256_set1_epi32(k), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
                __m512i h = mix64_lanes(_mm512_add_epi64(key, _mm512_mullo_epi64(_mm512_cvtepu32_epi64(kk), step)));
                /* the top 24 bits and bits 16 .. 39, each exact in a float */
                __m256 jx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm512_cvtepi64_epi32(_mm512_srli_epi64(h, 40))), unit);
                __m256 jy = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm512_cvtepi64_epi32(
                                              _mm512_and_si512(_mm512_srli_epi64(h, 16), _mm512_set1_epi64(0xFFFFFF)))),
                                          unit);
                __m256 px = _mm256_add_ps(fx, _mm256_div_ps(_mm256_add_ps(_mm256_loadu_ps(fi + k), jx), fxs));
                __m256 py = _mm256_add_ps(fy, _mm256_div_ps(_mm256_add_ps(_mm256_loadu_ps(fj + k), jy), fys));
                __mmask8 m = (__mmask8)(spp - k >= 8 ? 0xFF : (1u << (spp - k)) - 1);
                _mm256_mask_storeu_ps(b->sx + s + k, m, px);
                _mm256_mask_storeu_ps(b->sy + s + k, m, py);
            }
        }
}

#else
typedef int coil_sample_wide_unused; /* ISO C wants a declaration in every file */
#endif
