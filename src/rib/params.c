/* The checked parameter reader (rib/params.h) and parameter lookup. */
#include "rib/params.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rib/diag.h"
#include "rib/names.h"

static int in_specs(const coil_param_spec *specs, int n, const char *name)
{
    for (int k = 0; k < n; k++)
        if (strcmp(specs[k].name, name) == 0) return 1;
    return 0;
}

static coil_status refuse_unknown(coil_parser *p, const coil_request *req, int i, const char *variant,
                                  const coil_param_spec *specs, int n)
{
    const char *name = req->params.items[i].name;
    coil_source_pos at = req->param_pos[i];
    char what[160] = "";
    if (variant) snprintf(what, sizeof what, " for \"%s\"", variant);
    if (n == 0)
        return coil_rib_error(p, at.line, at.col, COIL_ERROR_INPUT, "%s: unknown parameter \"%s\"%s (it takes none)",
                              req->name, name, what);
    const char *names[64];
    int count = n < 64 ? n : 64;
    for (int k = 0; k < count; k++) names[k] = specs[k].name;
    const char *near = coil_nearest_name(name, strlen(name), names, (size_t)count);
    if (near)
        return coil_rib_error(p, at.line, at.col, COIL_ERROR_INPUT,
                              "%s: unknown parameter \"%s\"%s (did you mean \"%s\"?)", req->name, name, what, near);
    char list[512] = "";
    size_t len = 0;
    for (int k = 0; k < count && len < sizeof list; k++)
        len += (size_t)snprintf(list + len, sizeof list - len, "%s\"%s\"", k ? ", " : "", names[k]);
    return coil_rib_error(p, at.line, at.col, COIL_ERROR_INPUT, "%s: unknown parameter \"%s\"%s (it takes %s)",
                          req->name, name, what, list);
}

coil_status coil_check_param_names(coil_parser *p, const coil_request *req, const char *variant,
                                   const coil_param_spec *specs, int n, coil_unknown_params unknown)
{
    for (int i = 0; i < req->params.count; i++) {
        const char *name = req->params.items[i].name;
        if (in_specs(specs, n, name)) continue;
        if (unknown == COIL_PARAMS_REFUSE) return refuse_unknown(p, req, i, variant, specs, n);
        char key[300];
        snprintf(key, sizeof key, "param:%s:%s", req->name, name);
        if (coil_rib_first_time(p, key))
            coil_rib_warn(p, req->param_pos[i].line, req->param_pos[i].col,
                          "%s: parameter \"%s\" is not used by coil; ignored", req->name, name);
    }
    return COIL_OK;
}

static const char *storage_name(coil_param_class c)
{
    static const char *const names[] = {"constant", "uniform", "varying", "vertex", "facevarying"};
    return names[c];
}

static int integer_in(double x, double lo, double hi) { return x >= lo && x <= hi && x == floor(x); }

/* A numeric parameter with exactly n values (n 0: any count). */
static coil_status check_numbers(coil_parser *p, const coil_request *req, const coil_param *prm, int n)
{
    const char *name = prm->name;
    if (prm->type == COIL_PARAM_STRING || !prm->floats)
        return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" should be numbers, not strings", name);
    if (n > 0 && prm->count != n)
        return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" needs %d number%s, got %d", name, n,
                                    n == 1 ? "" : "s", prm->count);
    return COIL_OK;
}

static coil_status check_strings(coil_parser *p, const coil_request *req, const coil_param *prm)
{
    const char *name = prm->name;
    if (prm->type != COIL_PARAM_STRING || !prm->strings)
        return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" should be strings, not numbers", name);
    if (prm->count < 1) return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" is empty", name);
    return COIL_OK;
}

static coil_status read_float(coil_parser *p, const coil_request *req, const coil_param_spec *s, float x)
{
    const char *name = s->name;
    switch (s->bound) {
    case COIL_BOUND_ANY: break;
    case COIL_BOUND_AT_LEAST_ZERO:
        if (!(x >= 0.0f))
            return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be >= 0, got %g", name, (double)x);
        break;
    case COIL_BOUND_ABOVE_ZERO:
        if (!(x > 0.0f))
            return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be > 0, got %g", name, (double)x);
        break;
    case COIL_BOUND_RANGE:
        if (!(x >= s->lo && x <= s->hi))
            return coil_req_param_error(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be in %g..%g, got %g", name, s->lo,
                                        s->hi, (double)x);
        break;
    }
    *(float *)s->dest = x;
    return COIL_OK;
}

