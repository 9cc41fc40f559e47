/* The pixel filter's gather 16 lanes at a time, on processors with
 * AVX-512: four output pixels side by side. The portable gather
 * (sample_filter.c) adds each pixel's terms in four lanes, sample k into
 * lane k mod 4; here the four lanes of each of four pixels are one
 * 512-bit vector, each lane adding the same terms in the same order with
 * the same multiplies and adds (no fused multiply-adds), and the lanes are
 * summed and divided as the portable code does, so the two give the same
 * floats and the image does not depend on the processor
 * (tests/test_filter_gather.c compares them). */
#include "hide/filter_wide.h"

#ifdef COIL_FILTER_WIDE
#include <immintrin.h>

#define WIDE COIL_WIDE_TARGET

/* Within each 128-bit block (one pixel): lanes 0-1 of a with b's, 2-3. */
WIDE static inline __m512 low_halves(__m512 a, __m512 b)
{
    return _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
}

WIDE static inline __m512 high_halves(__m512 a, __m512 b)
{
    return _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
}

/* The weights of 16 samples in cells `cell` from a table of 64 cells:
 * two 32-entry permutes and a choice on the cell's bit 5. */
WIDE static inline __m512 lookup64(const float *t, __m512i cell)
{
    __m512 lo = _mm512_permutex2var_ps(_mm512_loadu_ps(t), cell, _mm512_loadu_ps(t + 16));
    __m512 hi = _mm512_permutex2var_ps(_mm512_loadu_ps(t + 32), cell, _mm512_loadu_ps(t + 48));
    return _mm512_mask_blend_ps(_mm512_test_epi32_mask(cell, _mm512_set1_epi32(32)), lo, hi);
}

/* The same four samples (from s) of n <= 4 pixels spp floats apart; past
 * the n-th, the first again (not to read past the row). */
WIDE static inline __m512 four_pixels(const float *s, int spp, int n)
{
    __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(s));
    v = _mm512_insertf32x4(v, _mm_loadu_ps(s + (n > 1 ? spp : 0)), 1);
    v = _mm512_insertf32x4(v, _mm_loadu_ps(s + (n > 2 ? 2 * spp : 0)), 2);
    return _mm512_insertf32x4(v, _mm_loadu_ps(s + (n > 3 ? 3 * spp : 0)), 3);
}

/* cells4 (sample_filter.c): (pos - origin) res, clamped to [0, res - 1]
 * (a NaN to 0), before truncating. */
WIDE static inline __m512 cells16(__m512 pos, __m512 origin)
{
    __m512 f = _mm512_mul_ps(_mm512_sub_ps(pos, origin), _mm512_set1_ps(64.0f));
    return _mm512_min_ps(_mm512_max_ps(f, _mm512_setzero_ps()), _mm512_set1_ps(63.0f));
}

/* Lanes of f outside [lo, hi) (four samples' bounds, per pixel). */
WIDE static inline __mmask16 outside(__mmask16 valid, __m512 f, const float *lo, const float *hi)
{
    return _mm512_mask_cmp_ps_mask(valid, f, _mm512_broadcast_f32x4(_mm_loadu_ps(lo)), _CMP_LT_OS) |
           _mm512_mask_cmp_ps_mask(valid, f, _mm512_broadcast_f32x4(_mm_loadu_ps(hi)), _CMP_GE_OS);
}

/* coil_filter_wide_row_weights with its sizes in locals (the masked
 * stores could alias the arguments) and, for the common radius 1, the
 * offsets' count a constant, so the tables stay in registers. */
