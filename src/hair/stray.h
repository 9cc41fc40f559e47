/* Stray hairs (thesis 6.2.2.2, fig 6.8): "By selecting and moving control
 * points of the stray hairs, the shape of the hairs can be modified, and
 * unwanted hairs can be selected and deleted." Hairs are named by their
 * index in a coil_hair_curves set (the order each step documents); apply
 * these before coil_hair_polyline to move control points, as the thesis
 * did, or after it to move polyline points. */
#ifndef COIL_HAIR_STRAY_H
#define COIL_HAIR_STRAY_H

#include <stddef.h>
#include "coil/coil.h"
#include "hair/curves.h"

/* Deletes the curves named in indices[0..count-1] (numbering before the
 * call; repeats allowed); the rest keep their order. Errors: an index out
 * of range (COIL_ERROR_INPUT, nothing deleted). */
coil_status coil_hair_delete(coil_hair_curves *curves, const int *indices, int count, char *err, size_t errlen);

/* Replaces the points of curve `index` by P[0..npoints-1] (npoints >= 2),
 * used as given; its root fields (triangle, barycentrics, normal, part)
 * are kept, so P[0] should be the old root for the hair to stay attached.
 * Errors: bad index or points (COIL_ERROR_INPUT); over memory_limit
 * (COIL_ERROR_LIMIT). On failure the curves are unchanged. */
coil_status coil_hair_reshape(coil_hair_curves *curves, int index, int npoints, const coil_vec3 *P,
                              size_t memory_limit, char *err, size_t errlen);

/* Moves every point of curve `index` but the root by `offset`, scaled by
 * the point's arc-length fraction from the root when ramp is 1 (a bend
 * that grows toward the tip, as when the thesis moved a stray hair's end
 * points down), in full when ramp is 0. Errors: bad index or offset. */
coil_status coil_hair_offset(coil_hair_curves *curves, int index, coil_vec3 offset, int ramp, char *err,
                             size_t errlen);

#endif