coil_status coil_param_int_at(coil_parser *p, const coil_request *req, const coil_param *prm, int i, int lo,
                              int hi, int *out)
{
    if (prm->type == COIL_PARAM_STRING || !prm->floats || prm->count <= i)
        return coil_req_param_error(p, req, prm->name, COIL_ERROR_INPUT, "\"%s\" needs %d number%s", prm->name,
                                    i + 1, i ? "s" : "");
    double x = prm->floats[i];
    if (!integer_in(x, lo, hi))
        return coil_req_param_error(p, req, prm->name, COIL_ERROR_INPUT,
                                    "\"%s\" must be an integer from %d to %d, got %g", prm->name, lo, hi, x);
    *out = (int)x;
    return COIL_OK;
}

static coil_status read_one(coil_parser *p, const coil_request *req, const coil_param_spec *s,
                            const coil_param *prm)
{
    coil_status st = COIL_OK;
    switch (s->kind) {
    case COIL_SPEC_FLOAT:
        if ((st = check_numbers(p, req, prm, 1)) != COIL_OK) return st;
        return read_float(p, req, s, prm->floats[0]);
    case COIL_SPEC_INT:
        if ((st = check_numbers(p, req, prm, 1)) != COIL_OK) return st;
        return coil_param_int_at(p, req, prm, 0, (int)s->lo, (int)s->hi, s->dest);
    case COIL_SPEC_FLAG:
        if ((st = check_numbers(p, req, prm, 1)) != COIL_OK) return st;
        if (prm->floats[0] != 0.0f && prm->floats[0] != 1.0f)
            return coil_req_param_error(p, req, s->name, COIL_ERROR_INPUT, "\"%s\" must be 0 or 1, got %g", s->name,
                                        (double)prm->floats[0]);
        *(int *)s->dest = prm->floats[0] != 0.0f;
        return COIL_OK;
    case COIL_SPEC_SEED: {
        int v;
        if ((st = check_numbers(p, req, prm, 1)) != COIL_OK) return st;
        if ((st = coil_param_int_at(p, req, prm, 0, 0, INT_MAX, &v)) != COIL_OK) return st;
        *(uint64_t *)s->dest = (uint64_t)v;
        return COIL_OK;
    }
    case COIL_SPEC_FLOATS:
        if ((st = check_numbers(p, req, prm, s->count)) != COIL_OK) return st;
        memcpy(s->dest, prm->floats, (size_t)s->count * sizeof(float));
        return COIL_OK;
    case COIL_SPEC_VEC3:
        if ((st = check_numbers(p, req, prm, 3)) != COIL_OK) return st;
        *(coil_vec3 *)s->dest = v3(prm->floats[0], prm->floats[1], prm->floats[2]);
        return COIL_OK;
    case COIL_SPEC_STRING:
        if ((st = check_strings(p, req, prm)) != COIL_OK) return st;
        if (prm->count != 1)
            return coil_req_param_error(p, req, s->name, COIL_ERROR_INPUT, "\"%s\" needs 1 string, got %d", s->name,
                                        prm->count);
        *(const char **)s->dest = prm->strings[0];
        return COIL_OK;
    case COIL_SPEC_STRINGS:
        if ((st = check_strings(p, req, prm)) != COIL_OK) return st;
        *(const coil_param **)s->dest = prm;
        return COIL_OK;
    case COIL_SPEC_NUMBERS:
        if ((st = check_numbers(p, req, prm, 0)) != COIL_OK) return st;
        *(const coil_param **)s->dest = prm;
        return COIL_OK;
    case COIL_SPEC_PRIMVAR: {
        if (prm->type == COIL_PARAM_STRING || !prm->floats)
            return coil_req_param_error(p, req, s->name, COIL_ERROR_INPUT, "\"%s\" should be numbers", s->name);
        int64_t need = s->class_counts[prm->storage] * s->count;
        if (prm->count != need)
            return coil_req_param_error(p, req, s->name, COIL_ERROR_INPUT, "%s \"%s\" needs %lld values, got %d",
                                        storage_name(prm->storage), s->name, (long long)need, prm->count);
        coil_prim_var *var = s->dest;
        var->data = prm->floats;
        var->storage = prm->storage;
        return COIL_OK;
    }
    case COIL_SPEC_OTHER:
        return COIL_OK;
    }
    return COIL_OK;
}

coil_status coil_read_param_values(coil_parser *p, const coil_request *req, const coil_param_spec *specs, int n)
{
    coil_status st = COIL_OK;
    for (int k = 0; k < n && st == COIL_OK; k++) {
        const coil_param *prm = coil_request_param(req, specs[k].name, NULL);
        if (specs[k].given) *specs[k].given = prm != NULL;
        if (prm) st = read_one(p, req, &specs[k], prm);
    }
    return st;
}

coil_status coil_read_params(coil_parser *p, const coil_request *req, const char *variant,
                             const coil_param_spec *specs, int n, coil_unknown_params unknown)
{
    coil_status st = coil_check_param_names(p, req, variant, specs, n, unknown);
    return st == COIL_OK ? coil_read_param_values(p, req, specs, n) : st;
}
