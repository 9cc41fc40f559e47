#include "hair/curves.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/mem.h"
#include "util/vecmath.h"

/* Per-curve fields: npoints, first_point, root_tri, part (int) and
 * root_bary, root_N (vec3). */
#define CURVE_BYTES (4 * sizeof(int) + 2 * sizeof(coil_vec3))

size_t coil_hair_curves_bytes(size_t ncurves, size_t total_points)
{
    size_t a, b;
    if (!coil_mul_size(ncurves, CURVE_BYTES, &a) || !coil_mul_size(total_points, sizeof(coil_vec3), &b) ||
        a > SIZE_MAX - b)
        return SIZE_MAX;
    return a + b;
}

coil_status coil_hair_curves_alloc(int ncurves, size_t total_points, size_t memory_limit,
                                   coil_hair_curves *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (ncurves < 0) {
        snprintf(err, errlen, "negative curve count %d", ncurves);
        return COIL_ERROR_INPUT;
    }
    if (total_points > (size_t)INT_MAX) {
        snprintf(err, errlen, "%zu hair points exceed the limit of %d", total_points, INT_MAX);
        return COIL_ERROR_LIMIT;
    }
    size_t bytes = coil_hair_curves_bytes((size_t)ncurves, total_points);
    if (bytes > memory_limit) {
        snprintf(err, errlen, "%d hair curves with %zu points need %zu bytes, over the memory limit of %zu",
                 ncurves, total_points, bytes, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    size_t n = (size_t)ncurves;
    out->npoints = coil_calloc(n, sizeof(int));
    out->first_point = coil_calloc(n, sizeof(int));
    out->root_tri = coil_calloc(n, sizeof(int));
    out->part = coil_calloc(n, sizeof(int));
    out->root_bary = coil_calloc(n, sizeof(coil_vec3));
    out->root_N = coil_calloc(n, sizeof(coil_vec3));
    out->P = coil_calloc(total_points, sizeof(coil_vec3));
    if (!out->npoints || !out->first_point || !out->root_tri || !out->part || !out->root_bary ||
        !out->root_N || !out->P) {
        coil_hair_curves_free(out);
        snprintf(err, errlen, "out of memory for %d hair curves", ncurves);
        return COIL_ERROR_NOMEM;
    }
    out->ncurves = ncurves;
    out->total_points = (int)total_points;
    return COIL_OK;
}

void coil_hair_curves_free(coil_hair_curves *curves)
{
    free(curves->npoints);
    free(curves->first_point);
    free(curves->P);
    free(curves->root_tri);
    free(curves->root_bary);
    free(curves->root_N);
    free(curves->part);
    memset(curves, 0, sizeof *curves);
}

static int finite3(coil_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

coil_status coil_hair_curves_check(const coil_hair_curves *c, char *err, size_t errlen)
{
    if (c->ncurves < 0 || c->total_points < 0) {
        snprintf(err, errlen, "hair curves have negative sizes");
        return COIL_ERROR_INPUT;
    }
    if (c->ncurves > 0 && (!c->npoints || !c->first_point || !c->P || !c->root_tri || !c->root_bary ||
                           !c->root_N || !c->part)) {
        snprintf(err, errlen, "hair curves are missing arrays");
        return COIL_ERROR_INPUT;
    }
    long long next = 0;
    for (int i = 0; i < c->ncurves; i++) {
        if (c->npoints[i] < 2) {
            snprintf(err, errlen, "hair curve %d has %d points; a curve needs at least 2", i, c->npoints[i]);
            return COIL_ERROR_INPUT;
        }
        if (c->first_point[i] != next) {
            snprintf(err, errlen, "hair curve %d does not follow curve %d in the point array", i, i - 1);
            return COIL_ERROR_INPUT;
        }
        next += c->npoints[i];
        if (next > c->total_points) {
            snprintf(err, errlen, "hair curve %d runs past the %d points", i, c->total_points);
            return COIL_ERROR_INPUT;
        }
    }
    if (next != c->total_points) {
        snprintf(err, errlen, "hair curves use %lld of %d points", next, c->total_points);
        return COIL_ERROR_INPUT;
    }
    for (int i = 0; i < c->total_points; i++)
        if (!finite3(c->P[i])) {
            snprintf(err, errlen, "hair point %d is not finite", i);
            return COIL_ERROR_INPUT;
        }
    return COIL_OK;
}

/* Copies curves [0, src->ncurves) of src into dst starting at curve `at`
 * and point `point_at`. */
static void copy_into(coil_hair_curves *dst, int at, int point_at, const coil_hair_curves *src)
{
    size_t n = (size_t)src->ncurves;
    memcpy(dst->npoints + at, src->npoints, n * sizeof(int));
    memcpy(dst->root_tri + at, src->root_tri, n * sizeof(int));
    memcpy(dst->part + at, src->part, n * sizeof(int));
    memcpy(dst->root_bary + at, src->root_bary, n * sizeof(coil_vec3));
    memcpy(dst->root_N + at, src->root_N, n * sizeof(coil_vec3));
    for (int i = 0; i < src->ncurves; i++) dst->first_point[at + i] = point_at + src->first_point[i];
    memcpy(dst->P + point_at, src->P, (size_t)src->total_points * sizeof(coil_vec3));
}

coil_status coil_hair_curves_copy(const coil_hair_curves *src, size_t memory_limit,
                                  coil_hair_curves *out, char *err, size_t errlen)
{
    coil_status st = coil_hair_curves_alloc(src->ncurves, (size_t)src->total_points, memory_limit, out, err, errlen);
    if (st != COIL_OK) return st;
    if (src->ncurves > 0) copy_into(out, 0, 0, src);
    return COIL_OK;
}

coil_status coil_hair_curves_append(coil_hair_curves *dst, const coil_hair_curves *src,
                                    size_t memory_limit, char *err, size_t errlen)
{
    if ((long long)dst->ncurves + src->ncurves > INT_MAX) {
        snprintf(err, errlen, "%d + %d hair curves exceed the limit of %d", dst->ncurves, src->ncurves, INT_MAX);
        return COIL_ERROR_LIMIT;
    }
    coil_hair_curves merged;
    coil_status st = coil_hair_curves_alloc(dst->ncurves + src->ncurves,
                                            (size_t)dst->total_points + (size_t)src->total_points, memory_limit,
                                            &merged, err, errlen);
    if (st != COIL_OK) return st;
    if (dst->ncurves > 0) copy_into(&merged, 0, 0, dst);
    if (src->ncurves > 0) copy_into(&merged, dst->ncurves, dst->total_points, src);
    coil_hair_curves_free(dst);
    *dst = merged;
    return COIL_OK;
}

float coil_hair_curve_length(const coil_hair_curves *curves, int i)
{
    const coil_vec3 *p = curves->P + curves->first_point[i];
    float length = 0.0f;
    for (int j = 1; j < curves->npoints[i]; j++) length += v3_length(v3_sub(p[j], p[j - 1]));
    return length;
}
