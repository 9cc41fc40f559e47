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

#define WIDE __attribute__((target("avx512f")))

int coil_samples_wide_available(void)
{
    return __builtin_cpu_supports("avx512f") != 0;
}

/* A micropolygon's triangles, with what a chunk reads of them as plain
 * floats: each is broadcast where it is used, folded into the arithmetic
 * ({1to16} operands), which costs less than storing 16 copies of each per
 * micropolygon (most are tested against a few chunks only). */
typedef struct wide_quad {
    raster_triangle tri[2];
    int n;
    float a[2][3], b[2][3], c[2][3], above[2][3]; /* edges ab, bc, ca */
    float inv_area[2], z[2][3];
    float cr[2][3], cg[2][3], cb[2][3]; /* smooth: the corners' colours */
} wide_quad;

static inline void copy_triangle(wide_quad *w, int t, const coil_grid *g, int smooth)
{
    const raster_triangle *tr = &w->tri[t];
    const raster_edge *e[3] = {&tr->ab, &tr->bc, &tr->ca};
    const int v[3] = {tr->va, tr->vb, tr->vc};
    for (int k = 0; k < 3; k++) {
        w->a[t][k] = e[k]->a;
        w->b[t][k] = e[k]->b;
        w->c[t][k] = e[k]->c;
        w->above[t][k] = e[k]->above;
        w->z[t][k] = g->rz[v[k]];
    }
    w->inv_area[t] = tr->inv_area;
    if (smooth)
        for (int k = 0; k < 3; k++) {
            w->cr[t][k] = g->Ci[v[k]].r;
            w->cg[t][k] = g->Ci[v[k]].g;
            w->cb[t][k] = g->Ci[v[k]].b;
        }
}

/* quad_setup's triangles, (a, b, d) and (a, d, c). Returns 0 if both are
 * degenerate. */
WIDE static int wide_setup(wide_quad *w, const coil_grid *g, int a, int bb, int c, int d, float ox, float oy,
                           int smooth)
{
    w->n = 0;
    if (setup_triangle(&w->tri[w->n], g, a, bb, d, ox, oy)) w->n++;
    if (setup_triangle(&w->tri[w->n], g, a, d, c, ox, oy)) w->n++;
    for (int t = 0; t < w->n; t++) copy_triangle(w, t, g, smooth);
    if (w->n == 1) { /* slot 1 repeats triangle 0, whose lanes it never gets */
        w->tri[1] = w->tri[0];
        copy_triangle(w, 1, g, smooth);
    }
    return w->n > 0;
}

/* edge_inside's value, (a x + b y) + c as the scalar computes it */
WIDE static inline __m512 edge_value(const wide_quad *w, int t, int k, __m512 x, __m512 y)
{
    return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(w->a[t][k]), x), _mm512_mul_ps(_mm512_set1_ps(w->b[t][k]), y)),
                         _mm512_set1_ps(w->c[t][k]));
}

/* The three corners' values weighed: (w0 va + w1 vb) + w2 vc. */
WIDE static inline __m512 weigh(__m512 w0, __m512 w1, __m512 w2, __m512 va, __m512 vb, __m512 vc)
{
    return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(w0, va), _mm512_mul_ps(w1, vb)), _mm512_mul_ps(w2, vc));
}

/* Per lane: triangle 0's value where in0, else triangle 1's. */
WIDE static inline __m512 pick(__mmask16 in0, __m512 v0, __m512 v1)
{
    return _mm512_mask_blend_ps(in0, v1, v0);
}

WIDE static inline __m512 pick1(__mmask16 in0, float v0, float v1)
{
    return _mm512_mask_blend_ps(in0, _mm512_set1_ps(v1), _mm512_set1_ps(v0));
}

/* Tests and stores the `live` lanes of the 16 samples from s. Returns 0
 * if the micropolygon turns out degenerate. */
