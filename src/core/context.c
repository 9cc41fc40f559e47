#include "core/context.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/mem.h"

#define DEFAULT_MEMORY_LIMIT ((size_t)8 << 30) /* 8 GiB: a third of a 24 GiB machine */

static void warn_to_stderr(void *user, const char *message)
{
    (void)user;
    fprintf(stderr, "%s\n", message);
}

coil_context *coil_context_new(void)
{
    coil_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx) return NULL;
    ctx->warn = warn_to_stderr;
    ctx->memory_limit = DEFAULT_MEMORY_LIMIT;
    if (coil_register_builtin_shaders(ctx) != COIL_OK) {
        coil_context_free(ctx);
        return NULL;
    }
    return ctx;
}

void coil_context_free(coil_context *ctx)
{
    if (!ctx) return;
    free(ctx->surfaces);
    free(ctx->lights);
    free(ctx);
}

const char *coil_context_error(const coil_context *ctx) { return ctx ? ctx->error : "no context"; }

void coil_context_set_warning_handler(coil_context *ctx, coil_message_fn fn, void *user)
{
    ctx->warn = fn;
    ctx->warn_user = user;
}

void coil_context_set_memory_limit(coil_context *ctx, size_t bytes) { ctx->memory_limit = bytes; }
size_t coil_context_memory_limit(const coil_context *ctx) { return ctx->memory_limit; }

coil_status coil_failv(coil_context *ctx, coil_status status, const char *fmt, va_list ap)
{
    if (ctx) vsnprintf(ctx->error, sizeof ctx->error, fmt, ap);
    return status;
}

coil_status coil_fail(coil_context *ctx, coil_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    coil_failv(ctx, status, fmt, ap);
    va_end(ap);
    return status;
}

void coil_warn(coil_context *ctx, const char *fmt, ...)
{
    if (!ctx || !ctx->warn) return;
    char buf[COIL_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ctx->warn(ctx->warn_user, buf);
}

coil_status coil_check_memory(coil_context *ctx, double bytes, const char *what)
{
    if (!(bytes <= (double)ctx->memory_limit))
        return coil_fail(ctx, COIL_ERROR_LIMIT,
                         "%s needs about %.3g GiB, over the memory limit of %.3g GiB "
                         "(raise it with --max-memory)",
                         what, bytes / (1024.0 * 1024.0 * 1024.0),
                         (double)ctx->memory_limit / (1024.0 * 1024.0 * 1024.0));
    return COIL_OK;
}

/* Shader tables: short linear lists, looked up once per Surface request. */
#define FIND_OR_ADD(list, n, cap, desc)                                        \
    do {                                                                       \
        for (int i_ = 0; i_ < (n); i_++)                                       \
            if (strcmp((list)[i_]->name, (desc)->name) == 0) {                 \
                (list)[i_] = (desc);                                           \
                return COIL_OK;                                                \
            }                                                                  \
        if ((n) == (cap)) {                                                    \
            int ncap_ = (cap) ? (cap) * 2 : 16;                                \
            void *p_ = coil_realloc((void *)(list), (size_t)ncap_, sizeof *(list)); \
            if (!p_) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory registering a shader"); \
            (list) = p_;                                                       \
            (cap) = ncap_;                                                     \
        }                                                                      \
        (list)[(n)++] = (desc);                                                \
    } while (0)

coil_status coil_register_surface_shader(coil_context *ctx, const coil_surface_shader_desc *desc)
{
    if (!desc || !desc->name || !desc->shade)
        return coil_fail(ctx, COIL_ERROR_INPUT, "surface shader needs a name and a shade function");
    FIND_OR_ADD(ctx->surfaces, ctx->nsurfaces, ctx->surfaces_cap, desc);
    return COIL_OK;
}

coil_status coil_register_light_shader(coil_context *ctx, const coil_light_shader_desc *desc)
{
    if (!desc || !desc->name || !desc->illuminate)
        return coil_fail(ctx, COIL_ERROR_INPUT, "light shader needs a name and an illuminate function");
    FIND_OR_ADD(ctx->lights, ctx->nlights, ctx->lights_cap, desc);
    return COIL_OK;
}

const coil_surface_shader_desc *coil_find_surface_shader(const coil_context *ctx, const char *name)
{
    for (int i = 0; i < ctx->nsurfaces; i++)
        if (strcmp(ctx->surfaces[i]->name, name) == 0) return ctx->surfaces[i];
    return NULL;
}

const coil_light_shader_desc *coil_find_light_shader(const coil_context *ctx, const char *name)
{
    for (int i = 0; i < ctx->nlights; i++)
        if (strcmp(ctx->lights[i]->name, name) == 0) return ctx->lights[i];
    return NULL;
}
