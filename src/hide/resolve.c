/* Compositing (coil_samples_resolve): each sample's transparent fragments
 * in front of its opaque depth, sorted by depth and composited front to
 * back, into the resolved colour and alpha the pixel filter reads. */
#include "hide/hider.h"

#include <math.h>
#include <stdlib.h>

#include "hide/hider_internal.h"
#include "util/array.h"
#ifdef COIL_SAMPLE_WIDE
#include <immintrin.h>
#endif

/* Depth order, ties settled by the fragments' own values, so the order in
 * which grids arrived never shows in the composite. */
static inline int fragment_before(const coil_fragment *x, const coil_fragment *y)
{
    if (x->z != y->z) return x->z < y->z;
    const float kx[6] = {x->o.r, x->o.g, x->o.b, x->c.r, x->c.g, x->c.b};
    const float ky[6] = {y->o.r, y->o.g, y->o.b, y->c.r, y->c.g, y->c.b};
    for (int i = 0; i < 6; i++)
        if (kx[i] != ky[i]) return kx[i] < ky[i];
    return 0;
}

static void sort_by_depth(coil_fragment *f, int n)
{
    for (int i = 1; i < n; i++) {
        coil_fragment x = f[i];
        int j = i - 1;
        while (j >= 0 && fragment_before(&x, &f[j])) {
            f[j + 1] = f[j];
            j--;
        }
        f[j + 1] = x;
    }
}

/* Fragments are stored in arrival order, so one sample's fragments lie far
 * apart and walking its list waits on a cache miss per fragment (twenty
 * curly layers: most of the resolve). Walking the lists of RESOLVE_AHEAD
 * samples side by side first keeps that many misses in flight; the resolve
 * of those samples then reads from cache. Only reads: no result depends on
 * it. */
#define RESOLVE_AHEAD 8

/* Returns the longest of the lists (the sort scratch it needs): a result,
 * so the compiler keeps the walk. */
static size_t touch_fragment_lists(const coil_sample_buffer *b, int s0, int count)
{
    int k[RESOLVE_AHEAD];
    size_t longest = 0;
    for (int i = 0; i < count; i++) k[i] = b->head[s0 + i];
    for (int live = 1; live; longest += (size_t)live) {
        live = 0;
        for (int i = 0; i < count; i++)
            if (k[i] >= 0) {
                k[i] = b->frags[k[i]].next;
                live = 1;
            }
    }
    return longest;
}

/* coil_samples_resolve when no sample has a transparent fragment (opaque
 * scenes): each sample is its opaque surface, whose colour the hider left
 * in rr, rg, rb, or empty. Arrays and selects only: the loop vectorises. */
static void resolve_opaque(coil_sample_buffer *b)
{
    for (int p = 0, s = 0; p < b->pw * b->ph; p++) {
        int used = 0;
        for (int k = 0; k < b->spp; k++) {
            int seen = b->zopaque[s + k] < INFINITY;
            b->rr[s + k] = seen ? b->rr[s + k] : 0.0f;
            b->rg[s + k] = seen ? b->rg[s + k] : 0.0f;
            b->rb[s + k] = seen ? b->rb[s + k] : 0.0f;
            b->ra[s + k] = seen ? 1.0f : 0.0f;
            used |= seen;
        }
        s += b->spp;
        b->pixel_used[p] = (unsigned char)used;
    }
}

#ifdef COIL_SAMPLE_WIDE
/* resolve_opaque a pixel of 16 samples at a time (the 16-lane sampler's
 * buffers): the same selects. */
COIL_WIDE_TARGET static void resolve_opaque_wide(coil_sample_buffer *b)
{
    const __m512 inf = _mm512_set1_ps(INFINITY), one = _mm512_set1_ps(1.0f);
    for (int p = 0, s = 0; p < b->pw * b->ph; p++, s += 16) {
        __mmask16 seen = _mm512_cmp_ps_mask(_mm512_loadu_ps(b->zopaque + s), inf, _CMP_LT_OQ);
        _mm512_storeu_ps(b->rr + s, _mm512_maskz_mov_ps(seen, _mm512_loadu_ps(b->rr + s)));
        _mm512_storeu_ps(b->rg + s, _mm512_maskz_mov_ps(seen, _mm512_loadu_ps(b->rg + s)));
        _mm512_storeu_ps(b->rb + s, _mm512_maskz_mov_ps(seen, _mm512_loadu_ps(b->rb + s)));
        _mm512_storeu_ps(b->ra + s, _mm512_maskz_mov_ps(seen, one));
        b->pixel_used[p] = seen != 0;
    }
}
#endif

