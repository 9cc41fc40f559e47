/* surface matte(float Ka = 1, Kd = 1)  (RI Spec 3.2, Appendix A)
 * {
 *     normal Nf = faceforward(normalize(N), I);
 *     Oi = Os;
 *     Ci = Os * Cs * (Ka * ambient() + Kd * diffuse(Nf));
 * } */
#include "shaders.h"

typedef struct matte_params {
    float Ka, Kd;
} matte_params;

static coil_status matte_bind(void *instance, const coil_param_list *params, char *err,
                              size_t errlen)
{
    matte_params *m = instance;
    m->Ka = 1.0f;
    m->Kd = 1.0f;
    coil_status st = coil_shader_read_float(params, "Ka", &m->Ka, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Kd", &m->Kd, err, errlen);
    return st;
}

static void matte_shade(const void *instance, const coil_shading_grid *grid,
                        const coil_shading_env *env)
{
    const matte_params *m = instance;
    coil_vec3 *Nf = coil_scratch_vec3(env, 0);
    coil_color *ambient = coil_scratch_color(env, 0);
    coil_color *diffuse = coil_scratch_color(env, 1);
    coil_shading_normals(grid, Nf, NULL);
    coil_ambient(env, grid, ambient);
    coil_diffuse(env, grid, Nf, diffuse);

    const float Ka = m->Ka, Kd = m->Kd;
    const coil_color *Cs = grid->Cs, *Os = grid->Os;
    coil_color *Ci = grid->Ci, *Oi = grid->Oi;
    for (int p = 0; p < grid->count; p++) {
        Oi[p].r = Os[p].r;
        Oi[p].g = Os[p].g;
        Oi[p].b = Os[p].b;
        Ci[p].r = Os[p].r * Cs[p].r * (Ka * ambient[p].r + Kd * diffuse[p].r);
        Ci[p].g = Os[p].g * Cs[p].g * (Ka * ambient[p].g + Kd * diffuse[p].g);
        Ci[p].b = Os[p].b * Cs[p].b * (Ka * ambient[p].b + Kd * diffuse[p].b);
    }
}

const coil_surface_shader_desc coil_matte_shader = {
    .name = "matte",
    .instance_size = sizeof(matte_params),
    .bind = matte_bind,
    .shade = matte_shade,
};
