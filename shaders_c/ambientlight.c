/* light ambientlight(float intensity = 1; color lightcolor = 1)
 * {
 *     Cl = intensity * lightcolor;   -- no illuminate(): no direction
 * }  (RI Spec 3.2, Appendix A) */
#include "shaders.h"

typedef struct ambientlight_params {
    coil_color Cl;
} ambientlight_params;

static coil_status ambientlight_bind(void *instance, const coil_param_list *params,
                                     const float shader_to_camera[4][4], unsigned *flags,
                                     char *err, size_t errlen)
{
    ambientlight_params *light = instance;
    (void)shader_to_camera;
    *flags = COIL_LIGHT_AMBIENT;
    return coil_shader_read_light_color(params, &light->Cl, err, errlen);
}

static void ambientlight_illuminate(const void *instance, int count, const coil_vec3 *P,
                                    coil_vec3 *L, coil_color *Cl)
{
    const coil_color color = ((const ambientlight_params *)instance)->Cl;
    (void)P;
    for (int p = 0; p < count; p++) {
        L[p].x = L[p].y = L[p].z = 0.0f;
        Cl[p].r = color.r;
        Cl[p].g = color.g;
        Cl[p].b = color.b;
    }
}

const coil_light_shader_desc coil_ambientlight_shader = {
    .name = "ambientlight",
    .instance_size = sizeof(ambientlight_params),
    .bind = ambientlight_bind,
    .illuminate = ambientlight_illuminate,
};
