/* surface hair(float Ka = 0, Kd = .5, Ks = .5, Kn = .1, Kb = 1, Fr = 1, Ft = 1;
 *              color specularcolor = 1)
 *
 * The thesis's hair illumination model (ch. 5.2, 6.3.1): Kajiya-Kay diffuse
 * (Kajiya & Kay 1989) with Banks' excess brightness exponent Kb (Banks 1994),
 * the Kajiya-Kay specular in Anjyo's simplified form (Anjyo et al. 1992), and
 * Goldman's directional attenuation between reflection Fr and transmission Ft
 * (Goldman 1997). With T the unit tangent, L the unit direction towards a
 * light, V = -normalize(I), H = normalize(L + V):
 *
 *     Ci = Cs*Os*Ka*ambient()
 *        + sum over lights of Cl * Fdir *
 *              ( Cs*Os*Kd*(1 - (T.L)^2)^(Kb/2)                 [lights without __nondiffuse]
 *              + Os*specularcolor*Ks*(1 - (T.H)^2)^(1/(2*Kn)) )  [lights without __nonspecular]
 *     Fdir  = ((1 + kappa)/2)*Fr + ((1 - kappa)/2)*Ft
 *     kappa = ((T x L).(T x V)) / (|T x L| |T x V|)
 *     Oi = Os
 *
 * The specular term leaves Cs out so that black hair keeps its highlights;
 * specularcolor is the thesis's suggested extension. A hair is lit from
 * every side, so there is no hemisphere test: a light behind the hair still
 * reaches it, weighted by Fdir (kappa < 0 there). */
#include <math.h>
#include <stdio.h>

#include "shaders.h"

/* Below this squared length a cross product has no usable direction, and
 * kappa is taken as 0 (Fdir the mean of Fr and Ft): T is then (nearly)
 * parallel to L or V and the side the light is on is undefined. */
#define HAIR_CROSS_EPSILON 1e-12f

/* Reads a float that must be >= 0; NaN fails too. */
static coil_status read_nonnegative(const coil_param_list *params, const char *name, float *value,
                                    char *err, size_t errlen)
{
    float v = *value;
    coil_status st = coil_shader_read_float(params, name, &v, err, errlen);
    if (st != COIL_OK) return st;
    if (!(v >= 0.0f)) {
        if (err && errlen > 0) snprintf(err, errlen, "%s must not be negative", name);
        return COIL_ERROR_INPUT;
    }
    *value = v;
    return COIL_OK;
}