WIDE static inline int row_weights(const coil_filter_wide_weights *a, const int kx, const int ky)
{
    const int groups = a->spp / 4, spp = a->spp, pw = a->pw, check_x = a->check_x, check_y = a->check_y;
    const size_t row = (size_t)pw * 4, offset = (size_t)groups * row; /* from one group (offset) row to the next */
    const float *const tx = a->tx, *const ty = a->ty, *const xsx = a->sx, *const xsy = a->sy;
    const float *const xlo = a->xlo, *const xhi = a->xhi, *const ylo = a->ylo, *const yhi = a->yhi;
    float *const wx = a->wx, *const wy = a->wy;
    /* which of the four pixels a lane is in */
    const __m512i lane_pixel = _mm512_set_epi32(3, 3, 3, 3, 2, 2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0);
    const __m512 oy = _mm512_set1_ps((float)a->py);
    const int px0 = a->px0;
    __mmask16 out = 0;
    for (int p = 0; p < pw; p += 4) {
        int n = pw - p < 4 ? pw - p : 4;
        __mmask16 valid = (__mmask16)((1u << (4 * n)) - 1u);
        __m512 ox = _mm512_cvtepi32_ps(_mm512_add_epi32(_mm512_set1_epi32(px0 + p), lane_pixel));
        const float *sx = xsx + (size_t)p * (size_t)spp, *sy = xsy + (size_t)p * (size_t)spp;
        for (int g = 0; g < groups; g++) {
            __m512 fx = cells16(four_pixels(sx + 4 * g, spp, n), ox);
            __m512 fy = cells16(four_pixels(sy + 4 * g, spp, n), oy);
            if (check_x) out |= outside(valid, fx, xlo + 4 * g, xhi + 4 * g);
            if (check_y) out |= outside(valid, fy, ylo + 4 * g, yhi + 4 * g);
            __m512i cx = _mm512_cvttps_epi32(fx), cy = _mm512_cvttps_epi32(fy);
            size_t at = (size_t)g * row + (size_t)p * 4;
            for (int d = 0; d < kx; d++)
                _mm512_mask_storeu_ps(wx + (size_t)d * offset + at, valid, lookup64(tx + 64 * d, cx));
            for (int d = 0; d < ky; d++)
                _mm512_mask_storeu_ps(wy + (size_t)d * offset + at, valid, lookup64(ty + 64 * d, cy));
        }
    }
    return out == 0;
}

WIDE int coil_filter_wide_row_weights(const coil_filter_wide_weights *a)
{
    if (a->kx == 3 && a->ky == 3) return row_weights(a, 3, 3);
    return row_weights(a, a->kx, a->ky);
}

WIDE void coil_filter_wide_regroup(const float *src, float *dst, int pw, int ph, int spp)
{
    const int groups = spp / 4;
    const size_t row = (size_t)pw * 4;
    for (int y = 0; y < ph; y++, dst += (size_t)groups * row) {
        const float *s = src + (size_t)y * (size_t)pw * (size_t)spp;
        int p = 0;
        if (spp == 16)
            /* four pixels' four groups: a transpose of 16-byte blocks */
            for (; p + 4 <= pw; p += 4, s += 64) {
                __m512 a0 = _mm512_loadu_ps(s), a1 = _mm512_loadu_ps(s + 16);
                __m512 a2 = _mm512_loadu_ps(s + 32), a3 = _mm512_loadu_ps(s + 48);
                __m512 t0 = _mm512_shuffle_f32x4(a0, a1, 0x44), t1 = _mm512_shuffle_f32x4(a0, a1, 0xEE);
                __m512 t2 = _mm512_shuffle_f32x4(a2, a3, 0x44), t3 = _mm512_shuffle_f32x4(a2, a3, 0xEE);
                float *d = dst + (size_t)p * 4;
                _mm512_storeu_ps(d, _mm512_shuffle_f32x4(t0, t2, 0x88));
                _mm512_storeu_ps(d + row, _mm512_shuffle_f32x4(t0, t2, 0xDD));
                _mm512_storeu_ps(d + 2 * row, _mm512_shuffle_f32x4(t1, t3, 0x88));
                _mm512_storeu_ps(d + 3 * row, _mm512_shuffle_f32x4(t1, t3, 0xDD));
            }
        for (; p < pw; p++, s += spp)
            for (int g = 0; g < groups; g++) _mm_storeu_ps(dst + (size_t)g * row + (size_t)p * 4, _mm_loadu_ps(s + 4 * g));
    }
}

