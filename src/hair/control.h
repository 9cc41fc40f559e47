/* Control hairs (thesis 3.2.1-3.2.2, 4.2.2 HPCurve): the few curves that
 * define a hairstyle, from which every other hair is made.
 *
 * HPCurve placed one straight curve at the centre (centroid) of each
 * selected triangle, along the triangle's normal, with a user length d and
 * n equal segments, n + 1 control points (4.2.2.1, fig 4.6-4.7); the user
 * then moved the control points by hand. Here the curves are either made
 * that way and shaped by styling operations (style.h), or given explicitly
 * point by point for hand-shaped styles. */
#ifndef COIL_HAIR_CONTROL_H
#define COIL_HAIR_CONTROL_H

#include <stddef.h>
#include "coil/coil.h"
#include "hair/curves.h"
#include "hair/scalp.h"

/* Most segments a generated control curve may have. */
#define COIL_CONTROL_MAX_SEGMENTS 10000

typedef struct coil_control_params {
    float length;            /* d, object-space units; default 0.3 */
    int segments;            /* n >= 1; default 4 (the thesis's fig 4.11 and 6.7 curves) */
    int smooth_normal;       /* 1: the interpolated vertex normal at the centroid; 0: the face normal (default, HPCurve) */
} coil_control_params;

void coil_control_params_defaults(coil_control_params *params);

/* One straight control curve per scalp triangle, in triangle order: root at
 * the centroid (barycentric 1/3, 1/3, 1/3), points root + (j d / n) * normal
 * for j = 0..n. root_N is the chosen normal and part the triangle's part.
 * Errors: empty scalp, length not positive and finite, segments outside
 * 1..COIL_CONTROL_MAX_SEGMENTS (COIL_ERROR_INPUT); over memory_limit
 * (COIL_ERROR_LIMIT). */
coil_status coil_control_from_scalp(const coil_scalp *scalp, const coil_control_params *params,
                                    size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen);

/* Control curves given point by point: curve i has npoints[i] >= 2 points,
 * all curves back to back in P, root first. With a scalp each curve is
 * attached to the scalp triangle nearest its root (root_tri, the
 * barycentrics of the nearest point, the interpolated normal there, that
 * triangle's part); the points themselves are kept as given. Without a
 * scalp (NULL) root_tri is -1, part 0 and root_N the first segment's
 * direction; such curves can be styled and polylined but not duplicated
 * or interpolated. Errors: counts < 1, a curve with fewer than 2 points,
 * non-finite points (COIL_ERROR_INPUT); over memory_limit (COIL_ERROR_LIMIT). */
coil_status coil_control_from_points(const coil_scalp *scalp, int ncurves, const int *npoints,
                                     const coil_vec3 *P, size_t memory_limit, coil_hair_curves *out,
                                     char *err, size_t errlen);

#endif
