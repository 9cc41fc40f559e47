/* light spotlight(float intensity = 1; color lightcolor = 1;
 *                 point from = point "shader" (0,0,0);
 *                 point to = point "shader" (0,0,1);
 *                 float coneangle = radians(30);
 *                 float conedeltaangle = radians(5);
 *                 float beamdistribution = 2)
 * {
 *     uniform vector A = (to - from) / length(to - from);
 *     illuminate(from, A, coneangle) {        -- here L = Ps - from
 *         float cosangle = L . A / length(L);
 *         float atten = pow(cosangle, beamdistribution) / (L . L);
 *         atten *= smoothstep(cos(coneangle), cos(coneangle - conedeltaangle), cosangle);
 *         Cl = atten * intensity * lightcolor;
 *     }
 * }  (RI Spec 3.2, Appendix A)
 * The surface then sees L = from - Ps. Outside the cone Cl = 0. */
#include <stdio.h>

#include "shaders.h"

typedef struct spotlight_params {
    coil_vec3 from;            /* camera space */
    coil_vec3 axis;            /* A, camera space, unit */
    float cos_outer;           /* cos(coneangle): the cone's edge */
    float inv_penumbra;        /* 1 / (cos(coneangle - conedeltaangle) - cos_outer) */
    float beamdistribution;
    coil_color Cl;
} spotlight_params;

static coil_status spotlight_bind(void *instance, const coil_param_list *params,
                                  const float shader_to_camera[4][4], unsigned *flags,
                                  char *err, size_t errlen)
{
    spotlight_params *light = instance;
    coil_vec3 from = {0.0f, 0.0f, 0.0f}, to = {0.0f, 0.0f, 1.0f};
    float coneangle = 30.0f * COIL_PI / 180.0f;
    float conedeltaangle = 5.0f * COIL_PI / 180.0f;
    float beamdistribution = 2.0f;
    *flags = 0;
    coil_status st = coil_shader_read_light_color(params, &light->Cl, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_point(params, "from", &from, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_point(params, "to", &to, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "coneangle", &coneangle, err, errlen);
    if (st == COIL_OK)
        st = coil_shader_read_float(params, "conedeltaangle", &conedeltaangle, err, errlen);
    if (st == COIL_OK)
        st = coil_shader_read_float(params, "beamdistribution", &beamdistribution, err, errlen);
    if (st != COIL_OK) return st;

    light->from = coil_shader_point(shader_to_camera, from);
    coil_vec3 axis = coil_vec3_sub(coil_shader_point(shader_to_camera, to), light->from);
    float length = coil_vec3_length(axis);
    if (!(length > 0.0f) || !isfinite(length)) {
        snprintf(err, errlen, "\"from\" and \"to\" must be distinct points");
        return COIL_ERROR_INPUT;
    }
    light->axis = coil_vec3_scale(axis, 1.0f / length);
    light->cos_outer = cosf(coneangle);
    /* smoothstep(min, max, x) with max <= min (no penumbra) is a hard edge:
     * a huge slope gives exactly that once clamped. */
    float penumbra = cosf(coneangle - conedeltaangle) - light->cos_outer;
    light->inv_penumbra = penumbra > 1e-30f ? 1.0f / penumbra : 1e30f;
    light->beamdistribution = beamdistribution;
    return COIL_OK;
}

/* Points a block: the arithmetic runs on local arrays (structure of
 * arrays), between copies from P and to L and Cl, so its loops vectorise. */
#define SPOT_BLOCK 64

static void spotlight_illuminate(const void *instance, int count, const coil_vec3 *P,
                                 coil_vec3 *L, coil_color *Cl)
{
    const spotlight_params *light = instance;
    const coil_vec3 from = light->from, A = light->axis;
    const float cos_outer = light->cos_outer, inv_penumbra = light->inv_penumbra;
    const float beam = light->beamdistribution;
    const coil_color color = light->Cl;
    for (int p0 = 0; p0 < count; p0 += SPOT_BLOCK) {
        const int m = count - p0 < SPOT_BLOCK ? count - p0 : SPOT_BLOCK;
        float lx[SPOT_BLOCK], ly[SPOT_BLOCK], lz[SPOT_BLOCK], distance2[SPOT_BLOCK];
        float cosangle[SPOT_BLOCK], beam_falloff[SPOT_BLOCK], atten[SPOT_BLOCK];
        /* Lv: from the light to the point, as inside illuminate(). */
        for (int i = 0; i < m; i++) {
            lx[i] = P[p0 + i].x - from.x;
            ly[i] = P[p0 + i].y - from.y;
            lz[i] = P[p0 + i].z - from.z;
        }
        for (int i = 0; i < m; i++) {
            distance2[i] = lx[i] * lx[i] + ly[i] * ly[i] + lz[i] * lz[i];
            cosangle[i] = (lx[i] * A.x + ly[i] * A.y + lz[i] * A.z) * coil_shader_inverse_sqrt(distance2[i]);
            /* pow of a negative cosine (cones wider than PI/2) would be NaN. */
            beam_falloff[i] = cosangle[i] > 0.0f ? cosangle[i] : 0.0f;
        }
        coil_pow_array(beam_falloff, m, beam);
        for (int i = 0; i < m; i++) {
            float t = (cosangle[i] - cos_outer) * inv_penumbra;
            t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
            float edge = t * t * (3.0f - 2.0f * t); /* smoothstep */
            float a = beam_falloff[i] * edge * coil_shader_inverse(distance2[i]);
            atten[i] = cosangle[i] >= cos_outer ? a : 0.0f;
        }
        for (int i = 0; i < m; i++) {
            L[p0 + i] = (coil_vec3){-lx[i], -ly[i], -lz[i]};
            Cl[p0 + i] = (coil_color){color.r * atten[i], color.g * atten[i], color.b * atten[i]};
        }
    }
}

const coil_light_shader_desc coil_spotlight_shader = {
    .name = "spotlight",
    .instance_size = sizeof(spotlight_params),
    .bind = spotlight_bind,
    .illuminate = spotlight_illuminate,
};

/* RenderMan's shadowspot: the same light; the core applies its "shadowname"
 * map (see shade/instance.c and docs/shadows.md), as it does for spotlight. */
const coil_light_shader_desc coil_shadowspot_shader = {
    .name = "shadowspot",
    .instance_size = sizeof(spotlight_params),
    .bind = spotlight_bind,
    .illuminate = spotlight_illuminate,
};
