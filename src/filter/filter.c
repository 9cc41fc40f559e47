#include "filter/filter.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/mem.h"

static float sinc1(float x)
{
    if (fabsf(x) < 1e-6f) return 1.0f;
    float px = COIL_PI * x;
    return sinf(px) / px;
}

float coil_filter_eval(coil_filter_kind kind, float xwidth, float ywidth, float x, float y)
{
    float hx = xwidth * 0.5f, hy = ywidth * 0.5f;
    if (!(fabsf(x) <= hx && fabsf(y) <= hy)) return 0.0f;
    switch (kind) {
    case COIL_FILTER_BOX:
        return 1.0f;
    case COIL_FILTER_TRIANGLE:
        return ((hx - fabsf(x)) / hx) * ((hy - fabsf(y)) / hy);
    case COIL_FILTER_CATMULL_ROM: {
        /* The RI spec's radial Catmull-Rom has support radius 2 at its
         * customary width 4; other widths scale it. */
        float sx = x * 4.0f / xwidth, sy = y * 4.0f / ywidth;
        float r2 = sx * sx + sy * sy, r = sqrtf(r2);
        if (r >= 2.0f) return 0.0f;
        if (r < 1.0f) return 3.0f * r * r2 - 5.0f * r2 + 2.0f;
        return -r * r2 + 5.0f * r2 - 8.0f * r + 4.0f;
    }
    case COIL_FILTER_GAUSSIAN: {
        float sx = x * 2.0f / xwidth, sy = y * 2.0f / ywidth;
        return expf(-2.0f * (sx * sx + sy * sy));
    }
    case COIL_FILTER_SINC:
        return sinc1(x) * sinc1(y);
    }
    return 0.0f;
}

static const struct {
    const char *name, *ri_name;
    coil_filter_kind kind;
    float width;
} filter_names[] = {
    {"box", "RiBoxFilter", COIL_FILTER_BOX, 1.0f},
    {"triangle", "RiTriangleFilter", COIL_FILTER_TRIANGLE, 2.0f},
    {"catmull-rom", "RiCatmullRomFilter", COIL_FILTER_CATMULL_ROM, 4.0f},
    {"gaussian", "RiGaussianFilter", COIL_FILTER_GAUSSIAN, 2.0f},
    {"sinc", "RiSincFilter", COIL_FILTER_SINC, 4.0f},
};

int coil_filter_from_name(const char *name, coil_filter_kind *out)
{
    for (size_t i = 0; i < sizeof filter_names / sizeof filter_names[0]; i++)
        if (strcmp(name, filter_names[i].name) == 0 || strcmp(name, filter_names[i].ri_name) == 0) {
            *out = filter_names[i].kind;
            return 1;
        }
    return 0;
}

const char *coil_filter_name(coil_filter_kind kind)
{
    for (size_t i = 0; i < sizeof filter_names / sizeof filter_names[0]; i++)
        if (filter_names[i].kind == kind) return filter_names[i].name;
    return "unknown";
}

float coil_filter_default_width(coil_filter_kind kind)
{
    for (size_t i = 0; i < sizeof filter_names / sizeof filter_names[0]; i++)
        if (filter_names[i].kind == kind) return filter_names[i].width;
    return 2.0f;
}

/* 64 cells per pixel keeps the nearest-cell error of the gaussian under
 * 1% of its peak while a width-4 table stays at 64K floats. */
#define FILTER_TABLE_RESOLUTION 64

/* out[(g * res + c) * 4 + i] = in[(4 g + i) * res + c], 0 past the last offset. */
static void interleave(float *out, const float *in, int offsets, int res)
{
    for (int g = 0; g < (offsets + 3) / 4; g++)
        for (int c = 0; c < res; c++)
            for (int i = 0; i < 4; i++)
                out[((size_t)g * (size_t)res + (size_t)c) * 4 + (size_t)i] =
                    4 * g + i < offsets ? in[(size_t)(4 * g + i) * (size_t)res + (size_t)c] : 0.0f;
}

