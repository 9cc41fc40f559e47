/* Interpolated hairs (thesis appendix C, left there as future work):
 * duplicates of one control hair placed in the same triangle make clumps
 * (6.2.2, fig 6.43 discussion), so new hairs are instead blended from the
 * control hairs nearest to where they grow.
 *
 * Appendix C.2 blends two control hairs with weights W1 = n2 / (n1 + n2),
 * W2 = n1 / (n1 + n2) (n the distances to the new root), that is weights
 * proportional to 1 / n; it suggests first "parameterising the control
 * hairs by arc length" and giving them the same number of points, and warns
 * that hairs on opposite sides of a parting, or a fringe and long hair,
 * must not be blended. Here:
 *  - roots are uniform over the scalp: a triangle chosen with probability
 *    proportional to its area, then a Turk point in it (duplicate.h);
 *  - the k nearest control roots of the same part id are blended (parts:
 *    scalp.h), with weights proportional to 1 / distance^power summing to
 *    1 (k = 2, power = 1 is exactly appendix C.2's formula); only
 *    triangles whose part has a control hair grow interpolated hairs;
 *  - every control is resampled to the same number of points, equally
 *    spaced in arc length on its Hermite curve (polyline.h);
 *  - the blended shape is the weighted sum of each control's offsets from
 *    its own root, added to the new root; each blended segment is then
 *    given the weighted mean segment length, so a hair blended from
 *    controls bending different ways keeps their length (appendix C.2's
 *    "the length of an interpolated hair may also be too short"). */
#ifndef COIL_HAIR_INTERPOLATE_H
#define COIL_HAIR_INTERPOLATE_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "hair/curves.h"
#include "hair/scalp.h"

#define COIL_INTERPOLATE_MAX_NEIGHBOURS 16
#define COIL_INTERPOLATE_MAX_POINTS 10000

typedef struct coil_interpolate_params {
    int count;               /* new hairs, >= 0; default 2000 */
    int neighbours;          /* k, 1..COIL_INTERPOLATE_MAX_NEIGHBOURS; default 3 */
    float power;             /* weights ~ 1 / distance^power, > 0; default 1 (appendix C.2) */
    int points;              /* points per new hair, 2..COIL_INTERPOLATE_MAX_POINTS; 0 (default): the controls' most */
    int keep_controls;       /* 1 (default): the output starts with the control curves */
    uint64_t seed;           /* default 0 */
    int threads;             /* <= 0 (default): every core; the result is the same for any count */
} coil_interpolate_params;

void coil_interpolate_params_defaults(coil_interpolate_params *params);

/* The up to k control curves of part `part` whose roots (point 0) are
 * nearest `root`, nearest first, and their normalised weights (1 /
 * distance^power; a control whose root is at `root` takes weight 1).
 * Returns how many were found (0 if the part has no control). */
int coil_hair_interpolate_neighbours(const coil_hair_curves *controls, coil_vec3 root, int part, int k,
                                     float power, int *index, float *weight);

/* Output: the controls (if keep_controls), then `count` new hairs, each on
 * its sampled triangle (root_tri, root_bary, interpolated normal, part).
 * Errors: a control not on a triangle of this scalp, bad parameters, no
 * control at all (COIL_ERROR_INPUT); over memory_limit, estimated before
 * allocating (COIL_ERROR_LIMIT). */
coil_status coil_hair_interpolate(const coil_hair_curves *controls, const coil_scalp *scalp,
                                  const coil_interpolate_params *params, size_t memory_limit,
                                  coil_hair_curves *out, char *err, size_t errlen);

#endif
