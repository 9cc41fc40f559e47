/* surface null(): RenderMan's null shader "does nothing" (RI Spec 3.2,
 * Appendix A), which leaves Ci and Oi undefined. coil defines both as zero,
 * so a surface with it is invisible: it adds no colour and hides nothing
 * behind it (Oi = Os with Ci = 0 would instead cut a black silhouette into
 * the image). Any parameters are ignored. */
#include <string.h>

#include "shaders.h"

static void null_shade(const void *instance, const coil_shading_grid *grid,
                       const coil_shading_env *env)
{
    (void)instance;
    (void)env;
    size_t count = grid->count > 0 ? (size_t)grid->count : 0;
    memset(grid->Ci, 0, count * sizeof *grid->Ci);
    memset(grid->Oi, 0, count * sizeof *grid->Oi);
}

const coil_surface_shader_desc coil_null_shader = {
    .name = "null",
    .instance_size = 0,
    .bind = NULL,
    .shade = null_shade,
};
