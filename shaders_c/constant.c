/* surface constant() { Oi = Os; Ci = Os * Cs; }  (RI Spec 3.2, Appendix A)
 * Flat colour, unaffected by lights. */
#include "shaders.h"

static void constant_shade(const void *instance, const coil_shading_grid *grid,
                           const coil_shading_env *env)
{
    (void)instance;
    (void)env;
    const coil_color *Cs = grid->Cs, *Os = grid->Os;
    coil_color *Ci = grid->Ci, *Oi = grid->Oi;
    for (int p = 0; p < grid->count; p++) {
        Oi[p].r = Os[p].r;
        Oi[p].g = Os[p].g;
        Oi[p].b = Os[p].b;
        Ci[p].r = Os[p].r * Cs[p].r;
        Ci[p].g = Os[p].g * Cs[p].g;
        Ci[p].b = Os[p].b * Cs[p].b;
    }
}

const coil_surface_shader_desc coil_constant_shader = {
    .name = "constant",
    .instance_size = 0,
    .bind = NULL,
    .shade = constant_shade,
};
