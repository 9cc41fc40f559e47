/* LeBlanc pixel blending: see blend.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hide/blend.h"
#include "util/mem.h"
#include "util/vecmath.h"

int coil_blend_init(coil_blend_buffer *b, int max_w, int max_h, coil_blend_order order, size_t max_bytes)
{
    memset(b, 0, sizeof *b);
    b->max_w = max_w;
    b->max_h = max_h;
    b->order = order;
    /* the fragments and their sorted copy */
    b->max_frags = max_bytes / (2 * sizeof(coil_blend_fragment));
    size_t n = (size_t)max_w * (size_t)max_h;
    b->pixel_start = coil_alloc(n + 1, sizeof *b->pixel_start);
    b->zmin = coil_alloc((size_t)(max_w + 2) * (size_t)(max_h + 2), sizeof *b->zmin);
    b->acc_cover = coil_calloc(n, sizeof *b->acc_cover);
    b->acc_z = coil_calloc(n, sizeof *b->acc_z);
    b->acc_x = coil_calloc(n, sizeof *b->acc_x);
    b->acc_y = coil_calloc(n, sizeof *b->acc_y);
    b->acc_c = coil_calloc(n, sizeof *b->acc_c);
    b->acc_o = coil_calloc(n, sizeof *b->acc_o);
    b->touched = coil_alloc(n, sizeof *b->touched);
    return b->pixel_start && b->zmin && b->acc_cover && b->acc_z && b->acc_x && b->acc_y && b->acc_c && b->acc_o && b->touched;
}

void coil_blend_free(coil_blend_buffer *b)
{
    free(b->frags);
    free(b->sorted);
    free(b->pixel_start);
    free(b->zmin);
    free(b->acc_cover);
    free(b->acc_z);
    free(b->acc_x);
    free(b->acc_y);
    free(b->acc_c);
    free(b->acc_o);
    free(b->touched);
    memset(b, 0, sizeof *b);
}

void coil_blend_begin(coil_blend_buffer *b, int x0, int y0, int w, int h)
{
    b->x0 = x0;
    b->y0 = y0;
    b->w = w;
    b->h = h;
    b->nfrags = 0;
    b->seq = 0;
    b->ntouched = 0;
}

/* ---- exact coverage ----------------------------------------------------- */

typedef struct point {
    double x, y;
} point;

/* One Sutherland-Hodgman step: keeps the side of the line `axis` (0: x,
 * 1: y) = bound where sign * (coordinate - bound) >= 0. */
static int clip_side(const point *in, int n, point *out, int axis, double bound, double sign)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        point a = in[i], c = in[(i + 1) % n];
        double da = sign * ((axis ? a.y : a.x) - bound), dc = sign * ((axis ? c.y : c.x) - bound);
        if (da >= 0.0) out[m++] = a;
        if ((da >= 0.0) != (dc >= 0.0)) {
            double t = da / (da - dc);
            out[m++] = (point){a.x + (c.x - a.x) * t, a.y + (c.y - a.y) * t};
        }
    }
    return m;
}

double coil_blend_pixel_coverage(const float *x, const float *y, int n, int px, int py, double *cx, double *cy)
{
    /* Pixel-local coordinates keep the clipping exact far from the origin. */
    point buf[2][16];
    point *poly = buf[0], *tmp = buf[1];
    double lox = INFINITY, hix = -INFINITY, loy = INFINITY, hiy = -INFINITY;
    for (int i = 0; i < n; i++) {
        poly[i] = (point){(double)x[i] - px, (double)y[i] - py};
        lox = poly[i].x < lox ? poly[i].x : lox;
        hix = poly[i].x > hix ? poly[i].x : hix;
        loy = poly[i].y < loy ? poly[i].y : loy;
        hiy = poly[i].y > hiy ? poly[i].y : hiy;
    }
    /* Clip only against the sides the polygon crosses (a thin hair's quad
     * mostly crosses one or two). */
    int m = n;
    const struct {
        int axis, crossed;
        double bound, sign;
    } sides[4] = {{0, lox < 0.0, 0.0, 1.0}, {0, hix > 1.0, 1.0, -1.0}, {1, loy < 0.0, 0.0, 1.0}, {1, hiy > 1.0, 1.0, -1.0}};
    for (int k = 0; k < 4 && m > 0; k++) {
        if (!sides[k].crossed) continue;
        m = clip_side(poly, m, tmp, sides[k].axis, sides[k].bound, sides[k].sign);
        point *t = poly;
        poly = tmp;
        tmp = t;
    }
    double area2 = 0.0, sx = 0.0, sy = 0.0;
    for (int i = 0; i < m; i++) {
        point a = poly[i], c = poly[(i + 1) % m];
        double cross = a.x * c.y - c.x * a.y;
        area2 += cross;
        sx += (a.x + c.x) * cross;
        sy += (a.y + c.y) * cross;
    }
    if (area2 == 0.0) {
        *cx = px + 0.5;
        *cy = py + 0.5;
        return 0.0;
    }
    *cx = px + sx / (3.0 * area2);
    *cy = py + sy / (3.0 * area2);
    return fabs(0.5 * area2);
}

