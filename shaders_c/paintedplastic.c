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
    coil_plastic_model plastic;
    coil_texture_options texopt;
    char texturename[TEXTURE_NAME_MAX];
} paintedplastic_params;

static coil_status paintedplastic_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    paintedplastic_params *m = instance;
    coil_texture_options_init(&m->texopt);
    coil_status st = coil_plastic_model_bind(&m->plastic, params, err, errlen);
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
    const coil_color *Cs = grid->Cs;
    if (m->texturename[0]) {
        /* Ci = Cs * color texture(texturename), in a slot plastic does not use. */
        coil_color *Ct = coil_scratch_color(env, 3);
        coil_texture_color(coil_texture_find(env, m->texturename), &m->texopt, grid, NULL, NULL, Ct);
        for (int p = 0; p < grid->count; p++) {
            Ct[p].r *= Cs[p].r;
            Ct[p].g *= Cs[p].g;
            Ct[p].b *= Cs[p].b;
        }
        Cs = Ct;
    }
    coil_plastic_model_shade(&m->plastic, grid, env, Cs);
}

static const char *const paintedplastic_textures[] = {"texturename", NULL};

const coil_surface_shader_desc coil_paintedplastic_shader = {
    .name = "paintedplastic",
    .instance_size = sizeof(paintedplastic_params),
    .bind = paintedplastic_bind,
    .shade = paintedplastic_shade,
    .texture_params = paintedplastic_textures,
};
