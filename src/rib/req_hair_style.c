/* The hair steps that reshape the curves of a hair block (thesis ch.
 * 4.2.3-4.2.6; docs/scene-format.md "Hair"): HairStyle, HairDuplicate,
 * HairInterpolate, HairStray and HairPolyline. The block itself is in
 * rib/req_hair.c. Unknown parameters are errors (COIL_PARAMS_REFUSE). */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hair/duplicate.h"
#include "hair/interpolate.h"
#include "hair/polyline.h"
#include "hair/stray.h"
#include "hair/style.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "rib/req_hair.h"
#include "util/mem.h"

static int integer_in(double x, double lo, double hi) { return x >= lo && x <= hi && x == floor(x); }

/* ---- HairStyle ------------------------------------------------------------------------ */

/* The parameters each style takes, in one table per style. */
static coil_status style_params(coil_parser *p, const coil_request *req, coil_style_op *op, float range[2],
                                int *has_range, float plane[6], int *has_plane)
{
    const coil_param_spec gravity[] = {
        {"direction", COIL_SPEC_VEC3, .dest = &op->direction},
        {"strength", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->strength},
        {"stiffness", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->stiffness},
    };
    const coil_param_spec comb[] = {
        {"direction", COIL_SPEC_VEC3, .dest = &op->direction},
        {"strength", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->strength},
        {"falloff", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &op->falloff},
    };
    const coil_param_spec wave[] = {
        {"direction", COIL_SPEC_VEC3, .dest = &op->direction},
        {"amplitude", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->amplitude},
        {"wavelength", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &op->wavelength},
        {"phase", COIL_SPEC_FLOAT, .dest = &op->phase},
        {"randomphase", COIL_SPEC_FLAG, .dest = &op->random_phase},
        {"samples", COIL_SPEC_INT, .lo = 4, .hi = 64, .dest = &op->samples},
        {"seed", COIL_SPEC_SEED, .dest = &op->seed},
    };
    const coil_param_spec length[] = {
        {"range", COIL_SPEC_FLOATS, .count = 2, .dest = range, .given = has_range},
        {"seed", COIL_SPEC_SEED, .dest = &op->seed},
    };
    const coil_param_spec cut[] = {
        {"length", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->max_length},
        {"plane", COIL_SPEC_FLOATS, .count = 6, .dest = plane, .given = has_plane},
        {"minlength", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->min_length},
    };
    const coil_param_spec jitter[] = {
        {"amount", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &op->amount},
        {"seed", COIL_SPEC_SEED, .dest = &op->seed},
    };
    const coil_param_spec *specs = gravity;
    int n = COIL_SPECS(gravity);
    switch (op->kind) {
    case COIL_STYLE_GRAVITY: break;
    case COIL_STYLE_COMB: specs = comb, n = COIL_SPECS(comb); break;
    case COIL_STYLE_CURL: specs = wave + 1, n = COIL_SPECS(wave) - 1; break; /* a wave without a direction */
    case COIL_STYLE_WAVE: specs = wave, n = COIL_SPECS(wave); break;
    case COIL_STYLE_LENGTH: specs = length, n = COIL_SPECS(length); break;
    case COIL_STYLE_CUT: specs = cut, n = COIL_SPECS(cut); break;
    case COIL_STYLE_JITTER: specs = jitter, n = COIL_SPECS(jitter); break;
    }
    return coil_read_params(p, req, coil_style_kind_name(op->kind), specs, n, COIL_PARAMS_REFUSE);
}

