/* The pixel filter's gather 16 lanes at a time, on processors with
 * AVX-512: four output pixels side by side. The portable gather
 * (sample_filter.c) adds each pixel's terms in four lanes, sample k into
 * lane k mod 4; here the four lanes of each of four pixels are one
 * 512-bit vector, each lane adding the same terms in the same order with
 * the same multiplies and adds (no fused multiply-adds), and the lanes are
 * summed and divided as the portable code does, so the two give the same
 * floats and the image does not depend on the processor
 * (tests/test_filter_wide.c compares them). */
#include "hide/filter_wide.h"

#ifdef COIL_FILTER_WIDE
#include <immintrin.h>

#define WIDE __attribute__((target("avx512f")))

/* Within each 128-bit block (one pixel): lanes 0-1 of a with b's, 2-3. */
WIDE static inline __m512 low_halves(__m512 a, __m512 b)
{
    return _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
}

WIDE static inline __m512 high_halves(__m512 a, __m512 b)
{
    return _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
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
