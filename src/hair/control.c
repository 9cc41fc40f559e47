#include "hair/control.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include "util/vecmath.h"

void coil_control_params_defaults(coil_control_params *params)
{
    params->length = 0.3f;
    params->segments = 4;
    params->smooth_normal = 0;
}

coil_status coil_control_from_scalp(const coil_scalp *scalp, const coil_control_params *params,
                                    size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen)
{
    if (!scalp || scalp->ntris <= 0) {
        snprintf(err, errlen, "control curves need a scalp with triangles");
        return COIL_ERROR_INPUT;
    }
    if (!(params->length > 0.0f) || !isfinite(params->length)) {
        snprintf(err, errlen, "control curve length %g must be positive", (double)params->length);
        return COIL_ERROR_INPUT;
    }
    if (params->segments < 1 || params->segments > COIL_CONTROL_MAX_SEGMENTS) {
        snprintf(err, errlen, "control curve segments %d is outside 1..%d", params->segments,
                 COIL_CONTROL_MAX_SEGMENTS);
        return COIL_ERROR_INPUT;
    }
    int n = params->segments;
    size_t total = (size_t)scalp->ntris * (size_t)(n + 1);
    coil_status st = coil_hair_curves_alloc(scalp->ntris, total, memory_limit, out, err, errlen);
    if (st != COIL_OK) return st;
    const coil_vec3 centre = v3(1.0f / 3.0f, 1.0f / 3.0f, 1.0f / 3.0f);
    for (int t = 0; t < scalp->ntris; t++) {
        coil_vec3 root = scalp->centroid[t];
        coil_vec3 normal = params->smooth_normal ? coil_scalp_normal(scalp, t, centre) : scalp->face_N[t];
        out->npoints[t] = n + 1;
        out->first_point[t] = t * (n + 1);
        out->root_tri[t] = t;
        out->root_bary[t] = centre;
        out->root_N[t] = normal;
        out->part[t] = scalp->part[t];
        /* Evenly spaced: every segment has length d / n (4.2.2.1). */
        for (int j = 0; j <= n; j++)
            out->P[t * (n + 1) + j] = v3_add(root, v3_scale(normal, params->length * (float)j / (float)n));
    }
    return COIL_OK;
}

coil_status coil_control_from_points(const coil_scalp *scalp, int ncurves, const int *npoints,
                                     const coil_vec3 *P, size_t memory_limit, coil_hair_curves *out,
                                     char *err, size_t errlen)
{
    if (ncurves < 1 || !npoints || !P) {
        snprintf(err, errlen, "explicit control curves need at least one curve");
        return COIL_ERROR_INPUT;
    }
    size_t total = 0;
    for (int i = 0; i < ncurves; i++) {
        if (npoints[i] < 2) {
            snprintf(err, errlen, "control curve %d has %d points; a curve needs at least 2", i, npoints[i]);
            return COIL_ERROR_INPUT;
        }
        total += (size_t)npoints[i];
        if (total > (size_t)INT_MAX) {
            snprintf(err, errlen, "explicit control curves have more than %d points", INT_MAX);
            return COIL_ERROR_LIMIT;
        }
    }
    for (size_t k = 0; k < total; k++)
        if (!isfinite(P[k].x) || !isfinite(P[k].y) || !isfinite(P[k].z)) {
            snprintf(err, errlen, "control point %zu is not finite", k);
            return COIL_ERROR_INPUT;
        }
    if (scalp && scalp->ntris <= 0) scalp = NULL;
    coil_status st = coil_hair_curves_alloc(ncurves, total, memory_limit, out, err, errlen);
    if (st != COIL_OK) return st;
    int first = 0;
    for (int i = 0; i < ncurves; i++) {
        out->npoints[i] = npoints[i];
        out->first_point[i] = first;
        for (int j = 0; j < npoints[i]; j++) out->P[first + j] = P[first + j];
        coil_vec3 root = P[first];
        if (scalp) {
            coil_vec3 bary = v3(1.0f / 3.0f, 1.0f / 3.0f, 1.0f / 3.0f);
            int t = coil_scalp_closest(scalp, root, &bary);
            out->root_tri[i] = t;
            out->root_bary[i] = bary;
            out->root_N[i] = coil_scalp_normal(scalp, t, bary);
            out->part[i] = scalp->part[t];
        } else {
            coil_vec3 dir = v3_sub(P[first + 1], root);
            out->root_tri[i] = -1;
            out->root_bary[i] = v3(0, 0, 0);
            out->root_N[i] = v3_length(dir) > 0.0f ? v3_normalize(dir) : v3(0, 1, 0);
            out->part[i] = 0;
        }
        first += npoints[i];
    }
    return COIL_OK;
}