int coil_filter_table_init(coil_filter_table *t, coil_filter_kind kind, float xwidth, float ywidth)
{
    memset(t, 0, sizeof *t);
    if (!(xwidth > 0.0f) || !(ywidth > 0.0f) || xwidth > 64.0f || ywidth > 64.0f) return 0;
    t->kind = kind;
    t->xwidth = xwidth;
    t->ywidth = ywidth;
    t->resolution = FILTER_TABLE_RESOLUTION;
    /* A sample at distance d from a pixel centre counts while d <= width/2;
     * samples lie anywhere within their pixel, so neighbours up to
     * ceil(width/2 - 0.5) pixels away contribute. */
    t->radius_x = (int)ceilf(xwidth * 0.5f - 0.5f);
    t->radius_y = (int)ceilf(ywidth * 0.5f - 0.5f);
    if (t->radius_x < 0) t->radius_x = 0;
    if (t->radius_y < 0) t->radius_y = 0;
    t->nx = (int)ceilf(xwidth * (float)t->resolution);
    t->ny = (int)ceilf(ywidth * (float)t->resolution);
    t->weights = coil_alloc((size_t)t->nx * (size_t)t->ny, sizeof *t->weights);
    t->separable = kind != COIL_FILTER_CATMULL_ROM;
    t->wx = coil_alloc((size_t)t->nx, sizeof *t->wx);
    t->wy = coil_alloc((size_t)t->ny, sizeof *t->wy);
    t->sub_wx = coil_alloc((size_t)(2 * t->radius_x + 1) * (size_t)t->resolution, sizeof *t->sub_wx);
    t->sub_wy = coil_alloc((size_t)(2 * t->radius_y + 1) * (size_t)t->resolution, sizeof *t->sub_wy);
    size_t groups_x = (size_t)(2 * t->radius_x + 4) / 4, groups_y = (size_t)(2 * t->radius_y + 4) / 4;
    t->sub_wx4 = coil_alloc(groups_x * (size_t)t->resolution * 4, sizeof *t->sub_wx4);
    t->sub_wy4 = coil_alloc(groups_y * (size_t)t->resolution * 4, sizeof *t->sub_wy4);
    if (!t->weights || !t->wx || !t->wy || !t->sub_wx || !t->sub_wy || !t->sub_wx4 || !t->sub_wy4) {
        coil_filter_table_free(t);
        return 0;
    }
    /* Each separable kernel is 1 at the centre along either axis, so a
     * slice through the centre is its 1-D factor. */
    for (int ix = 0; ix < t->nx; ix++)
        t->wx[ix] = coil_filter_eval(kind, xwidth, ywidth, ((float)ix + 0.5f) / (float)t->resolution - xwidth * 0.5f, 0.0f);
    for (int iy = 0; iy < t->ny; iy++)
        t->wy[iy] = coil_filter_eval(kind, xwidth, ywidth, 0.0f, ((float)iy + 0.5f) / (float)t->resolution - ywidth * 0.5f);
    /* A sample at the centre of cell c sits (c + 0.5) / resolution - 0.5 - (d -
     * radius) pixels from the centre of the pixel d - radius away; its weight
     * is the 1-D table's there, as a per-sample lookup gives. */
    for (int d = 0; d <= 2 * t->radius_x; d++)
        for (int c = 0; c < t->resolution; c++) {
            float x = ((float)c + 0.5f) / (float)t->resolution - 0.5f - (float)(d - t->radius_x);
            t->sub_wx[d * t->resolution + c] = coil_filter_table_x(t, x);
        }
    for (int d = 0; d <= 2 * t->radius_y; d++)
        for (int c = 0; c < t->resolution; c++) {
            float y = ((float)c + 0.5f) / (float)t->resolution - 0.5f - (float)(d - t->radius_y);
            t->sub_wy[d * t->resolution + c] = coil_filter_table_y(t, y);
        }
    interleave(t->sub_wx4, t->sub_wx, 2 * t->radius_x + 1, t->resolution);
    interleave(t->sub_wy4, t->sub_wy, 2 * t->radius_y + 1, t->resolution);
    for (int iy = 0; iy < t->ny; iy++)
        for (int ix = 0; ix < t->nx; ix++) {
            float x = ((float)ix + 0.5f) / (float)t->resolution - xwidth * 0.5f;
            float y = ((float)iy + 0.5f) / (float)t->resolution - ywidth * 0.5f;
            t->weights[iy * t->nx + ix] = coil_filter_eval(kind, xwidth, ywidth, x, y);
        }
    return 1;
}

void coil_filter_table_free(coil_filter_table *t)
{
    free(t->weights);
    free(t->wx);
    free(t->wy);
    free(t->sub_wx);
    free(t->sub_wy);
    free(t->sub_wx4);
    free(t->sub_wy4);
    t->weights = t->wx = t->wy = t->sub_wx = t->sub_wy = t->sub_wx4 = t->sub_wy4 = NULL;
}
