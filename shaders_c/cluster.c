/* surface cluster(string model = "hair";
 *                 float Ka, Kd, Ks, Kn, Kb, Fr, Ft; color specularcolor;   [model "hair", hair.c's defaults]
 *                 float roughness = .1;                                    [model "plastic": Ka 1 Kd .5 Ks .5]
 *                 string colormap = "", opacitymap = "", bumpmap = "";
 *                 float opacitychannel = 3, bumpchannel = 4, Km = .002, groove = .6;
 *                 float srepeat = 1, trepeat = 1)
 *
 * The surface of a hair cluster: a generalized cylinder of a braid or twist
 * textured with a strand texture (thesis 6.3.3, figs 6.33-6.36). The
 * colour map multiplies Cs, the opacity map multiplies Os (so the gaps
 * between strands are transparent, in the image and in shadow maps: the
 * depth passes run this shader too), the bump map (Blinn 1978, through
 * coil_texture_bump) displaces the surface along N by Km * height.
 *
 * model "hair": the thesis's hair model (hair.c) with T the direction in
 * which t grows on the surface, i.e. along the cylinder (dP/dt, from the
 * grid's corners, made perpendicular to the smooth normal). The colour map
 * tints all the reflected light (black hair shows its strands in its
 * highlights), and the bump map's height darkens the grooves between
 * strands by up to `groove` (the model has no normal to bump).
 * model "plastic": RenderMan's plastic with the colour map on Cs and the
 * bumped normal (Km).
 * Smooth against constant shading is the attribute ShadingInterpolation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "shaders.h"

/* Colour operations (coil/shader.h has the vector ones). */
static inline coil_color cmul(coil_color a, coil_color b) { return (coil_color){a.r * b.r, a.g * b.g, a.b * b.b}; }
static inline coil_color cscale(coil_color a, float k) { return (coil_color){a.r * k, a.g * k, a.b * k}; }
static inline coil_color cadd(coil_color a, coil_color b) { return (coil_color){a.r + b.r, a.g + b.g, a.b + b.b}; }

#define COIL_CLUSTER_NAME_MAX 256

typedef struct cluster_params {
    int plastic;
    coil_hair_model hair;
    float Ka, Kd, Ks, roughness;    /* plastic */
    coil_color specularcolor;
    /* Copied: the parameter list does not outlive bind(). */
    char colormap[COIL_CLUSTER_NAME_MAX], opacitymap[COIL_CLUSTER_NAME_MAX], bumpmap[COIL_CLUSTER_NAME_MAX];
    int opacity_channel, bump_channel;
    float Km, groove, srepeat, trepeat;
} cluster_params;

static coil_status read_channel(const coil_param_list *params, const char *name, int *channel, char *err,
                                size_t errlen)
{
    float v = (float)*channel;
    coil_status st = coil_shader_read_float(params, name, &v, err, errlen);
    if (st != COIL_OK) return st;
    if (!(v >= 0.0f && v <= 15.0f) || v != floorf(v)) {
        snprintf(err, errlen, "%s must be a channel number 0..15, got %g", name, (double)v);
        return COIL_ERROR_INPUT;
    }
    *channel = (int)v;
    return COIL_OK;
}

static coil_status copy_name(const coil_param_list *params, const char *name, char *out, char *err, size_t errlen)
{
    const coil_param *prm = coil_param_find(params, name);
    out[0] = '\0';
    if (!prm) return COIL_OK;
    if (prm->type != COIL_PARAM_STRING || prm->count != 1) {
        snprintf(err, errlen, "%s must be one string", name);
        return COIL_ERROR_INPUT;
    }
    size_t len = strlen(prm->strings[0]);
    if (len >= COIL_CLUSTER_NAME_MAX) {
        snprintf(err, errlen, "%s is longer than %d characters", name, COIL_CLUSTER_NAME_MAX - 1);
        return COIL_ERROR_INPUT;
    }
    memcpy(out, prm->strings[0], len + 1);
    return COIL_OK;
}