/* ---- drawing segments -------------------------------------------------- */

/* The curve segment a grid row quad belongs to (by its middle). v is the
 * centre line's, once a row (blend.h). */
static int quad_segment(const coil_grid *g, int j, int segments)
{
    float v = 0.5f * (g->v[j] + g->v[j + 1]);
    int k = (int)floorf(v * (float)segments);
    return k < 0 ? 0 : k >= segments ? segments - 1 : k;
}

static float row_depth(const coil_grid *g, int j)
{
    return 0.5f * (g->rz[2 * j] + g->rz[2 * j + 1]);
}

/* Adds ribbon quad j (rows j and j+1) to the segment's per-pixel sums. */
static void draw_quad(coil_blend_buffer *b, const coil_grid *g, int j, int smooth, float near_clip, float far_clip)
{
    const int idx[4] = {2 * j, 2 * j + 1, 2 * j + 3, 2 * j + 2};
    float x[4], y[4];
    float minx = INFINITY, maxx = -INFINITY, miny = INFINITY, maxy = -INFINITY;
    for (int i = 0; i < 4; i++) {
        float z = g->rz[idx[i]];
        if (!(z >= near_clip && z <= far_clip)) return;
        x[i] = g->rx[idx[i]];
        y[i] = g->ry[idx[i]];
        if (!isfinite(x[i]) || !isfinite(y[i])) return;
        minx = x[i] < minx ? x[i] : minx;
        maxx = x[i] > maxx ? x[i] : maxx;
        miny = y[i] < miny ? y[i] : miny;
        maxy = y[i] > maxy ? y[i] : maxy;
    }
    if (maxx <= (float)b->x0 || minx >= (float)(b->x0 + b->w) || maxy <= (float)b->y0 ||
        miny >= (float)(b->y0 + b->h))
        return;
    b->quads++;
    int ix0 = (int)floorf(coil_maxf(minx, (float)b->x0)), iy0 = (int)floorf(coil_maxf(miny, (float)b->y0));
    int ix1 = (int)ceilf(coil_minf(maxx, (float)(b->x0 + b->w))) - 1;
    int iy1 = (int)ceilf(coil_minf(maxy, (float)(b->y0 + b->h))) - 1;
    /* The quad's centre line, to place a covered part along the ribbon. */
    double m0x = 0.5 * (x[0] + x[1]), m0y = 0.5 * (y[0] + y[1]);
    double ax = 0.5 * (x[2] + x[3]) - m0x, ay = 0.5 * (y[2] + y[3]) - m0y;
    double len2 = ax * ax + ay * ay;
    float z0 = row_depth(g, j), z1 = row_depth(g, j + 1);
    coil_color c0 = g->Ci[2 * j], c1 = g->Ci[2 * j + 2], o0 = g->Oi[2 * j], o1 = g->Oi[2 * j + 2];
    for (int py = iy0; py <= iy1; py++)
        for (int px = ix0; px <= ix1; px++) {
            double cx, cy;
            double area = coil_blend_pixel_coverage(x, y, 4, px, py, &cx, &cy);
            if (!(area > 0.0)) continue;
            float t = len2 > 0.0 ? (float)(((cx - m0x) * ax + (cy - m0y) * ay) / len2) : 0.5f;
            t = t < 0.0f ? 0.0f : t > 1.0f ? 1.0f : t;
            float a = (float)area;
            float ts = smooth ? t : 0.0f;
            coil_color c = rgb_add(rgb_scale(c0, 1.0f - ts), rgb_scale(c1, ts));
            coil_color o = rgb_add(rgb_scale(o0, 1.0f - ts), rgb_scale(o1, ts));
            int p = (py - b->y0) * b->w + (px - b->x0);
            if (b->acc_cover[p] == 0.0f) b->touched[b->ntouched++] = p;
            b->acc_cover[p] += a;
            b->acc_z[p] += a * (z0 + (z1 - z0) * t);
            b->acc_x[p] += a * (float)cx;
            b->acc_y[p] += a * (float)cy;
            b->acc_c[p] = rgb_add(b->acc_c[p], rgb_scale(c, a));
            b->acc_o[p] = rgb_add(b->acc_o[p], rgb_scale(o, a));
        }
}

