/* Parting patterns, the parted-scalp layer and strand textures (parting.h). */
#include "hair/parting.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "util/random.h"
#include "util/vecmath.h"

enum { STREAM_STRANDS = 101 };

void coil_parting_defaults(coil_parting *p)
{
    p->kind = COIL_PARTING_SQUARES;
    p->cells_u = 16;
    p->cells_v = 8;
    p->width = 0.08f;
}

int coil_parting_kind_from_name(const char *name, coil_parting_kind *out)
{
    static const char *const names[] = {"squares", "diamonds", "hexagons", "strips"};
    for (int k = 0; k < 4; k++)
        if (strcmp(name, names[k]) == 0) {
            *out = (coil_parting_kind)k;
            return 1;
        }
    return 0;
}

coil_status coil_parting_check(const coil_parting *p, char *err, size_t errlen)
{
    if (p->cells_u < 1 || p->cells_v < 1 || p->cells_u > COIL_PARTING_MAX_CELLS || p->cells_v > COIL_PARTING_MAX_CELLS) {
        snprintf(err, errlen, "cells must be from 1 to %d each way, got %d x %d", COIL_PARTING_MAX_CELLS, p->cells_u,
                 p->cells_v);
        return COIL_ERROR_INPUT;
    }
    if (p->kind == COIL_PARTING_HEXAGONS && p->cells_v % 2 != 0) {
        snprintf(err, errlen, "hexagons need an even number of cells in v (rows come in offset pairs), got %d",
                 p->cells_v);
        return COIL_ERROR_INPUT;
    }
    if (!(p->width >= 0.0f && p->width <= 1.0f)) {
        snprintf(err, errlen, "the parting width must be in 0..1 cell, got %g", (double)p->width);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

/* Lattice generators in one period cell of the pattern (cell units) and
 * that period's height in V. */
static int generators(coil_parting_kind kind, float g[2][2], int *period_v)
{
    *period_v = 1;
    g[0][0] = 0.5f, g[0][1] = 0.5f;
    if (kind == COIL_PARTING_DIAMONDS) {
        g[1][0] = 0.0f, g[1][1] = 0.0f;
        return 2;
    }
    if (kind == COIL_PARTING_HEXAGONS) {
        *period_v = 2;
        g[1][0] = 0.0f, g[1][1] = 1.5f;
        return 2;
    }
    return 1;
}

static float wrap01(float x) { return x - floorf(x); }

float coil_parting_distance(const coil_parting *p, float u, float v, float *cu, float *cv)
{
    float U = wrap01(u) * (float)p->cells_u, V = wrap01(v) * (float)p->cells_v;
    if (p->kind == COIL_PARTING_STRIPS) {
        float fv = V - floorf(V);
        *cu = (floorf(U) + 0.5f) / (float)p->cells_u;
        *cv = (floorf(V) + 0.5f) / (float)p->cells_v;
        return fv < 1.0f - fv ? fv : 1.0f - fv;
    }
    float g[2][2];
    int pv, ng = generators(p->kind, g, &pv);
    /* Candidates: the generators of the period cells around (U, V). */
    float cx[32], cy[32];
    int n = 0;
    float bu = floorf(U), bv = floorf(V / (float)pv) * (float)pv;
    for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++)
            for (int k = 0; k < ng; k++) {
                cx[n] = bu + (float)di + g[k][0];
                cy[n] = bv + (float)(dj * pv) + g[k][1];
                n++;
            }
    int best = 0;
    float bd = FLT_MAX;
    for (int k = 0; k < n; k++) {
        float d = (U - cx[k]) * (U - cx[k]) + (V - cy[k]) * (V - cy[k]);
        if (d < bd) bd = d, best = k;
    }
    /* Distance to the nearest Voronoi edge: to the bisector with each other centre. */
    float edge = FLT_MAX;
    for (int k = 0; k < n; k++) {
        if (k == best) continue;
        float dx = cx[k] - cx[best], dy = cy[k] - cy[best];
        float sep = sqrtf(dx * dx + dy * dy);
        float d = (U - cx[k]) * (U - cx[k]) + (V - cy[k]) * (V - cy[k]);
        float e = (d - bd) / (2.0f * sep);
        if (e < edge) edge = e;
    }
    *cu = wrap01(cx[best] / (float)p->cells_u);
    *cv = wrap01(cy[best] / (float)p->cells_v);
    return edge;
}

int coil_parting_cell_count(const coil_parting *p)
{
    int per = p->kind == COIL_PARTING_DIAMONDS ? 2 : 1;
    return per * p->cells_u * p->cells_v;
}

void coil_parting_cell_centres(const coil_parting *p, float *uv)
{
    float g[2][2];
    int pv, ng = generators(p->kind, g, &pv);
    if (p->kind == COIL_PARTING_STRIPS) ng = 1, pv = 1;
    int n = 0;
    for (int j = 0; j < p->cells_v; j += pv)
        for (int i = 0; i < p->cells_u; i++)
            for (int k = 0; k < ng; k++) {
                uv[2 * n] = wrap01(((float)i + g[k][0]) / (float)p->cells_u);
                uv[2 * n + 1] = wrap01(((float)j + g[k][1]) / (float)p->cells_v);
                n++;
            }
}

static float smoothstep(float e0, float e1, float x)
{
    if (e1 <= e0) return x < e0 ? 0.0f : 1.0f;
    float t = (x - e0) / (e1 - e0);
    t = t < 0.0f ? 0.0f : t > 1.0f ? 1.0f : t;
    return t * t * (3.0f - 2.0f * t);
}

void coil_parting_texture(const coil_parting *p, coil_color hair, float softness, int width, int height, float *out)
{
    float half = 0.5f * p->width;
    for (int y = 0; y < height; y++)
        for (int x = 0; x < width; x++) {
            float u = ((float)x + 0.5f) / (float)width, v = ((float)y + 0.5f) / (float)height, cu, cv;
            float d = coil_parting_distance(p, u, v, &cu, &cv);
            /* Streaks: the angle about the cell centre (in cell units),
             * with a whole number of waves round it so they meet up. */
            float du = (u - cu) * (float)p->cells_u, dv = (v - cv) * (float)p->cells_v;
            du -= (float)p->cells_u * roundf(du / (float)p->cells_u);
            float a = atan2f(dv, du);
            float streak = 0.78f + 0.12f * sinf(37.0f * a + 3.0f * sinf(5.0f * a)) + 0.1f * sinf(91.0f * a);
            float alpha = smoothstep(half - softness, half + softness, d);
            float *px = out + ((size_t)y * (size_t)width + (size_t)x) * 4;
            px[0] = hair.r * streak;
            px[1] = hair.g * streak;
            px[2] = hair.b * streak;
            px[3] = alpha;
        }
}

coil_status coil_parting_layer(const coil_scalp *scalp, const coil_head_map *map, float lift, size_t memory_limit,
                               coil_hair_mesh *m, char *err, size_t errlen)
{
    coil_status st = coil_hair_mesh_reserve(m, (size_t)scalp->ntris * 3, (size_t)scalp->ntris, memory_limit, err, errlen);
    if (st != COIL_OK) return st;
    for (int t = 0; t < scalp->ntris; t++) {
        int base = m->nverts;
        float u[3], v[3];
        for (int k = 0; k < 3; k++) {
            coil_vec3 n = scalp->N[3 * t + k];
            m->P[base + k] = v3_add(scalp->P[3 * t + k], v3_scale(n, lift));
            m->N[base + k] = n;
            m->Cs[base + k] = rgb(1.0f, 1.0f, 1.0f);
            coil_head_map_uv(map, scalp->P[3 * t + k], &u[k], &v[k]);
        }
        float lo = fminf(u[0], fminf(u[1], u[2])), hi = fmaxf(u[0], fmaxf(u[1], u[2]));
        for (int k = 0; k < 3; k++) {
            if (hi - lo > 0.5f && u[k] < 0.5f) u[k] += 1.0f;
            m->st[2 * (base + k)] = u[k];
            m->st[2 * (base + k) + 1] = v[k];
            m->tris[3 * m->ntris + k] = base + k;
        }
        m->nverts += 3;
        m->ntris++;
    }
    return COIL_OK;
}

void coil_strand_texture_defaults(coil_strand_texture_params *p)
{
    memset(p, 0, sizeof *p);
    p->width = 256;
    p->height = 256;
    p->strands = 160;
    p->min_width = 0.8f;
    p->max_width = 2.2f;
    p->brightness = 0.5f;
    p->colour = rgb(1.0f, 1.0f, 1.0f);
    p->colour_variation = 0.15f;
    p->wave = 1.5f;
}

coil_status coil_strand_texture_check(const coil_strand_texture_params *p, char *err, size_t errlen)
{
    if (p->width < 4 || p->height < 4 || p->width > COIL_TEXTURE_MAX_SIZE || p->height > COIL_TEXTURE_MAX_SIZE) {
        snprintf(err, errlen, "the texture size must be from 4 to %d pixels each way, got %d x %d",
                 COIL_TEXTURE_MAX_SIZE, p->width, p->height);
        return COIL_ERROR_INPUT;
    }
    if (p->strands < 1 || p->strands > 100000) {
        snprintf(err, errlen, "strands must be from 1 to 100000, got %d", p->strands);
        return COIL_ERROR_INPUT;
    }
    if (!(p->min_width >= 0.25f && p->max_width <= 64.0f && p->min_width <= p->max_width)) {
        snprintf(err, errlen, "strand widths must have 0.25 <= min <= max <= 64 pixels, got %g and %g",
                 (double)p->min_width, (double)p->max_width);
        return COIL_ERROR_INPUT;
    }
    /* The work is strands x height x strand width: bounded so that a small
     * scene file cannot ask for minutes of texture making. */
    double work = (double)p->strands * (double)p->height * (2.0 * p->max_width + 2.0);
    if (work > COIL_STRAND_TEXTURE_MAX_WORK) {
        snprintf(err, errlen, "%d strands of up to %g pixels over %d rows are over coil's limit of %g texel writes",
                 p->strands, 2.0 * (double)p->max_width, p->height, (double)COIL_STRAND_TEXTURE_MAX_WORK);
        return COIL_ERROR_LIMIT;
    }
    if (!(p->brightness >= 0.0f && p->brightness <= 1.0f) ||
        !(p->colour_variation >= 0.0f && p->colour_variation <= 1.0f) || !(p->wave >= 0.0f && p->wave <= 64.0f)) {
        snprintf(err, errlen, "brightness and colour variation must be in 0..1, wave in 0..64 pixels");
        return COIL_ERROR_INPUT;
    }
    if (!(p->colour.r >= 0.0f && p->colour.g >= 0.0f && p->colour.b >= 0.0f)) {
        snprintf(err, errlen, "the colour must not be negative");
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

void coil_strand_texture(const coil_strand_texture_params *p, float *out)
{
    const int W = p->width, H = p->height, C = COIL_STRAND_TEXTURE_CHANNELS;
    const size_t n = (size_t)W * (size_t)H;
    /* Start transparent; each strand is laid over, its round cross-section
     * as height, and the highest strand at a pixel gives its colour. */
    for (size_t i = 0; i < n * (size_t)C; i++) out[i] = 0.0f;
    for (int k = 0; k < p->strands; k++) {
        float rx = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 0);
        float rw = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 1);
        float rb = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 2);
        float rc = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 3);
        float rp = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 4);
        float rq = coil_random4(p->seed, STREAM_STRANDS, (uint64_t)k, 0, 5);
        float centre = rx * (float)W;
        float hw = p->min_width + (p->max_width - p->min_width) * rw;
        float bright = 1.0f - p->brightness * rb;
        float tint = 1.0f + p->colour_variation * (2.0f * rc - 1.0f);
        /* Whole numbers of waves along t, so the texture tiles. */
        int waves = 1 + (int)(rq * 3.0f);
        float phase = 2.0f * COIL_PI * rp;
        for (int y = 0; y < H; y++) {
            float ty = (float)y / (float)H;
            float x0 = centre + p->wave * sinf(2.0f * COIL_PI * (float)waves * ty + phase);
            float b = bright * (0.85f + 0.15f * sinf(2.0f * COIL_PI * (float)(waves + 1) * ty + 2.0f * phase));
            int xa = (int)floorf(x0 - hw), xb = (int)ceilf(x0 + hw);
            for (int x = xa; x <= xb; x++) {
                float dx = ((float)x + 0.5f - x0) / hw;
                if (dx <= -1.0f || dx >= 1.0f) continue;
                float h = sqrtf(1.0f - dx * dx);
                int xw = ((x % W) + W) % W;
                float *px = out + ((size_t)y * (size_t)W + (size_t)xw) * (size_t)C;
                /* Coverage: the strand covers most of its width, its
                 * edges partly (antialiased by the profile). */
                float cover = h > 0.5f ? 1.0f : 2.0f * h;
                px[3] = 1.0f - (1.0f - px[3]) * (1.0f - cover);
                if (h > px[4]) {
                    px[4] = h;
                    float shade = b * (0.6f + 0.4f * h);
                    px[0] = p->colour.r * tint * shade;
                    px[1] = p->colour.g * tint * shade;
                    px[2] = p->colour.b * tint * shade;
                }
            }
        }
    }
}
