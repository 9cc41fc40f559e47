/* Twist and braid wisps and their clusters (wisp.h). */
#include "hair/wisp.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hair/frames.h"
#include "util/random.h"
#include "hair/polyline.h"
#include "util/mem.h"
#include "util/vecmath.h"

#define DEG (COIL_PI / 180.0f)

void coil_wisp_params_defaults(coil_wisp_params *p, coil_wisp_kind kind)
{
    memset(p, 0, sizeof *p);
    p->kind = kind;
    p->curves = 3;
    p->radius = 0.012f;
    p->twist = 30.0f;
    p->angle = 120.0f;
    p->samples = 4;
    p->flatness = 2.0f;
}

coil_status coil_wisp_params_check(const coil_wisp_params *p, char *err, size_t errlen)
{
    if (p->curves < 1 || p->curves > COIL_WISP_MAX_CURVES) {
        snprintf(err, errlen, "the number of curves must be from 1 to %d, got %d", COIL_WISP_MAX_CURVES, p->curves);
        return COIL_ERROR_INPUT;
    }
    if (!(p->radius >= 0.0f) || !isfinite(p->radius)) {
        snprintf(err, errlen, "the radius must be >= 0, got %g", (double)p->radius);
        return COIL_ERROR_INPUT;
    }
    if (!isfinite(p->twist) || !isfinite(p->angle) || !isfinite(p->phase) || fabsf(p->twist) > 360.0f ||
        fabsf(p->angle) > 360.0f) {
        snprintf(err, errlen, "twist and angle must be finite degrees in -360..360, got %g and %g", (double)p->twist,
                 (double)p->angle);
        return COIL_ERROR_INPUT;
    }
    if (p->samples < 1 || p->samples > COIL_WISP_MAX_SAMPLES) {
        snprintf(err, errlen, "samples must be from 1 to %d, got %d", COIL_WISP_MAX_SAMPLES, p->samples);
        return COIL_ERROR_INPUT;
    }
    if (!(p->flatness >= 1.0f && p->flatness <= 3.0f)) {
        snprintf(err, errlen, "flatness must be in 1..3 (thesis 4.2.5), got %g", (double)p->flatness);
        return COIL_ERROR_INPUT;
    }
    if (!(p->taper >= 0.0f && p->taper <= 1.0f) || !(p->taper_start >= 0.0f && p->taper_start < 1.0f)) {
        snprintf(err, errlen, "taper must be in 0..1 and taperstart in 0..1 (below 1)");
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

size_t coil_wisp_points(const coil_wisp_params *p, int npoints)
{
    return (size_t)(npoints - 1) * (size_t)p->samples + 1;
}

/* The cross-section offset of one wisp (wisp.h). */
static void wisp_offset(const coil_wisp_params *p, float theta, float r, float *x, float *y)
{
    float a = r * cosf(theta);
    float b = p->kind == COIL_WISP_BRAID ? r * sinf(2.0f * theta) / p->flatness : r * sinf(theta);
    *x = p->invert ? b : a;
    *y = p->invert ? a : b;
}

coil_status coil_wisp_curves(const coil_hair_curves *guides, const coil_wisp_params *p, size_t memory_limit,
                             coil_hair_curves *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    coil_status st = coil_wisp_params_check(p, err, errlen);
    if (st == COIL_OK) st = coil_hair_curves_check(guides, err, errlen);
    if (st != COIL_OK) return st;
    /* Sizes first, in double so that absurd counts cannot wrap. */
    double total = 0.0, longest = 0.0;
    for (int g = 0; g < guides->ncurves; g++) {
        double n = (double)(guides->npoints[g] - 1) * p->samples + 1;
        total += n * p->curves;
        longest = n > longest ? n : longest;
    }
    double bytes = (double)coil_hair_curves_bytes(0, 0) + total * sizeof(coil_vec3) +
                   longest * (sizeof(coil_frame) + sizeof(coil_vec3));
    if (total > (double)INT32_MAX || (double)guides->ncurves * p->curves > (double)INT32_MAX ||
        bytes > (double)memory_limit) {
        snprintf(err, errlen, "%g wisp points are over the memory limit of %zu bytes", total, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    int ncurves = guides->ncurves * p->curves;
    st = coil_hair_curves_alloc(ncurves, (size_t)total, memory_limit, out, err, errlen);
    if (st != COIL_OK) return st;
    coil_vec3 *line = coil_alloc((size_t)longest, sizeof *line);
    coil_frame *f = coil_alloc((size_t)longest, sizeof *f);
    coil_vec3 *r = coil_alloc((size_t)longest, sizeof *r);
    if (!line || !f || !r) {
        free(line), free(f), free(r);
        coil_hair_curves_free(out);
        snprintf(err, errlen, "out of memory making wisps");
        return COIL_ERROR_NOMEM;
    }
    int next = 0;
    for (int g = 0; g < guides->ncurves; g++) {
        const coil_vec3 *P = guides->P + guides->first_point[g];
        int n = guides->npoints[g], m = (n - 1) * p->samples + 1;
        coil_polyline_tangents(P, n, r);
        for (int s = 0, k = 0; s < n - 1; s++)
            for (int j = 0; j < p->samples; j++, k++)
                line[k] = coil_hermite_point(P[s], P[s + 1], r[s], r[s + 1], (float)j / (float)p->samples);
        line[m - 1] = P[n - 1];
        coil_rmf_frames(line, m, f);
        /* Arc length fractions for the taper. */
        float length = 0.0f;
        for (int i = 1; i < m; i++) length += v3_length(v3_sub(line[i], line[i - 1]));
        float phase = p->phase;
        if (p->random_phase) phase += 360.0f * coil_random4(p->seed, COIL_HAIR_STREAM_PHASE, (uint64_t)g, 1, 0);
        for (int k = 0; k < p->curves; k++) {
            int c = g * p->curves + k;
            out->npoints[c] = m;
            out->first_point[c] = next;
            out->root_tri[c] = guides->root_tri[g];
            out->root_bary[c] = guides->root_bary[g];
            out->root_N[c] = guides->root_N[g];
            out->part[c] = guides->part[g];
            float s = 0.0f;
            for (int i = 0; i < m; i++) {
                if (i > 0) s += v3_length(v3_sub(line[i], line[i - 1]));
                float a = length > 0.0f ? s / length : 0.0f;
                float ramp = a <= p->taper_start ? 0.0f : (a - p->taper_start) / (1.0f - p->taper_start);
                float radius = p->radius * (1.0f - p->taper * (ramp < 1.0f ? ramp : 1.0f));
                float theta = (phase + (float)i * p->twist + (float)k * p->angle) * DEG, x, y;
                wisp_offset(p, theta, radius, &x, &y);
                out->P[next++] = v3_add(line[i], v3_add(v3_scale(f[i].N, x), v3_scale(f[i].B, y)));
            }
        }
    }
    free(line), free(f), free(r);
    return COIL_OK;
}

void coil_cluster_layers_defaults(coil_cluster_layers *l)
{
    memset(l, 0, sizeof *l);
    l->count = 3;
    l->radii[0] = 1.0f;
    l->radii[1] = 0.8f;
    l->radii[2] = 0.6f;
    l->radii[3] = 0.4f;
    l->darkening = 0.5f;
}

coil_status coil_cluster_layers_check(const coil_cluster_layers *l, char *err, size_t errlen)
{
    if (l->count < 1 || l->count > COIL_CLUSTER_MAX_LAYERS) {
        snprintf(err, errlen, "layers must be from 1 to %d, got %d", COIL_CLUSTER_MAX_LAYERS, l->count);
        return COIL_ERROR_INPUT;
    }
    for (int k = 0; k < l->count; k++)
        if (!(l->radii[k] > 0.0f && l->radii[k] <= 1.0f)) {
            snprintf(err, errlen, "layer radius %d must be in (0, 1], got %g", k, (double)l->radii[k]);
            return COIL_ERROR_INPUT;
        }
    if (!(l->darkening >= 0.0f && l->darkening <= 1.0f)) {
        snprintf(err, errlen, "darkening must be in 0..1, got %g", (double)l->darkening);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

size_t coil_cluster_triangles(const coil_hair_curves *wisps, const coil_gc_params *gc,
                              const coil_cluster_layers *layers)
{
    size_t total = 0;
    for (int c = 0; c < wisps->ncurves; c++) {
        size_t v, t;
        coil_gc_counts(gc, wisps->npoints[c], &v, &t);
        total += t * (size_t)layers->count;
    }
    return total;
}

coil_status coil_cluster_build(const coil_hair_curves *wisps, const coil_gc_params *gc,
                               const coil_cluster_layers *layers, coil_color colour, const coil_head_sdf *head,
                               float clearance, size_t memory_limit, coil_hair_mesh *mesh, char *err, size_t errlen)
{
    coil_status st = coil_gc_params_check(gc, err, errlen);
    if (st == COIL_OK) st = coil_cluster_layers_check(layers, err, errlen);
    if (st == COIL_OK) st = coil_hair_curves_check(wisps, err, errlen);
    if (st != COIL_OK) return st;
    double verts = 0.0, tris = 0.0;
    int longest = 2;
    for (int c = 0; c < wisps->ncurves; c++) {
        double segs = (double)(wisps->npoints[c] - 1) * gc->segments;
        verts += (segs + 1) * (gc->sides + 1) * layers->count;
        tris += segs * gc->sides * 2.0 * layers->count;
        longest = wisps->npoints[c] > longest ? wisps->npoints[c] : longest;
    }
    double scratch = (double)(longest - 1) * gc->segments * 64.0 + longest * 16.0;
    if (verts > (double)INT32_MAX || tris > (double)(INT32_MAX / 3) ||
        (double)coil_hair_mesh_bytes((size_t)verts, (size_t)tris) + scratch > (double)memory_limit) {
        snprintf(err, errlen, "%g triangles of clusters are over the memory limit of %zu bytes", tris, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    st = coil_hair_mesh_reserve(mesh, (size_t)verts, (size_t)tris, memory_limit, err, errlen);
    if (st != COIL_OK) return st;
    void *buf = malloc(coil_gc_scratch_bytes(gc, longest));
    if (!buf) {
        snprintf(err, errlen, "out of memory making clusters");
        return COIL_ERROR_NOMEM;
    }
    for (int c = 0; c < wisps->ncurves; c++)
        for (int k = 0; k < layers->count; k++) {
            float dark = layers->count > 1 ? layers->darkening * (float)k / (float)(layers->count - 1) : 0.0f;
            coil_gc_append(mesh, wisps->P + wisps->first_point[c], wisps->npoints[c], gc, layers->radii[k],
                           rgb_scale(colour, 1.0f - dark), head, clearance, buf);
        }
    free(buf);
    return COIL_OK;
}