coil_status coil_req_hair_style(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_style_kind kind;
    if (!coil_style_kind_from_name(req->args[0].string, &kind))
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                  "unknown style \"%s\" (coil has \"gravity\", \"comb\", \"curl\", \"wave\", "
                                  "\"length\", \"cut\", \"jitter\")",
                                  req->args[0].string);
    coil_style_op op = coil_style_op_defaults(kind);
    float range[2], plane[6];
    int has_range = 0, has_plane = 0;
    if ((st = style_params(p, req, &op, range, &has_range, plane, &has_plane)) != COIL_OK) return st;
    if (kind == COIL_STYLE_COMB && !(op.falloff <= 1.0f))
        return coil_req_param_error(p, req, "falloff", COIL_ERROR_INPUT, "\"falloff\" must be in (0, 1], got %g",
                                    (double)op.falloff);
    if (has_range && !(range[0] > 0.0f && range[0] <= range[1]))
        return coil_req_param_error(p, req, "range", COIL_ERROR_INPUT, "\"range\" [%g %g] must have 0 < min <= max",
                                    (double)range[0], (double)range[1]);
    if (has_range) op.min_factor = range[0], op.max_factor = range[1];
    if (has_plane) {
        op.use_plane = 1;
        op.plane_point = v3(plane[0], plane[1], plane[2]);
        op.plane_normal = v3(plane[3], plane[4], plane[5]);
    }
    if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    st = coil_style_apply(&b->curves, &op, 1, b->collide ? &b->sdf : NULL, b->offset,
                          coil_context_memory_limit(p->ctx), err, sizeof err);
    return st == COIL_OK ? st : coil_hair_step_error(p, req, st, err);
}

/* ---- HairDuplicate, HairInterpolate ------------------------------------------------------ */

