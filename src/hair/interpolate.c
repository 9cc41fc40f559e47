#include "hair/interpolate.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hair/duplicate.h"
#include "util/parallel.h"
#include "util/random.h"
#include "hair/polyline.h"
#include "util/mem.h"
#include "util/vecmath.h"

void coil_interpolate_params_defaults(coil_interpolate_params *params)
{
    params->count = 2000;
    params->neighbours = 3;
    params->power = 1.0f;
    params->points = 0;
    params->keep_controls = 1;
    params->seed = 0;
    params->threads = 0;
}

int coil_hair_interpolate_neighbours(const coil_hair_curves *controls, coil_vec3 root, int part, int k,
                                     float power, int *index, float *weight)
{
    if (k < 1) return 0;
    if (k > COIL_INTERPOLATE_MAX_NEIGHBOURS) k = COIL_INTERPOLATE_MAX_NEIGHBOURS;
    float dist[COIL_INTERPOLATE_MAX_NEIGHBOURS];
    int found = 0;
    /* Insertion into a short sorted list: controls are few (tens to thousands). */
    for (int c = 0; c < controls->ncurves; c++) {
        if (controls->part[c] != part) continue;
        float d = v3_length(v3_sub(controls->P[controls->first_point[c]], root));
        if (found == k && d >= dist[k - 1]) continue;
        int at = found < k ? found++ : k - 1;
        while (at > 0 && dist[at - 1] > d) {
            dist[at] = dist[at - 1];
            index[at] = index[at - 1];
            at--;
        }
        dist[at] = d;
        index[at] = c;
    }
    if (found == 0) return 0;
    if (!(dist[0] > 1e-12f)) {
        weight[0] = 1.0f;
        for (int i = 1; i < found; i++) weight[i] = 0.0f;
        return found;
    }
    double sum = 0.0;
    for (int i = 0; i < found; i++) sum += pow((double)dist[i], -(double)power);
    for (int i = 0; i < found; i++) weight[i] = (float)(pow((double)dist[i], -(double)power) / sum);
    return found;
}

