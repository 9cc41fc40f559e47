/* Filtered texture lookups. The footprint of a shading point is the
 * parallelogram its two derivative vectors span in (s, t); the mip level is
 * chosen so one texel is about as wide as the footprint (Williams 1983), and
 * the two levels around it are blended (trilinear). The anisotropic filter
 * takes the level from the footprint's narrow side instead and averages
 * probes along its long side (the "footprint assembly" of Schilling,
 * Knittel and Strasser 1996), which keeps a receding plane sharp without
 * aliasing. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "texture/texture.h"

#define MAX_ANISOTROPY 16

typedef struct lookup_plan {
    const coil_texture *tex;
    int first, nread, nout;     /* channels first..first+nread-1 are read, nout written */
    float fill;
    coil_texture_wrap swrap, twrap;
    float swidth, twidth;       /* width multipliers, times the finest level's size */
    float blur;                 /* in texels of the finest level */
    int anisotropic;
} lookup_plan;

void coil_texture_options_init(coil_texture_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->swrap = opt->twrap = COIL_WRAP_DEFAULT;
    opt->filter = COIL_TEXTURE_TRILINEAR;
    opt->channels = 1;
    opt->swidth = opt->twidth = 1.0f;
}

static float finite_or(float v, float fallback) { return isfinite(v) ? v : fallback; }

static void plan_lookup(lookup_plan *p, const coil_texture *tex, const coil_texture_options *opt, int nout)
{
    coil_texture_options defaults;
    if (!opt) {
        coil_texture_options_init(&defaults);
        opt = &defaults;
    }
    p->tex = tex;
    p->nout = nout;
    p->fill = opt->fill;
    p->first = opt->first_channel < 0 ? 0 : opt->first_channel;
    p->nread = 0;
    p->anisotropic = opt->filter == COIL_TEXTURE_ANISOTROPIC;
    if (!tex) return;
    p->nread = tex->channels - p->first;
    if (p->nread > nout) p->nread = nout;
    if (p->nread < 0) p->nread = 0;
    p->swrap = opt->swrap == COIL_WRAP_DEFAULT ? tex->swrap : opt->swrap;
    p->twrap = opt->twrap == COIL_WRAP_DEFAULT ? tex->twrap : opt->twrap;
    float w = (float)tex->levels[0].width, h = (float)tex->levels[0].height;
    p->swidth = fabsf(finite_or(opt->swidth, 1.0f)) * w;
    p->twidth = fabsf(finite_or(opt->twidth, 1.0f)) * h;
    float sblur = fabsf(finite_or(opt->sblur, 0.0f)) * w, tblur = fabsf(finite_or(opt->tblur, 0.0f)) * h;
    p->blur = sblur > tblur ? sblur : tblur;
}

/* floor(x) as an int, for |x| well inside the int range. */
static inline int ifloor(float x)
{
    int i = (int)x;
    return i - (x < (float)i);
}

/* Brings a coordinate into the range the axis code expects: [0, 1) when
 * periodic, [-1, 2] otherwise (beyond that every tap is outside anyway). */
static inline float reduce(float x, coil_texture_wrap wrap)
{
    if (wrap == COIL_WRAP_PERIODIC) {
        x -= floorf(x);
        return x < 1.0f ? x : 0.0f;    /* -tiny - floor(-tiny) rounds to 1 */
    }
    return x < -1.0f ? -1.0f : x > 2.0f ? 2.0f : x;
}

/* One axis of a bilinear lookup at reduced coordinate x (texel centres at
 * (i + 0.5) / size): the two texel indices and their weights. */
static inline void axis_taps(float x, int size, coil_texture_wrap wrap, int *i0, int *i1, float *w0, float *w1)
{
    float fx = x * (float)size - 0.5f;
    int i = ifloor(fx);
    float a = fx - (float)i;
    int j = i + 1;
    float v0 = 1.0f - a, v1 = a;
    if (wrap == COIL_WRAP_PERIODIC) {
        /* i in [-1, size - 1] */
        *i0 = i < 0 ? size - 1 : i;
        *i1 = j >= size ? 0 : j;
    } else {
        if (wrap == COIL_WRAP_BLACK) {
            v0 = (unsigned)i >= (unsigned)size ? 0.0f : v0;
            v1 = (unsigned)j >= (unsigned)size ? 0.0f : v1;
        }
        *i0 = i < 0 ? 0 : i >= size ? size - 1 : i;
        *i1 = j < 0 ? 0 : j >= size ? size - 1 : j;
    }
    /* Selects, not branches, so the loops over a chunk vectorise. */
    *w0 = v0;
    *w1 = v1;
}

