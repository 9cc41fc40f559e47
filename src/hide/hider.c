#include "hide/hider.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/random.h"
#include "util/array.h"
#include "util/mem.h"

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
    size_t n;
    if (!coil_mul_size((size_t)max_w * (size_t)max_h, (size_t)b->spp, &n) || n > (size_t)1 << 30) return 0;
    b->capacity = (int)n;
    b->sx = coil_alloc(n, sizeof(float));
    b->sy = coil_alloc(n, sizeof(float));
    b->zopaque = coil_alloc(n, sizeof(float));
    b->copaque = coil_alloc(n, sizeof(coil_color));
    b->head = coil_alloc(n, sizeof(int));
    b->rr = coil_alloc(n, sizeof(float));
    b->rg = coil_alloc(n, sizeof(float));
    b->rb = coil_alloc(n, sizeof(float));
    b->ra = coil_alloc(n, sizeof(float));
    b->pixel_used = coil_alloc((size_t)max_w * (size_t)max_h, 1);
    b->frags_cap = 1024;
    b->frags = coil_alloc(b->frags_cap, sizeof(coil_fragment));
    b->sort_cap = 64;
    b->sort_scratch = coil_alloc(b->sort_cap, sizeof(coil_fragment));
    if (!b->sx || !b->sy || !b->zopaque || !b->copaque || !b->head || !b->rr || !b->rg || !b->rb || !b->ra || !b->pixel_used || !b->frags ||
        !b->sort_scratch) {
        coil_samples_free(b);
        return 0;
    }
    return 1;
}

int coil_samples_depth_mode(coil_sample_buffer *b, float opaque_threshold, int keep_transparent, int midpoint)
{
    b->opaque_threshold = opaque_threshold;
    b->keep_transparent = keep_transparent;
    if (midpoint && !b->zsecond) {
        b->zsecond = coil_alloc((size_t)b->capacity, sizeof(float));
        if (!b->zsecond) return 0;
    }
    return 1;
}

void coil_samples_free(coil_sample_buffer *b)
{
    free(b->zsecond);
    free(b->fwx);
    free(b->pixel_used);
    free(b->fwy);
    free(b->sx); free(b->sy); free(b->zopaque); free(b->copaque); free(b->head);
    free(b->rr); free(b->rg); free(b->rb); free(b->ra); free(b->frags); free(b->sort_scratch);
    memset(b, 0, sizeof *b);
}

void coil_samples_begin(coil_sample_buffer *b, int px0, int py0, int pw, int ph)
{
    b->px0 = px0;
    b->py0 = py0;
    b->pw = pw;
    b->ph = ph;
    b->nsamples = pw * ph * b->spp;
    b->nfrags = 0;
    b->hits = 0;
    int s = 0;
    for (int y = py0; y < py0 + ph; y++)
        for (int x = px0; x < px0 + pw; x++) {
            uint64_t key = pixel_key(b->seed, x, y);
            for (int k = 0; k < b->spp; k++, s++) {
                jittered(key, x, y, b->xs, b->ys, k, &b->sx[s], &b->sy[s]);
                b->zopaque[s] = INFINITY;
                b->head[s] = -1;
                if (b->zsecond) b->zsecond[s] = INFINITY;
            }
        }
}

/* A triangle in raster space, set up for point tests with edge functions. */
typedef struct raster_triangle {
    float ax, ay, bx, by, cx, cy;
    float inv_area;
    int va, vb, vc;         /* grid vertex indices */
} raster_triangle;

static int setup_triangle(raster_triangle *t, const coil_grid *g, int a, int b, int c)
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
    t->ax = ax; t->ay = ay; t->bx = bx; t->by = by; t->cx = cx; t->cy = cy;
    t->inv_area = 1.0f / area;
    t->va = a; t->vb = b; t->vc = c;
    return 1;
}

