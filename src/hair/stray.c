#include "hair/stray.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/mem.h"
#include "util/vecmath.h"

static coil_status check_index(const coil_hair_curves *curves, int index, char *err, size_t errlen)
{
    if (index < 0 || index >= curves->ncurves) {
        snprintf(err, errlen, "hair %d does not exist (there are %d)", index, curves->ncurves);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

coil_status coil_hair_delete(coil_hair_curves *c, const int *indices, int count, char *err, size_t errlen)
{
    if (count < 0 || (count > 0 && !indices)) {
        snprintf(err, errlen, "bad list of hairs to delete");
        return COIL_ERROR_INPUT;
    }
    for (int k = 0; k < count; k++)
        if (check_index(c, indices[k], err, errlen) != COIL_OK) return COIL_ERROR_INPUT;
    if (count == 0) return COIL_OK;
    unsigned char *gone = coil_calloc((size_t)c->ncurves, 1);
    if (!gone) {
        snprintf(err, errlen, "out of memory deleting hairs");
        return COIL_ERROR_NOMEM;
    }
    for (int k = 0; k < count; k++) gone[indices[k]] = 1;
    /* Compact in place: curves and points only ever move toward the front. */
    int curve = 0, first = 0;
    for (int i = 0; i < c->ncurves; i++) {
        if (gone[i]) continue;
        int n = c->npoints[i];
        memmove(c->P + first, c->P + c->first_point[i], (size_t)n * sizeof(coil_vec3));
        c->npoints[curve] = n;
        c->first_point[curve] = first;
        c->root_tri[curve] = c->root_tri[i];
        c->root_bary[curve] = c->root_bary[i];
        c->root_N[curve] = c->root_N[i];
        c->part[curve] = c->part[i];
        curve++;
        first += n;
    }
    free(gone);
    c->ncurves = curve;
    c->total_points = first;
    return COIL_OK;
}

coil_status coil_hair_reshape(coil_hair_curves *c, int index, int npoints, const coil_vec3 *P,
                              size_t memory_limit, char *err, size_t errlen)
{
    if (check_index(c, index, err, errlen) != COIL_OK) return COIL_ERROR_INPUT;
    if (npoints < 2 || !P) {
        snprintf(err, errlen, "hair %d: a new shape needs at least 2 points, not %d", index, npoints);
        return COIL_ERROR_INPUT;
    }
    for (int j = 0; j < npoints; j++)
        if (!isfinite(P[j].x) || !isfinite(P[j].y) || !isfinite(P[j].z)) {
            snprintf(err, errlen, "hair %d: new point %d is not finite", index, j);
            return COIL_ERROR_INPUT;
        }
    int old = c->npoints[index];
    size_t total = (size_t)c->total_points - (size_t)old + (size_t)npoints;
    if (total > (size_t)0x7fffffff || coil_hair_curves_bytes((size_t)c->ncurves, total) > memory_limit) {
        snprintf(err, errlen, "hair %d: %d new points are over the memory limit", index, npoints);
        return COIL_ERROR_LIMIT;
    }
    coil_vec3 *np = coil_alloc(total, sizeof(coil_vec3));
    if (!np) {
        snprintf(err, errlen, "out of memory reshaping hair %d", index);
        return COIL_ERROR_NOMEM;
    }
    int at = c->first_point[index];
    memcpy(np, c->P, (size_t)at * sizeof(coil_vec3));
    memcpy(np + at, P, (size_t)npoints * sizeof(coil_vec3));
    memcpy(np + at + npoints, c->P + at + old, (size_t)(c->total_points - at - old) * sizeof(coil_vec3));
    free(c->P);
    c->P = np;
    c->npoints[index] = npoints;
    for (int i = index + 1; i < c->ncurves; i++) c->first_point[i] += npoints - old;
    c->total_points = (int)total;
    return COIL_OK;
}

coil_status coil_hair_offset(coil_hair_curves *c, int index, coil_vec3 offset, int ramp, char *err,
                             size_t errlen)
{
    if (check_index(c, index, err, errlen) != COIL_OK) return COIL_ERROR_INPUT;
    if (!isfinite(offset.x) || !isfinite(offset.y) || !isfinite(offset.z)) {
        snprintf(err, errlen, "hair %d: the offset is not finite", index);
        return COIL_ERROR_INPUT;
    }
    coil_vec3 *p = c->P + c->first_point[index];
    int n = c->npoints[index];
    float length = coil_hair_curve_length(c, index), s = 0.0f;
    coil_vec3 prev = p[0];
    for (int j = 1; j < n; j++) {
        s += v3_length(v3_sub(p[j], prev));
        prev = p[j];
        float f = !ramp ? 1.0f : length > 0.0f ? s / length : (float)j / (float)(n - 1);
        p[j] = v3_add(p[j], v3_scale(offset, f));
    }
    return COIL_OK;
}