/* acc += weight * bilinear(level l at reduced (s, t)) for the plan's channels. */
static inline void bilinear_add(const lookup_plan *p, int n, int l, float s, float t, float weight, float *acc)
{
    const coil_texture_level *L = &p->tex->levels[l];
    int x0, x1, y0, y1;
    float wx0, wx1, wy0, wy1;
    axis_taps(s, L->width, p->swrap, &x0, &x1, &wx0, &wx1);
    axis_taps(t, L->height, p->twrap, &y0, &y1, &wy0, &wy1);
    size_t c = (size_t)p->tex->channels, w = (size_t)L->width;
    const float *r0 = L->texels + (size_t)y0 * w * c + (size_t)p->first;
    const float *r1 = L->texels + (size_t)y1 * w * c + (size_t)p->first;
    const float *p00 = r0 + (size_t)x0 * c, *p01 = r0 + (size_t)x1 * c;
    const float *p10 = r1 + (size_t)x0 * c, *p11 = r1 + (size_t)x1 * c;
    float a = weight * wy0, b = weight * wy1;
    float w00 = a * wx0, w01 = a * wx1, w10 = b * wx0, w11 = b * wx1;
    for (int k = 0; k < n; k++) acc[k] += w00 * p00[k] + w01 * p01[k] + w10 * p10[k] + w11 * p11[k];
}

/* log2(x) for x >= 1 within 2e-5: the exponent, and the series
 * log2(m) = 2/ln2 (z + z^3/3 + z^5/5 + z^7/7), z = (m - 1)/(m + 1), for the
 * mantissa m in [1, 2) (z <= 1/3). Cheaper than a call to log2f in the
 * lookup loop; level blends need no more precision. */
static inline float log2_from_one(float x)
{
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    float e = (float)((int)(bits >> 23) - 127);
    bits = (bits & 0x7fffffu) | 0x3f800000u;
    float m;
    memcpy(&m, &bits, sizeof m);
    float z = (m - 1.0f) / (m + 1.0f), z2 = z * z;
    return e + 2.885390082f * z * (1.0f + z2 * (1.0f / 3.0f + z2 * (0.2f + z2 * (1.0f / 7.0f))));
}

/* Blends the two levels around the footprint's width: lod is log2 of it in
 * texels of the finest level. */
static inline void trilinear_add_lod(const lookup_plan *p, int n, float s, float t, float lod, float weight,
                                     float *acc)
{
    s = reduce(s, p->swrap);
    t = reduce(t, p->twrap);
    int last = p->tex->nlevels - 1;
    if (!(lod < (float)last)) {
        bilinear_add(p, n, last, s, t, weight, acc);
        return;
    }
    int l0 = (int)lod;
    float f = lod - (float)l0;
    bilinear_add(p, n, l0, s, t, weight * (1.0f - f), acc);
    if (f > 0.0f) bilinear_add(p, n, l0 + 1, s, t, weight * f, acc);
}

static inline void trilinear_add(const lookup_plan *p, int n, float s, float t, float width, float weight,
                                 float *acc)
{
    trilinear_add_lod(p, n, s, t, width > 1.0f && width < 1e30f ? log2_from_one(width) : width > 1.0f ? 100.0f : 0.0f,
                      weight, acc);
}

/* The anisotropic filter: the footprint's major axis (ms, mt) in texture
 * coordinates, its length and the parallelogram's height over it (its
 * minor width) in texels; up to MAX_ANISOTROPY trilinear probes along the
 * major axis at the minor width's level. */
