/* Reading shader parameters by name (once per shader instance, at bind time). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "coil/shader.h"
#include "util/vecmath.h"

const coil_param *coil_param_find(const coil_param_list *list, const char *name)
{
    if (!list) return NULL;
    for (int i = list->count - 1; i >= 0; i--) /* the last one given wins */
        if (strcmp(list->items[i].name, name) == 0) return &list->items[i];
    return NULL;
}

static int is_numeric(const coil_param *p)
{
    return p->type != COIL_PARAM_STRING && p->floats != NULL;
}

float coil_param_float(const coil_param_list *list, const char *name, float fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 1) return fallback;
    return p->floats[0];
}

coil_color coil_param_color(const coil_param_list *list, const char *name, coil_color fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 1) return fallback;
    if (p->count < 3) {
        coil_color grey = {p->floats[0], p->floats[0], p->floats[0]};
        return grey;
    }
    coil_color c = {p->floats[0], p->floats[1], p->floats[2]};
    return c;
}

coil_vec3 coil_param_vec3(const coil_param_list *list, const char *name, coil_vec3 fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 3) return fallback;
    coil_vec3 v = {p->floats[0], p->floats[1], p->floats[2]};
    return v;
}

const char *coil_param_string(const coil_param_list *list, const char *name, const char *fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || p->type != COIL_PARAM_STRING || p->count < 1 || !p->strings) return fallback;
    return p->strings[0];
}

/* ---- checked readers (coil/shader.h) ------------------------------------ */

static const char *type_name(coil_param_type type)
{
    switch (type) {
    case COIL_PARAM_FLOAT: return "a float";
    case COIL_PARAM_INTEGER: return "an integer";
    case COIL_PARAM_STRING: return "a string";
    case COIL_PARAM_COLOR: return "a color";
    case COIL_PARAM_POINT: return "a point";
    case COIL_PARAM_VECTOR: return "a vector";
    case COIL_PARAM_NORMAL: return "a normal";
    case COIL_PARAM_MATRIX: return "a matrix";
    }
    return "an unknown type";
}

static coil_status fail(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static coil_status fail(char *err, size_t errlen, const char *fmt, ...)
{
    if (err && errlen > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return COIL_ERROR_INPUT;
}

static int is_float_type(coil_param_type type)
{
    return type == COIL_PARAM_FLOAT || type == COIL_PARAM_INTEGER;
}

/* Checks that p holds `want` finite numbers (or one of `also` numbers when
 * also > 0) and that its values exist. */
static coil_status check_values(const coil_param *p, int want, int also, char *err, size_t errlen)
{
    if (!p->floats || (p->count != want && (also <= 0 || p->count != also)))
        return fail(err, errlen, "parameter \"%s\" needs %d value%s, not %d", p->name, want,
                    want == 1 ? "" : "s", p->floats ? p->count : 0);
    for (int k = 0; k < p->count; k++)
        if (!isfinite(p->floats[k]))
            return fail(err, errlen, "parameter \"%s\" must be a finite number", p->name);
    return COIL_OK;
}

coil_status coil_shader_read_float(const coil_param_list *params, const char *name,
                                   float *value, char *err, size_t errlen)
{
    const coil_param *p = coil_param_find(params, name);
    if (!p) return COIL_OK;
    if (!is_float_type(p->type))
        return fail(err, errlen, "parameter \"%s\" must be a float, not %s", name, type_name(p->type));
    coil_status st = check_values(p, 1, 0, err, errlen);
    if (st != COIL_OK) return st;
    *value = p->floats[0];
    return COIL_OK;
}

coil_status coil_shader_read_positive(const coil_param_list *params, const char *name,
                                      float *value, char *err, size_t errlen)
{
    const coil_param *p = coil_param_find(params, name);
    if (!p) return COIL_OK;
    if (!is_float_type(p->type))
        return fail(err, errlen, "parameter \"%s\" must be a float, not %s", name, type_name(p->type));
    /* NaN fails here too, with the message that says what is wanted. */
    if (p->floats && p->count == 1 && !(p->floats[0] > 0.0f))
        return fail(err, errlen, "%s must be positive", name);
    coil_status st = check_values(p, 1, 0, err, errlen);
    if (st != COIL_OK) return st;
    *value = p->floats[0];
    return COIL_OK;
}

coil_status coil_shader_read_color(const coil_param_list *params, const char *name,
                                   coil_color *value, char *err, size_t errlen)
{
    const coil_param *p = coil_param_find(params, name);
    if (!p) return COIL_OK;
    coil_status st;
    if (p->type == COIL_PARAM_COLOR)
        st = check_values(p, 3, 0, err, errlen);
    else if (is_float_type(p->type))
        st = check_values(p, 3, 1, err, errlen);
    else
        return fail(err, errlen, "parameter \"%s\" must be a color, not %s", name, type_name(p->type));
    if (st != COIL_OK) return st;
    if (p->count == 1) {
        value->r = value->g = value->b = p->floats[0];
    } else {
        value->r = p->floats[0];
        value->g = p->floats[1];
        value->b = p->floats[2];
    }
    return COIL_OK;
}

coil_status coil_shader_read_point(const coil_param_list *params, const char *name,
                                   coil_vec3 *value, char *err, size_t errlen)
{
    const coil_param *p = coil_param_find(params, name);
    if (!p) return COIL_OK;
    if (p->type != COIL_PARAM_POINT && p->type != COIL_PARAM_VECTOR &&
        p->type != COIL_PARAM_NORMAL && !is_float_type(p->type))
        return fail(err, errlen, "parameter \"%s\" must be a point, not %s", name, type_name(p->type));
    coil_status st = check_values(p, 3, 0, err, errlen);
    if (st != COIL_OK) return st;
    value->x = p->floats[0];
    value->y = p->floats[1];
    value->z = p->floats[2];
    return COIL_OK;
}

coil_status coil_shader_read_light_color(const coil_param_list *params, coil_color *value,
                                         char *err, size_t errlen)
{
    float intensity = 1.0f;
    coil_color lightcolor = {1.0f, 1.0f, 1.0f};
    coil_status st = coil_shader_read_float(params, "intensity", &intensity, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_color(params, "lightcolor", &lightcolor, err, errlen);
    if (st != COIL_OK) return st;
    value->r = intensity * lightcolor.r;
    value->g = intensity * lightcolor.g;
    value->b = intensity * lightcolor.b;
    return COIL_OK;
}

coil_vec3 coil_shader_point(const float shader_to_camera[4][4], coil_vec3 p)
{
    coil_mat4 m = mat4_identity();
    if (shader_to_camera)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) m.m[i][j] = shader_to_camera[i][j];
    return mat4_point(&m, p);
}