/* Edge p->q at s. A point exactly on an edge belongs to one side only: the
 * rule picks the edge by its direction, and the neighbour sharing the edge
 * sees it reversed, so shared edges are never counted twice. */
static inline int edge_inside(float px, float py, float qx, float qy, float sx, float sy, float *e)
{
    float dx = qx - px, dy = qy - py;
    *e = dx * (sy - py) - dy * (sx - px);
    if (*e > 0.0f) return 1;
    if (*e < 0.0f) return 0;
    return dy > 0.0f || (dy == 0.0f && dx > 0.0f);
}

static inline int triangle_weights(const raster_triangle *t, float sx, float sy, float w[3])
{
    float eab, ebc, eca;
    if (!edge_inside(t->ax, t->ay, t->bx, t->by, sx, sy, &eab)) return 0;
    if (!edge_inside(t->bx, t->by, t->cx, t->cy, sx, sy, &ebc)) return 0;
    if (!edge_inside(t->cx, t->cy, t->ax, t->ay, sx, sy, &eca)) return 0;
    w[0] = ebc * t->inv_area; /* weight of a */
    w[1] = eca * t->inv_area; /* weight of b */
    w[2] = eab * t->inv_area; /* weight of c */
    return 1;
}

static int grow_fragments(coil_sample_buffer *b)
{
    if (b->nfrags == INT_MAX) return 0;
    return COIL_ARRAY_RESERVE(b->frags, &b->frags_cap, (size_t)b->nfrags + 1, 0) == COIL_OK;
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
        b->copaque[s] = c;
        b->hits++;
        return;
    }
    if (!b->keep_transparent || !(z < b->zopaque[s])) return;
    if ((size_t)b->nfrags == b->frags_cap && !grow_fragments(b)) return; /* out of memory: drop the fragment */
    coil_fragment *f = &b->frags[b->nfrags];
    f->z = z;
    f->c = c;
    f->o = o;
    f->next = b->head[s];
    b->head[s] = b->nfrags++;
    b->hits++;
}

void coil_samples_store(coil_sample_buffer *b, int s, float z, coil_color c, coil_color o)
{
    store_sample(b, s, z, c, o);
}

/* Samples one micropolygon: the quad a, b, c, d (grid order) as the two
 * triangles (a, b, d) and (a, d, c) sharing the diagonal. Each sample in the
 * quad's bound is tested once: first against the quad's nearest depth, then
 * the triangles. */
