/* HPDuplicate (thesis 3.2.2, 4.2.3): N copies of each control curve, each
 * moved rigidly to a random point of the control's own triangle, so a few
 * control hairs become a full head of hair ("By changing the number of
 * copies, a user is able to define the density of the hair"). */
#ifndef COIL_HAIR_DUPLICATE_H
#define COIL_HAIR_DUPLICATE_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "hair/curves.h"
#include "hair/scalp.h"

#define COIL_DUPLICATE_MAX_COPIES 1000000

/* Barycentric weights of a uniformly distributed point in a triangle from
 * two uniform numbers in [0, 1) (Turk 1990, "Generating random points in
 * triangles", Graphics Gems): p = (1 - sqrt r1) A + sqrt r1 (1 - r2) B +
 * sqrt r1 r2 C. */
coil_vec3 coil_triangle_uniform_bary(float r1, float r2);

typedef struct coil_duplicate_params {
    int copies;              /* N >= 0 per control curve; default 60 (fig 4.13) */
    int keep_controls;       /* 1 (default): the output holds each control before its copies */
    uint64_t seed;           /* default 0 */
    int threads;             /* <= 0 (default): every core; the result is the same for any count */
} coil_duplicate_params;

void coil_duplicate_params_defaults(coil_duplicate_params *params);

/* For control curve c (in order): the control itself if keep_controls, then
 * its N copies. Copy k of c has the control's points translated by
 * (q - r), where r is the control's root position on its triangle (its
 * root barycentrics; the centroid for coil_control_from_scalp curves) and
 * q the Turk point from draw (seed, c, k): same shape, same number of
 * points, same triangle and part, root_bary of q and the interpolated
 * normal there. Errors: a control curve not attached to a triangle of this
 * scalp, N outside 0..COIL_DUPLICATE_MAX_COPIES (COIL_ERROR_INPUT); a
 * result over memory_limit, estimated before anything is allocated
 * (COIL_ERROR_LIMIT). */
coil_status coil_hair_duplicate(const coil_hair_curves *controls, const coil_scalp *scalp,
                                const coil_duplicate_params *params, size_t memory_limit,
                                coil_hair_curves *out, char *err, size_t errlen);

#endif
