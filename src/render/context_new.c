/* coil_context_new: a context with coil's own shaders registered. It lives
 * here, above both core/ and shaders_c/, so that the context does not call
 * the shaders that call it (the shaders register through the public API). */
#include "core/context.h"
#include "shaders.h"
#include "texture/texture.h"

coil_context *coil_context_new(void)
{
    coil_context *ctx = coil_context_create();
    if (!ctx) return NULL;
    ctx->textures = coil_texture_cache_new(&ctx->memory_limit);
    if (!ctx->textures) {
        coil_context_free(ctx);
        return NULL;
    }
    ctx->textures_free = coil_texture_cache_free;
    if (coil_register_builtin_shaders(ctx) != COIL_OK) {
        coil_context_free(ctx);
        return NULL;
    }
    return ctx;
}