static coil_status cluster_bind(void *instance, const coil_param_list *params, char *err, size_t errlen)
{
    cluster_params *m = instance;
    const char *model = coil_param_string(params, "model", "hair");
    if (strcmp(model, "plastic") == 0) m->plastic = 1;
    else if (strcmp(model, "hair") != 0) {
        snprintf(err, errlen, "model must be \"hair\" or \"plastic\", got \"%s\"", model);
        return COIL_ERROR_INPUT;
    }
    coil_status st = COIL_OK;
    if (m->plastic) {
        m->Ka = 1.0f, m->Kd = 0.5f, m->Ks = 0.5f, m->roughness = 0.1f;
        m->specularcolor = (coil_color){1.0f, 1.0f, 1.0f};
        st = coil_shader_read_float(params, "Ka", &m->Ka, err, errlen);
        if (st == COIL_OK) st = coil_shader_read_float(params, "Kd", &m->Kd, err, errlen);
        if (st == COIL_OK) st = coil_shader_read_float(params, "Ks", &m->Ks, err, errlen);
        if (st == COIL_OK) st = coil_shader_read_positive(params, "roughness", &m->roughness, err, errlen);
        if (st == COIL_OK) st = coil_shader_read_color(params, "specularcolor", &m->specularcolor, err, errlen);
    } else {
        st = coil_hair_model_bind(&m->hair, params, err, errlen);
    }
    if (st == COIL_OK) st = copy_name(params, "colormap", m->colormap, err, errlen);
    if (st == COIL_OK) st = copy_name(params, "opacitymap", m->opacitymap, err, errlen);
    if (st == COIL_OK) st = copy_name(params, "bumpmap", m->bumpmap, err, errlen);
    m->opacity_channel = 3;
    m->bump_channel = 4;
    m->Km = 0.002f;
    m->groove = 0.6f;
    m->srepeat = m->trepeat = 1.0f;
    if (st == COIL_OK) st = read_channel(params, "opacitychannel", &m->opacity_channel, err, errlen);
    if (st == COIL_OK) st = read_channel(params, "bumpchannel", &m->bump_channel, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Km", &m->Km, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "groove", &m->groove, err, errlen);
    if (st == COIL_OK && !(m->groove >= 0.0f && m->groove <= 1.0f)) {
        snprintf(err, errlen, "groove must be in 0..1, got %g", (double)m->groove);
        st = COIL_ERROR_INPUT;
    }
    if (st == COIL_OK) st = coil_shader_read_positive(params, "srepeat", &m->srepeat, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_positive(params, "trepeat", &m->trepeat, err, errlen);
    return st;
}

/* dP/dt over a grid from three of its corners: with dP_u = P_s ds_u +
 * P_t dt_u and dP_v likewise, eliminating P_s gives
 * P_t ~ ds_v dP_u - ds_u dP_v (up to sign, which the hair model ignores).
 * On a triangle P and (s, t) are both linear, so this is exact and the same
 * everywhere; the corner triple with the larger result is used, because a
 * piece of a triangle collapses to a point along its far edge. */
static coil_vec3 grid_t_direction(const coil_shading_grid *g, const float *s)
{
    const int nu = g->nu, nv = g->nv;
    const int c00 = 0, c10 = nu - 1, c01 = (nv - 1) * nu, c11 = nv * nu - 1;
    const int triples[2][3] = {{c00, c10, c01}, {c11, c01, c10}};
    coil_vec3 best = {0.0f, 0.0f, 0.0f};
    for (int k = 0; k < 2; k++) {
        int o = triples[k][0], a = triples[k][1], b = triples[k][2];
        float su = s[a] - s[o], sv = s[b] - s[o];
        coil_vec3 pu = coil_vec3_sub(g->P[a], g->P[o]), pv = coil_vec3_sub(g->P[b], g->P[o]);
        coil_vec3 t = coil_vec3_sub(coil_vec3_scale(pu, sv), coil_vec3_scale(pv, su));
        if (coil_vec3_dot(t, t) > coil_vec3_dot(best, best)) best = t;
    }
    return best;
}

static void cluster_shade(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env)
{
    const cluster_params *m = instance;
    const int capacity = coil_scratch_capacity(env);
    const int n = grid->count < capacity ? grid->count : capacity;
    coil_shading_grid g = *grid;
    g.count = n;
    float *s = coil_scratch_float(env, 1), *t = coil_scratch_float(env, 2), *alpha = coil_scratch_float(env, 3);
    for (int k = 0; k < n; k++) {
        s[k] = grid->s[k] * m->srepeat;
        t[k] = grid->t[k] * m->trepeat;
    }
    /* Without lights (the depth passes of shadow maps) only the opacity
     * matters: colour and bump are skipped. */
    const int lit = coil_light_count(env) > 0;
    /* The colour, opacity and height maps are looked up together: one
     * footprint, and one set of texel weights for maps of the same size
     * (they are usually channels of one strand texture). */
    coil_texture_options copt, oopt, hopt;
    coil_texture_options_init(&copt);
    copt.channels = 3;
    copt.fill = 1.0f;
    coil_texture_options_init(&oopt);
    oopt.first_channel = m->opacity_channel;
    oopt.fill = 1.0f;
    hopt = oopt;
    hopt.first_channel = m->bump_channel;
    coil_texture_map maps[3];
    int nmaps = 0;
    coil_color *Cmap = NULL, *Os = NULL;
    float *height = NULL;
    if (m->colormap[0] && lit) {
        Cmap = coil_scratch_color(env, 3);
        maps[nmaps++] = (coil_texture_map){coil_texture_find(env, m->colormap), &copt, (float *)Cmap};
    }
    if (m->opacitymap[0]) {
        Os = coil_scratch_color(env, 4);
        maps[nmaps++] = (coil_texture_map){coil_texture_find(env, m->opacitymap), &oopt, alpha};
    }
    if (m->bumpmap[0] && !m->plastic && m->groove > 0.0f && lit) {
        height = coil_scratch_float(env, 4);
        maps[nmaps++] = (coil_texture_map){coil_texture_find(env, m->bumpmap), &hopt, height};
    }
    coil_texture_grid_maps(grid, s, t, nmaps, maps);
    if (Cmap && m->plastic) {
        coil_color *Cs = coil_scratch_color(env, 5);
        for (int k = 0; k < n; k++) Cs[k] = cmul(Cmap[k], grid->Cs[k]);
        g.Cs = Cs;
    }
    if (Os) {
        for (int k = 0; k < n; k++) Os[k] = cscale(grid->Os[k], alpha[k]);
        g.Os = Os;
    }
    coil_vec3 *Nb = NULL;
    if (m->bumpmap[0] && m->plastic && m->Km != 0.0f && lit) {
        Nb = coil_scratch_vec3(env, 4);
        coil_texture_options opt;
        coil_texture_options_init(&opt);
        opt.first_channel = m->bump_channel;
        coil_texture_bump(coil_texture_find(env, m->bumpmap), &opt, grid, s, t, m->Km, Nb);
        g.N = Nb;
    }
    if (!lit) {
        for (int k = 0; k < n; k++) {
            grid->Oi[k] = g.Os[k];
            grid->Ci[k] = (coil_color){0.0f, 0.0f, 0.0f};
        }
    } else if (m->plastic) {
        coil_vec3 *Nf = coil_scratch_vec3(env, 0), *V = coil_scratch_vec3(env, 1);
        coil_color *amb = coil_scratch_color(env, 0), *dif = coil_scratch_color(env, 1), *spe = coil_scratch_color(env, 2);
        coil_shading_normals(&g, Nf, V);
        coil_ambient(env, &g, amb);
        coil_diffuse(env, &g, Nf, dif);
        coil_specular(env, &g, Nf, V, m->roughness, spe);
        const coil_color Ks = cscale(m->specularcolor, m->Ks);
        for (int k = 0; k < n; k++) {
            coil_color c = cadd(cmul(g.Cs[k], cadd(cscale(amb[k], m->Ka), cscale(dif[k], m->Kd))),
                                   cmul(Ks, spe[k]));
            grid->Oi[k] = g.Os[k];
            grid->Ci[k] = cmul(g.Os[k], c);
        }
    } else {
        /* T is dP/dt made perpendicular to the (smooth, maybe bumped)
         * normal: it then turns smoothly along a bending tube instead of
         * jumping at every ring, and the bump map tilts it. No s change
         * across the grid (a degenerate piece) falls back on dPdv. */
        coil_vec3 *T = coil_scratch_vec3(env, 3);
        coil_vec3 t0 = grid_t_direction(grid, s);
        const coil_vec3 *Nn = grid->N;
        for (int k = 0; k < n; k++) {
            coil_vec3 t = coil_vec3_dot(t0, t0) > 0.0f ? t0 : grid->dPdv[k], nb = Nn[k];
            T[k] = coil_vec3_sub(t, coil_vec3_scale(nb, coil_vec3_dot(t, nb) / fmaxf(coil_vec3_dot(nb, nb), 1e-30f)));
        }
        g.Ci = grid->Ci;
        g.Oi = grid->Oi;
        coil_hair_model_shade(&m->hair, &g, env, T);
        /* Black hair shows its strands in the highlights, which the model
         * keeps free of Cs: the colour map tints all reflected light. */
        if (Cmap)
            for (int k = 0; k < n; k++) grid->Ci[k] = cmul(grid->Ci[k], Cmap[k]);
        /* The strands' round cross-sections as light lost in the grooves
         * between them: Kajiya-Kay has no normal for a bump to tilt, and
         * tilting T by the bumped normal bands the tube at its rings. */
        if (height)
            for (int k = 0; k < n; k++) {
                float h = height[k] < 0.0f ? 0.0f : height[k] > 1.0f ? 1.0f : height[k];
                grid->Ci[k] = cscale(grid->Ci[k], 1.0f - m->groove * (1.0f - h));
            }
    }
    for (int k = n; k < grid->count; k++) {
        grid->Ci[k] = (coil_color){0.0f, 0.0f, 0.0f};
        grid->Oi[k] = (coil_color){0.0f, 0.0f, 0.0f};
    }
}

/* The strand texture's opacity makes the gaps between strands (ray-traced
 * shadows run the shader for it). */
static int cluster_opacity_varies(const void *instance)
{
    const cluster_params *m = instance;
    return m->opacitymap[0] != '\0';
}

static const char *const cluster_textures[] = {"colormap", "opacitymap", "bumpmap", NULL};

const coil_surface_shader_desc coil_cluster_shader = {
    .name = "cluster",
    .instance_size = sizeof(cluster_params),
    .bind = cluster_bind,
    .shade = cluster_shade,
    .texture_params = cluster_textures,
    .opacity_varies = cluster_opacity_varies,
};