static void anisotropic_add(const lookup_plan *p, int n, float s, float t, float au, float bu, float av, float bv,
                            float ms_u, float mt_u, float ms_v, float mt_v, float *acc)
{
    float lu2 = au * au + bu * bu, lv2 = av * av + bv * bv;
    int u_major = lu2 >= lv2;
    float major = sqrtf(u_major ? lu2 : lv2);
    float ms = u_major ? ms_u : ms_v, mt = u_major ? mt_u : mt_v;
    float area = fabsf(au * bv - bu * av);
    float minor = major > 0.0f ? area / major : 0.0f;
    if (minor < major / MAX_ANISOTROPY) minor = major / MAX_ANISOTROPY;
    major += p->blur;
    minor += p->blur;
    int probes = minor > 0.0f ? (int)ceilf(major / minor - 0.01f) : 1;
    if (probes < 1) probes = 1;
    if (probes > MAX_ANISOTROPY) probes = MAX_ANISOTROPY;
    float weight = 1.0f / (float)probes;
    for (int k = 0; k < probes; k++) {
        float o = ((float)k + 0.5f) / (float)probes - 0.5f;
        trilinear_add(p, n, s + o * ms, t + o * mt, minor, weight, acc);
    }
}

/* The anisotropic filter at one point. n: the channels read, p->nread,
 * passed as a constant where it is 1 or 3 so the channel loops unroll. */
static inline void lookup_one(const lookup_plan *p, int n, float s, float t, float dsu, float dtu, float dsv,
                              float dtv, float *out)
{
    float acc[COIL_TEXTURE_MAX_CHANNELS];
    for (int k = 0; k < n; k++) acc[k] = 0.0f;
    s = finite_or(s, 0.0f);
    t = finite_or(t, 0.0f);
    dsu = finite_or(dsu, 0.0f);
    dtu = finite_or(dtu, 0.0f);
    dsv = finite_or(dsv, 0.0f);
    dtv = finite_or(dtv, 0.0f);
    /* The footprint's axes in texels of the finest level. */
    float au = dsu * p->swidth, bu = dtu * p->twidth;
    float av = dsv * p->swidth, bv = dtv * p->twidth;
    anisotropic_add(p, n, s, t, au, bu, av, bv, dsu, dtu, dsv, dtv, acc);
    for (int k = 0; k < n; k++) out[k] = acc[k];
    for (int k = n; k < p->nout; k++) out[k] = p->fill;
}

/* ---- trilinear lookups a chunk at a time ------------------------------- */

#define CHUNK 64

/* lod[i]: the mip level lookup_one's trilinear filter picks for point i,
 * log2 of the footprint's longer axis (plus blur) in texels of the finest
 * level. Branch-free without blur, so the loop vectorises. */
static void chunk_lods(const lookup_plan *p, int n, const float *dsu, const float *dtu, const float *dsv,
                       const float *dtv, float *lod)
{
    const float sw = p->swidth, tw = p->twidth, blur = p->blur;
    for (int i = 0; i < n; i++) {
        float au = finite_or(dsu[i], 0.0f) * sw, bu = finite_or(dtu[i], 0.0f) * tw;
        float av = finite_or(dsv[i], 0.0f) * sw, bv = finite_or(dtv[i], 0.0f) * tw;
        float lu2 = au * au + bu * bu, lv2 = av * av + bv * bv;
        lod[i] = lu2 > lv2 ? lu2 : lv2;
    }
    if (blur > 0.0f) {
        for (int i = 0; i < n; i++) {
            float width = sqrtf(lod[i]) + blur;
            lod[i] = width > 1.0f && width < 1e30f ? log2_from_one(width) : width > 1.0f ? 100.0f : 0.0f;
        }
        return;
    }
    /* log2 of the width is half log2 of its square: no sqrt. */
    for (int i = 0; i < n; i++) {
        float w2 = lod[i], l = 0.5f * log2_from_one(w2);
        lod[i] = w2 > 1.0f && w2 < 1e30f ? l : w2 > 1.0f ? 100.0f : 0.0f;
    }
}

