/* The checked parameter reader of every request.
 *
 * A handler describes the parameters it takes in one table and reads them
 * all with one call:
 *
 *     int detail = 4;                              (the default)
 *     const coil_param_spec specs[] = {
 *         {"detail", COIL_SPEC_INT, .lo = 1, .hi = 8, .dest = &detail},
 *     };
 *     st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE);
 *
 * Each row is {name, kind, count, bound, lo, hi, dest, given}: the
 * destination holds the default and is written only when the parameter is
 * given, with a value of the right type, count and range; `given` (optional)
 * is set to 1 when it is there. A value that does not fit is an error at the
 * parameter: "file:line:col: error: Request: "name" must be ...".
 *
 * Parameters not in the table: RenderMan's own requests warn once per
 * request and name and ignore them, as RenderMan renderers do
 * (COIL_PARAMS_WARN); coil's own requests (Hair*, LightRig, Geometry,
 * Attribute "coil") refuse them, naming the nearest known name
 * (COIL_PARAMS_REFUSE: `unknown parameter "detial" (did you mean "detail"?)`),
 * so that a typo is loud. */
#ifndef COIL_RIB_PARAMS_H
#define COIL_RIB_PARAMS_H

#include <stdint.h>

#include "rib/parser.h"
#include "state/state.h"

typedef enum coil_spec_kind {
    COIL_SPEC_FLOAT,    /* one number -> float, within `bound` */
    COIL_SPEC_INT,      /* one integer in lo..hi -> int */
    COIL_SPEC_FLAG,     /* 0 or 1 -> int */
    COIL_SPEC_SEED,     /* an integer 0..INT_MAX -> uint64_t */
    COIL_SPEC_FLOATS,   /* exactly `count` numbers -> float[count] */
    COIL_SPEC_VEC3,     /* 3 numbers -> coil_vec3 */
    COIL_SPEC_STRING,   /* one string -> const char * */
    COIL_SPEC_STRINGS,  /* one or more strings -> const coil_param * */
    COIL_SPEC_NUMBERS,  /* numbers, any count -> const coil_param * */
    COIL_SPEC_PRIMVAR,  /* a primitive variable (RI 3.2, 5.1): `count` numbers per value, as many values
                           as class_counts gives for its storage class -> coil_prim_var */
    COIL_SPEC_OTHER     /* known, read by the handler itself (primitive variables): dest unused */
} coil_spec_kind;

typedef enum coil_spec_bound {
    COIL_BOUND_ANY,            /* any finite number */
    COIL_BOUND_AT_LEAST_ZERO,  /* >= 0 */
    COIL_BOUND_ABOVE_ZERO,     /* > 0 */
    COIL_BOUND_RANGE           /* lo <= x <= hi */
} coil_spec_bound;

typedef struct coil_param_spec {
    const char *name;
    coil_spec_kind kind;
    int count;                 /* COIL_SPEC_FLOATS: how many numbers */
    coil_spec_bound bound;     /* COIL_SPEC_FLOAT */
    double lo, hi;             /* COIL_SPEC_INT; COIL_SPEC_FLOAT with COIL_BOUND_RANGE */
    const int64_t *class_counts; /* COIL_SPEC_PRIMVAR: values for constant, uniform, varying, vertex,
                                    facevarying */
    void *dest;                /* holds the default; written only when given */
    int *given;                /* optional: 1 when the parameter is there */
} coil_param_spec;

#define COIL_SPECS(table) ((int)(sizeof(table) / sizeof((table)[0])))

typedef enum coil_unknown_params {
    COIL_PARAMS_WARN,          /* RenderMan's requests: warn once, ignore */
    COIL_PARAMS_REFUSE         /* coil's own requests: an error with the nearest name */
} coil_unknown_params;

/* Reads req's parameters by `specs` (n rows; specs may be NULL when n is 0).
 * `variant` names the request's variant for messages (HairStyle "gravity"),
 * or NULL. Returns COIL_OK, or an error at the first bad parameter. */
coil_status coil_read_params(coil_parser *p, const coil_request *req, const char *variant,
                             const coil_param_spec *specs, int n, coil_unknown_params unknown);

/* Refuses (or warns about) parameters whose names are not in specs,
 * without reading values: the first half of coil_read_params. */
coil_status coil_check_param_names(coil_parser *p, const coil_request *req, const char *variant,
                                   const coil_param_spec *specs, int n, coil_unknown_params unknown);

/* Reads the values of the parameters in specs that are given, without
 * looking at other names: the second half of coil_read_params. */
coil_status coil_read_param_values(coil_parser *p, const coil_request *req, const coil_param_spec *specs, int n);

/* Value `i` of a numeric parameter as an integer in lo..hi: for parameters
 * read in a loop (Option), with the reader's messages. */
coil_status coil_param_int_at(coil_parser *p, const coil_request *req, const coil_param *prm, int i, int lo,
                              int hi, int *out);

#endif
