#include "hair/strands.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/random.h"
#include "util/mem.h"
#include "util/vecmath.h"

void coil_emit_params_defaults(coil_emit_params *params)
{
    memset(params, 0, sizeof *params);
    params->root_width = 0.004f;
    params->tip_width = 0.001f;
    params->colour = rgb(0.1f, 0.07f, 0.05f);
}

void coil_hair_strands_free(coil_hair_strands *s)
{
    free(s->npoints);
    free(s->first_point);
    free(s->P);
    free(s->width);
    free(s->Cs);
    memset(s, 0, sizeof *s);
}

coil_status coil_hair_emit(const coil_hair_curves *curves, const coil_emit_params *params, size_t memory_limit,
                           coil_hair_strands *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    coil_status st = coil_hair_curves_check(curves, err, errlen);
    if (st != COIL_OK) return st;
    if (!(params->root_width >= 0.0f) || !(params->tip_width >= 0.0f) || !isfinite(params->root_width) ||
        !isfinite(params->tip_width)) {
        snprintf(err, errlen, "hair widths %g, %g must be >= 0", (double)params->root_width,
                 (double)params->tip_width);
        return COIL_ERROR_INPUT;
    }
    if (params->use_colour &&
        (!(params->colour.r >= 0.0f && params->colour.g >= 0.0f && params->colour.b >= 0.0f) ||
         !isfinite(params->colour.r + params->colour.g + params->colour.b) ||
         !(params->colour_variation >= 0.0f && params->colour_variation <= 1.0f))) {
        snprintf(err, errlen, "hair colour must be finite and >= 0, its variation in 0..1");
        return COIL_ERROR_INPUT;
    }
    size_t n = (size_t)curves->ncurves, np = (size_t)curves->total_points;
    size_t bytes = n * 2 * sizeof(int) + np * (sizeof(coil_vec3) + sizeof(float)) +
                   (params->use_colour ? n * sizeof(coil_color) : 0);
    if (bytes > memory_limit) {
        snprintf(err, errlen, "%zu hair strands of %zu points are over the memory limit of %zu bytes", n, np,
                 memory_limit);
        return COIL_ERROR_LIMIT;
    }
    out->npoints = coil_alloc(n ? n : 1, sizeof(int));
    out->first_point = coil_alloc(n ? n : 1, sizeof(int));
    out->P = coil_alloc(np ? np : 1, sizeof(coil_vec3));
    out->width = coil_alloc(np ? np : 1, sizeof(float));
    if (params->use_colour) out->Cs = coil_alloc(n ? n : 1, sizeof(coil_color));
    if (!out->npoints || !out->first_point || !out->P || !out->width || (params->use_colour && !out->Cs)) {
        coil_hair_strands_free(out);
        snprintf(err, errlen, "out of memory for %zu hair strands", n);
        return COIL_ERROR_NOMEM;
    }
    out->nstrands = curves->ncurves;
    out->total_points = curves->total_points;
    memcpy(out->npoints, curves->npoints, n * sizeof(int));
    memcpy(out->first_point, curves->first_point, n * sizeof(int));
    memcpy(out->P, curves->P, np * sizeof(coil_vec3));
    for (int i = 0; i < curves->ncurves; i++) {
        const coil_vec3 *p = curves->P + curves->first_point[i];
        float *w = out->width + curves->first_point[i];
        int k = curves->npoints[i];
        float length = coil_hair_curve_length(curves, i), s = 0.0f;
        for (int j = 0; j < k; j++) {
            if (j > 0) s += v3_length(v3_sub(p[j], p[j - 1]));
            float u = length > 0.0f ? s / length : (float)j / (float)(k - 1);
            w[j] = params->root_width + (params->tip_width - params->root_width) * u;
        }
        if (out->Cs) {
            float u = coil_random4(params->seed, COIL_HAIR_STREAM_COLOUR, (uint64_t)i, 0, 0);
            out->Cs[i] = rgb_scale(params->colour, 1.0f + params->colour_variation * (2.0f * u - 1.0f));
        }
    }
    return COIL_OK;
}