/* One chunk's bilinear taps, shared by every map of the same size looked up
 * at the same points: per point the level, whether the next one is blended
 * in, and four texels (index in the level, weight with the level's share)
 * in each of the two: taps 0-3 in the level, 4-7 in the next, each over
 * the chunk's points (structure of arrays, so the loops making them
 * vectorise). */
typedef struct chunk_taps {
    int level[CHUNK];
    unsigned char two[CHUNK];
    size_t idx[8][CHUNK];
    float w[8][CHUNK];
} chunk_taps;

/* axis_taps over points 0..n-1, each at its level's size. */
__attribute__((always_inline)) static inline void axis_taps_chunk(int n, const float *x, const int *size,
                                                                  coil_texture_wrap wrap, int *i0, int *i1,
                                                                  float *w0, float *w1)
{
    for (int k = 0; k < n; k++) {
        int a, b;
        float wa, wb;
        axis_taps(x[k], size[k], wrap, &a, &b, &wa, &wb);
        i0[k] = a;
        i1[k] = b;
        w0[k] = wa;
        w1[k] = wb;
    }
}

/* The taps of points 0..n-1 for lods from chunk_lods (the same as
 * trilinear_add_lod's). Inlined into both calls, so that the periodic one
 * has its wrap modes constant. */
__attribute__((always_inline)) static inline void chunk_taps_wrap(const lookup_plan *p, int n, const float *s,
                                                                  const float *t, const float *lod,
                                                                  coil_texture_wrap swrap, coil_texture_wrap twrap,
                                                                  chunk_taps *tp)
{
    const int last = p->tex->nlevels - 1;
    const coil_texture_level *levels = p->tex->levels;
    float si[CHUNK], ti[CHUNK], wl[2][CHUNK];
    int width[2][CHUNK], height[2][CHUNK];
    for (int i = 0; i < n; i++) {
        si[i] = reduce(finite_or(s[i], 0.0f), swrap);
        ti[i] = reduce(finite_or(t[i], 0.0f), twrap);
    }
    /* The level and its share: beyond the coarsest level all of it. */
    for (int i = 0; i < n; i++) {
        float l = lod[i];
        int below = l < (float)last, l0 = below ? (int)l : last;
        float f = below ? l - (float)l0 : 0.0f;
        tp->level[i] = l0;
        tp->two[i] = f > 0.0f;
        wl[0][i] = 1.0f * (1.0f - f);
        wl[1][i] = 1.0f * f;
    }
    for (int i = 0; i < n; i++) {
        int l0 = tp->level[i], l1 = l0 < last ? l0 + 1 : last;
        width[0][i] = levels[l0].width;
        height[0][i] = levels[l0].height;
        width[1][i] = levels[l1].width;
        height[1][i] = levels[l1].height;
    }
    for (int l = 0; l < 2; l++) {
        int x0[CHUNK], x1[CHUNK], y0[CHUNK], y1[CHUNK];
        float wx0[CHUNK], wx1[CHUNK], wy0[CHUNK], wy1[CHUNK];
        axis_taps_chunk(n, si, width[l], swrap, x0, x1, wx0, wx1);
        axis_taps_chunk(n, ti, height[l], twrap, y0, y1, wy0, wy1);
        size_t *idx = tp->idx[4 * l], *i1 = tp->idx[4 * l + 1], *i2 = tp->idx[4 * l + 2], *i3 = tp->idx[4 * l + 3];
        float *w0 = tp->w[4 * l], *w1 = tp->w[4 * l + 1], *w2 = tp->w[4 * l + 2], *w3 = tp->w[4 * l + 3];
        for (int i = 0; i < n; i++) {
            size_t r0 = (size_t)y0[i] * (size_t)width[l][i], r1 = (size_t)y1[i] * (size_t)width[l][i];
            idx[i] = r0 + (size_t)x0[i];
            i1[i] = r0 + (size_t)x1[i];
            i2[i] = r1 + (size_t)x0[i];
            i3[i] = r1 + (size_t)x1[i];
        }
        for (int i = 0; i < n; i++) {
            float a = wl[l][i] * wy0[i], b = wl[l][i] * wy1[i];
            w0[i] = a * wx0[i];
            w1[i] = a * wx1[i];
            w2[i] = b * wx0[i];
            w3[i] = b * wx1[i];
        }
    }
}