void coil_samples_resolve(coil_sample_buffer *b)
{
    if (b->nfrags == 0) {
#ifdef COIL_SAMPLE_WIDE
        if (b->wide && b->spp == 16) {
            resolve_opaque_wide(b);
            return;
        }
#endif
        resolve_opaque(b);
        return;
    }
    const float cutoff = b->opaque_transmittance;
    int used = 0, place = 0; /* any sample of this pixel so far with colour or alpha; the sample's place in it */
    for (int s = 0; s < b->nsamples; s++) {
        if (s % RESOLVE_AHEAD == 0 && b->nfrags > 0) {
            size_t longest = touch_fragment_lists(b, s, b->nsamples - s < RESOLVE_AHEAD ? b->nsamples - s : RESOLVE_AHEAD);
            /* out of memory here is met again, and handled, below */
            (void)COIL_ARRAY_RESERVE(b->sort_scratch, &b->sort_cap, longest, 0);
        }
        int h = b->head[s];
        coil_color c = rgb(0, 0, 0);
        float alpha = 0.0f;
        if (h >= 0) {
            int n = 0;
            for (int k = h; k >= 0; k = b->frags[k].next) {
                if (!(b->frags[k].z < b->zopaque[s])) continue;
                if ((size_t)n == b->sort_cap &&
                    COIL_ARRAY_RESERVE(b->sort_scratch, &b->sort_cap, (size_t)n + 1, 0) != COIL_OK)
                    break;
                b->sort_scratch[n++] = b->frags[k];
            }
            /* Lists hold the newest fragment first, and patches reach a
             * bucket nearest first: reversed, a list is nearly in depth
             * order, which is the insertion sort's best case. */
            for (int lo = 0, hi = n - 1; lo < hi; lo++, hi--) {
                coil_fragment t = b->sort_scratch[lo];
                b->sort_scratch[lo] = b->sort_scratch[hi];
                b->sort_scratch[hi] = t;
            }
            sort_by_depth(b->sort_scratch, n);
            /* Front to back: C += (1 - A) Ci, A += (1 - A) Oi, per channel
             * for colour; alpha follows the mean opacity. Once every
             * channel lets through less than the cutoff, the sample counts
             * as opaque: what lies behind cannot change it visibly (twenty
             * layers of curly hair stop after the first few). */
            coil_color trans = rgb(1, 1, 1);
            int opaque = 0;
            for (int k = 0; k < n && !opaque; k++) {
                const coil_fragment *f = &b->sort_scratch[k];
                c = rgb_add(c, rgb_mul(trans, f->c));
                trans = rgb(trans.r * (1.0f - f->o.r), trans.g * (1.0f - f->o.g), trans.b * (1.0f - f->o.b));
                opaque = coil_maxf(trans.r, coil_maxf(trans.g, trans.b)) < cutoff;
            }
            if (opaque) {
                trans = rgb(0, 0, 0); /* counted as opaque: alpha 1, as an opaque surface behind gives */
            } else if (b->zopaque[s] < INFINITY) {
                c = rgb_add(c, rgb_mul(trans, rgb(b->rr[s], b->rg[s], b->rb[s])));
                trans = rgb(0, 0, 0);
            }
            alpha = 1.0f - (trans.r + trans.g + trans.b) * (1.0f / 3.0f);
        } else if (b->zopaque[s] < INFINITY) {
            c = rgb(b->rr[s], b->rg[s], b->rb[s]);
            alpha = 1.0f;
        }
        b->rr[s] = c.r;
        b->rg[s] = c.g;
        b->rb[s] = c.b;
        b->ra[s] = alpha;
        /* Pixels whose samples are all empty: filtering skips neighbourhoods of them. */
        used |= (alpha != 0.0f) | (c.r != 0.0f) | (c.g != 0.0f) | (c.b != 0.0f);
        if (++place == b->spp) {
            b->pixel_used[s / b->spp] = (unsigned char)used;
            used = 0;
            place = 0;
        }
    }
}
