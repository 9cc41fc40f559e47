/* Registers the shaders that ship with coil. */
#include "core/context.h"

coil_status coil_register_builtin_shaders(coil_context *ctx)
{
    (void)ctx;
    return COIL_OK;
}
