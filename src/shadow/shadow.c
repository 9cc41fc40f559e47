#include "shadow/shadow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/random.h"

void coil_depth_map_free(coil_depth_map *m)
{
    free(m->depth);
    memset(m, 0, sizeof *m);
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

/* When the region covers no more texels than the samples asked for, every
 * texel is tested once and weighted by the area of it that the region
 * covers: the exact box-filtered result, noise-free and no dearer. Larger
 * regions (blurred shadows) take `samples` regular or stochastic samples. */
float coil_pcf_shadowed(const coil_depth_map *m, float x, float y, float z, float radius, int samples,
                        int regular, float bias, uint64_t key)
{
    if (!m->depth) return 0.0f;
    if (samples < 1) samples = 1;
    if (!(radius > 0.0f)) return z - bias > texel(m, floorf(x), floorf(y)) ? 1.0f : 0.0f; /* a point lookup */
    if (!on_map(x, y, radius, m->width, m->height)) return 0.0f; /* off the map: lit */
    texel_region g = region_of(x, y, radius);
    if (region_texels(&g) <= samples) {
        float inv_area = 1.0f / (4.0f * radius * radius), shadowed = 0.0f;
        for (int ty = g.ty0; ty <= g.ty1; ty++)
            for (int tx = g.tx0; tx <= g.tx1; tx++)
                /* compare first, average after (Reeves et al.; thesis fig 2.11) */
                if (z - bias > texel(m, (float)tx, (float)ty)) shadowed += texel_weight(&g, tx, ty, inv_area);
        return shadowed;
    }
    int side = (int)ceilf(sqrtf((float)samples));
    int n = regular ? side * side : samples;
    int count = 0;
    for (int k = 0; k < n; k++) {
        float dx, dy;
        filter_offset(k, regular ? n : samples, regular, radius, key, &dx, &dy);
        if (z - bias > texel(m, floorf(x + dx), floorf(y + dy))) count++;
    }
    return (float)count / (float)n;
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

float coil_shadow_visibility(const coil_light_shadows *s, coil_vec3 P, float cos_theta, uint64_t key)
{
    if (!s->active) return 1.0f;
    coil_vec3 q = mat4_point(&s->camera.view, P);
    if (s->camera.perspective && q.z <= COIL_EYE_EPSILON) return 1.0f;
    coil_camera flat = s->camera;
    flat.has_view = 0;
    coil_vec3 r = coil_camera_project(&flat, q);
    float width = (float)s->camera.xres;
    float radius = fmaxf(0.5f, s->blur * width * 0.5f);
    /* Slope-scaled bias: a receiver tilted by theta changes depth by
     * texel * tan(theta) across one texel (its diagonal, for PCF), so that
     * much more bias keeps it from shadowing itself at any resolution. */
    float texel_size = s->camera.perspective ? 2.0f * q.z / (s->camera.focal * width)
                                             : 1.0f / s->camera.scale_x;
    float c = fminf(1.0f, fabsf(cos_theta));
    float tan_theta = c > 0.0f ? sqrtf(1.0f - c * c) / c : MAX_SLOPE;
    float bias = s->bias + s->slope_bias * texel_size * 1.4142f * fminf(tan_theta, MAX_SLOPE);
    if (s->is_deep) return coil_deep_visibility(&s->deep, r.x, r.y, q.z, radius, s->samples, s->regular, bias, key);
    float lit = 1.0f;
    if (s->scene_map.depth)
        lit *= 1.0f - coil_pcf_shadowed(&s->scene_map, r.x, r.y, q.z, radius, s->samples, s->regular, bias, key);
    if (s->hair_map.depth)
        lit *= 1.0f - coil_pcf_shadowed(&s->hair_map, r.x, r.y, q.z, radius, s->samples, s->regular, bias,
                                        key ^ 0x5bd1e995u);
    return lit;
}
