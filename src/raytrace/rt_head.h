/* The head as an Embree scene for closest-point (rtcPointQuery) and ray
 * queries, with the interface of the collision grid (hair/head_sdf.h):
 * the same results (distance, closest point, face normal, sign from the
 * nearest face) for the same points, so either can keep hair out of the
 * head. coil-bench --only raytrace compares their accuracy and time. */
#ifndef COIL_RAYTRACE_RT_HEAD_H
#define COIL_RAYTRACE_RT_HEAD_H

#include <stddef.h>

#include "coil/coil.h"
#include "geometry/mesh_data.h"
#include "hair/head_sdf.h"

typedef struct coil_rt_head coil_rt_head;

/* Builds the query scene (its own Embree device). Errors as
 * coil_head_sdf_build, plus Embree's own (COIL_ERROR_RENDER). */
coil_status coil_rt_head_build(const coil_mesh_data *mesh, size_t memory_limit, coil_rt_head **out, char *err,
                               size_t errlen);
void coil_rt_head_free(coil_rt_head *h);

/* As coil_head_sdf_query: signed distance, closest point, normal. */
coil_head_hit coil_rt_head_query(const coil_rt_head *h, coil_vec3 p);

/* As coil_head_sdf_within: 1 and *hit if p is inside the head (by a ray:
 * the first face it meets faces away) or nearer than radius. */
int coil_rt_head_within(const coil_rt_head *h, coil_vec3 p, float radius, coil_head_hit *hit);

#endif
