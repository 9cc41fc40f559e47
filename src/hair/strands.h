/* The output of hair modelling: strands ready to become a RenderMan
 * `Curves "linear" [npoints...] "nonperiodic" "P" [...] "width" [...]`
 * primitive (thesis 3.2.3: hair rendered as polylines). Positions are in
 * the head's object space; the scene builder transforms them to camera
 * space (coil_curves in scene/scene.h). For linear curves RenderMan's
 * varying count equals the vertex count, so `width` is per point. */
#ifndef COIL_HAIR_STRANDS_H
#define COIL_HAIR_STRANDS_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "hair/curves.h"

typedef struct coil_hair_strands {
    int nstrands;
    int total_points;
    int *npoints;            /* per strand, >= 2 */
    int *first_point;        /* per strand: index of its root in P */
    coil_vec3 *P;            /* total_points, object space */
    float *width;            /* per point, object units */
    coil_color *Cs;          /* per strand (RenderMan "uniform"), or NULL: the attribute colour */
} coil_hair_strands;

typedef struct coil_emit_params {
    float root_width;        /* >= 0, object units; default 0.004 */
    float tip_width;         /* >= 0; default 0.001 */
    int use_colour;          /* 1: fill Cs; default 0 */
    coil_color colour;       /* default (0.1, 0.07, 0.05), dark brown */
    float colour_variation;  /* 0..1: each strand's colour scaled by 1 + v (2u - 1), u seeded; default 0 */
    uint64_t seed;
} coil_emit_params;

void coil_emit_params_defaults(coil_emit_params *params);

/* One strand per curve, same points; width goes linearly in arc length from
 * root_width at the root to tip_width at the tip. Errors: bad widths or
 * colour, invalid curves (COIL_ERROR_INPUT); over memory_limit
 * (COIL_ERROR_LIMIT). */
coil_status coil_hair_emit(const coil_hair_curves *curves, const coil_emit_params *params, size_t memory_limit,
                           coil_hair_strands *out, char *err, size_t errlen);

void coil_hair_strands_free(coil_hair_strands *strands);

#endif