static const float no_derivatives[CHUNK];

static void chunk_taps_make(const lookup_plan *p, int n, const float *s, const float *t, const float *dsu,
                            const float *dtu, const float *dsv, const float *dtv, chunk_taps *tp)
{
    float lod[CHUNK];
    chunk_lods(p, n, dsu ? dsu : no_derivatives, dtu ? dtu : no_derivatives, dsv ? dsv : no_derivatives,
               dtv ? dtv : no_derivatives, lod);
    /* Tiled maps wrap periodically both ways: that case gets its own loop
     * with the wrap modes constant. */
    if (p->swrap == COIL_WRAP_PERIODIC && p->twrap == COIL_WRAP_PERIODIC)
        chunk_taps_wrap(p, n, s, t, lod, COIL_WRAP_PERIODIC, COIL_WRAP_PERIODIC, tp);
    else
        chunk_taps_wrap(p, n, s, t, lod, p->swrap, p->twrap, tp);
}

/* The plan's channels at the taps into out (nout per point). n: the
 * channels read, a constant where it is 1 or 3 so the loops unroll. */
static inline void chunk_gather_n(const lookup_plan *p, int nch, const chunk_taps *tp, int count, float *out)
{
    const size_t c = (size_t)p->tex->channels, nout = (size_t)p->nout;
    const coil_texture_level *levels = p->tex->levels;
    for (int i = 0; i < count; i++) {
        float *o = out + (size_t)i * nout;
        const float *T = levels[tp->level[i]].texels + p->first;
        const float *p00 = T + tp->idx[0][i] * c, *p01 = T + tp->idx[1][i] * c;
        const float *p10 = T + tp->idx[2][i] * c, *p11 = T + tp->idx[3][i] * c;
        float w0 = tp->w[0][i], w1 = tp->w[1][i], w2 = tp->w[2][i], w3 = tp->w[3][i];
        float acc[COIL_TEXTURE_MAX_CHANNELS];
        for (int k = 0; k < nch; k++) acc[k] = 0.0f + (w0 * p00[k] + w1 * p01[k] + w2 * p10[k] + w3 * p11[k]);
        if (tp->two[i]) {
            const float *U = levels[tp->level[i] + 1].texels + p->first;
            const float *q00 = U + tp->idx[4][i] * c, *q01 = U + tp->idx[5][i] * c;
            const float *q10 = U + tp->idx[6][i] * c, *q11 = U + tp->idx[7][i] * c;
            float v0 = tp->w[4][i], v1 = tp->w[5][i], v2 = tp->w[6][i], v3 = tp->w[7][i];
            for (int k = 0; k < nch; k++) acc[k] += v0 * q00[k] + v1 * q01[k] + v2 * q10[k] + v3 * q11[k];
        }
        for (int k = 0; k < nch; k++) o[k] = acc[k];
        for (int k = nch; k < p->nout; k++) o[k] = p->fill;
    }
}

static void chunk_gather(const lookup_plan *p, const chunk_taps *tp, int count, float *out)
{
    if (p->nread == 1) chunk_gather_n(p, 1, tp, count, out);
    else if (p->nread == 3) chunk_gather_n(p, 3, tp, count, out);
    else chunk_gather_n(p, p->nread, tp, count, out);
}

/* Whether two plans' taps are the same: the same level sizes, wrap modes and
 * filter widths (channels, fill and texels may differ). */
static int same_taps(const lookup_plan *a, const lookup_plan *b)
{
    if (a->swrap != b->swrap || a->twrap != b->twrap || a->swidth != b->swidth || a->twidth != b->twidth ||
        a->blur != b->blur || a->tex->nlevels != b->tex->nlevels)
        return 0;
    for (int l = 0; l < a->tex->nlevels; l++)
        if (a->tex->levels[l].width != b->tex->levels[l].width || a->tex->levels[l].height != b->tex->levels[l].height)
            return 0;
    return 1;
}

static void fill_out(const lookup_plan *p, int count, float *out)
{
    for (size_t i = 0; i < (size_t)(count > 0 ? count : 0) * (size_t)p->nout; i++) out[i] = p->fill;
}

