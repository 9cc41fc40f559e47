/* surface hairlayer(float Ka = 0, Kd = .5, Ks = .5, Kn = .1, Kb = 1, Fr = 1, Ft = 1;
 *                   color specularcolor = 1;
 *                   string opacitymap = "", tangentmap = "", shapemap = "";
 *                   float tile = 16)
 *
 * The textured-layer variant of the hair shader (thesis appendix A; ch. 3.1,
 * 5.4.1), for the layers of natural curly hair (docs/hair-curly.md). It is
 * shaders_c/hair.c's model with two changes:
 *
 *   - T comes from the tangent map: RGB = (T + 1) / 2 for T in the layer's
 *     surface frame (x along dP/ds, y along dP/dt, both made perpendicular
 *     to N, z along N), looked up at (tile * s, tile * t);
 *   - Os is multiplied by the opacity map at (tile * s, tile * t) and by the
 *     shape map at (s, t) (an optional outline for the hairstyle, thesis
 *     fig 6.2; clamped at its edges), in the colour and in Oi alike.
 *
 * Both maps are looked up mip-mapped with the filter width of the tiled
 * coordinates, so the layers do not alias at any distance. Where the
 * tangent map holds no tangent (a gap), T falls back to dP/ds: the point is
 * transparent there anyway. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "shaders.h"

static inline coil_vec3 add3(coil_vec3 a, coil_vec3 b) { return (coil_vec3){a.x + b.x, a.y + b.y, a.z + b.z}; }

static inline coil_vec3 cross3(coil_vec3 a, coil_vec3 b)
{
    return (coil_vec3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

static inline coil_vec3 normalize3(coil_vec3 a)
{
    return coil_vec3_scale(a, coil_shader_inverse_sqrt(coil_vec3_dot(a, a)));
}

typedef struct hairlayer {
    coil_hair_model model;
    const char *opacitymap, *tangentmap, *shapemap; /* "" for none */
    float tile;
    coil_texture_options tiled, shape;
} hairlayer;

/* The string parameter `name`, or "" when absent; strings live as long as
 * the scene's parameters, which outlive the instance. */
static coil_status read_map_name(const coil_param_list *params, const char *name, const char **value, char *err,
                                 size_t errlen)
{
    *value = "";
    const coil_param *p = coil_param_find(params, name);
    if (!p) return COIL_OK;
    if (p->type != COIL_PARAM_STRING || p->count != 1 || !p->strings || !p->strings[0]) {
        if (err && errlen > 0) snprintf(err, errlen, "parameter \"%s\" needs one string (a texture name)", name);
        return COIL_ERROR_INPUT;
    }
    *value = p->strings[0];
    return COIL_OK;
}

static coil_status hairlayer_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    hairlayer *h = instance;
    coil_status st = coil_hair_model_bind(&h->model, params, err, errlen);
    if (st == COIL_OK) st = read_map_name(params, "opacitymap", &h->opacitymap, err, errlen);
    if (st == COIL_OK) st = read_map_name(params, "tangentmap", &h->tangentmap, err, errlen);
    if (st == COIL_OK) st = read_map_name(params, "shapemap", &h->shapemap, err, errlen);
    h->tile = 16.0f; /* the thesis tiled its maps 16 times */
    if (st == COIL_OK) st = coil_shader_read_positive(params, "tile", &h->tile, err, errlen);
    coil_texture_options_init(&h->tiled);
    h->tiled.swrap = h->tiled.twrap = COIL_WRAP_PERIODIC;
    /* RenderMan's texture() options ("blur", "width", "filter", ...) apply
     * to the tiled maps. */
    if (st == COIL_OK) st = coil_texture_options_read(&h->tiled, params, NULL, err, errlen);
    coil_texture_options_init(&h->shape);
    h->shape.swrap = h->shape.twrap = COIL_WRAP_CLAMP;
    return st;
}

/* Per point, dP/ds and dP/dt from the grid's differences of P, s and t
 * along u and v (central inside, one-sided at the edges): solving
 * dP/du = dP/ds ds/du + dP/dt dt/du and the same along v. The layer's
 * frame follows the texture coordinates, so the tangent map turns with
 * them and is continuous across the mesh's triangles. */
static void st_frame(const coil_shading_grid *g, int count, coil_vec3 *x_axis, coil_vec3 *y_axis, coil_vec3 *n_axis)
{
    int nu = g->nu > 0 ? g->nu : 1, nv = g->nv > 0 ? g->nv : 1;
    /* Column i and row j of point p, stepped rather than divided out. */
    for (int p = 0, i = 0, j = 0; p < count; p++, i = i + 1 < nu ? i + 1 : 0, j += i == 0) {
        int u0 = i > 0 ? p - 1 : p, u1 = i + 1 < nu ? p + 1 : p;
        int v0 = j > 0 ? p - nu : p, v1 = j + 1 < nv && p + nu < count ? p + nu : p;
        coil_vec3 dPu = coil_vec3_sub(g->P[u1], g->P[u0]), dPv = coil_vec3_sub(g->P[v1], g->P[v0]);
        float su = g->s[u1] - g->s[u0], tu = g->t[u1] - g->t[u0];
        float sv = g->s[v1] - g->s[v0], tv = g->t[v1] - g->t[v0];
        float det = su * tv - tu * sv;
        coil_vec3 n = normalize3(g->N[p]);
        coil_vec3 dPds, dPdt;
        if (fabsf(det) > 1e-20f) {
            float inv = 1.0f / det;
            dPds = coil_vec3_scale(coil_vec3_sub(coil_vec3_scale(dPu, tv), coil_vec3_scale(dPv, tu)), inv);
            dPdt = coil_vec3_scale(coil_vec3_sub(coil_vec3_scale(dPv, su), coil_vec3_scale(dPu, sv)), inv);
        } else {
            /* No usable st here (a one-point grid, a degenerate mapping). */
            dPds = g->dPdu[p];
            dPdt = g->dPdv[p];
        }
        coil_vec3 x = coil_vec3_sub(dPds, coil_vec3_scale(n, coil_vec3_dot(dPds, n)));
        float xl = coil_vec3_length(x);
        x = xl > 0.0f ? coil_vec3_scale(x, 1.0f / xl) : normalize3(cross3(n, cross3(dPdt, n)));
        coil_vec3 y = cross3(n, x);
        if (coil_vec3_dot(y, dPdt) < 0.0f) y = coil_vec3_scale(y, -1.0f);
        x_axis[p] = x;
        y_axis[p] = y;
        n_axis[p] = n;
    }
}

