#include "hair/polyline.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include "util/parallel.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* Sub-segments per span of the fine polyline that measures arc length and
 * estimates how much a span turns. */
#define FINE_STEPS 16

void coil_polyline_params_defaults(coil_polyline_params *params)
{
    params->segments = 5;
    params->max_angle = 0.0f;
    params->max_segments = 16;
    params->threads = 0;
}

coil_vec3 coil_hermite_point(coil_vec3 p1, coil_vec3 p2, coil_vec3 r1, coil_vec3 r2, float t)
{
    /* The thesis's coefficients, 4.2.6.1 [Wright 2002]. */
    float t2 = t * t;
    float t3 = t2 * t;
    float h2 = 3.0f * t2 - t3 - t3;
    float h1 = 1.0f - h2;
    float h4 = t3 - t2;
    float h3 = h4 - t2 + t;
    return v3_add(v3_add(v3_scale(p1, h1), v3_scale(p2, h2)), v3_add(v3_scale(r1, h3), v3_scale(r2, h4)));
}

void coil_polyline_tangents(const coil_vec3 *p, int n, coil_vec3 *r)
{
    coil_vec3 before, after;
    if (n >= 3) {
        /* Imaginary points on the parabola through the nearest three. */
        before = v3_add(v3_scale(v3_sub(p[0], p[1]), 3.0f), p[2]);
        after = v3_add(v3_scale(v3_sub(p[n - 1], p[n - 2]), 3.0f), p[n - 3]);
    } else {
        before = v3_sub(v3_scale(p[0], 2.0f), p[1]);
        after = v3_sub(v3_scale(p[n - 1], 2.0f), p[n - 2]);
    }
    for (int i = 0; i < n; i++) {
        coil_vec3 prev = i > 0 ? p[i - 1] : before;
        coil_vec3 next = i < n - 1 ? p[i + 1] : after;
        r[i] = v3_scale(v3_sub(next, prev), 0.5f);
    }
}

/* Writes span i of the curve with m segments: the m points at t = 0 .. (m-1)/m. */
static void emit_span(const coil_vec3 *p, const coil_vec3 *r, int i, int m, coil_vec3 *out)
{
    out[0] = p[i];
    for (int k = 1; k < m; k++) out[k] = coil_hermite_point(p[i], p[i + 1], r[i], r[i + 1], (float)k / (float)m);
}

/* The angle in degrees between segments a and b; 0 if either vanishes. */
static float turn_degrees(coil_vec3 a, coil_vec3 b)
{
    float la = v3_length(a), lb = v3_length(b);
    if (!(la > 0.0f) || !(lb > 0.0f)) return 0.0f;
    float c = v3_dot(a, b) / (la * lb);
    c = c > 1.0f ? 1.0f : c < -1.0f ? -1.0f : c;
    return acosf(c) * (180.0f / COIL_PI);
}

/* Total turning of span i, on a fine polyline. */
static float span_turning(const coil_vec3 *p, const coil_vec3 *r, int i)
{
    coil_vec3 prev = p[i], prev_seg = v3(0, 0, 0);
    float total = 0.0f;
    for (int k = 1; k <= FINE_STEPS; k++) {
        coil_vec3 q = coil_hermite_point(p[i], p[i + 1], r[i], r[i + 1], (float)k / FINE_STEPS);
        coil_vec3 seg = v3_sub(q, prev);
        if (k > 1) total += turn_degrees(prev_seg, seg);
        prev_seg = seg;
        prev = q;
    }
    return total;
}

/* Builds the polyline of one curve of n points with segments m[] per span
 * into out; returns its point count. */
static int build(const coil_vec3 *p, const coil_vec3 *r, int n, const int *m, coil_vec3 *out)
{
    int k = 0;
    for (int i = 0; i + 1 < n; i++) {
        emit_span(p, r, i, m[i], out + k);
        k += m[i];
    }
    out[k++] = p[n - 1];
    return k;
}

/* Adaptive segment counts for one curve: an estimate from each span's
 * turning, then one more segment for every span touching a corner that
 * still exceeds the bound, until none does or the cap stops it. seg_span
 * and bumped are scratch of (n-1)*cap and n-1 entries; line holds the
 * polyline, (n-1)*cap + 1 points. */
