#include "hair/duplicate.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include "util/parallel.h"
#include "util/mem.h"
#include "util/random.h"
#include "util/vecmath.h"

coil_vec3 coil_triangle_uniform_bary(float r1, float r2)
{
    float q = sqrtf(r1);
    return v3(1.0f - q, q * (1.0f - r2), q * r2);
}

void coil_duplicate_params_defaults(coil_duplicate_params *params)
{
    params->copies = 60;
    params->keep_controls = 1;
    params->seed = 0;
    params->threads = 0;
}

/* Copies of a range of controls, written where the serial order puts them. */
typedef struct duplicate_job {
    const coil_hair_curves *controls;
    const coil_scalp *scalp;
    const coil_duplicate_params *params;
    coil_hair_curves *out;
    int per;                     /* output curves per control */
} duplicate_job;

static int duplicate_some(void *user, int begin, int end)
{
    const duplicate_job *jb = user;
    const coil_hair_curves *controls = jb->controls;
    const coil_scalp *scalp = jb->scalp;
    const coil_duplicate_params *params = jb->params;
    coil_hair_curves *out = jb->out;
    for (int c = begin; c < end; c++) {
        /* copies of earlier controls fill the points before this one's */
        int curve = c * jb->per, first = jb->controls->first_point[c] * jb->per;
        const coil_vec3 *p = controls->P + controls->first_point[c];
        int n = controls->npoints[c], tri = controls->root_tri[c];
        coil_vec3 anchor = coil_scalp_point(scalp, tri, controls->root_bary[c]);
        for (int k = params->keep_controls ? -1 : 0; k < params->copies; k++) {
            coil_vec3 bary = controls->root_bary[c], normal = controls->root_N[c], move = v3(0, 0, 0);
            if (k >= 0) {
                float r1 = coil_random4(params->seed, COIL_HAIR_STREAM_DUPLICATE, (uint64_t)c, (uint64_t)k, 0);
                float r2 = coil_random4(params->seed, COIL_HAIR_STREAM_DUPLICATE, (uint64_t)c, (uint64_t)k, 1);
                bary = coil_triangle_uniform_bary(r1, r2);
                normal = coil_scalp_normal(scalp, tri, bary);
                move = v3_sub(coil_scalp_point(scalp, tri, bary), anchor);
            }
            for (int j = 0; j < n; j++) out->P[first + j] = v3_add(p[j], move);
            out->npoints[curve] = n;
            out->first_point[curve] = first;
            out->root_tri[curve] = tri;
            out->root_bary[curve] = bary;
            out->root_N[curve] = normal;
            out->part[curve] = controls->part[c];
            curve++;
            first += n;
        }
    }
    return 1;
}

coil_status coil_hair_duplicate(const coil_hair_curves *controls, const coil_scalp *scalp,
                                const coil_duplicate_params *params, size_t memory_limit,
                                coil_hair_curves *out, char *err, size_t errlen)
{
    coil_status st = coil_hair_curves_check(controls, err, errlen);
    if (st != COIL_OK) return st;
    if (params->copies < 0 || params->copies > COIL_DUPLICATE_MAX_COPIES) {
        snprintf(err, errlen, "%d duplicates per control curve is outside 0..%d", params->copies,
                 COIL_DUPLICATE_MAX_COPIES);
        return COIL_ERROR_INPUT;
    }
    for (int c = 0; c < controls->ncurves; c++)
        if (!scalp || controls->root_tri[c] < 0 || controls->root_tri[c] >= scalp->ntris) {
            snprintf(err, errlen, "control curve %d is not on a scalp triangle, so it cannot be duplicated", c);
            return COIL_ERROR_INPUT;
        }
    size_t per = (size_t)params->copies + (params->keep_controls ? 1u : 0u);
    /* Sizes in double first: a billion copies must fail here, not wrap. */
    double ncurves = (double)controls->ncurves * (double)per;
    double npoints = (double)controls->total_points * (double)per;
    if (ncurves > (double)INT_MAX || npoints > (double)INT_MAX) {
        snprintf(err, errlen, "%d control curves x %zu would make %.0f curves of %.0f points, over the limit of %d",
                 controls->ncurves, per, ncurves, npoints, INT_MAX);
        return COIL_ERROR_LIMIT;
    }
    st = coil_hair_curves_alloc((int)ncurves, (size_t)npoints, memory_limit, out, err, errlen);
    if (st != COIL_OK) return st;

    duplicate_job jb = {controls, scalp, params, out, (int)per};
    coil_parallel(controls->ncurves, params->threads, 8, duplicate_some, &jb);
    return COIL_OK;
}
