#include "shadow/shadow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/mem.h"
#include "util/random.h"

static inline int imin(int a, int b) { return a < b ? a : b; }
static inline int imax(int a, int b) { return a > b ? a : b; }

void coil_depth_map_free(coil_depth_map *m)
{
    free(m->depth);
    memset(m, 0, sizeof *m);
}

void coil_depth_bounds_free(coil_depth_bounds *b)
{
    free(b->minmax);
    memset(b, 0, sizeof *b);
}

void coil_depth_cells_make(const coil_depth_map *m, float *cells, int x0, int y0, int w, int h)
{
    const int nx = (m->width + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP;
    const int x1 = imin(x0 + w, m->width), y1 = imin(y0 + h, m->height);
    for (int cy = y0 / COIL_BOUND_STEP; cy * COIL_BOUND_STEP < y1; cy++)
        for (int cx = x0 / COIL_BOUND_STEP; cx * COIL_BOUND_STEP < x1; cx++) {
            float lo = INFINITY, hi = -INFINITY;
            for (int y = cy * COIL_BOUND_STEP; y < imin((cy + 1) * COIL_BOUND_STEP, m->height); y++)
                for (int x = cx * COIL_BOUND_STEP; x < imin((cx + 1) * COIL_BOUND_STEP, m->width); x++) {
                    float d = m->depth[(size_t)y * (size_t)m->width + (size_t)x];
                    /* A NaN texel never shadows: it cannot lower the
                     * nearest depth, and as the farthest it rules out
                     * "all in shadow". */
                    if (d != d) d = INFINITY;
                    lo = d < lo ? d : lo; /* not fminf: a call, and no NaN is left */
                    hi = d > hi ? d : hi;
                }
            cells[2 * ((size_t)cy * (size_t)nx + (size_t)cx)] = lo;
            cells[2 * ((size_t)cy * (size_t)nx + (size_t)cx) + 1] = hi;
        }
}

/* Window (i, j) is cells i..i+1 x j..j+1 (fewer at the map's far edges). */
int coil_depth_bounds_from_cells(const coil_depth_map *m, const float *cells, coil_depth_bounds *b)
{
    coil_depth_bounds_free(b);
    if (m->width <= 0 || m->height <= 0) return 1;
    int nx = (m->width + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP;
    int ny = (m->height + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP;
    float *win = coil_alloc((size_t)nx * (size_t)ny * 2, sizeof *win);
    if (!win) return 0;
    for (int wy = 0; wy < ny; wy++)
        for (int wx = 0; wx < nx; wx++) {
            float lo = INFINITY, hi = -INFINITY;
            for (int cy = wy; cy < imin(wy + 2, ny); cy++)
                for (int cx = wx; cx < imin(wx + 2, nx); cx++) {
                    const float *c = cells + 2 * ((size_t)cy * (size_t)nx + (size_t)cx);
                    lo = c[0] < lo ? c[0] : lo;
                    hi = c[1] > hi ? c[1] : hi;
                }
            win[2 * ((size_t)wy * (size_t)nx + (size_t)wx)] = lo;
            win[2 * ((size_t)wy * (size_t)nx + (size_t)wx) + 1] = hi;
        }
    b->nx = nx;
    b->ny = ny;
    b->minmax = win;
    return 1;
}

static size_t cells_bytes(const coil_depth_map *m)
{
    size_t nx = m->width > 0 ? ((size_t)m->width + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP : 1;
    size_t ny = m->height > 0 ? ((size_t)m->height + COIL_BOUND_STEP - 1) / COIL_BOUND_STEP : 1;
    return nx * ny * 2 * sizeof(float);
}

/* Huge pages (util/mem.h): the drawing threads first touch them. */
float *coil_depth_cells_alloc(const coil_depth_map *m) { return coil_pages_alloc(cells_bytes(m)); }

void coil_depth_cells_free(const coil_depth_map *m, float *cells) { coil_pages_free(cells, cells_bytes(m)); }

int coil_depth_bounds_make(const coil_depth_map *m, coil_depth_bounds *b)
{
    coil_depth_bounds_free(b);
    if (!m->depth || m->width <= 0 || m->height <= 0) return 1;
    float *cells = coil_depth_cells_alloc(m);
    if (!cells) return 0;
    coil_depth_cells_make(m, cells, 0, 0, m->width, m->height);
    int ok = coil_depth_bounds_from_cells(m, cells, b);
    coil_depth_cells_free(m, cells);
    return ok;
}

void coil_deep_map_free(coil_deep_map *m)
{
    free(m->start);
    free(m->z);
    free(m->vis);
    memset(m, 0, sizeof *m);
}

void coil_light_shadows_free(coil_light_shadows *s)
{
    coil_depth_map_free(&s->scene_map);
    coil_depth_map_free(&s->hair_map);
    coil_depth_bounds_free(&s->scene_bounds);
    coil_depth_bounds_free(&s->hair_bounds);
    coil_deep_map_free(&s->deep);
    memset(s, 0, sizeof *s);
}

coil_mat4 coil_light_view(coil_vec3 from, coil_vec3 to)
{
    coil_vec3 z = v3_normalize(v3_sub(to, from));
    coil_vec3 up = fabsf(z.y) < 0.99f ? v3(0, 1, 0) : v3(1, 0, 0);
    coil_vec3 x = v3_normalize(v3_cross(up, z));
    coil_vec3 y = v3_cross(z, x);
    coil_mat4 m = mat4_identity();
    /* p_light = ((p - from).x, (p - from).y, (p - from).z) */
    m.m[0][0] = x.x; m.m[1][0] = x.y; m.m[2][0] = x.z;
    m.m[0][1] = y.x; m.m[1][1] = y.y; m.m[2][1] = y.z;
    m.m[0][2] = z.x; m.m[1][2] = z.y; m.m[2][2] = z.z;
    m.m[3][0] = -v3_dot(from, x);
    m.m[3][1] = -v3_dot(from, y);
    m.m[3][2] = -v3_dot(from, z);
    return m;
}

/* Sample k of n in a square of half-width r: one per stratum of a
 * side x side lattice (side = ceil(sqrt(n))), at the centre (regular) or
 * jittered by `key`. When n is not a square, the n strata used are a run of
 * the lattice starting at a keyed offset, so no stratum is favoured. */
static void filter_offset(int k, int n, int regular, float r, uint64_t key, float *dx, float *dy)
{
    int side = (int)ceilf(sqrtf((float)n));
    int strata = side * side;
    float jx = 0.5f, jy = 0.5f;
    int cell = k;
    if (!regular) {
        uint64_t h = coil_mix64(key + (uint64_t)k * 0x9E3779B97F4A7C15ull);
        jx = (float)(h >> 40) * (1.0f / 16777216.0f);
        jy = (float)((h >> 16) & 0xFFFFFFu) * (1.0f / 16777216.0f);
        if (strata != n) cell = (int)((uint64_t)(k + (int)(coil_mix64(key) % (uint64_t)strata)) % (uint64_t)strata);
    }
    int i = cell % side, j = cell / side;
    *dx = (((float)i + jx) / (float)side * 2.0f - 1.0f) * r;
    *dy = (((float)j + jy) / (float)side * 2.0f - 1.0f) * r;
}

/* Map coordinates are compared as floats before they become ints: a point
 * far outside the map (or NaN, from a degenerate light camera) would
 * overflow the conversion. Outside the map nothing is in front. */
static inline int texel_index(float x, float y, int width, int height, size_t *t)
{
    if (!(x >= 0.0f && x < (float)width && y >= 0.0f && y < (float)height)) return 0;
    *t = (size_t)(int)y * (size_t)width + (size_t)(int)x;
    return 1;
}

static inline float texel(const coil_depth_map *m, float x, float y)
{
    size_t t;
    if (!texel_index(x, y, m->width, m->height, &t)) return INFINITY;
    return m->depth[t];
}

/* Does the square [x-r, x+r]^2 reach the map at all? (NaN: no.) Checked
 * before texel ranges are taken as integers. */
static int on_map(float x, float y, float r, int w, int h)
{
    return x + r > 0.0f && x - r < (float)w && y + r > 0.0f && y - r < (float)h && r < 65536.0f;
}

/* The square [x-r, x+r]^2 covers texels tx0..tx1 x ty0..ty1. */
typedef struct texel_region {
    float x0, x1, y0, y1;
    int tx0, tx1, ty0, ty1;
} texel_region;

static texel_region region_of(float x, float y, float r)
{
    texel_region g = {x - r, x + r, y - r, y + r, 0, 0, 0, 0};
    g.tx0 = (int)floorf(g.x0);
    g.tx1 = (int)ceilf(g.x1) - 1;
    g.ty0 = (int)floorf(g.y0);
    g.ty1 = (int)ceilf(g.y1) - 1;
    return g;
}

static int region_texels(const texel_region *g)
{
    return (g->tx1 - g->tx0 + 1) * (g->ty1 - g->ty0 + 1);
}

/* The share of the region that texel (tx, ty) covers. */
static float texel_weight(const texel_region *g, int tx, int ty, float inv_area)
{
    float wx = coil_minf((float)tx + 1.0f, g->x1) - coil_maxf((float)tx, g->x0);
    float wy = coil_minf((float)ty + 1.0f, g->y1) - coil_maxf((float)ty, g->y0);
    return wx * wy * inv_area;
}

/* What bounds b say of texels tx0..tx1 x ty0..ty1 of map m for a receiver
 * at zb (its depth less the bias): -1 when no texel is nearer than zb (lit),
 * 1 when every one is (in shadow), 0 when the texels must be read. Texels
 * off the map hold nothing, so they leave "lit" possible and rule out "in
 * shadow". A NaN zb is lit, as in the full test. Windows are taken every
 * other one (WINDOW texels apart) from the one the run starts in, until
 * one reaches its end. */
static inline int by_bounds(const coil_depth_map *m, const coil_depth_bounds *b, int tx0, int tx1, int ty0, int ty1,
                     float zb)
{
    if (!b || !b->minmax) return 0;
    int inside = tx0 >= 0 && ty0 >= 0 && tx1 < m->width && ty1 < m->height;
    if (inside && tx1 - tx0 / COIL_BOUND_STEP * COIL_BOUND_STEP < COIL_BOUND_WINDOW &&
        ty1 - ty0 / COIL_BOUND_STEP * COIL_BOUND_STEP < COIL_BOUND_WINDOW) { /* most lookups: one window */
        const float *w = b->minmax + 2 * ((size_t)(ty0 / COIL_BOUND_STEP) * (size_t)b->nx + (size_t)(tx0 / COIL_BOUND_STEP));
        return !(zb > w[0]) ? -1 : zb > w[1] ? 1 : 0;
    }
    tx0 = imax(tx0, 0);
    ty0 = imax(ty0, 0);
    tx1 = imin(tx1, m->width - 1);
    ty1 = imin(ty1, m->height - 1);
    if (tx0 > tx1 || ty0 > ty1) return -1; /* nothing of the map: lit */
    int lit = 1, dark = inside;
    for (int wy = ty0 / COIL_BOUND_STEP;; wy += 2) {
        for (int wx = tx0 / COIL_BOUND_STEP;; wx += 2) {
            const float *w = b->minmax + 2 * ((size_t)wy * (size_t)b->nx + (size_t)wx);
            lit &= !(zb > w[0]);
            dark &= zb > w[1];
            if (wx * COIL_BOUND_STEP + COIL_BOUND_WINDOW > tx1) break;
        }
        if (!(lit | dark) || wy * COIL_BOUND_STEP + COIL_BOUND_WINDOW > ty1) break;
    }
    return lit ? -1 : dark ? 1 : 0;
}

/* One receiver's lookup, as the maps of a light share it: where it falls,
 * its depth less the bias, and the filter. */
typedef struct pcf_lookup {
    float x, y, zb, radius;
    int samples, regular;
    texel_region g;
    int exact;          /* every texel of the region is tested (see below) */
    float all_weight;   /* exact: the weights' sum, once computed (NAN before) */
} pcf_lookup;

static pcf_lookup pcf_prepare(float x, float y, float z, float radius, int samples, int regular, float bias)
{
    pcf_lookup q = {.x = x, .y = y, .zb = z - bias, .radius = radius, .samples = samples < 1 ? 1 : samples,
                    .regular = regular, .all_weight = NAN};
    /* Elsewhere (or NaN) on_map refuses the lookup before the region is used. */
    if (radius > 0.0f && radius < 65536.0f && fabsf(x) < 1e7f && fabsf(y) < 1e7f) {
        q.g = region_of(x, y, radius);
        q.exact = region_texels(&q.g) <= q.samples;
    }
    return q;
}

/* The exact box-filtered test: each texel of the region once, weighted by
 * the area of it that the region covers (texel_weight's arithmetic, with
 * each row's share taken once). With all_dark every texel is in shadow; the
 * weights are still summed in the same order, so the result is the same
 * float as testing them. Adding 0 for a lit texel leaves the sum as it is,
 * so the loop needs no branch on the (noisy) comparisons. */
static float pcf_exact(const coil_depth_map *m, pcf_lookup *q, int all_dark)
{
    if (all_dark && !isnan(q->all_weight)) return q->all_weight;
    const texel_region *g = &q->g;
    int inside = g->tx0 >= 0 && g->ty0 >= 0 && g->tx1 < m->width && g->ty1 < m->height;
    float inv_area = 1.0f / (4.0f * q->radius * q->radius), shadowed = 0.0f, zb = q->zb;
    for (int ty = g->ty0; ty <= g->ty1; ty++) {
        float wy = coil_minf((float)ty + 1.0f, g->y1) - coil_maxf((float)ty, g->y0);
        const float *row = inside ? m->depth + (size_t)ty * (size_t)m->width : NULL;
        for (int tx = g->tx0; tx <= g->tx1; tx++) {
            float wx = coil_minf((float)tx + 1.0f, g->x1) - coil_maxf((float)tx, g->x0);
            float w = wx * wy * inv_area;
            /* compare first, average after (Reeves et al.; thesis fig 2.11) */
            float d = row ? row[tx] : texel(m, (float)tx, (float)ty);
            shadowed += all_dark || zb > d ? w : 0.0f;
        }
    }
    if (all_dark) q->all_weight = shadowed;
    return shadowed;
}

/* The shadowed fraction of q on map m (bounds b, or NULL). */
static float pcf_run(const coil_depth_map *m, const coil_depth_bounds *b, pcf_lookup *q, uint64_t key)
{
    if (!m->depth) return 0.0f;
    if (!(q->radius > 0.0f)) return q->zb > texel(m, floorf(q->x), floorf(q->y)) ? 1.0f : 0.0f; /* a point lookup */
    if (!on_map(q->x, q->y, q->radius, m->width, m->height)) return 0.0f; /* off the map: lit */
    const texel_region *g = &q->g;
    if (q->exact) {
        int known = by_bounds(m, b, g->tx0, g->tx1, g->ty0, g->ty1, q->zb);
        return known < 0 ? 0.0f : pcf_exact(m, q, known > 0);
    }
    /* Larger regions (blurred shadows) take `samples` regular or stochastic
     * samples. They fall in texels floor(x0)..floor(x1): where the bounds
     * decide all of those, every sample agrees. */
    int known = by_bounds(m, b, (int)floorf(g->x0), (int)floorf(g->x1), (int)floorf(g->y0), (int)floorf(g->y1), q->zb);
    if (known != 0) return known > 0 ? 1.0f : 0.0f;
    int side = (int)ceilf(sqrtf((float)q->samples));
    int n = q->regular ? side * side : q->samples;
    int count = 0;
    for (int k = 0; k < n; k++) {
        float dx, dy;
        filter_offset(k, q->regular ? n : q->samples, q->regular, q->radius, key, &dx, &dy);
        if (q->zb > texel(m, floorf(q->x + dx), floorf(q->y + dy))) count++;
    }
    return (float)count / (float)n;
}

/* When the region covers no more texels than the samples asked for, every
 * texel is tested once and weighted by the area of it that the region
 * covers: the exact box-filtered result, noise-free and no dearer. */
float coil_pcf_shadowed(const coil_depth_map *m, float x, float y, float z, float radius, int samples,
                        int regular, float bias, uint64_t key)
{
    return coil_pcf_shadowed_bounded(m, NULL, x, y, z, radius, samples, regular, bias, key);
}

float coil_pcf_shadowed_bounded(const coil_depth_map *m, const coil_depth_bounds *b, float x, float y, float z,
                                float radius, int samples, int regular, float bias, uint64_t key)
{
    pcf_lookup q = pcf_prepare(x, y, z, radius, samples, regular, bias);
    return pcf_run(m, b, &q, key);
}

static float deep_texel(const coil_deep_map *m, float x, float y, float z)
{
    size_t t;
    if (!texel_index(x, y, m->width, m->height, &t)) return 1.0f;
    uint32_t lo = m->start[t], hi = m->start[t + 1];
    /* last step at or before z */
    float v = 1.0f;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (m->z[mid] <= z) {
            v = m->vis[mid];
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return v;
}

float coil_deep_visibility(const coil_deep_map *m, float x, float y, float z, float radius, int samples,
                           int regular, float bias, uint64_t key)
{
    if (!m->start) return 1.0f;
    if (samples < 1) samples = 1;
    if (!(radius > 0.0f)) return deep_texel(m, floorf(x), floorf(y), z - bias);
    if (!on_map(x, y, radius, m->width, m->height)) return 1.0f;
    texel_region g = region_of(x, y, radius);
    if (region_texels(&g) <= samples) { /* exact, as for depth maps */
        float inv_area = 1.0f / (4.0f * radius * radius), sum = 0.0f;
        for (int ty = g.ty0; ty <= g.ty1; ty++)
            for (int tx = g.tx0; tx <= g.tx1; tx++)
                sum += texel_weight(&g, tx, ty, inv_area) * deep_texel(m, (float)tx, (float)ty, z - bias);
        return sum;
    }
    int side = (int)ceilf(sqrtf((float)samples));
    int n = regular ? side * side : samples;
    float sum = 0.0f;
    for (int k = 0; k < n; k++) {
        float dx, dy;
        filter_offset(k, regular ? n : samples, regular, radius, key, &dx, &dy);
        sum += deep_texel(m, floorf(x + dx), floorf(y + dy), z - bias);
    }
    return sum / (float)n;
}

/* tan(theta) stops growing here: beyond it a surface is so nearly edge-on
 * that more bias would only detach shadows from their casters. */
#define MAX_SLOPE 6.0f

/* Points are taken into the light's space and their biases worked out in
 * runs of this many, in loops over arrays (vectorised), before the map
 * lookups. */
#define RUN 64

/* The light-space depth, the map raster position and the depth bias of
 * each point of a run; near[k] when the point is behind a spotlight's eye
 * (lit). The arithmetic is mat4_point's and coil_camera_project's. */
static void light_space(const coil_light_shadows *s, int n, const coil_vec3 *P, const float *cos_theta, float *rx,
                        float *ry, float *rz, float *bias, int *near)
{
    const coil_camera *cam = &s->camera;
    const coil_mat4 *m = &cam->view;
    float width = (float)cam->xres;
    for (int k = 0; k < n; k++) {
        float x = P[k].x * m->m[0][0] + P[k].y * m->m[1][0] + P[k].z * m->m[2][0] + m->m[3][0];
        float y = P[k].x * m->m[0][1] + P[k].y * m->m[1][1] + P[k].z * m->m[2][1] + m->m[3][1];
        float z = P[k].x * m->m[0][2] + P[k].y * m->m[1][2] + P[k].z * m->m[2][2] + m->m[3][2];
        float w = P[k].x * m->m[0][3] + P[k].y * m->m[1][3] + P[k].z * m->m[2][3] + m->m[3][3];
        int divide = w != 1.0f && w != 0.0f;
        float iw = 1.0f / (divide ? w : 1.0f);
        x = divide ? x * iw : x;
        y = divide ? y * iw : y;
        z = divide ? z * iw : z;
        near[k] = cam->perspective && z <= COIL_EYE_EPSILON;
        float iz = cam->focal / (near[k] ? 1.0f : z);
        float sx = cam->perspective ? x * iz : x, sy = cam->perspective ? y * iz : y;
        rx[k] = sx * cam->scale_x + cam->offset_x;
        ry[k] = sy * cam->scale_y + cam->offset_y;
        rz[k] = z;
        /* Slope-scaled bias: a receiver tilted by theta changes depth by
         * texel * tan(theta) across one texel (its diagonal, for PCF), so
         * that much more bias keeps it from shadowing itself at any
         * resolution. Divisions are by safe values, then selected, so the
         * loop has no branches. */
        float texel_size = cam->perspective ? 2.0f * z / (cam->focal * width) : 1.0f / cam->scale_x;
        float a = fabsf(cos_theta[k]);
        float c = a < 1.0f ? a : 1.0f; /* fminf(1, a), NaN -> 1 */
        float tan_theta = c > 0.0f ? sqrtf(1.0f - c * c) / (c > 0.0f ? c : 1.0f) : MAX_SLOPE;
        bias[k] = s->bias + s->slope_bias * texel_size * 1.4142f * (tan_theta < MAX_SLOPE ? tan_theta : MAX_SLOPE);
    }
}

void coil_shadow_visibility_n(const coil_light_shadows *s, int n, const coil_vec3 *P, const float *cos_theta,
                              const uint64_t *key, float *vis)
{
    if (!s->active) {
        for (int k = 0; k < n; k++) vis[k] = 1.0f;
        return;
    }
    float radius = fmaxf(0.5f, s->blur * (float)s->camera.xres * 0.5f);
    for (int k0 = 0; k0 < n; k0 += RUN) {
        int len = n - k0 < RUN ? n - k0 : RUN;
        float rx[RUN], ry[RUN], rz[RUN], bias[RUN];
        int near[RUN];
        light_space(s, len, P + k0, cos_theta + k0, rx, ry, rz, bias, near);
        for (int k = 0; k < len; k++) {
            float *v = &vis[k0 + k];
            uint64_t kk = key[k0 + k];
            if (near[k]) {
                *v = 1.0f;
            } else if (s->is_deep) {
                *v = coil_deep_visibility(&s->deep, rx[k], ry[k], rz[k], radius, s->samples, s->regular, bias[k], kk);
            } else {
                /* A composite light's two maps share the camera, so the lookup too. */
                pcf_lookup look = pcf_prepare(rx[k], ry[k], rz[k], radius, s->samples, s->regular, bias[k]);
                float lit = 1.0f;
                if (s->scene_map.depth) lit *= 1.0f - pcf_run(&s->scene_map, &s->scene_bounds, &look, kk);
                if (s->hair_map.depth) lit *= 1.0f - pcf_run(&s->hair_map, &s->hair_bounds, &look, kk ^ 0x5bd1e995u);
                *v = lit;
            }
        }
    }
}

float coil_shadow_visibility(const coil_light_shadows *s, coil_vec3 P, float cos_theta, uint64_t key)
{
    float vis;
    coil_shadow_visibility_n(s, 1, &P, &cos_theta, &key, &vis);
    return vis;
}