static void lookup_plan_run(const lookup_plan *plan, int count, const float *s, const float *t, const float *dsu,
                            const float *dtu, const float *dsv, const float *dtv, float *out)
{
    /* A local copy: stores to out cannot change it, so its fields stay in
     * registers. */
    const lookup_plan local = *plan, *p = &local;
    size_t nout = (size_t)p->nout;
    if (!p->tex || !s || !t) {
        fill_out(p, count, out);
        return;
    }
    int has_u = dsu && dtu, has_v = dsv && dtv;
    if (!p->anisotropic) {
        chunk_taps tp;
        for (int first = 0; first < count; first += CHUNK) {
            int n = count - first < CHUNK ? count - first : CHUNK;
            chunk_taps_make(p, n, s + first, t + first, has_u ? dsu + first : NULL, has_u ? dtu + first : NULL,
                            has_v ? dsv + first : NULL, has_v ? dtv + first : NULL, &tp);
            chunk_gather(p, &tp, n, out + (size_t)first * nout);
        }
        return;
    }
#define LOOKUP_LOOP(N)                                                                                      \
    for (int i = 0; i < count; i++)                                                                         \
        lookup_one(p, N, s[i], t[i], has_u ? dsu[i] : 0.0f, has_u ? dtu[i] : 0.0f, has_v ? dsv[i] : 0.0f, \
                   has_v ? dtv[i] : 0.0f, out + (size_t)i * nout)
    if (p->nread == 1) LOOKUP_LOOP(1);
    else if (p->nread == 3) LOOKUP_LOOP(3);
    else LOOKUP_LOOP(p->nread);
#undef LOOKUP_LOOP
}

static int clamp_channels(int n)
{
    return n < 1 ? 1 : n > COIL_TEXTURE_MAX_CHANNELS ? COIL_TEXTURE_MAX_CHANNELS : n;
}

void coil_texture_lookup(const coil_texture *tex, const coil_texture_options *opt, int count, const float *s,
                         const float *t, const float *dsu, const float *dtu, const float *dsv, const float *dtv,
                         float *out)
{
    if (!out || count <= 0) return;
    lookup_plan p;
    plan_lookup(&p, tex, opt, clamp_channels(opt ? opt->channels : 1));
    lookup_plan_run(&p, count, s, t, dsu, dtu, dsv, dtv, out);
}

/* ---- grids ------------------------------------------------------------- */

#define GRID_CHUNK 64

/* The change of f to the next point along u (index +1) and along v (index
 * +nu); at the last column or row, from the previous one. */
static inline float grid_du(const float *f, int i, int col, int nu)
{
    if (nu < 2) return 0.0f;
    return col + 1 < nu ? f[i + 1] - f[i] : f[i] - f[i - 1];
}

static inline float grid_dv(const float *f, int i, int row, int nu, int nv)
{
    if (nv < 2) return 0.0f;
    return row + 1 < nv ? f[i + nu] - f[i] : f[i] - f[i - nu];
}

void coil_texture_grid_footprint(const coil_shading_grid *grid, const float *s, const float *t, int first,
                                 int n, float *dsu, float *dtu, float *dsv, float *dtv)
{
    int nu = grid->nu, nv = grid->nv;
    if (!(nu > 0 && nv > 0 && (long long)nu * nv >= grid->count)) {
        for (int k = 0; k < n; k++) dsu[k] = dtu[k] = dsv[k] = dtv[k] = 0.0f;
        return;
    }
    /* The column and row are stepped, not divided out per point. */
    int col = first % nu, row = first / nu;
    for (int k = 0; k < n; k++) {
        int i = first + k;
        dsu[k] = grid_du(s, i, col, nu);
        dtu[k] = grid_du(t, i, col, nu);
        dsv[k] = grid_dv(s, i, row, nu, nv);
        dtv[k] = grid_dv(t, i, row, nu, nv);
        if (++col == nu) {
            col = 0;
            row++;
        }
    }
}

/* Looks up every plan over the grid into outs[j]. Per chunk of points the
 * footprint is taken once, and the taps once for all plans that share them
 * (same level sizes, wrap modes and widths). */