WIDE static inline int wide_chunk(coil_sample_buffer *b, const coil_grid *g, wide_quad *w, int *set_up,
                                  const int v[4], int smooth, int opaque, const float *zlimit, __m512 zmin,
                                  __m512 ox, __m512 oy, int s, __mmask16 live)
{
    /* The depth early-out, the coverage and the depth are worked out for
     * every lane without a branch: which lanes pass is hard to predict,
     * and the loads and compares of one chunk overlap the next's. */
    /* whole vectors: the arrays are padded (COIL_SAMPLE_PAD), and a
     * masked load of what a masked store just wrote waits for the store */
    __m512 zl = _mm512_loadu_ps(zlimit + s);
    __mmask16 m = _mm512_mask_cmp_ps_mask(live, zmin, zl, _CMP_LT_OQ);
    if (!m) return 1; /* hidden behind what the samples already have */
    if (!*set_up) { /* when a first sample passes: a hidden micropolygon costs its bound only */
        if (!wide_setup(w, g, v[0], v[1], v[2], v[3], g->rx[v[0]], g->ry[v[0]], smooth)) return 0;
        *set_up = 1;
    }
    __m512 x = _mm512_sub_ps(_mm512_loadu_ps(b->sx + s), ox);
    __m512 y = _mm512_sub_ps(_mm512_loadu_ps(b->sy + s), oy);
    __m512 e0[3], e1[3];
    __mmask16 i0[3], i1[3];
    for (int k = 0; k < 3; k++) {
        e0[k] = edge_value(w, 0, k, x, y);
        e1[k] = edge_value(w, 1, k, x, y);
        i0[k] = _mm512_cmp_ps_mask(e0[k], _mm512_set1_ps(w->above[0][k]), _CMP_GT_OQ);
        i1[k] = _mm512_cmp_ps_mask(e1[k], _mm512_set1_ps(w->above[1][k]), _CMP_GT_OQ);
    }
    __mmask16 in0 = m & i0[0] & i0[1] & i0[2];
    __mmask16 in1 = m & (__mmask16)~in0 & i1[0] & i1[1] & i1[2];
    __mmask16 covered = in0 | in1;
    /* shade_sample_at's weights and depth */
    __m512 e_ab = pick(in0, e0[0], e1[0]), e_bc = pick(in0, e0[1], e1[1]), e_ca = pick(in0, e0[2], e1[2]);
    __m512 inv = pick1(in0, w->inv_area[0], w->inv_area[1]);
    __m512 w0 = _mm512_mul_ps(e_bc, inv), w1 = _mm512_mul_ps(e_ca, inv), w2 = _mm512_mul_ps(e_ab, inv);
    __m512 z = weigh(w0, w1, w2, pick1(in0, w->z[0][0], w->z[1][0]), pick1(in0, w->z[0][1], w->z[1][1]),
                     pick1(in0, w->z[0][2], w->z[1][2]));
    __mmask16 ok = covered & _mm512_cmp_ps_mask(z, _mm512_set1_ps(b->near_clip), _CMP_NLT_UQ) &
                   _mm512_cmp_ps_mask(z, _mm512_set1_ps(b->far_clip), _CMP_NGT_UQ) & _mm512_cmp_ps_mask(z, zl, _CMP_LT_OQ);
    if (!ok) return 1;
    if (opaque) {
        /* store_sample's opaque surface: nearer than zopaque (zcull, which
         * z passed, is never farther), then zopaque and zcull are z */
        __m512 zo = _mm512_loadu_ps(b->zopaque + s);
        ok = _mm512_mask_cmp_ps_mask(ok, z, zo, _CMP_LT_OQ);
        __m512 r, gg, bl;
        if (smooth) {
            r = weigh(w0, w1, w2, pick1(in0, w->cr[0][0], w->cr[1][0]), pick1(in0, w->cr[0][1], w->cr[1][1]),
                      pick1(in0, w->cr[0][2], w->cr[1][2]));
            gg = weigh(w0, w1, w2, pick1(in0, w->cg[0][0], w->cg[1][0]), pick1(in0, w->cg[0][1], w->cg[1][1]),
                       pick1(in0, w->cg[0][2], w->cg[1][2]));
            bl = weigh(w0, w1, w2, pick1(in0, w->cb[0][0], w->cb[1][0]), pick1(in0, w->cb[0][1], w->cb[1][1]),
                       pick1(in0, w->cb[0][2], w->cb[1][2]));
        } else {
            r = _mm512_set1_ps(g->Ci[v[0]].r);
            gg = _mm512_set1_ps(g->Ci[v[0]].g);
            bl = _mm512_set1_ps(g->Ci[v[0]].b);
        }
        /* the depths are read back by the next micropolygons: whole
         * stores, which a whole load can take straight from the store */
        _mm512_storeu_ps(b->zopaque + s, _mm512_mask_blend_ps(ok, zo, z));
        if (zlimit == b->zcull) _mm512_storeu_ps(b->zcull + s, _mm512_mask_blend_ps(ok, zl, z));
        else _mm512_storeu_ps(b->zcull + s, _mm512_mask_blend_ps(ok, _mm512_loadu_ps(b->zcull + s), z));
        _mm512_mask_storeu_ps(b->rr + s, ok, r);
        _mm512_mask_storeu_ps(b->rg + s, ok, gg);
        _mm512_mask_storeu_ps(b->rb + s, ok, bl);
        b->hits += (uint64_t)__builtin_popcount((unsigned)ok);
        return 1;
    }
    /* Transparent or mixed: each stored as the portable sampler stores it,
     * from the same edge values. */
    float ab[16], bc[16], ca[16];
    _mm512_storeu_ps(ab, e_ab);
    _mm512_storeu_ps(bc, e_bc);
    _mm512_storeu_ps(ca, e_ca);
    for (unsigned left = ok; left; left &= left - 1) {
        int l = __builtin_ctz(left);
        const raster_triangle *t = &w->tri[(in0 >> l & 1u) ? 0 : 1];
        shade_sample_at(b, g, t, ab[l], bc[l], ca[l], s + l, zlimit, smooth, v[0]);
    }
    return 1;
}

