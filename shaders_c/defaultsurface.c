/* surface defaultsurface(float Kd = .8, Ka = .2): the surface RenderMan
 * renderers use when no Surface is given (RI Spec 3.2 leaves it to the
 * implementation; this is PRMan's)
 * {
 *     float d = normalize(I) . normalize(N);
 *     Ci = Os * Cs * (Ka + Kd * abs(d));
 *     Oi = Os;
 * }
 * A headlight at the eye: needs no light sources, shades both sides alike. */
#include <math.h>

#include "shaders.h"

typedef struct defaultsurface_params {
    float Ka, Kd;
} defaultsurface_params;

static coil_status defaultsurface_bind(void *instance, const coil_param_list *params, char *err,
                                       size_t errlen)
{
    defaultsurface_params *m = instance;
    m->Ka = 0.2f;
    m->Kd = 0.8f;
    coil_status st = coil_shader_read_float(params, "Ka", &m->Ka, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Kd", &m->Kd, err, errlen);
    return st;
}

static void defaultsurface_shade(const void *instance, const coil_shading_grid *grid,
                                 const coil_shading_env *env)
{
    const defaultsurface_params *m = instance;
    (void)env;
    const float Ka = m->Ka, Kd = m->Kd;
    const coil_vec3 *I = grid->I, *N = grid->N;
    const coil_color *Cs = grid->Cs, *Os = grid->Os;
    coil_color *Ci = grid->Ci, *Oi = grid->Oi;
    for (int p = 0; p < grid->count; p++) {
        float i_dot_n = I[p].x * N[p].x + I[p].y * N[p].y + I[p].z * N[p].z;
        float lengths2 = (I[p].x * I[p].x + I[p].y * I[p].y + I[p].z * I[p].z) *
                         (N[p].x * N[p].x + N[p].y * N[p].y + N[p].z * N[p].z);
        /* normalize(I) . normalize(N) = I . N / sqrt(|I|^2 |N|^2) */
        float cosine = fabsf(i_dot_n) * coil_shader_inverse_sqrt(lengths2);
        float k = Ka + Kd * cosine;
        Oi[p].r = Os[p].r;
        Oi[p].g = Os[p].g;
        Oi[p].b = Os[p].b;
        Ci[p].r = Os[p].r * Cs[p].r * k;
        Ci[p].g = Os[p].g * Cs[p].g * k;
        Ci[p].b = Os[p].b * Cs[p].b * k;
    }
}

const coil_surface_shader_desc coil_defaultsurface_shader = {
    .name = "defaultsurface",
    .instance_size = sizeof(defaultsurface_params),
    .bind = defaultsurface_bind,
    .shade = defaultsurface_shade,
};
