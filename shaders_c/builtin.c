/* Registers the shaders that ship with coil, and the parameter checks their
 * bind() functions share. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include "core/context.h"
#include "shaders.h"

static const coil_surface_shader_desc *const builtin_surfaces[] = {
    &coil_constant_shader, &coil_matte_shader, &coil_plastic_shader, &coil_paintedplastic_shader,
    &coil_defaultsurface_shader, &coil_null_shader, &coil_hair_shader, &coil_cluster_shader,
};

static const coil_light_shader_desc *const builtin_lights[] = {
    &coil_ambientlight_shader, &coil_distantlight_shader, &coil_pointlight_shader,
    &coil_spotlight_shader, &coil_shadowspot_shader, &coil_shadowdistant_shader,
    &coil_shadowpoint_shader,
};

coil_status coil_register_builtin_shaders(coil_context *ctx)
{
    for (size_t i = 0; i < sizeof builtin_surfaces / sizeof builtin_surfaces[0]; i++) {
        coil_status st = coil_register_surface_shader(ctx, builtin_surfaces[i]);
        if (st != COIL_OK) return st;
    }
    for (size_t i = 0; i < sizeof builtin_lights / sizeof builtin_lights[0]; i++) {
        coil_status st = coil_register_light_shader(ctx, builtin_lights[i]);
        if (st != COIL_OK) return st;
    }
    return COIL_OK;
}

/* ---- parameter checks ------------------------------------------------- */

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
