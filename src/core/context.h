/* The context: everything a render needs that is not the scene. */
#ifndef COIL_CORE_CONTEXT_H
#define COIL_CORE_CONTEXT_H

#include <stdarg.h>
#include "coil/coil.h"
#include "coil/shader.h"

#define COIL_ERROR_MAX 1024

struct coil_context {
    char error[COIL_ERROR_MAX];
    coil_message_fn warn;
    void *warn_user;
    size_t memory_limit;
    /* registered shaders: coil_surface_shader_desc / coil_light_shader_desc */
    const void **surfaces;
    int nsurfaces, surfaces_cap;
    const void **lights;
    int nlights, lights_cap;
    /* textures by name, shared by the rendering threads (texture/texture.h) */
    struct coil_texture_cache *textures;
};

/* Records a message and returns status, so callers can `return coil_fail(...)`. */
coil_status coil_fail(coil_context *ctx, coil_status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
coil_status coil_failv(coil_context *ctx, coil_status status, const char *fmt, va_list ap);
void coil_warn(coil_context *ctx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Fails with COIL_ERROR_LIMIT when `bytes` exceeds the context's memory limit;
 * `what` names the request in the message. */
coil_status coil_check_memory(coil_context *ctx, double bytes, const char *what);

const coil_surface_shader_desc *coil_find_surface_shader(const coil_context *ctx, const char *name);
const coil_light_shader_desc *coil_find_light_shader(const coil_context *ctx, const char *name);

/* Defined in shaders_c/builtin.c: registers constant, matte, plastic, ... */
coil_status coil_register_builtin_shaders(coil_context *ctx);

#endif
