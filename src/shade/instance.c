/* Turning Surface and LightSource requests into bound shader instances. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "shade/shading.h"

coil_status coil_surface_instantiate(coil_context *ctx, coil_arena *arena, const char *name,
                                     const coil_param_list *params,
                                     const coil_surface_instance **out)
{
    const coil_surface_shader_desc *desc = coil_find_surface_shader(ctx, name);
    if (!desc) return coil_fail(ctx, COIL_ERROR_INPUT, "unknown surface shader \"%s\"", name);
    coil_surface_instance *inst = coil_arena_alloc(arena, 1, sizeof *inst);
    void *data = coil_arena_alloc(arena, 1, desc->instance_size ? desc->instance_size : 1);
    if (!inst || !data) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory binding shader \"%s\"", name);
    if (desc->bind) {
        char err[512] = "";
        coil_status st = desc->bind(data, params, err, sizeof err);
        if (st != COIL_OK)
            return coil_fail(ctx, st, "surface shader \"%s\": %s", name, err[0] ? err : "bad parameters");
    }
    /* Textures the shader names are read now, so a missing or corrupt file
     * is reported at the request (the parser adds file:line:col). */
    for (const char *const *tp = desc->texture_params; tp && *tp; tp++) {
        const char *file = coil_param_string(params, *tp, "");
        if (!file[0]) continue;
        coil_status st = coil_texture_open(ctx, file, NULL);
        if (st != COIL_OK) {
            char why[COIL_ERROR_MAX];
            snprintf(why, sizeof why, "%s", coil_context_error(ctx));
            return coil_fail(ctx, st, "surface shader \"%s\": \"%s\": %s", name, *tp, why);
        }
    }
    inst->desc = desc;
    inst->data = data;
    *out = inst;
    return COIL_OK;
}

static int name_is(const char *name, const char *a, const char *b)
{
    return strcmp(name, a) == 0 || strcmp(name, b) == 0;
}

/* The light's place and its shadow settings, read from the standard
 * parameter names so that every light shader gets shadows the same way. */
static coil_status coil_light_shadow_params(coil_context *ctx, coil_arena *arena, const char *name,
                                            const coil_param_list *params, const coil_mat4 *to_camera,
                                            coil_light *out)
{
    out->is_spot = name_is(name, "spotlight", "shadowspot");
    out->is_distant = name_is(name, "distantlight", "shadowdistant");
    out->is_point = name_is(name, "pointlight", "shadowpoint");
    out->from = mat4_point(to_camera, coil_param_vec3(params, "from", v3(0, 0, 0)));
    out->to = mat4_point(to_camera, coil_param_vec3(params, "to", v3(0, 0, 1)));
    out->coneangle = coil_param_float(params, "coneangle", 30.0f * COIL_PI / 180.0f);

    coil_light_shadow *sh = &out->shadow;
    memset(sh, 0, sizeof *sh);
    sh->resolution = (int)coil_param_float(params, "shadowmapsize", 1024.0f);
    sh->samples = (int)coil_param_float(params, "samples", 16.0f);
    sh->blur = coil_param_float(params, "blur", 0.0f);
    sh->bias = coil_param_float(params, "bias", NAN);
    sh->slope_bias = coil_param_float(params, "slopebias", NAN);
    sh->threshold = coil_param_float(params, "shadowthreshold", 0.5f);
    sh->composite = coil_param_float(params, "shadowcomposite", 1.0f) != 0.0f;
    const char *depth = coil_param_string(params, "shadowdepth", "");
    sh->midpoint = strcmp(depth, "midpoint") == 0 ? 1 : strcmp(depth, "min") == 0 ? 0 : -1;
    if (depth[0] && sh->midpoint < 0)
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"shadowdepth\" is \"min\" or \"midpoint\", not \"%s\"",
                         name, depth);
    const char *sampling = coil_param_string(params, "shadowsampling", "stochastic");
    if (strcmp(sampling, "regular") != 0 && strcmp(sampling, "stochastic") != 0)
        return coil_fail(ctx, COIL_ERROR_INPUT,
                         "light \"%s\": \"shadowsampling\" is \"stochastic\" or \"regular\", not \"%s\"", name, sampling);
    sh->regular = strcmp(sampling, "regular") == 0;
    const char *type = coil_param_string(params, "shadowtype", "depth");
    if (strcmp(type, "deep") != 0 && strcmp(type, "depth") != 0)
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"shadowtype\" is \"depth\" or \"deep\", not \"%s\"",
                         name, type);
    sh->deep = strcmp(type, "deep") == 0;
    if (!(sh->resolution >= 16 && sh->resolution <= 16384))
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"shadowmapsize\" must be 16..16384", name);
    if (!(sh->samples >= 1 && sh->samples <= 1024))
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"samples\" must be 1..1024", name);
    if (!(sh->blur >= 0.0f && sh->blur <= 1.0f))
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"blur\" must be 0..1", name);
    if (!(sh->threshold > 0.0f && sh->threshold <= 1.0f))
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"shadowthreshold\" must be in (0, 1]", name);
    if (isnan(sh->bias) == 0 && !isfinite(sh->bias))
        return coil_fail(ctx, COIL_ERROR_INPUT, "light \"%s\": \"bias\" must be finite", name);
    const char *shadowname = coil_param_string(params, "shadowname", "");
    if (shadowname[0] == 0) {
        sh->source = COIL_SHADOW_NONE;
    } else if (strcmp(shadowname, "auto") == 0) {
        sh->source = COIL_SHADOW_AUTO;
    } else if (strcmp(shadowname, "raytrace") == 0) {
        sh->source = COIL_SHADOW_RAYTRACE; /* RenderMan's name for shadows by rays */
    } else {
        sh->source = COIL_SHADOW_FILE;
        sh->file = coil_arena_strdup(arena, shadowname);
        if (!sh->file) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory");
    }
    if (sh->source == COIL_SHADOW_AUTO && !out->is_spot && !out->is_distant)
        return coil_fail(ctx, COIL_ERROR_INPUT,
                         "light \"%s\": automatic shadow maps need a spotlight or distantlight", name);
    return COIL_OK;
}

coil_status coil_light_instantiate(coil_context *ctx, coil_arena *arena, const char *name,
                                   const coil_param_list *params, const coil_mat4 *to_camera,
                                   coil_light *out)
{
    const coil_light_shader_desc *desc = coil_find_light_shader(ctx, name);
    if (!desc) return coil_fail(ctx, COIL_ERROR_INPUT, "unknown light shader \"%s\"", name);
    void *data = coil_arena_alloc(arena, 1, desc->instance_size ? desc->instance_size : 1);
    if (!data) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory binding light \"%s\"", name);
    unsigned flags = 0;
    if (desc->bind) {
        char err[512] = "";
        coil_status st = desc->bind(data, params, (const float(*)[4])to_camera->m, &flags, err, sizeof err);
        if (st != COIL_OK)
            return coil_fail(ctx, st, "light shader \"%s\": %s", name, err[0] ? err : "bad parameters");
    }
    coil_status st = coil_light_shadow_params(ctx, arena, name, params, to_camera, out);
    if (st != COIL_OK) return st;
    /* RenderMan's convention for lights that skip diffuse or specular terms. */
    if (coil_param_float(params, "__nondiffuse", 0.0f) != 0.0f) flags |= COIL_LIGHT_NONDIFFUSE;
    if (coil_param_float(params, "__nonspecular", 0.0f) != 0.0f) flags |= COIL_LIGHT_NONSPECULAR;
    out->desc = desc;
    out->data = data;
    out->flags = flags;
    return COIL_OK;
}
