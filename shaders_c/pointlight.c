/* light pointlight(float intensity = 1; color lightcolor = 1;
 *                  point from = point "shader" (0,0,0))
 * {
 *     illuminate(from) Cl = intensity * lightcolor / (L . L);
 * }  (RI Spec 3.2, Appendix A)
 * Inverse-square falloff. A point exactly at the light gets no light rather
 * than an infinite amount. */
#include "shaders.h"

typedef struct pointlight_params {
    coil_vec3 from;            /* camera space */
    coil_color Cl;
} pointlight_params;

static coil_status pointlight_bind(void *instance, const coil_param_list *params,
                                   const float shader_to_camera[4][4], unsigned *flags,
                                   char *err, size_t errlen)
{
    pointlight_params *light = instance;
    coil_vec3 from = {0.0f, 0.0f, 0.0f};
    *flags = 0;
    coil_status st = coil_shader_read_light_color(params, &light->Cl, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_point(params, "from", &from, err, errlen);
    if (st != COIL_OK) return st;
    light->from = coil_shader_point(shader_to_camera, from);
    return COIL_OK;
}

static void pointlight_illuminate(const void *instance, int count, const coil_vec3 *P,
                                  coil_vec3 *L, coil_color *Cl)
{
    const pointlight_params *light = instance;
    const coil_vec3 from = light->from;
    const coil_color color = light->Cl;
    for (int p = 0; p < count; p++) {
        float lx = from.x - P[p].x, ly = from.y - P[p].y, lz = from.z - P[p].z;
        float distance2 = lx * lx + ly * ly + lz * lz;
        float falloff = coil_shader_inverse(distance2);
        L[p].x = lx;
        L[p].y = ly;
        L[p].z = lz;
        Cl[p].r = color.r * falloff;
        Cl[p].g = color.g * falloff;
        Cl[p].b = color.b * falloff;
    }
}

const coil_light_shader_desc coil_pointlight_shader = {
    .name = "pointlight",
    .instance_size = sizeof(pointlight_params),
    .bind = pointlight_bind,
    .illuminate = pointlight_illuminate,
};

/* RenderMan's shadowpoint: the same light; the core applies its "shadowname"
 * map (see shade/instance.c and docs/shadows.md), as it does for pointlight. */
const coil_light_shader_desc coil_shadowpoint_shader = {
    .name = "shadowpoint",
    .instance_size = sizeof(pointlight_params),
    .bind = pointlight_bind,
    .illuminate = pointlight_illuminate,
};