static void adapt(const coil_vec3 *p, const coil_vec3 *r, int n, float max_angle, int cap, int *m,
                  int *seg_span, unsigned char *bumped, coil_vec3 *line)
{
    for (int i = 0; i + 1 < n; i++) {
        int est = (int)ceilf(span_turning(p, r, i) / max_angle);
        m[i] = est < 1 ? 1 : est > cap ? cap : est;
    }
    for (;;) {
        int count = build(p, r, n, m, line), s = 0;
        for (int i = 0; i + 1 < n; i++) {
            for (int k = 0; k < m[i]; k++) seg_span[s++] = i;
            bumped[i] = 0;
        }
        int changed = 0;
        for (int k = 1; k + 1 < count; k++) {
            if (turn_degrees(v3_sub(line[k], line[k - 1]), v3_sub(line[k + 1], line[k])) <= max_angle) continue;
            int a = seg_span[k - 1], b = seg_span[k];
            if (!bumped[a] && m[a] < cap) {
                m[a]++;
                bumped[a] = changed = 1;
            }
            if (!bumped[b] && m[b] < cap) {
                m[b]++;
                bumped[b] = changed = 1;
            }
        }
        if (!changed) return;
    }
}

static coil_status check_params(const coil_polyline_params *params, char *err, size_t errlen)
{
    if (params->max_angle != 0.0f) {
        if (!(params->max_angle > 0.0f && params->max_angle < 180.0f)) {
            snprintf(err, errlen, "polyline maximum angle %g is outside (0, 180) degrees", (double)params->max_angle);
            return COIL_ERROR_INPUT;
        }
        if (params->max_segments < 1 || params->max_segments > COIL_POLYLINE_MAX_SEGMENTS) {
            snprintf(err, errlen, "polyline maximum segments %d is outside 1..%d", params->max_segments,
                     COIL_POLYLINE_MAX_SEGMENTS);
            return COIL_ERROR_INPUT;
        }
    } else if (params->segments < 1 || params->segments > COIL_POLYLINE_MAX_SEGMENTS) {
        snprintf(err, errlen, "polyline segments %d is outside 1..%d", params->segments, COIL_POLYLINE_MAX_SEGMENTS);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

/* A range of curves on one thread (parallel.h), with its own scratch: one
 * curve's tangents, polyline and span map at the cap. */
typedef struct polyline_job {
    const coil_hair_curves *in;
    const coil_polyline_params *params;
    int adaptive, cap, maxn;
    size_t line_cap;
    int *m;                      /* segments per span, all curves */
    const size_t *span0;         /* per curve: its first span in m */
    coil_hair_curves *out;       /* pass 2 */
} polyline_job;

static int count_some(void *user, int begin, int end)
{
    const polyline_job *jb = user;
    const coil_hair_curves *in = jb->in;
    coil_vec3 *r = coil_alloc((size_t)jb->maxn, sizeof(coil_vec3));
    coil_vec3 *line = coil_alloc(jb->line_cap, sizeof(coil_vec3));
    int *seg_span = coil_alloc(jb->line_cap, sizeof(int));
    unsigned char *bumped = coil_alloc((size_t)jb->maxn, 1);
    int ok = r && line && seg_span && bumped;
    for (int c = begin; ok && c < end; c++) {
        const coil_vec3 *p = in->P + in->first_point[c];
        int n = in->npoints[c];
        int *m = jb->m + jb->span0[c];
        if (jb->adaptive) {
            coil_polyline_tangents(p, n, r);
            adapt(p, r, n, jb->params->max_angle, jb->cap, m, seg_span, bumped, line);
        } else {
            for (int i = 0; i + 1 < n; i++) m[i] = jb->cap;
        }
    }
    free(r);
    free(line);
    free(seg_span);
    free(bumped);
    return ok;
}

static int build_some(void *user, int begin, int end)
{
    const polyline_job *jb = user;
    const coil_hair_curves *in = jb->in;
    coil_hair_curves *out = jb->out;
    coil_vec3 *r = coil_alloc((size_t)jb->maxn, sizeof(coil_vec3));
    if (!r) return 0;
    for (int c = begin; c < end; c++) {
        const coil_vec3 *p = in->P + in->first_point[c];
        int n = in->npoints[c];
        coil_polyline_tangents(p, n, r);
        out->npoints[c] = build(p, r, n, jb->m + jb->span0[c], out->P + out->first_point[c]);
        out->root_tri[c] = in->root_tri[c];
        out->root_bary[c] = in->root_bary[c];
        out->root_N[c] = in->root_N[c];
        out->part[c] = in->part[c];
    }
    free(r);
    return 1;
}

coil_status coil_hair_polyline(const coil_hair_curves *in, const coil_polyline_params *params,
                               size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen)
{
    coil_status st = check_params(params, err, errlen);
    if (st == COIL_OK) st = coil_hair_curves_check(in, err, errlen);
    if (st != COIL_OK) return st;
    int adaptive = params->max_angle > 0.0f;
    int cap = adaptive ? params->max_segments : params->segments;
    int maxn = 2;
    for (int i = 0; i < in->ncurves; i++) maxn = in->npoints[i] > maxn ? in->npoints[i] : maxn;
    size_t nspans = (size_t)in->total_points - (size_t)in->ncurves;

    /* Scratch: per-span counts for every curve, and per thread one curve's
     * tangents, polyline and span map at the cap. */
    size_t line_cap = (size_t)(maxn - 1) * (size_t)cap + 1;
    double per_thread = (double)maxn * (double)sizeof(coil_vec3) +
                        (double)line_cap * (double)(sizeof(coil_vec3) + sizeof(int)) + (double)maxn;
    double scratch_d = (double)nspans * (double)sizeof(int) + per_thread * coil_parallel_thread_count(params->threads);
    size_t scratch = scratch_d < (double)SIZE_MAX / 2 ? (size_t)scratch_d : SIZE_MAX / 2;
    if (scratch > memory_limit) {
        snprintf(err, errlen, "polylines need %zu bytes of scratch, over the memory limit of %zu", scratch, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    int *m = coil_alloc(nspans ? nspans : 1, sizeof(int));
    size_t *span0 = coil_alloc((size_t)in->ncurves + 1, sizeof(size_t));
    if (!m || !span0) {
        st = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory making polylines");
        goto done;
    }
    span0[0] = 0;
    for (int c = 0; c < in->ncurves; c++) span0[c + 1] = span0[c] + (size_t)(in->npoints[c] - 1);
    polyline_job jb = {in, params, adaptive, cap, maxn, line_cap, m, span0, NULL};

    /* Pass 1: segment counts and the output size, checked before allocating. */
    if (!coil_parallel(in->ncurves, params->threads, 32, count_some, &jb)) {
        st = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory making polylines");
        goto done;
    }
    size_t total = 0;
    for (size_t i = 0; i < nspans; i++) total += (size_t)m[i];
    total += (size_t)in->ncurves;
    if (coil_hair_curves_bytes((size_t)in->ncurves, total) > memory_limit - scratch) {
        st = COIL_ERROR_LIMIT;
        snprintf(err, errlen, "polylines of %zu points are over the memory limit of %zu bytes", total, memory_limit);
        goto done;
    }
    st = coil_hair_curves_alloc(in->ncurves, total, memory_limit, out, err, errlen);
    if (st != COIL_OK) goto done;

    /* Pass 2: the points, each curve where the serial order puts it. */
    int first = 0;
    for (int c = 0; c < in->ncurves; c++) {
        out->first_point[c] = first;
        for (size_t i = span0[c]; i < span0[c + 1]; i++) first += m[i];
        first += 1;
    }
    jb.out = out;
    if (!coil_parallel(in->ncurves, params->threads, 32, build_some, &jb)) {
        coil_hair_curves_free(out);
        st = COIL_ERROR_NOMEM;
        snprintf(err, errlen, "out of memory making polylines");
    }

done:
    free(m);
    free(span0);
    return st;
}

size_t coil_polyline_resample_scratch(int n)
{
    size_t fine = (size_t)(n - 1) * FINE_STEPS + 1;
    return (size_t)n + 2 * fine;
}

void coil_polyline_resample(const coil_vec3 *p, int n, int m, coil_vec3 *out, coil_vec3 *scratch)
{
    size_t fine = (size_t)(n - 1) * FINE_STEPS + 1;
    coil_vec3 *r = scratch, *line = scratch + n, *arc = line + fine; /* arc[k].x: length up to line[k] */
    coil_polyline_tangents(p, n, r);
    size_t k = 0;
    for (int i = 0; i + 1 < n; i++)
        for (int j = 0; j < FINE_STEPS; j++)
            line[k++] = coil_hermite_point(p[i], p[i + 1], r[i], r[i + 1], (float)j / FINE_STEPS);
    line[k] = p[n - 1];
    arc[0].x = 0.0f;
    for (k = 1; k < fine; k++) arc[k].x = arc[k - 1].x + v3_length(v3_sub(line[k], line[k - 1]));
    float length = arc[fine - 1].x;
    out[0] = p[0];
    size_t seg = 1;
    for (int j = 1; j + 1 < m; j++) {
        float s = length * (float)j / (float)(m - 1);
        while (seg + 1 < fine && arc[seg].x < s) seg++;
        float a = arc[seg - 1].x, b = arc[seg].x;
        float f = b > a ? (s - a) / (b - a) : 0.0f;
        f = f < 0.0f ? 0.0f : f > 1.0f ? 1.0f : f;
        out[j] = v3_lerp(line[seg - 1], line[seg], f);
    }
    out[m - 1] = p[n - 1];
}