static void grid_run_plans(const lookup_plan *plans, float *const *outs, int nplans, const coil_shading_grid *grid,
                           const float *s, const float *t)
{
    if (!grid || grid->count <= 0) return;
    if (!s) s = grid->s;
    if (!t) t = grid->t;
    if (!s || !t) {
        for (int j = 0; j < nplans; j++) fill_out(&plans[j], grid->count, outs[j]);
        return;
    }
    float dsu[CHUNK], dtu[CHUNK], dsv[CHUNK], dtv[CHUNK];
    chunk_taps tp;
    for (int first = 0; first < grid->count; first += CHUNK) {
        int n = grid->count - first < CHUNK ? grid->count - first : CHUNK;
        coil_texture_grid_footprint(grid, s, t, first, n, dsu, dtu, dsv, dtv);
        unsigned char done[COIL_TEXTURE_GRID_MAPS] = {0};
        for (int j = 0; j < nplans; j++) {
            const lookup_plan *p = &plans[j];
            if (done[j]) continue;
            if (!p->tex || p->anisotropic) {
                lookup_plan_run(p, n, s + first, t + first, dsu, dtu, dsv, dtv,
                                outs[j] + (size_t)first * (size_t)p->nout);
                continue;
            }
            chunk_taps_make(p, n, s + first, t + first, dsu, dtu, dsv, dtv, &tp);
            for (int k = j; k < nplans; k++) {
                const lookup_plan *q = &plans[k];
                if (done[k] || !q->tex || q->anisotropic || !same_taps(p, q)) continue;
                chunk_gather(q, &tp, n, outs[k] + (size_t)first * (size_t)q->nout);
                done[k] = 1;
            }
        }
    }
}

static void grid_run(const lookup_plan *p, const coil_shading_grid *grid, const float *s, const float *t,
                     float *out)
{
    grid_run_plans(p, &out, 1, grid, s, t);
}

void coil_texture_grid_maps(const coil_shading_grid *grid, const float *s, const float *t, int nmaps,
                            const coil_texture_map *maps)
{
    if (!maps) return;
    for (int first = 0; first < nmaps; first += COIL_TEXTURE_GRID_MAPS) {
        int n = nmaps - first < COIL_TEXTURE_GRID_MAPS ? nmaps - first : COIL_TEXTURE_GRID_MAPS, used = 0;
        lookup_plan plans[COIL_TEXTURE_GRID_MAPS];
        float *outs[COIL_TEXTURE_GRID_MAPS];
        for (int j = 0; j < n; j++) {
            const coil_texture_map *m = &maps[first + j];
            if (!m->out) continue;
            plan_lookup(&plans[used], m->tex, m->opt, clamp_channels(m->opt ? m->opt->channels : 1));
            outs[used++] = m->out;
        }
        grid_run_plans(plans, outs, used, grid, s, t);
    }
}

void coil_texture_grid(const coil_texture *tex, const coil_texture_options *opt, const coil_shading_grid *grid,
                       const float *s, const float *t, float *out)
{
    if (!out) return;
    lookup_plan p;
    plan_lookup(&p, tex, opt, clamp_channels(opt ? opt->channels : 1));
    grid_run(&p, grid, s, t, out);
}

void coil_texture_color(const coil_texture *tex, const coil_texture_options *opt, const coil_shading_grid *grid,
                        const float *s, const float *t, coil_color *out)
{
    if (!out) return;
    lookup_plan p;
    plan_lookup(&p, tex, opt, 3);
    /* coil_color is three floats, so the colours are the interleaved
     * 3-channel results. */
    _Static_assert(sizeof(coil_color) == 3 * sizeof(float), "coil_color is three floats");
    grid_run(&p, grid, s, t, (float *)out);
}

void coil_texture_float(const coil_texture *tex, const coil_texture_options *opt, const coil_shading_grid *grid,
                        const float *s, const float *t, float *out)
{
    if (!out) return;
    lookup_plan p;
    plan_lookup(&p, tex, opt, 1);
    grid_run(&p, grid, s, t, out);
}
