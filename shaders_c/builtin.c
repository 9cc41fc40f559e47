/* Registers the shaders that ship with coil, through the public API as a
 * program embedding coil registers its own. */
#include "shaders.h"

static const coil_surface_shader_desc *const builtin_surfaces[] = {
    &coil_constant_shader, &coil_matte_shader, &coil_plastic_shader, &coil_paintedplastic_shader,
    &coil_defaultsurface_shader, &coil_null_shader, &coil_hair_shader,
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