/* Turns the segment's per-pixel sums into fragments (and clears them). */
static int emit_segment(coil_blend_buffer *b, float segment_key)
{
    int ok = 1;
    for (int i = 0; i < b->ntouched; i++) {
        int p = b->touched[i];
        float a = b->acc_cover[p];
        if (ok && b->nfrags == b->cap) {
            size_t cap = b->cap ? b->cap * 2 : 1024;
            if (cap > b->max_frags) cap = b->max_frags;
            coil_blend_fragment *f = cap > b->cap ? coil_realloc(b->frags, cap, sizeof *f) : NULL;
            if (f) b->frags = f;
            coil_blend_fragment *g = f ? coil_realloc(b->sorted, cap, sizeof *g) : NULL;
            if (g) b->sorted = g;
            if (!f || !g) ok = 0;
            else b->cap = cap;
        }
        if (ok) {
            float inv = 1.0f / a;
            coil_blend_fragment *f = &b->frags[b->nfrags++];
            f->z = b->acc_z[p] * inv;
            f->cx = b->acc_x[p] * inv;
            f->cy = b->acc_y[p] * inv;
            f->key = b->order == COIL_BLEND_ORDER_PIXEL ? f->z : segment_key;
            /* Quads of one ribbon do not overlap, so their areas add; a
             * ribbon folded on itself at a sharp bend is capped. */
            f->cover = coil_minf(a, 1.0f);
            f->c = rgb_scale(b->acc_c[p], inv);
            f->o = rgb_scale(b->acc_o[p], inv);
            f->pixel = p;
            f->seq = b->seq++;
        }
        b->acc_cover[p] = 0.0f;
        b->acc_z[p] = b->acc_x[p] = b->acc_y[p] = 0.0f;
        b->acc_c[p] = b->acc_o[p] = rgb(0.0f, 0.0f, 0.0f);
    }
    b->ntouched = 0;
    return ok;
}

int coil_blend_add_grid(coil_blend_buffer *b, const coil_grid *g, int segments, int smooth, float near_clip,
                        float far_clip)
{
    if (segments < 1) segments = 1;
    for (int j = 0; j < g->nv;) {
        int k = quad_segment(g, j, segments), j1 = j;
        float zsum = row_depth(g, j);
        while (j1 < g->nv && quad_segment(g, j1, segments) == k) {
            draw_quad(b, g, j1, smooth, near_clip, far_clip);
            j1++;
            zsum += row_depth(g, j1);
        }
        /* LeBlanc's order: a segment's depth is the mean over its rows. */
        if (!emit_segment(b, zsum / (float)(j1 - j + 1))) return 0;
        j = j1;
    }
    return 1;
}

/* ---- blending ----------------------------------------------------------- */

/* Sorts the fragments into `sorted` pixel by pixel (counting sort, which
 * keeps creation order), each pixel's back to front: larger keys first,
 * equal keys in creation order (insertion sort: a pixel holds few). */
static void sort_fragments(coil_blend_buffer *b)
{
    int npix = b->w * b->h;
    memset(b->pixel_start, 0, ((size_t)npix + 1) * sizeof *b->pixel_start);
    for (size_t i = 0; i < b->nfrags; i++) b->pixel_start[b->frags[i].pixel + 1]++;
    for (int p = 0; p < npix; p++) b->pixel_start[p + 1] += b->pixel_start[p];
    for (size_t i = 0; i < b->nfrags; i++) b->sorted[b->pixel_start[b->frags[i].pixel]++] = b->frags[i];
    for (int p = npix; p > 0; p--) b->pixel_start[p] = b->pixel_start[p - 1];
    b->pixel_start[0] = 0;
    for (int p = 0; p < npix; p++) {
        coil_blend_fragment *f = b->sorted + b->pixel_start[p];
        size_t n = b->pixel_start[p + 1] - b->pixel_start[p];
        for (size_t i = 1; i < n; i++) {
            coil_blend_fragment x = f[i];
            size_t j = i;
            while (j > 0 && f[j - 1].key < x.key) {
                f[j] = f[j - 1];
                j--;
            }
            f[j] = x;
        }
    }
}