coil_status coil_hair_model_bind(coil_hair_model *model, const coil_param_list *params, char *err,
                                 size_t errlen)
{
    /* The thesis's defaults (ch. 5.2). */
    model->Ka = 0.0f;
    model->Kd = 0.5f;
    model->Ks = 0.5f;
    model->Kn = 0.1f;
    model->Kb = 1.0f;
    model->Fr = 1.0f;
    model->Ft = 1.0f;
    model->specularcolor = (coil_color){1.0f, 1.0f, 1.0f};
    coil_status st = coil_shader_read_float(params, "Ka", &model->Ka, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Kd", &model->Kd, err, errlen);
    if (st == COIL_OK) st = coil_shader_read_float(params, "Ks", &model->Ks, err, errlen);
    /* The Phong exponent is 1/Kn: zero, negative or NaN has no meaning. */
    if (st == COIL_OK) st = coil_shader_read_positive(params, "Kn", &model->Kn, err, errlen);
    /* A negative Kb would brighten the hair towards grazing light without
     * bound (0^-x); negative Fr or Ft would subtract light. */
    if (st == COIL_OK) st = read_nonnegative(params, "Kb", &model->Kb, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, "Fr", &model->Fr, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, "Ft", &model->Ft, err, errlen);
    if (st == COIL_OK)
        st = coil_shader_read_color(params, "specularcolor", &model->specularcolor, err, errlen);
    return st;
}

/* Per-grid values of one model, worked out once before the light loop. */
typedef struct hair_terms {
    float diffuse_exponent;  /* Kb / 2 */
    float specular_exponent; /* 1 / (2 Kn) */
    float fdir_mean;         /* (Fr + Ft) / 2: Fdir = fdir_mean + fdir_half_gap * kappa */
    float fdir_half_gap;     /* (Fr - Ft) / 2 */
} hair_terms;

/* (1 - c^2)^exponent, the sine of the angle to T raised to twice the
 * exponent; clamped at 0 because |c| may exceed 1 by rounding. */
static inline float sine_power(float c, float exponent)
{
    float s2 = 1.0f - c * c;
    return coil_pow(s2 > 0.0f ? s2 : 0.0f, exponent);
}

/* kappa's cosine between the planes (T, L) and (T, V), given T x L and the
 * unit T x V (zero when it has no direction). */
static inline float hair_kappa(coil_vec3 t_cross_l, coil_vec3 unit_t_cross_v)
{
    float c2 = t_cross_l.x * t_cross_l.x + t_cross_l.y * t_cross_l.y + t_cross_l.z * t_cross_l.z;
    float inv = 1.0f / sqrtf(c2 > HAIR_CROSS_EPSILON ? c2 : 1.0f);
    inv = c2 > HAIR_CROSS_EPSILON ? inv : 0.0f;
    float kappa = (t_cross_l.x * unit_t_cross_v.x + t_cross_l.y * unit_t_cross_v.y +
                   t_cross_l.z * unit_t_cross_v.z) * inv;
    kappa = kappa > 1.0f ? 1.0f : kappa;
    return kappa < -1.0f ? -1.0f : kappa;
}

static inline coil_vec3 cross(coil_vec3 a, coil_vec3 b)
{
    coil_vec3 r = {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return r;
}

/* Fdir = ((1 + kappa)/2) Fr + ((1 - kappa)/2) Ft for one light (Goldman 1997). */
static void light_fdir(const hair_terms *k, int count, const coil_vec3 *T, const coil_vec3 *TxV,
                       const coil_vec3 *L, float *fdir)
{
    for (int p = 0; p < count; p++)
        fdir[p] = k->fdir_mean + k->fdir_half_gap * hair_kappa(cross(T[p], L[p]), TxV[p]);
}

/* Adds one light's Cl * Fdir * (1 - (T.L)^2)^(Kb/2) to diffuse. */
static void add_light_diffuse(const hair_terms *k, int count, const coil_vec3 *T,
                              const coil_vec3 *L, const coil_color *Cl, const float *fdir,
                              coil_color *diffuse)
{
    if (k->diffuse_exponent == 0.5f) {
        /* Kb = 1, the thesis's default, is plain Kajiya-Kay: sin(T, L). */
        for (int p = 0; p < count; p++) {
            float t_dot_l = T[p].x * L[p].x + T[p].y * L[p].y + T[p].z * L[p].z;
            float s2 = 1.0f - t_dot_l * t_dot_l;
            float w = fdir[p] * sqrtf(s2 > 0.0f ? s2 : 0.0f);
            diffuse[p].r += Cl[p].r * w;
            diffuse[p].g += Cl[p].g * w;
            diffuse[p].b += Cl[p].b * w;
        }
        return;
    }
    for (int p = 0; p < count; p++) {
        float t_dot_l = T[p].x * L[p].x + T[p].y * L[p].y + T[p].z * L[p].z;
        float w = fdir[p] * sine_power(t_dot_l, k->diffuse_exponent);
        diffuse[p].r += Cl[p].r * w;
        diffuse[p].g += Cl[p].g * w;
        diffuse[p].b += Cl[p].b * w;
    }
}

/* Adds one light's Cl * Fdir * (1 - (T.H)^2)^(1/(2 Kn)) to specular. */
static void add_light_specular(const hair_terms *k, int count, const coil_vec3 *T,
                               const coil_vec3 *V, const coil_vec3 *L, const coil_color *Cl,
                               const float *fdir, coil_color *specular)
{
    for (int p = 0; p < count; p++) {
        float hx = L[p].x + V[p].x, hy = L[p].y + V[p].y, hz = L[p].z + V[p].z;
        float h2 = hx * hx + hy * hy + hz * hz;
        float t_dot_h = (T[p].x * hx + T[p].y * hy + T[p].z * hz) * coil_shader_inverse_sqrt(h2);
        /* L = -V exactly (the light straight behind the hair, seen through
         * it) leaves H undefined: no highlight rather than a full one. */
        float term = h2 > 0.0f ? sine_power(t_dot_h, k->specular_exponent) : 0.0f;
        float w = fdir[p] * term;
        specular[p].r += Cl[p].r * w;
        specular[p].g += Cl[p].g * w;
        specular[p].b += Cl[p].b * w;
    }
}

/* Scratch use: vec3 slots 0 (unit T), 1 (V), 2 (unit T x V); color slots 0
 * (ambient), 1 (diffuse), 2 (specular); float slot 0 (Fdir). T itself may
 * sit in any vec3 slot: it is read into slot 0 before anything is written. */
void coil_hair_model_shade(const coil_hair_model *model, const coil_shading_grid *grid,
                           const coil_shading_env *env, const coil_vec3 *T)
{
    int capacity = coil_scratch_capacity(env);
    int count = grid->count < capacity ? grid->count : capacity;
    if (count < 0) count = 0;
    coil_vec3 *unit_T = coil_scratch_vec3(env, 0);
    coil_vec3 *V = coil_scratch_vec3(env, 1);
    coil_vec3 *TxV = coil_scratch_vec3(env, 2);
    coil_color *ambient = coil_scratch_color(env, 0);
    coil_color *diffuse = coil_scratch_color(env, 1);
    coil_color *specular = coil_scratch_color(env, 2);
    float *fdir = coil_scratch_float(env, 0);

    /* No tangent (a zero dPdv, or none given) leaves T zero: every light
     * then counts as perpendicular to the hair, with kappa 0. */
    for (int p = 0; p < count; p++) {
        coil_vec3 t = T ? T[p] : (coil_vec3){0.0f, 0.0f, 0.0f};
        float inv = coil_shader_inverse_sqrt(t.x * t.x + t.y * t.y + t.z * t.z);
        unit_T[p].x = t.x * inv;
        unit_T[p].y = t.y * inv;
        unit_T[p].z = t.z * inv;
    }
    /* V = -normalize(I), as coil_shading_normals gives it, but only over
     * the points the scratch buffers hold. */
    for (int p = 0; p < count; p++) {
        coil_vec3 I = grid->I[p];
        float inv = -coil_shader_inverse_sqrt(I.x * I.x + I.y * I.y + I.z * I.z);
        V[p].x = I.x * inv;
        V[p].y = I.y * inv;
        V[p].z = I.z * inv;
    }
    for (int p = 0; p < count; p++) {
        coil_vec3 c = cross(unit_T[p], V[p]);
        float c2 = c.x * c.x + c.y * c.y + c.z * c.z;
        float inv = 1.0f / sqrtf(c2 > HAIR_CROSS_EPSILON ? c2 : 1.0f);
        inv = c2 > HAIR_CROSS_EPSILON ? inv : 0.0f;
        TxV[p].x = c.x * inv;
        TxV[p].y = c.y * inv;
        TxV[p].z = c.z * inv;
        ambient[p] = diffuse[p] = specular[p] = (coil_color){0.0f, 0.0f, 0.0f};
    }

    const hair_terms k = {
        .diffuse_exponent = 0.5f * model->Kb,
        .specular_exponent = 0.5f / model->Kn,
        .fdir_mean = 0.5f * (model->Fr + model->Ft),
        .fdir_half_gap = 0.5f * (model->Fr - model->Ft),
    };
    /* One evaluation per light serves ambient, diffuse and specular alike. */
    for (int i = 0; i < coil_light_count(env); i++) {
        unsigned flags = coil_light_flags(env, i);
        int wants_diffuse = !(flags & COIL_LIGHT_NONDIFFUSE);
        int wants_specular = !(flags & COIL_LIGHT_NONSPECULAR);
        if (!(flags & COIL_LIGHT_AMBIENT) && !wants_diffuse && !wants_specular) continue;
        const coil_vec3 *L;
        const coil_color *Cl;
        coil_light_eval(env, i, grid, &L, &Cl);
        if (flags & COIL_LIGHT_AMBIENT) {
            for (int p = 0; p < count; p++) {
                ambient[p].r += Cl[p].r;
                ambient[p].g += Cl[p].g;
                ambient[p].b += Cl[p].b;
            }
            continue;
        }
        light_fdir(&k, count, unit_T, TxV, L, fdir);
        if (wants_diffuse) add_light_diffuse(&k, count, unit_T, L, Cl, fdir, diffuse);
        if (wants_specular) add_light_specular(&k, count, unit_T, V, L, Cl, fdir, specular);
    }

    const float Ka = model->Ka, Kd = model->Kd;
    const coil_color Ks = {model->Ks * model->specularcolor.r, model->Ks * model->specularcolor.g,
                           model->Ks * model->specularcolor.b};
    const coil_color *Cs = grid->Cs, *Os = grid->Os;
    coil_color *Ci = grid->Ci, *Oi = grid->Oi;
    for (int p = 0; p < count; p++) {
        Oi[p].r = Os[p].r;
        Oi[p].g = Os[p].g;
        Oi[p].b = Os[p].b;
        Ci[p].r = Os[p].r * (Cs[p].r * (Ka * ambient[p].r + Kd * diffuse[p].r) + Ks.r * specular[p].r);
        Ci[p].g = Os[p].g * (Cs[p].g * (Ka * ambient[p].g + Kd * diffuse[p].g) + Ks.g * specular[p].g);
        Ci[p].b = Os[p].b * (Cs[p].b * (Ka * ambient[p].b + Kd * diffuse[p].b) + Ks.b * specular[p].b);
    }
    /* Points past the env's buffers (never handed over by the renderer)
     * are left invisible rather than unwritten. */
    for (int p = count; p < grid->count; p++) {
        Ci[p] = (coil_color){0.0f, 0.0f, 0.0f};
        Oi[p] = (coil_color){0.0f, 0.0f, 0.0f};
    }
}

static coil_status hair_bind(void *instance, const coil_param_list *params, char *err,
                             size_t errlen)
{
    return coil_hair_model_bind(instance, params, err, errlen);
}

/* For curves dPdv runs along the hair: it is the tangent T. */
static void hair_shade(const void *instance, const coil_shading_grid *grid,
                       const coil_shading_env *env)
{
    coil_hair_model_shade(instance, grid, env, grid->dPdv);
}

const coil_surface_shader_desc coil_hair_shader = {
    .name = "hair",
    .instance_size = sizeof(coil_hair_model),
    .bind = hair_bind,
    .shade = hair_shade,
};
