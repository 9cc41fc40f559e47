/* Turning Surface and LightSource requests into bound shader instances. */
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
    inst->desc = desc;
    inst->data = data;
    *out = inst;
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
    /* RenderMan's convention for lights that skip diffuse or specular terms. */
    if (coil_param_float(params, "__nondiffuse", 0.0f) != 0.0f) flags |= COIL_LIGHT_NONDIFFUSE;
    if (coil_param_float(params, "__nonspecular", 0.0f) != 0.0f) flags |= COIL_LIGHT_NONSPECULAR;
    out->desc = desc;
    out->data = data;
    out->flags = flags;
    return COIL_OK;
}
