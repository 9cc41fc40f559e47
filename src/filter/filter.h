/* Pixel reconstruction filters, as the RenderMan Interface 3.2 defines them
 * (RiBoxFilter, RiTriangleFilter, RiCatmullRomFilter, RiGaussianFilter,
 * RiSincFilter). Every filter is zero outside |x| <= xwidth/2, |y| <= ywidth/2. */
#ifndef COIL_FILTER_FILTER_H
#define COIL_FILTER_FILTER_H

#include "scene/scene.h"

/* The filter's weight at offset (x, y) pixels from the pixel centre. */
float coil_filter_eval(coil_filter_kind kind, float xwidth, float ywidth, float x, float y);

/* "box", "triangle", "catmull-rom", "gaussian", "sinc" (also the RenderMan C
 * names "RiGaussianFilter", ...). Returns 0 if the name is unknown. */
int coil_filter_from_name(const char *name, coil_filter_kind *out);
const char *coil_filter_name(coil_filter_kind kind);
/* RenderMan's customary widths: box 1, triangle 2, catmull-rom 4, gaussian 2, sinc 4. */
float coil_filter_default_width(coil_filter_kind kind);

/* A tabulated filter for the sample-gathering loop: weights on a regular
 * lattice of `resolution` cells per pixel covering the whole support, looked
 * up with the nearest cell. */
typedef struct coil_filter_table {
    coil_filter_kind kind;
    float xwidth, ywidth;
    int radius_x, radius_y;   /* pixels beyond the centre pixel whose samples contribute */
    int resolution;           /* cells per pixel */
    int nx, ny;               /* table size */
    float *weights;           /* ny * nx */
    /* Separable filters (all but the radial Catmull-Rom) also keep 1-D
     * tables: weight(x, y) = wx(x) * wy(y). */
    int separable;
    float *wx, *wy;           /* nx and ny entries */
    /* The same 1-D factors by a sample's place in its own pixel: entry
     * [d * resolution + c] weighs a sample in cell c (of `resolution`
     * across its pixel) towards the pixel d - radius columns (rows) away,
     * so filtering a sample looks up 2 (2 radius + 1) weights and computes
     * none (separable filters only). */
    float *sub_wx, *sub_wy;
    /* The same weights four offsets at a time: entry [(g * resolution +
     * c) * 4 + i] is sub_wx's [(4 g + i) * resolution + c] (0 past the
     * last offset), so one cell's weights towards four neighbours are one
     * 16-byte load. */
    float *sub_wx4, *sub_wy4;
} coil_filter_table;

int coil_filter_table_init(coil_filter_table *table, coil_filter_kind kind, float xwidth, float ywidth);
void coil_filter_table_free(coil_filter_table *table);

/* 1-D weights of a separable filter at offset d (pixels) along x or y. */
static inline float coil_filter_table_x(const coil_filter_table *t, float dx)
{
    int ix = (int)((dx + t->xwidth * 0.5f) * (float)t->resolution);
    return (ix < 0 || ix >= t->nx) ? 0.0f : t->wx[ix];
}

static inline float coil_filter_table_y(const coil_filter_table *t, float dy)
{
    int iy = (int)((dy + t->ywidth * 0.5f) * (float)t->resolution);
    return (iy < 0 || iy >= t->ny) ? 0.0f : t->wy[iy];
}

static inline float coil_filter_table_lookup(const coil_filter_table *t, float dx, float dy)
{
    /* dx, dy: sample minus pixel centre, in pixels. */
    int ix = (int)((dx + t->xwidth * 0.5f) * (float)t->resolution);
    int iy = (int)((dy + t->ywidth * 0.5f) * (float)t->resolution);
    if (ix < 0 || iy < 0 || ix >= t->nx || iy >= t->ny) return 0.0f;
    return t->weights[iy * t->nx + ix];
}

#endif
