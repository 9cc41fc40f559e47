/* Occlusion culling (REYES): before a grid is shaded, the samples it could
 * reach are asked whether they already hold something nearer than the
 * grid's nearest point. If every one does, sampling the grid would store
 * nothing (sample_quad tests exactly this first, per sample), so it need
 * not be shaded at all. Patches reach a bucket nearest first
 * (render/render.c), which is what gives the test something to find. */
#ifndef COIL_HIDE_OCCLUSION_H
#define COIL_HIDE_OCCLUSION_H

#include "hide/hider.h"

/* 1 when every sample of the pixels that the raster box [minx, maxx] x
 * [miny, maxy] touches, clipped to the buffer's region, has its culling
 * depth at or nearer than zmin (the second-nearest opaque depth for
 * midpoint maps, else zcull: the nearest opaque depth, or where
 * transparent layers already hide the rest). 0 when any does not, or the
 * box misses the region or is not a number. */
int coil_samples_occluded(const coil_sample_buffer *b, float minx, float miny, float maxx, float maxy, float zmin);

#endif