static void sample_quad(coil_sample_buffer *b, const coil_grid *g, int a, int bb, int c, int d, int smooth)
{
    raster_triangle tri[2];
    int n = 0;
    if (setup_triangle(&tri[n], g, a, bb, d)) n++;
    if (setup_triangle(&tri[n], g, a, d, c)) n++;
    if (n == 0) return;
    const float *rx = g->rx, *ry = g->ry, *rz = g->rz;
    float minx = coil_minf(coil_minf(rx[a], rx[bb]), coil_minf(rx[c], rx[d]));
    float maxx = coil_maxf(coil_maxf(rx[a], rx[bb]), coil_maxf(rx[c], rx[d]));
    float miny = coil_minf(coil_minf(ry[a], ry[bb]), coil_minf(ry[c], ry[d]));
    float maxy = coil_maxf(coil_maxf(ry[a], ry[bb]), coil_maxf(ry[c], ry[d]));
    float zmin = coil_minf(coil_minf(rz[a], rz[bb]), coil_minf(rz[c], rz[d]));
    /* Sample (i, j) of pixel (x, y) lies in the stratum [x + i/xs, x +
     * (i+1)/xs) x [y + j/ys, ...): only strata the bound touches are
     * visited, in global stratum coordinates X = x*xs + i, Y = y*ys + j. */
    const int xs = b->xs, ys = b->ys;
    /* clamped to the buffer in floating point first: huge coordinates
     * would overflow an int */
    float lox = (float)(b->px0 * xs), hix = (float)((b->px0 + b->pw) * xs - 1);
    float loy = (float)(b->py0 * ys), hiy = (float)((b->py0 + b->ph) * ys - 1);
    int X0 = (int)coil_maxf(lox, coil_minf(hix + 1.0f, floorf(minx * (float)xs)));
    int X1 = (int)coil_minf(hix, coil_maxf(lox - 1.0f, floorf(maxx * (float)xs)));
    int Y0 = (int)coil_maxf(loy, coil_minf(hiy + 1.0f, floorf(miny * (float)ys)));
    int Y1 = (int)coil_minf(hiy, coil_maxf(loy - 1.0f, floorf(maxy * (float)ys)));
    const float *zlimit = b->zsecond ? b->zsecond : b->zopaque;
    const coil_color *ci = g->Ci, *oi = g->Oi;
    for (int Y = Y0; Y <= Y1; Y++) {
        int py = Y / ys, j = Y - py * ys;
        int row = (py - b->py0) * b->pw;
        int px = X0 / xs, i = X0 - px * xs;
        for (int X = X0; X <= X1; X++) {
            int s = (row + px - b->px0) * b->spp + j * xs + i;
            if (++i == xs) {
                i = 0;
                px++;
            }
            float sx = b->sx[s], sy = b->sy[s];
            if (sx < minx || sx > maxx || sy < miny || sy > maxy || !(zmin < zlimit[s])) continue;
            float w[3];
            const raster_triangle *t = &tri[0];
            if (!triangle_weights(t, sx, sy, w)) {
                if (n < 2 || !triangle_weights(&tri[1], sx, sy, w)) continue;
                t = &tri[1];
            }
            float z = w[0] * rz[t->va] + w[1] * rz[t->vb] + w[2] * rz[t->vc];
            if (z < b->near_clip || z > b->far_clip || !(z < zlimit[s])) continue;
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
    }
}

uint64_t coil_samples_add_grid(coil_sample_buffer *b, const coil_grid *g, int smooth, int cull_back)
{
    const float rx0 = (float)b->px0, ry0 = (float)b->py0;
    const float rx1 = (float)(b->px0 + b->pw), ry1 = (float)(b->py0 + b->ph);
    const int row = g->nu + 1;
    uint64_t reached = 0;
    for (int j = 0; j < g->nv; j++)
        for (int i = 0; i < g->nu; i++) {
            int a = j * row + i, bb = a + 1, c = a + row, d = c + 1;
            float minx = coil_minf(coil_minf(g->rx[a], g->rx[bb]), coil_minf(g->rx[c], g->rx[d]));
            float maxx = coil_maxf(coil_maxf(g->rx[a], g->rx[bb]), coil_maxf(g->rx[c], g->rx[d]));
            float miny = coil_minf(coil_minf(g->ry[a], g->ry[bb]), coil_minf(g->ry[c], g->ry[d]));
            float maxy = coil_maxf(coil_maxf(g->ry[a], g->ry[bb]), coil_maxf(g->ry[c], g->ry[d]));
            if (maxx < rx0 || minx >= rx1 || maxy < ry0 || miny >= ry1) continue;
            if (!(minx <= maxx && miny <= maxy)) continue; /* NaN corners */
            if (cull_back && v3_dot(g->Ng[a], g->I[a]) > 0.0f) continue;
            reached++;
            sample_quad(b, g, a, bb, c, d, smooth);
        }
    return reached;
}

static void sort_by_depth(coil_fragment *f, int n)
{
    for (int i = 1; i < n; i++) {
        coil_fragment x = f[i];
        int j = i - 1;
        while (j >= 0 && f[j].z > x.z) {
            f[j + 1] = f[j];
            j--;
        }
        f[j + 1] = x;
    }
}

void coil_samples_resolve(coil_sample_buffer *b)
{
    for (int s = 0; s < b->nsamples; s++) {
        int h = b->head[s];
        coil_color c = rgb(0, 0, 0);
        float alpha = 0.0f;
        if (h >= 0) {
            int n = 0;
            for (int k = h; k >= 0; k = b->frags[k].next) {
                if (!(b->frags[k].z < b->zopaque[s])) continue;
                if (COIL_ARRAY_RESERVE(b->sort_scratch, &b->sort_cap, (size_t)n + 1, 0) != COIL_OK) break;
                b->sort_scratch[n++] = b->frags[k];
            }
            sort_by_depth(b->sort_scratch, n);
            /* Front to back: C += (1 - A) Ci, A += (1 - A) Oi, per channel
             * for colour; alpha follows the mean opacity. */
            coil_color trans = rgb(1, 1, 1);
            for (int k = 0; k < n; k++) {
                const coil_fragment *f = &b->sort_scratch[k];
                c = rgb_add(c, rgb_mul(trans, f->c));
                trans = rgb(trans.r * (1.0f - f->o.r), trans.g * (1.0f - f->o.g), trans.b * (1.0f - f->o.b));
            }
            if (b->zopaque[s] < INFINITY) {
                c = rgb_add(c, rgb_mul(trans, b->copaque[s]));
                trans = rgb(0, 0, 0);
            }
            alpha = 1.0f - (trans.r + trans.g + trans.b) * (1.0f / 3.0f);
        } else if (b->zopaque[s] < INFINITY) {
            c = b->copaque[s];
            alpha = 1.0f;
        }
        b->rr[s] = c.r;
        b->rg[s] = c.g;
        b->rb[s] = c.b;
        b->ra[s] = alpha;
    }
    /* Pixels whose samples are all empty: filtering skips neighbourhoods of them. */
    for (int p = 0; p < b->pw * b->ph; p++) {
        int any = 0;
        for (int s = p * b->spp; s < (p + 1) * b->spp; s++)
            any |= (b->ra[s] != 0.0f) | (b->rr[s] != 0.0f) | (b->rg[s] != 0.0f) | (b->rb[s] != 0.0f);
        b->pixel_used[p] = (unsigned char)any;
    }
}

/* Nearest opaque depth of a pixel's own samples (Woo's midpoint for
 * zfiles made with depthfilter "midpoint"). */
static float pixel_depth(const coil_sample_buffer *b, int x, int y)
{
    float zmin = INFINITY;
    int s0 = ((y - b->py0) * b->pw + (x - b->px0)) * b->spp;
    for (int s = s0; s < s0 + b->spp; s++) {
        float zs = b->zopaque[s];
        if (b->zsecond && zs < INFINITY && b->zsecond[s] < INFINITY) zs = 0.5f * (zs + b->zsecond[s]);
        zmin = coil_minf(zmin, zs);
    }
    return zmin;
}

/* Separable filters: each sample's 1-D weights towards the 2r+1 pixel
 * columns and rows around its own pixel, worked out once, so gathering is
 * multiply-adds. Returns 0 if out of memory (then the 2-D path is used). */
static int separable_weights(coil_sample_buffer *b, const coil_filter_table *f)
{
    const int kx = 2 * f->radius_x + 1, ky = 2 * f->radius_y + 1;
    size_t need = (size_t)b->nsamples * (size_t)(kx > ky ? kx : ky);
    if (COIL_ARRAY_RESERVE(b->fwx, &b->fwx_cap, need, 0) != COIL_OK ||
        COIL_ARRAY_RESERVE(b->fwy, &b->fwy_cap, need, 0) != COIL_OK)
        return 0;
    int s = 0;
    for (int py = b->py0; py < b->py0 + b->ph; py++)
        for (int px = b->px0; px < b->px0 + b->pw; px++)
            for (int k = 0; k < b->spp; k++, s++) {
                /* entry i: the target pixel x = px + i - r, seeing the sample at sx - (x + 0.5) */
                /* planar: all samples' weights for one offset lie together */
                for (int i = 0; i < kx; i++)
                    b->fwx[(size_t)i * (size_t)b->nsamples + (size_t)s] =
                        coil_filter_table_x(f, b->sx[s] - ((float)(px + i - f->radius_x) + 0.5f));
                for (int j = 0; j < ky; j++)
                    b->fwy[(size_t)j * (size_t)b->nsamples + (size_t)s] =
                        coil_filter_table_y(f, b->sy[s] - ((float)(py + j - f->radius_y) + 0.5f));
            }
    return 1;
}

/* Accumulated filter sums of one output pixel. */
typedef struct filter_sum {
    float r, g, b, a, w;
} filter_sum;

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
    const int rx = filter->radius_x, ry = filter->radius_y, spp = b->spp;
    const size_t ns = (size_t)b->nsamples;
    int separable = filter->separable && separable_weights(b, filter);
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++) {
            float cx = (float)x + 0.5f, cy = (float)y + 0.5f;
            filter_sum f = {0, 0, 0, 0, 0};
            /* Nothing but empty samples around: the pixel is empty, whatever the weights. */
            int used = 0;
            for (int py = y - ry; py <= y + ry && !used; py++)
                for (int px = x - rx; px <= x + rx; px++) used |= b->pixel_used[(py - b->py0) * b->pw + (px - b->px0)];
            if (!used) {
                store_pixel(&f, &rgba[((size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)) * 4]);
                if (z) z[(size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)] = pixel_depth(b, x, y);
                continue;
            }
            for (int py = y - ry; py <= y + ry; py++)
                for (int px = x - rx; px <= x + rx; px++) {
                    int s0 = ((py - b->py0) * b->pw + (px - b->px0)) * spp;
                    const float *cr = b->rr + s0, *cg = b->rg + s0, *cb = b->rb + s0, *ca = b->ra + s0;
                    if (separable) {
                        /* this pixel's entry in the samples' weights */
                        const float *wx = b->fwx + (size_t)(x - px + rx) * ns + (size_t)s0;
                        const float *wy = b->fwy + (size_t)(y - py + ry) * ns + (size_t)s0;
                        /* four lanes of partial sums, so the compiler can
                         * use vector registers without reassociating */
                        float lr[4] = {0}, lg[4] = {0}, lb[4] = {0}, la[4] = {0}, lw[4] = {0};
                        int k = 0;
                        for (; k + 4 <= spp; k += 4)
                            for (int l = 0; l < 4; l++) {
                                float wt = wx[k + l] * wy[k + l];
                                lr[l] += wt * cr[k + l];
                                lg[l] += wt * cg[k + l];
                                lb[l] += wt * cb[k + l];
                                la[l] += wt * ca[k + l];
                                lw[l] += wt;
                            }
                        for (; k < spp; k++) {
                            float wt = wx[k] * wy[k];
                            lr[0] += wt * cr[k];
                            lg[0] += wt * cg[k];
                            lb[0] += wt * cb[k];
                            la[0] += wt * ca[k];
                            lw[0] += wt;
                        }
                        for (int l = 0; l < 4; l++) {
                            f.r += lr[l];
                            f.g += lg[l];
                            f.b += lb[l];
                            f.a += la[l];
                            f.w += lw[l];
                        }
                    } else {
                        for (int k = 0; k < spp; k++) {
                            float wt = coil_filter_table_lookup(filter, b->sx[s0 + k] - cx, b->sy[s0 + k] - cy);
                            f.r += wt * cr[k];
                            f.g += wt * cg[k];
                            f.b += wt * cb[k];
                            f.a += wt * ca[k];
                            f.w += wt;
                        }
                    }
                }
            store_pixel(&f, &rgba[((size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)) * 4]);
            if (z) z[(size_t)(y - y0) * (size_t)stride + (size_t)(x - x0)] = pixel_depth(b, x, y);
        }
}