static coil_status check(const coil_hair_curves *controls, const coil_scalp *scalp,
                         const coil_interpolate_params *params, char *err, size_t errlen)
{
    coil_status st = coil_hair_curves_check(controls, err, errlen);
    if (st != COIL_OK) return st;
    if (controls->ncurves < 1) {
        snprintf(err, errlen, "interpolation needs at least one control curve");
        return COIL_ERROR_INPUT;
    }
    if (!scalp || scalp->ntris < 1) {
        snprintf(err, errlen, "interpolation needs a scalp");
        return COIL_ERROR_INPUT;
    }
    for (int c = 0; c < controls->ncurves; c++)
        if (controls->root_tri[c] < 0 || controls->root_tri[c] >= scalp->ntris) {
            snprintf(err, errlen, "control curve %d is not on a scalp triangle, so it cannot be interpolated", c);
            return COIL_ERROR_INPUT;
        }
    if (params->count < 0) {
        snprintf(err, errlen, "interpolated hair count %d is negative", params->count);
        return COIL_ERROR_INPUT;
    }
    if (params->neighbours < 1 || params->neighbours > COIL_INTERPOLATE_MAX_NEIGHBOURS) {
        snprintf(err, errlen, "interpolation neighbours %d is outside 1..%d", params->neighbours,
                 COIL_INTERPOLATE_MAX_NEIGHBOURS);
        return COIL_ERROR_INPUT;
    }
    if (!(params->power > 0.0f) || !isfinite(params->power)) {
        snprintf(err, errlen, "interpolation power %g must be > 0", (double)params->power);
        return COIL_ERROR_INPUT;
    }
    if (params->points != 0 && (params->points < 2 || params->points > COIL_INTERPOLATE_MAX_POINTS)) {
        snprintf(err, errlen, "interpolated hair points %d is outside 2..%d", params->points,
                 COIL_INTERPOLATE_MAX_POINTS);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

/* Whether any control curve has this part. */
static int part_has_control(const coil_hair_curves *controls, int part)
{
    for (int c = 0; c < controls->ncurves; c++)
        if (controls->part[c] == part) return 1;
    return 0;
}

/* The triangle whose cumulative-area interval holds x (binary search). */
static int pick_triangle(const double *cumulative, int n, double x)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (cumulative[mid] > x) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* New hairs [begin, end): each from its own random draws, written where
 * the serial order puts it, so the result does not depend on threads. */
typedef struct interpolate_job {
    const coil_hair_curves *controls;
    const coil_scalp *scalp;
    const coil_interpolate_params *params;
    coil_hair_curves *out;
    const coil_vec3 *offsets;
    const float *lengths;
    const double *cumulative;
    double area;
    int m;
    int kept;
    size_t kept_points;
} interpolate_job;

static int interpolate_some(void *user, int begin, int end)
{
    const interpolate_job *jb = user;
    const coil_hair_curves *controls = jb->controls;
    const coil_scalp *scalp = jb->scalp;
    const coil_interpolate_params *params = jb->params;
    coil_hair_curves *out = jb->out;
    const coil_vec3 *offsets = jb->offsets;
    const float *lengths = jb->lengths;
    const double *cumulative = jb->cumulative;
    const double area = jb->area;
    const int m = jb->m;
    coil_vec3 *blend = coil_alloc((size_t)m, sizeof(coil_vec3));
    if (!blend) return 0;
    for (int h = begin; h < end; h++) {
        int curve = jb->kept + h, first = (int)(jb->kept_points + (size_t)h * (size_t)m);
        double x = coil_random4(params->seed, COIL_HAIR_STREAM_INTERPOLATE, (uint64_t)h, 0, 0) * area;
        int tri = pick_triangle(cumulative, scalp->ntris, x);
        float r1 = coil_random4(params->seed, COIL_HAIR_STREAM_INTERPOLATE, (uint64_t)h, 0, 1);
        float r2 = coil_random4(params->seed, COIL_HAIR_STREAM_INTERPOLATE, (uint64_t)h, 0, 2);
        coil_vec3 bary = coil_triangle_uniform_bary(r1, r2);
        coil_vec3 root = coil_scalp_point(scalp, tri, bary), normal = coil_scalp_normal(scalp, tri, bary);
        int index[COIL_INTERPOLATE_MAX_NEIGHBOURS];
        float weight[COIL_INTERPOLATE_MAX_NEIGHBOURS];
        int found = coil_hair_interpolate_neighbours(controls, root, scalp->part[tri], params->neighbours,
                                                     params->power, index, weight);
        float seg_length = 0.0f;
        for (int j = 0; j < m; j++) blend[j] = v3(0, 0, 0);
        for (int i = 0; i < found; i++) {
            const coil_vec3 *o = offsets + (size_t)index[i] * (size_t)m;
            for (int j = 0; j < m; j++) blend[j] = v3_add(blend[j], v3_scale(o[j], weight[i]));
            seg_length += weight[i] * lengths[index[i]] / (float)(m - 1);
        }
        /* Root plus blended offsets, each segment at the mean length. */
        coil_vec3 *q = out->P + first, dir = normal;
        q[0] = root;
        for (int j = 1; j < m; j++) {
            coil_vec3 d = v3_sub(blend[j], blend[j - 1]);
            if (v3_length(d) > 0.0f) dir = v3_normalize(d);
            q[j] = v3_add(q[j - 1], v3_scale(dir, seg_length));
        }
        out->npoints[curve] = m;
        out->first_point[curve] = first;
        out->root_tri[curve] = tri;
        out->root_bary[curve] = bary;
        out->root_N[curve] = normal;
        out->part[curve] = scalp->part[tri];
    }
    free(blend);
    return 1;
}

coil_status coil_hair_interpolate(const coil_hair_curves *controls, const coil_scalp *scalp,
                                  const coil_interpolate_params *params, size_t memory_limit,
                                  coil_hair_curves *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    coil_status st = check(controls, scalp, params, err, errlen);
    if (st != COIL_OK) return st;
    int m = params->points, maxn = 2;
    for (int c = 0; c < controls->ncurves; c++) maxn = controls->npoints[c] > maxn ? controls->npoints[c] : maxn;
    if (m == 0) m = maxn > COIL_INTERPOLATE_MAX_POINTS ? COIL_INTERPOLATE_MAX_POINTS : maxn;

    size_t kept = params->keep_controls ? (size_t)controls->ncurves : 0;
    size_t kept_points = params->keep_controls ? (size_t)controls->total_points : 0;
    double ncurves = (double)kept + (double)params->count;
    double npoints = (double)kept_points + (double)params->count * (double)m;
    if (ncurves > (double)INT_MAX || npoints > (double)INT_MAX) {
        snprintf(err, errlen, "%d interpolated hairs of %d points exceed the limit of %d points", params->count, m,
                 INT_MAX);
        return COIL_ERROR_LIMIT;
    }
    /* Scratch: resampled control offsets and lengths, cumulative areas, one hair. */
    size_t scratch = (size_t)controls->ncurves * (size_t)m * sizeof(coil_vec3) +
                     (size_t)controls->ncurves * sizeof(float) + (size_t)scalp->ntris * sizeof(double) +
                     (coil_polyline_resample_scratch(maxn) + (size_t)m) * sizeof(coil_vec3);
    size_t result = coil_hair_curves_bytes((size_t)ncurves, (size_t)npoints);
    if (scratch > memory_limit || result > memory_limit - scratch) {
        snprintf(err, errlen, "%d interpolated hairs of %d points are over the memory limit of %zu bytes",
                 params->count, m, memory_limit);
        return COIL_ERROR_LIMIT;
    }

    coil_vec3 *offsets = coil_alloc((size_t)controls->ncurves * (size_t)m, sizeof(coil_vec3));
    float *lengths = coil_alloc((size_t)controls->ncurves, sizeof(float));
    double *cumulative = coil_alloc((size_t)scalp->ntris, sizeof(double));
    coil_vec3 *resample = coil_alloc(coil_polyline_resample_scratch(maxn), sizeof(coil_vec3));
    if (!offsets || !lengths || !cumulative || !resample) {
        st = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory interpolating hair");
        goto done;
    }

    /* Controls by arc length, as offsets from their roots (appendix C.2). */
    for (int c = 0; c < controls->ncurves; c++) {
        coil_vec3 *o = offsets + (size_t)c * (size_t)m;
        const coil_vec3 *p = controls->P + controls->first_point[c];
        coil_polyline_resample(p, controls->npoints[c], m, o, resample);
        float length = 0.0f;
        for (int j = 1; j < m; j++) length += v3_length(v3_sub(o[j], o[j - 1]));
        for (int j = m - 1; j >= 0; j--) o[j] = v3_sub(o[j], o[0]);
        lengths[c] = length;
    }

    /* Area-weighted triangle choice over the parts that have controls. */
    double area = 0.0;
    for (int t = 0; t < scalp->ntris; t++) {
        if (part_has_control(controls, scalp->part[t])) area += scalp->area[t];
        cumulative[t] = area;
    }
    if (!(area > 0.0) && params->count > 0) {
        st = COIL_ERROR_INPUT;
        snprintf(err, errlen, "no scalp triangle shares a part with a control curve");
        goto done;
    }

    st = coil_hair_curves_alloc((int)ncurves, (size_t)npoints, memory_limit, out, err, errlen);
    if (st != COIL_OK) goto done;
    if (params->keep_controls) {
        memcpy(out->npoints, controls->npoints, kept * sizeof(int));
        memcpy(out->first_point, controls->first_point, kept * sizeof(int));
        memcpy(out->root_tri, controls->root_tri, kept * sizeof(int));
        memcpy(out->root_bary, controls->root_bary, kept * sizeof(coil_vec3));
        memcpy(out->root_N, controls->root_N, kept * sizeof(coil_vec3));
        memcpy(out->part, controls->part, kept * sizeof(int));
        memcpy(out->P, controls->P, kept_points * sizeof(coil_vec3));
    }
    interpolate_job jb = {controls, scalp, params, out, offsets, lengths, cumulative, area, m,
                          (int)kept, kept_points};
    if (!coil_parallel(params->count, params->threads, 64, interpolate_some, &jb)) {
        coil_hair_curves_free(out);
        st = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory interpolating hair");
    }

done:
    free(offsets);
    free(lengths);
    free(cumulative);
    free(resample);
    return st;
}