WIDE void coil_samples_quad_wide(coil_sample_buffer *b, const coil_grid *g, int a, int bb, int c, int d, int smooth,
                                 const quad_bound *qb)
{
    const float *rx = g->rx, *ry = g->ry;
    /* sample_quad's bound in strata, clamped to the buffer */
    const int xs = b->xs, ys = b->ys, spp = b->spp;
    const float fxs = (float)xs, fys = (float)ys;
    float lox = (float)(b->px0 * xs), hix = (float)((b->px0 + b->pw) * xs - 1);
    float loy = (float)(b->py0 * ys), hiy = (float)((b->py0 + b->ph) * ys - 1);
    int X0 = (int)coil_maxf(lox, coil_minf(hix + 1.0f, floorf(qb->minx * fxs)));
    int X1 = (int)coil_minf(hix, coil_maxf(lox - 1.0f, floorf(qb->maxx * fxs)));
    int Y0 = (int)coil_maxf(loy, coil_minf(hiy + 1.0f, floorf(qb->miny * fys)));
    int Y1 = (int)coil_minf(hiy, coil_maxf(loy - 1.0f, floorf(qb->maxy * fys)));
    if (X0 > X1 || Y0 > Y1) return;
    const float *zlimit = b->zsecond ? b->zsecond : b->zcull;
    const int opaque = !b->zsecond && quad_all_opaque(g->Oi, a, bb, c, d, smooth, b->opaque_threshold);
    const float pad = 1e-3f; /* raster pixels: rounding in the span never loses a sample */
    const int clip_rows = X1 - X0 >= 2 * xs;
    span_segment sides[5];
    if (clip_rows) {
        const int ends[5][2] = {{a, bb}, {bb, d}, {d, c}, {c, a}, {a, d}};
        for (int e = 0; e < 5; e++)
            span_segment_setup(&sides[e], rx[ends[e][0]], ry[ends[e][0]], rx[ends[e][1]], ry[ends[e][1]]);
    }
    wide_quad w;
    int set_up = 0;
    const int v[4] = {a, bb, c, d};
    const __m512 zmin = _mm512_set1_ps(qb->zmin), ox = _mm512_set1_ps(rx[a]), oy = _mm512_set1_ps(ry[a]);
    const int px0 = b->px0, py0 = b->py0, pw = b->pw;
    const int P0 = floor_div(X0, xs), P1 = floor_div(X1, xs);
    for (int py = floor_div(Y0, ys), last = floor_div(Y1, ys); py <= last; py++) {
        int pxl = P0, pxr = P1;
        if (clip_rows) { /* the pixel row's part of the quad */
            float band0 = (float)py - pad, band1 = (float)(py + 1) + pad;
            float spanlo = INFINITY, spanhi = -INFINITY;
            for (int e = 0; e < 5; e++) band_span(&sides[e], band0, band1, &spanlo, &spanhi);
            if (!(spanlo <= spanhi)) continue;
            int XL = (int)coil_maxf((float)X0, floorf((spanlo - pad) * fxs));
            int XR = (int)coil_minf((float)X1, floorf((spanhi + pad) * fxs));
            if (XL > XR) continue;
            pxl = floor_div(XL, xs);
            pxr = floor_div(XR, xs);
        }
        /* the row's pixels pxl .. pxr: consecutive samples */
        int base = ((py - py0) * pw + pxl - px0) * spp, n = (pxr - pxl + 1) * spp;
        for (int o = 0; o < n; o += 16) {
            __mmask16 live = n - o >= 16 ? (__mmask16)0xFFFF : (__mmask16)((1u << (n - o)) - 1);
            if (!wide_chunk(b, g, &w, &set_up, v, smooth, opaque, zlimit, zmin, ox, oy, base + o, live)) return;
        }
    }
}

#else
typedef int coil_sample_wide_unused; /* ISO C wants a declaration in every file */
#endif