/* Scratch: the model uses vec3 0-2, colour 0-2 and float 0; this shader
 * vec3 3-6, colour 3-4 and float 1-4. */
static void hairlayer_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    const hairlayer *h = instance;
    int capacity = coil_scratch_capacity(env);
    int count = grid->count < capacity ? grid->count : capacity;
    if (count < 0) count = 0;
    float *s = coil_scratch_float(env, 1), *t = coil_scratch_float(env, 2);
    float *alpha = coil_scratch_float(env, 3), *shape = coil_scratch_float(env, 4);
    coil_color *Os = coil_scratch_color(env, 3), *encoded = coil_scratch_color(env, 4);
    coil_vec3 *T = coil_scratch_vec3(env, 3), *x_axis = coil_scratch_vec3(env, 4);
    coil_vec3 *y_axis = coil_scratch_vec3(env, 5), *n_axis = coil_scratch_vec3(env, 6);
    for (int p = 0; p < count; p++) {
        s[p] = h->tile * grid->s[p];
        t[p] = h->tile * grid->t[p];
        alpha[p] = 1.0f;
        shape[p] = 1.0f;
    }
    const int lit = coil_light_count(env) > 0;
    /* Lit, the opacity and tangent maps are looked up together (one
     * footprint and one set of texel weights for both). */
    coil_texture_options tiled1 = h->tiled, tiled3 = h->tiled;
    tiled1.channels = 1;
    tiled3.channels = 3;
    coil_texture_map maps[2];
    int nmaps = 0;
    if (h->opacitymap[0]) maps[nmaps++] = (coil_texture_map){coil_texture_find(env, h->opacitymap), &tiled1, alpha};
    if (lit && h->tangentmap[0])
        maps[nmaps++] = (coil_texture_map){coil_texture_find(env, h->tangentmap), &tiled3, (float *)encoded};
    coil_texture_grid_maps(grid, s, t, nmaps, maps);
    if (h->shapemap[0]) coil_texture_float(coil_texture_find(env, h->shapemap), &h->shape, grid, NULL, NULL, shape);
    for (int p = 0; p < count; p++) {
        float a = alpha[p] * shape[p];
        a = a < 0.0f ? 0.0f : a > 1.0f ? 1.0f : a;
        Os[p] = (coil_color){grid->Os[p].r * a, grid->Os[p].g * a, grid->Os[p].b * a};
    }
    if (!lit) {
        /* No light reaches the layer (a shadow map's depth pass, which
         * needs only Oi): the model would give Ci = 0 everywhere. */
        for (int p = 0; p < count; p++) {
            grid->Oi[p] = Os[p];
            grid->Ci[p] = (coil_color){0.0f, 0.0f, 0.0f};
        }
        for (int p = count; p < grid->count; p++) grid->Ci[p] = grid->Oi[p] = (coil_color){0.0f, 0.0f, 0.0f};
        return;
    }
    st_frame(grid, count, x_axis, y_axis, n_axis);
    if (!h->tangentmap[0]) {
        /* No map: the hair lies along s. */
        for (int p = 0; p < count; p++) encoded[p] = (coil_color){1.0f, 0.5f, 0.5f};
    }
    for (int p = 0; p < count; p++) {
        float tx = 2.0f * encoded[p].r - 1.0f, ty = 2.0f * encoded[p].g - 1.0f, tz = 2.0f * encoded[p].b - 1.0f;
        coil_vec3 v = add3(add3(coil_vec3_scale(x_axis[p], tx), coil_vec3_scale(y_axis[p], ty)), coil_vec3_scale(n_axis[p], tz));
        T[p] = coil_vec3_dot(v, v) > 1e-12f ? v : x_axis[p];
    }
    coil_shading_grid layer = *grid;
    layer.Os = Os;
    coil_hair_model_shade(&h->model, &layer, env, T);
}

/* The opacity and shape maps thin the layer (ray-traced shadows run the
 * shader for them). */
static int hairlayer_opacity_varies(const void *instance)
{
    const hairlayer *h = instance;
    return h->opacitymap[0] || h->shapemap[0];
}

static const char *const hairlayer_textures[] = {"opacitymap", "tangentmap", "shapemap", NULL};

const coil_surface_shader_desc coil_hairlayer_shader = {
    .name = "hairlayer",
    .instance_size = sizeof(hairlayer),
    .bind = hairlayer_bind,
    .shade = hairlayer_shade,
    .texture_params = hairlayer_textures,
    .opacity_varies = hairlayer_opacity_varies,
};

void coil_hairlayer_set_maps(void *instance, const char *opacitymap, const char *tangentmap, const char *shapemap,
                             float tile)
{
    hairlayer *h = instance;
    if (opacitymap) h->opacitymap = opacitymap;
    if (tangentmap) h->tangentmap = tangentmap;
    if (shapemap) h->shapemap = shapemap;
    if (tile > 0.0f) h->tile = tile;
}
