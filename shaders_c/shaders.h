/* The standard RenderMan shaders written in C (RI Spec 3.2, Appendix A) and
 * coil's hair shader. They use only the installed headers (coil/shader.h),
 * exactly as a lab's own shader would. */
#ifndef COIL_SHADERS_C_SHADERS_H
#define COIL_SHADERS_C_SHADERS_H

#include <math.h>
#include <stddef.h>

#include "coil/shader.h"

extern const coil_surface_shader_desc coil_constant_shader;
extern const coil_surface_shader_desc coil_matte_shader;
extern const coil_surface_shader_desc coil_plastic_shader;
extern const coil_surface_shader_desc coil_paintedplastic_shader;
extern const coil_surface_shader_desc coil_defaultsurface_shader;
extern const coil_surface_shader_desc coil_null_shader;
extern const coil_surface_shader_desc coil_hair_shader;
extern const coil_surface_shader_desc coil_hairlayer_shader;
extern const coil_surface_shader_desc coil_cluster_shader;

extern const coil_light_shader_desc coil_ambientlight_shader;
extern const coil_light_shader_desc coil_distantlight_shader;
extern const coil_light_shader_desc coil_pointlight_shader;
extern const coil_light_shader_desc coil_spotlight_shader;
extern const coil_light_shader_desc coil_shadowspot_shader;
extern const coil_light_shader_desc coil_shadowdistant_shader;
extern const coil_light_shader_desc coil_shadowpoint_shader;

/* RenderMan's plastic (RI Spec 3.2, Appendix A; shaders_c/plastic.c),
 * shared by "plastic" and "paintedplastic". */
typedef struct coil_plastic_model {
    float Ka, Kd, Ks, roughness;
    coil_color specularcolor;
} coil_plastic_model;

/* Sets plastic's defaults (Ka 1, Kd .5, Ks .5, roughness .1, specularcolor
 * 1) and reads the parameters over them. */
coil_status coil_plastic_model_bind(coil_plastic_model *model, const coil_param_list *params, char *err,
                                    size_t errlen);
/* Writes grid->Ci and grid->Oi: Oi = Os, Ci = Os * (Cs * (Ka ambient() +
 * Kd diffuse(Nf)) + specularcolor Ks specular(Nf, V, roughness)) with the
 * surface colour Cs given per point. Uses vec3 and color scratch slots 0-2;
 * Cs may be in another color slot. */
void coil_plastic_model_shade(const coil_plastic_model *model, const coil_shading_grid *grid,
                              const coil_shading_env *env, const coil_color *Cs);

/* The thesis's hair illumination model (ch. 5.2, 6.3.1; shaders_c/hair.c),
 * used by the "hair" surface; a variant with its own tangents or opacity
 * calls coil_hair_model_shade with them. */
typedef struct coil_hair_model {
    float Ka, Kd, Ks;
    float Kn;                  /* Phong exponent 1/Kn; > 0 */
    float Kb;                  /* Banks' excess brightness exponent; >= 0 */
    float Fr, Ft;              /* Goldman's reflection and transmission; >= 0 */
    coil_color specularcolor;
} coil_hair_model;

/* Sets the thesis's defaults (Ka 0, Kd .5, Ks .5, Kn .1, Kb 1, Fr 1, Ft 1,
 * specularcolor 1) and reads the parameters over them; fails naming the
 * parameter as the coil_shader_read_* functions below do. */
coil_status coil_hair_model_bind(coil_hair_model *model, const coil_param_list *params, char *err,
                                 size_t errlen);
/* Writes grid->Ci and grid->Oi with the model, T[i] being the tangent at
 * point i (any length; normalised here; NULL or zero means none). A variant
 * changes Os by passing a copy of the grid with its own Os. Uses vec3 and
 * color scratch slots 0-2; T must be in none of those (vec3 slot 3 or
 * above, or the grid's own). */
void coil_hair_model_shade(const coil_hair_model *model, const coil_shading_grid *grid,
                           const coil_shading_env *env, const coil_vec3 *T);

/* The "hairlayer" surface (shaders_c/hairlayer.c) for one layer of curly
 * hair: sets the maps and tile of `instance`, the bound data of a
 * "hairlayer" instance (a copy of it, for a layer), where given (NULL or
 * tile <= 0 keeps what it has). The strings must outlive the instance. */
void coil_hairlayer_set_maps(void *instance, const char *opacitymap, const char *tangentmap, const char *shapemap,
                             float tile);

/* Registers every shader above into ctx (render/ calls it for each new
 * context). */
coil_status coil_register_builtin_shaders(coil_context *ctx);

/* 1/x, or 0 when x is not positive; and 1/sqrt(x) likewise. The division
 * is done on a safe value and the result selected, so that per-point loops
 * have no branches (a guarded division might trap, which stops GCC from
 * vectorising them). */
static inline float coil_shader_inverse(float x)
{
    float inv = 1.0f / (x > 0.0f ? x : 1.0f);
    return x > 0.0f ? inv : 0.0f;
}

static inline float coil_shader_inverse_sqrt(float x)
{
    float inv = 1.0f / sqrtf(x > 0.0f ? x : 1.0f);
    return x > 0.0f ? inv : 0.0f;
}

#endif
