/* surface null(): RenderMan's null shader "does nothing" (RI Spec 3.2,
 * Appendix A): Ci stays black and Oi keeps the surface's opacity Os, as in
 * other RenderMan renderers. That is what depth passes rely on: RIBs made
 * for them use Surface "null" so the shadow map gets the geometry's depth
 * without paying for shading. Any parameters are ignored. */
#include <string.h>

#include "shaders.h"

static void null_shade(const void *instance, const coil_shading_grid *grid,
                       const coil_shading_env *env)
{
    (void)instance;
    (void)env;
    size_t count = grid->count > 0 ? (size_t)grid->count : 0;
    memset(grid->Ci, 0, count * sizeof *grid->Ci);
    memcpy(grid->Oi, grid->Os, count * sizeof *grid->Oi);
}

const coil_surface_shader_desc coil_null_shader = {
    .name = "null",
    .instance_size = 0,
    .bind = NULL,
    .shade = null_shade,
};
