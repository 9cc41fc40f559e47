/* surface paintedplastic(float Ks = .5, Kd = .5, Ka = 1, roughness = .1;
 *                        color specularcolor = 1; string texturename = "")
 *                        (RI Spec 3.2, Appendix A)
 * {
 *     normal Nf = faceforward(normalize(N), I);
 *     vector V = -normalize(I);
 *     Ci = Cs;
 *     if (texturename != "")
 *         Ci *= color texture(texturename);
 *     Oi = Os;
 *     Ci = Os * (Ci * (Ka * ambient() + Kd * diffuse(Nf)) +
 *                specularcolor * Ks * specular(Nf, V, roughness));
 * }
 *
 * The texture() options are parameters too: "blur", "sblur", "tblur",
 * "width", "swidth", "twidth", "filter", "wrap", "swrap", "twrap", "fill",
 * "firstchannel" (coil_texture_options_read). */
#include <stdio.h>
#include <string.h>

#include "shaders.h"

#define TEXTURE_NAME_MAX 1024

typedef struct paintedplastic_params {
    float Ka, Kd, Ks, roughness;
    coil_color specularcolor;
    coil_texture_options texopt;
    char texturename[TEXTURE_NAME_MAX];
} paintedplastic_params;

static coil_status paintedplastic_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    paintedplastic_params *m = instance;
    m->Ka = 1.0f;
    m->Kd = 0.5f;
    m->Ks = 0.5f;
    m->roughness = 0.1f;
    m->specularcolor = (coil_color){1.0f, 1.0f, 1.0f};
    coil_texture_options_init(&m->texopt);
    coil_status st = coil_shader_read_float(params, "Ka", &m->Ka, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Kd", &m->Kd, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Ks", &m->Ks, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_positive(params, "roughness", &m->roughness, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_color(params, "specularcolor", &m->specularcolor, err, errlen);
    if (st == COIL_OK) st = coil_texture_options_read(&m->texopt, params, NULL, err, errlen);
    if (st != COIL_OK) return st;
    const char *name = coil_param_string(params, "texturename", "");
    if (strlen(name) >= TEXTURE_NAME_MAX) {
        snprintf(err, errlen, "parameter \"texturename\" is longer than %d characters", TEXTURE_NAME_MAX - 1);
        return COIL_ERROR_INPUT;
    }
    memcpy(m->texturename, name, strlen(name) + 1);
    return COIL_OK;
}

static void paintedplastic_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    const paintedplastic_params *m = instance;
    coil_vec3 *Nf = coil_scratch_vec3(env, 0);
    coil_vec3 *V = coil_scratch_vec3(env, 1);
    coil_color *ambient = coil_scratch_color(env, 0);
    coil_color *diffuse = coil_scratch_color(env, 1);
    coil_color *specular = coil_scratch_color(env, 2);
    coil_color *Ct = coil_scratch_color(env, 3);
    coil_shading_normals(grid, Nf, V);
    coil_ambient(env, grid, ambient);
    coil_diffuse(env, grid, Nf, diffuse);
    coil_specular(env, grid, Nf, V, m->roughness, specular);

    const coil_color *Cs = grid->Cs, *Os = grid->Os;
    if (m->texturename[0]) {
        coil_texture_color(coil_texture_find(env, m->texturename), &m->texopt, grid, NULL, NULL, Ct);
        for (int p = 0; p < grid->count; p++) {
            Ct[p].r *= Cs[p].r;
            Ct[p].g *= Cs[p].g;
            Ct[p].b *= Cs[p].b;
        }
        Cs = Ct;
    }
    const float Ka = m->Ka, Kd = m->Kd;
    const coil_color Ks = {m->Ks * m->specularcolor.r, m->Ks * m->specularcolor.g, m->Ks * m->specularcolor.b};
    coil_color *Ci = grid->Ci, *Oi = grid->Oi;
    for (int p = 0; p < grid->count; p++) {
        Oi[p] = Os[p];
        Ci[p].r = Os[p].r * (Cs[p].r * (Ka * ambient[p].r + Kd * diffuse[p].r) + Ks.r * specular[p].r);
        Ci[p].g = Os[p].g * (Cs[p].g * (Ka * ambient[p].g + Kd * diffuse[p].g) + Ks.g * specular[p].g);
        Ci[p].b = Os[p].b * (Cs[p].b * (Ka * ambient[p].b + Kd * diffuse[p].b) + Ks.b * specular[p].b);
    }
}

static const char *const paintedplastic_textures[] = {"texturename", NULL};

const coil_surface_shader_desc coil_paintedplastic_shader = {
    .name = "paintedplastic",
    .instance_size = sizeof(paintedplastic_params),
    .bind = paintedplastic_bind,
    .shade = paintedplastic_shade,
    .texture_params = paintedplastic_textures,
};