coil_status coil_req_hair_duplicate(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_duplicate_params dp;
    coil_duplicate_params_defaults(&dp);
    const coil_param_spec specs[] = {
        {"seed", COIL_SPEC_SEED, .dest = &dp.seed},
        {"keepcontrols", COIL_SPEC_FLAG, .dest = &dp.keep_controls},
    };
    if ((st = coil_check_param_names(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    dp.copies = req->args[0].integer;
    if (dp.copies < 0)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "the number of copies must be >= 0, got %d", dp.copies);
    /* Refused here, before anything is allocated. */
    if (dp.copies > COIL_DUPLICATE_MAX_COPIES)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_LIMIT, "%d copies per control curve is over coil's limit of %d",
                                  dp.copies, COIL_DUPLICATE_MAX_COPIES);
    if ((st = coil_read_param_values(p, req, specs, COIL_SPECS(specs))) != COIL_OK) return st;
    if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
    if ((st = coil_hair_need_scalp(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_duplicate(&b->curves, &b->scalp, &dp, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    coil_hair_replace_curves(b, &out);
    coil_hair_collide(b);
    return COIL_OK;
}

coil_status coil_req_hair_interpolate(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_interpolate_params ip;
    coil_interpolate_params_defaults(&ip);
    const coil_param_spec specs[] = {
        {"neighbours", COIL_SPEC_INT, .lo = 1, .hi = COIL_INTERPOLATE_MAX_NEIGHBOURS, .dest = &ip.neighbours},
        {"power", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &ip.power},
        {"points", COIL_SPEC_INT, .lo = 0, .hi = COIL_INTERPOLATE_MAX_POINTS, .dest = &ip.points},
        {"seed", COIL_SPEC_SEED, .dest = &ip.seed},
        {"keepcontrols", COIL_SPEC_FLAG, .dest = &ip.keep_controls},
    };
    if ((st = coil_check_param_names(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    ip.count = req->args[0].integer;
    if (ip.count < 0)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "the number of hairs must be >= 0, got %d", ip.count);
    if ((st = coil_read_param_values(p, req, specs, COIL_SPECS(specs))) != COIL_OK) return st;
    if (ip.points == 1)
        return coil_req_param_error(p, req, "points", COIL_ERROR_INPUT,
                                    "\"points\" must be 0 (the controls' most) or at least 2");
    if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
    if ((st = coil_hair_need_scalp(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_interpolate(&b->curves, &b->scalp, &ip, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    coil_hair_replace_curves(b, &out);
    coil_hair_collide(b);
    return COIL_OK;
}

/* ---- HairStray --------------------------------------------------------------------------- */

/* Argument i as one hair index. */
static coil_status hair_index(coil_parser *p, const coil_request *req, int i, int *index)
{
    if (req->nargs <= i || req->args[i].count != 1)
        return coil_req_error(p, req, COIL_ERROR_INPUT, "\"%s\" needs one hair number after it", req->args[0].string);
    double x = req->args[i].floats[0];
    if (!integer_in(x, 0, INT_MAX))
        return coil_req_arg_error(p, req, i, COIL_ERROR_INPUT, "hair number %g is not an integer >= 0", x);
    *index = (int)x;
    return COIL_OK;
}

coil_status coil_req_hair_stray(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    size_t limit = coil_context_memory_limit(p->ctx);
    if (strcmp(kind, "delete") == 0) {
        if ((st = coil_read_params(p, req, kind, NULL, 0, COIL_PARAMS_REFUSE)) != COIL_OK) return st;
        if (req->nargs != 2)
            return coil_req_error(p, req, COIL_ERROR_INPUT, "\"delete\" needs one array of hair numbers");
        if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
        const coil_arg *list = &req->args[1];
        int *indices = coil_alloc(list->count > 0 ? (size_t)list->count : 1, sizeof *indices);
        if (!indices) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
        for (int i = 0; i < list->count; i++) {
            if (!integer_in(list->floats[i], 0, INT_MAX)) {
                free(indices);
                return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT, "hair number %g is not an integer >= 0",
                                          (double)list->floats[i]);
            }
            indices[i] = (int)list->floats[i];
        }
        st = coil_hair_delete(&b->curves, indices, list->count, err, sizeof err);
        free(indices);
    } else if (strcmp(kind, "reshape") == 0) {
        int index = 0;
        const coil_param *P = NULL;
        const coil_param_spec specs[] = {{"P", COIL_SPEC_NUMBERS, .dest = &P}};
        if ((st = coil_check_param_names(p, req, kind, specs, 1, COIL_PARAMS_REFUSE)) != COIL_OK) return st;
        if ((st = hair_index(p, req, 1, &index)) != COIL_OK) return st;
        if (req->nargs > 2)
            return coil_req_arg_error(p, req, 2, COIL_ERROR_INPUT, "\"reshape\" takes the points as \"P\"");
        if ((st = coil_read_param_values(p, req, specs, 1)) != COIL_OK) return st;
        if (!P || P->count % 3 != 0)
            return coil_req_param_error(p, req, P ? "P" : NULL, COIL_ERROR_INPUT,
                                        "\"reshape\" needs \"P\" with 3 numbers per point");
        if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
        st = coil_hair_reshape(&b->curves, index, P->count / 3, (const coil_vec3 *)P->floats, limit, err, sizeof err);
    } else if (strcmp(kind, "offset") == 0) {
        int index = 0, ramp = 1;
        const coil_param_spec specs[] = {{"ramp", COIL_SPEC_FLAG, .dest = &ramp}};
        if ((st = coil_check_param_names(p, req, kind, specs, 1, COIL_PARAMS_REFUSE)) != COIL_OK) return st;
        if ((st = hair_index(p, req, 1, &index)) != COIL_OK) return st;
        if (req->nargs != 3 || req->args[2].count != 3)
            return coil_req_error(p, req, COIL_ERROR_INPUT, "\"offset\" needs a hair number and a vector [x y z]");
        if ((st = coil_read_param_values(p, req, specs, 1)) != COIL_OK) return st;
        if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
        const float *o = req->args[2].floats;
        st = coil_hair_offset(&b->curves, index, v3(o[0], o[1], o[2]), ramp, err, sizeof err);
    } else {
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                  "unknown operation \"%s\" (use \"delete\", \"reshape\" or \"offset\")", kind);
    }
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    coil_hair_collide(b);
    return COIL_OK;
}

/* ---- HairPolyline ------------------------------------------------------------------------ */

coil_status coil_req_hair_polyline(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_polyline_params pp;
    coil_polyline_params_defaults(&pp);
    int has_angle = 0;
    const coil_param_spec specs[] = {
        {"segments", COIL_SPEC_INT, .lo = 1, .hi = COIL_POLYLINE_MAX_SEGMENTS, .dest = &pp.segments},
        {"maxangle", COIL_SPEC_FLOAT, .dest = &pp.max_angle, .given = &has_angle},
        {"maxsegments", COIL_SPEC_INT, .lo = 1, .hi = COIL_POLYLINE_MAX_SEGMENTS, .dest = &pp.max_segments},
    };
    if ((st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    if (has_angle && !(pp.max_angle > 0.0f && pp.max_angle < 180.0f))
        return coil_req_param_error(p, req, "maxangle", COIL_ERROR_INPUT,
                                    "\"maxangle\" must be in (0, 180) degrees, got %g", (double)pp.max_angle);
    if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_polyline(&b->curves, &pp, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    coil_hair_replace_curves(b, &out);
    coil_hair_collide(b);
    return COIL_OK;
}
