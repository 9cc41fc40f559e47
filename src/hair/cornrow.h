/* Guides laid on the head for cornrows and parted styles (thesis 3.3.2,
 * 5.4.3; notes 1.3): cornrows lie on the scalp from front to back, so their
 * guides cannot be grown from triangle centroids as control hairs are.
 *
 * The head map: a spherical parameterisation of the head about a centre
 * inside it. u in [0, 1) is the angle about `axis` measured from `front`
 * (the direction of u = 0), v in [0, 1] the angle from the axis over pi.
 * With the axis from ear to ear, lines of constant v are the parallel
 * front-to-back rows of a cornrow style, and a tessellation of (u, v)
 * (parting.h) is a parted scalp whose cells the braids can be placed at.
 * A direction becomes a point on the head where the ray from the centre
 * leaves it (bisection on the signed distance, head_sdf.h): the head must
 * be star-shaped about the centre, as the built-in head is about
 * (0, 0.5, -0.03). */
#ifndef COIL_HAIR_CORNROW_H
#define COIL_HAIR_CORNROW_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "hair/curves.h"
#include "hair/head_sdf.h"

#define COIL_CORNROW_MAX_POINTS 1000
#define COIL_CORNROW_MAX_ROWS 10000
/* Most guide points one request may lay (each is a bisection on the head). */
#define COIL_CORNROW_MAX_TOTAL 50000

typedef struct coil_head_map {
    coil_vec3 centre;
    coil_vec3 axis;          /* unit */
    coil_vec3 front;         /* unit, orthogonal to axis: u = 0 */
    coil_vec3 side;          /* axis x front: u = 1/4 */
} coil_head_map;

/* The built-in head's map: centre (0, 0.5, -0.03), axis (1, 0, 0) (ear to
 * ear), front (0, 0, 1) (the face). */
void coil_head_map_defaults(coil_head_map *map);

/* Sets the map from a centre, an axis and a front direction (made
 * orthogonal to the axis). Errors: a zero axis, or a front parallel to it. */
coil_status coil_head_map_set(coil_head_map *map, coil_vec3 centre, coil_vec3 axis, coil_vec3 front, char *err,
                              size_t errlen);

/* The unit direction of (u, v), and the (u, v) of a point. */
coil_vec3 coil_head_map_direction(const coil_head_map *map, float u, float v);
void coil_head_map_uv(const coil_head_map *map, coil_vec3 p, float *u, float *v);

/* Where the ray from the centre along the unit direction d leaves the head,
 * and the head's normal there. 0 if the centre is not inside the head or
 * the ray never leaves it within the grid. */
int coil_head_surface_point(const coil_head_sdf *head, const coil_head_map *map, coil_vec3 d, coil_vec3 *point,
                            coil_vec3 *normal);

/* p moved (to the nearest head point plus h along its normal, a few
 * rounds) until it is at least h outside the head; unchanged if it is. */
coil_vec3 coil_head_keep_clear(const coil_head_sdf *head, coil_vec3 p, float h);

typedef struct coil_cornrow_params {
    int points;              /* control points per guide, 2..COIL_CORNROW_MAX_POINTS; default 11 (thesis: 10 segments) */
    float height;            /* >= 0: how far above the head the guide runs (the braid's radius); default 0.03 */
} coil_cornrow_params;

void coil_cornrow_params_defaults(coil_cornrow_params *params);

/* One guide per row from start[i] to end[i] (i < rows): the directions from
 * the centre to the two points are interpolated along the great circle
 * between them, each taken to the head's surface and lifted by height
 * along the head's normal; every point is then at least height outside the
 * head. Root fields: root_tri -1, part the row index, root_N the normal at
 * the start. Errors: bad parameters, start and end in opposite directions
 * from the centre, a direction that never reaches the head
 * (COIL_ERROR_INPUT); over memory_limit (COIL_ERROR_LIMIT). */
coil_status coil_cornrow_guides(const coil_head_sdf *head, const coil_head_map *map, const coil_vec3 *start,
                                const coil_vec3 *end, int rows, const coil_cornrow_params *params,
                                size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen);

/* The same with each row's ends given as head-map coordinates (u, v), 2
 * floats per row, the path going straight across the map: rows of one v
 * follow the strips of a "strips" parting exactly. */
coil_status coil_cornrow_guides_uv(const coil_head_sdf *head, const coil_head_map *map, const float *uv_start,
                                   const float *uv_end, int rows, const coil_cornrow_params *params,
                                   size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen);

#endif