WIDE void coil_filter_wide_depth(const float *z, int n, float *out)
{
    const __m512 inf = _mm512_set1_ps(__builtin_inff());
    for (int i = 0; i < n; i++, z += 16)
        /* min(z, inf) is z < inf ? z : inf, so inf for a NaN; the minimum
         * of the rest is one value whatever the order, but for a zero's
         * sign */
        out[i] = _mm512_reduce_min_ps(_mm512_min_ps(_mm512_loadu_ps(z), inf));
}

WIDE void coil_filter_wide_gather_row(const coil_filter_wide_row *r)
{
    const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
    for (int x = 0; x < r->w; x += 4) {
        int n = r->w - x < 4 ? r->w - x : 4;
        __mmask16 valid = (__mmask16)((1u << (4 * n)) - 1u), used = 0;
        for (int i = 0; i < n; i++)
            if (r->used[x + i]) used |= (__mmask16)(0xFu << (4 * i));
        float *out = r->rgba + (size_t)x * 4;
        if (!used) {
            _mm512_mask_storeu_ps(out, valid, zero);
            continue;
        }
        const int off = 4 * x;
        __m512 sr = zero, sg = zero, sb = zero, sa = zero, sw = zero;
        for (int t = 0; t < r->ntaps; t++) {
            __m512 wt = _mm512_mul_ps(_mm512_loadu_ps(r->wx + r->tap_wx[t] + off),
                                      _mm512_loadu_ps(r->wy + r->tap_wy[t] + off));
            const int c = r->tap_c[t] + off;
            sr = _mm512_add_ps(sr, _mm512_mul_ps(wt, _mm512_loadu_ps(r->cr + c)));
            sg = _mm512_add_ps(sg, _mm512_mul_ps(wt, _mm512_loadu_ps(r->cg + c)));
            sb = _mm512_add_ps(sb, _mm512_mul_ps(wt, _mm512_loadu_ps(r->cb + c)));
            sa = _mm512_add_ps(sa, _mm512_mul_ps(wt, _mm512_loadu_ps(r->ca + c)));
            sw = _mm512_add_ps(sw, wt);
        }
        /* _MM_TRANSPOSE4_PS in each pixel's block: l0 holds lane 0 of r,
         * g, b, a, l1 lane 1 ...; then lane 0 + 1 + 2 + 3 as lane_sum */
        __m512 rg0 = _mm512_unpacklo_ps(sr, sg), rg1 = _mm512_unpackhi_ps(sr, sg);
        __m512 ba0 = _mm512_unpacklo_ps(sb, sa), ba1 = _mm512_unpackhi_ps(sb, sa);
        __m512 l0 = low_halves(rg0, ba0), l1 = high_halves(rg0, ba0);
        __m512 l2 = low_halves(rg1, ba1), l3 = high_halves(rg1, ba1);
        __m512 sum = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(l0, l1), l2), l3);
        __m512 w = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_permute_ps(sw, 0x00), _mm512_permute_ps(sw, 0x55)),
                                               _mm512_permute_ps(sw, 0xAA)),
                                 _mm512_permute_ps(sw, 0xFF));
        /* (the portable sums then add the empty tail's +0, which changes
         * nothing: sums started at +0 are never -0) */
        /* store_pixel: w != 0 ? 1 / w : 0 (a NaN w is not 0) */
        __m512 inv = _mm512_maskz_div_ps(_mm512_cmp_ps_mask(w, zero, _CMP_NEQ_UQ), one, w);
        _mm512_mask_storeu_ps(out, valid, _mm512_maskz_mul_ps(used, sum, inv));
    }
}
#endif
