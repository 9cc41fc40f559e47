/* light distantlight(float intensity = 1; color lightcolor = 1;
 *                    point from = point "shader" (0,0,0);
 *                    point to = point "shader" (0,0,1))
 * {
 *     solar(to - from, 0) Cl = intensity * lightcolor;
 * }  (RI Spec 3.2, Appendix A)
 * Light arrives along to - from everywhere, so L (towards the light) is
 * from - to, the same for every point: computed once, in camera space. */
#include <stdio.h>

#include "shaders.h"

typedef struct distantlight_params {
    coil_vec3 towards_light;   /* camera space, unit */
    coil_color Cl;
} distantlight_params;

static coil_status distantlight_bind(void *instance, const coil_param_list *params,
                                     const float shader_to_camera[4][4], unsigned *flags,
                                     char *err, size_t errlen)
{
    distantlight_params *light = instance;
    coil_vec3 from = {0.0f, 0.0f, 0.0f}, to = {0.0f, 0.0f, 1.0f};
    *flags = 0;
    coil_status st = coil_shader_read_light_color(params, &light->Cl, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_point(params, "from", &from, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_point(params, "to", &to, err, errlen);
    if (st != COIL_OK) return st;
    /* from and to are points: both take the translation, which cancels. */
    coil_vec3 direction = coil_vec3_sub(coil_shader_point(shader_to_camera, from), coil_shader_point(shader_to_camera, to));
    float length = coil_vec3_length(direction);
    if (!(length > 0.0f) || !isfinite(length)) {
        snprintf(err, errlen, "\"from\" and \"to\" must be distinct points");
        return COIL_ERROR_INPUT;
    }
    light->towards_light = coil_vec3_scale(direction, 1.0f / length);
    return COIL_OK;
}

static void distantlight_illuminate(const void *instance, int count, const coil_vec3 *P,
                                    coil_vec3 *L, coil_color *Cl)
{
    const distantlight_params *light = instance;
    const coil_vec3 direction = light->towards_light;
    const coil_color color = light->Cl;
    (void)P;
    for (int p = 0; p < count; p++) {
        L[p].x = direction.x;
        L[p].y = direction.y;
        L[p].z = direction.z;
        Cl[p].r = color.r;
        Cl[p].g = color.g;
        Cl[p].b = color.b;
    }
}

const coil_light_shader_desc coil_distantlight_shader = {
    .name = "distantlight",
    .instance_size = sizeof(distantlight_params),
    .bind = distantlight_bind,
    .illuminate = distantlight_illuminate,
};

/* RenderMan's shadowdistant: the same light; the core applies its "shadowname"
 * map (see shade/instance.c and docs/shadows.md), as it does for distantlight. */
const coil_light_shader_desc coil_shadowdistant_shader = {
    .name = "shadowdistant",
    .instance_size = sizeof(distantlight_params),
    .bind = distantlight_bind,
    .illuminate = distantlight_illuminate,
};