/* The nearest opaque depth among each background pixel's samples, for the
 * bucket and a one-pixel border (+inf: none, or outside the buffer). */
static void background_depths(coil_blend_buffer *b, const coil_sample_buffer *bg)
{
    int W = b->w + 2;
    for (int y = b->y0 - 1; y <= b->y0 + b->h; y++)
        for (int x = b->x0 - 1; x <= b->x0 + b->w; x++) {
            float z = INFINITY;
            if (x >= bg->px0 && y >= bg->py0 && x < bg->px0 + bg->pw && y < bg->py0 + bg->ph) {
                const float *zs = bg->zopaque + ((size_t)(y - bg->py0) * (size_t)bg->pw + (size_t)(x - bg->px0)) * (size_t)bg->spp;
                for (int s = 0; s < bg->spp; s++) z = zs[s] < z ? zs[s] : z;
            }
            b->zmin[(y - b->y0 + 1) * W + (x - b->x0 + 1)] = z;
        }
}

/* The background's depth slope at a pixel from its neighbours: the smaller
 * one-sided difference, 0 where they disagree in sign (minmod), so a
 * silhouette next to the pixel does not tilt it. */
static float minmod_slope(float zl, float zc, float zr)
{
    float a = zc - zl, b = zr - zc;
    int fa = isfinite(a), fb = isfinite(b);
    if (!fa && !fb) return 0.0f;
    if (!fa) return b;
    if (!fb) return a;
    if ((a > 0.0f) != (b > 0.0f)) return 0.0f;
    return fabsf(a) < fabsf(b) ? a : b;
}

/* The fraction of a pixel's background samples behind depth z at (cx, cy).
 * Each sample's depth is carried to (cx, cy) along the background's slope:
 * hair lying on skin seen at a grazing angle is in front of the skin under
 * it, though behind the skin a sample's width away. */
static float visible_fraction(const coil_blend_buffer *b, const coil_sample_buffer *bg, int lx, int ly, float z,
                              float cx, float cy)
{
    int px = b->x0 + lx, py = b->y0 + ly, W = b->w + 2;
    const float *zm = b->zmin + (ly + 1) * W + lx + 1;
    float zc = zm[0];
    if (!isfinite(zc)) return 1.0f;
    const size_t s0 = ((size_t)(py - bg->py0) * (size_t)bg->pw + (size_t)(px - bg->px0)) * (size_t)bg->spp;
    float gx = minmod_slope(zm[-1], zc, zm[1]);
    float gy = minmod_slope(zm[-W], zc, zm[W]);
    int behind = 0;
    for (int s = 0; s < bg->spp; s++) {
        float zs = bg->zopaque[s0 + (size_t)s];
        behind += zs + gx * (cx - bg->sx[s0 + (size_t)s]) + gy * (cy - bg->sy[s0 + (size_t)s]) > z;
    }
    return (float)behind / (float)bg->spp;
}

void coil_blend_resolve(coil_blend_buffer *b, const coil_sample_buffer *bg, float *rgba, float *z, int stride)
{
    if (b->nfrags == 0) return;
    /* Blending pixel by pixel in each pixel's back-to-front order gives the
     * same image as drawing whole segments in the global order. */
    sort_fragments(b);
    if (bg) background_depths(b, bg);
    for (size_t i = 0; i < b->nfrags; i++) {
        const coil_blend_fragment *f = &b->sorted[i];
        int lx = f->pixel % b->w, ly = f->pixel / b->w;
        /* The depth test against the background: hair behind the head is
         * hidden, and at the head's silhouette partly so. */
        float vis = bg ? visible_fraction(b, bg, lx, ly, f->z, f->cx, f->cy) : 1.0f;
        float P = f->cover * vis;
        if (!(P > 0.0f)) continue;
        float *q = rgba + ((size_t)ly * (size_t)stride + (size_t)lx) * 4;
        float oa = (f->o.r + f->o.g + f->o.b) * (1.0f / 3.0f);
        /* I_n = (1 - P_n) I_(n-1) + P_n H_n, with the hair's own opacity */
        q[0] = q[0] * (1.0f - P * f->o.r) + P * f->c.r;
        q[1] = q[1] * (1.0f - P * f->o.g) + P * f->c.g;
        q[2] = q[2] * (1.0f - P * f->o.b) + P * f->c.b;
        q[3] = q[3] * (1.0f - P * oa) + P * oa;
        float *zp = z + (size_t)ly * (size_t)stride + (size_t)lx;
        if (f->z < *zp) *zp = f->z;
    }
}
