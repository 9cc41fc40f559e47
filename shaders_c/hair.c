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

/* 1 / |c| for a cross product c of squared length c2, or 0 where it has no
 * direction; a select rather than a branch, so the loops vectorise. */
static inline float cross_inverse(float c2)
{
    float inv = 1.0f / sqrtf(c2 > HAIR_CROSS_EPSILON ? c2 : 1.0f);
    return c2 > HAIR_CROSS_EPSILON ? inv : 0.0f;
}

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

/* The shader works in structure-of-arrays form, so that its loops
 * vectorise: the grid's and the lights' arrays hold xyz structures, which
 * GCC does not vectorise through. A per-grid vector is three arrays of the
 * scratch slot it lives in (x, then y, then z, capacity floats each). */
typedef struct soa3 {
    float *x, *y, *z;
} soa3;

static soa3 soa_view(void *slot, int capacity)
{
    float *f = slot;
    return (soa3){f, f + capacity, f + 2 * (size_t)capacity};
}

/* One light over a block of points: its unit L and Cl, Fdir and a term,
 * copied out of the light's xyz arrays. */
#define HAIR_BLOCK 64

typedef struct light_block {
    float lx[HAIR_BLOCK], ly[HAIR_BLOCK], lz[HAIR_BLOCK];
    float r[HAIR_BLOCK], g[HAIR_BLOCK], b[HAIR_BLOCK];
    float fdir[HAIR_BLOCK], term[HAIR_BLOCK];
} light_block;

/* term[p] = (1 - c^2)^exponent for the cosines c in term: the sine of the
 * angle to T raised to twice the exponent; clamped at 0 because |c| may
 * exceed 1 by rounding. */
static void sine_powers(float *term, int n, float exponent)
{
    for (int p = 0; p < n; p++) {
        float s2 = 1.0f - term[p] * term[p];
        term[p] = s2 > 0.0f ? s2 : 0.0f;
    }
    coil_pow_array(term, n, exponent);
}

/* Fdir = ((1 + kappa)/2) Fr + ((1 - kappa)/2) Ft (Goldman 1997), kappa the
 * cosine between the planes (T, L) and (T, V): (T x L).(unit T x V) / |T x
 * L|, 0 where T x L has no direction. Points p0 .. p0 + n - 1. */
static void light_fdir(const hair_terms *k, const soa3 *T, const soa3 *TxV, int p0, int n, light_block *lb)
{
    const float *restrict tx = T->x + p0, *restrict ty = T->y + p0, *restrict tz = T->z + p0;
    const float *restrict cx = TxV->x + p0, *restrict cy = TxV->y + p0, *restrict cz = TxV->z + p0;
    for (int p = 0; p < n; p++) {
        float ax = ty[p] * lb->lz[p] - tz[p] * lb->ly[p];
        float ay = tz[p] * lb->lx[p] - tx[p] * lb->lz[p];
        float az = tx[p] * lb->ly[p] - ty[p] * lb->lx[p];
        float c2 = ax * ax + ay * ay + az * az;
        float inv = cross_inverse(c2);
        float kappa = (ax * cx[p] + ay * cy[p] + az * cz[p]) * inv;
        kappa = kappa > 1.0f ? 1.0f : kappa;
        kappa = kappa < -1.0f ? -1.0f : kappa;
        lb->fdir[p] = k->fdir_mean + k->fdir_half_gap * kappa;
    }
}

/* acc += Cl * w[p] for the block. */
static void add_weighted(const soa3 *acc, int p0, int n, const light_block *lb, const float *w)
{
    float *restrict r = acc->x + p0, *restrict g = acc->y + p0, *restrict b = acc->z + p0;
    for (int p = 0; p < n; p++) {
        r[p] += lb->r[p] * w[p];
        g[p] += lb->g[p] * w[p];
        b[p] += lb->b[p] * w[p];
    }
}

/* Adds one light's Cl * Fdir * (1 - (T.L)^2)^(Kb/2) to diffuse. */
static void add_light_diffuse(const hair_terms *k, const soa3 *T, int p0, int n, light_block *lb,
                              const soa3 *diffuse)
{
    const float *restrict tx = T->x + p0, *restrict ty = T->y + p0, *restrict tz = T->z + p0;
    if (k->diffuse_exponent == 0.5f) {
        /* Kb = 1, the thesis's default, is plain Kajiya-Kay: sin(T, L). */
        for (int p = 0; p < n; p++) {
            float t_dot_l = tx[p] * lb->lx[p] + ty[p] * lb->ly[p] + tz[p] * lb->lz[p];
            float s2 = 1.0f - t_dot_l * t_dot_l;
            lb->term[p] = lb->fdir[p] * sqrtf(s2 > 0.0f ? s2 : 0.0f);
        }
    } else {
        for (int p = 0; p < n; p++) lb->term[p] = tx[p] * lb->lx[p] + ty[p] * lb->ly[p] + tz[p] * lb->lz[p];
        sine_powers(lb->term, n, k->diffuse_exponent);
        for (int p = 0; p < n; p++) lb->term[p] = lb->fdir[p] * lb->term[p];
    }
    add_weighted(diffuse, p0, n, lb, lb->term);
}

/* Adds one light's Cl * Fdir * (1 - (T.H)^2)^(1/(2 Kn)) to specular. */
static void add_light_specular(const hair_terms *k, const soa3 *T, const soa3 *V, int p0, int n, light_block *lb,
                               const soa3 *specular)
{
    const float *restrict tx = T->x + p0, *restrict ty = T->y + p0, *restrict tz = T->z + p0;
    const float *restrict vx = V->x + p0, *restrict vy = V->y + p0, *restrict vz = V->z + p0;
    float h2[HAIR_BLOCK];
    for (int p = 0; p < n; p++) {
        float hx = lb->lx[p] + vx[p], hy = lb->ly[p] + vy[p], hz = lb->lz[p] + vz[p];
        h2[p] = hx * hx + hy * hy + hz * hz;
        lb->term[p] = (tx[p] * hx + ty[p] * hy + tz[p] * hz) * coil_shader_inverse_sqrt(h2[p]);
    }
    sine_powers(lb->term, n, k->specular_exponent);
    /* L = -V exactly (the light straight behind the hair, seen through
     * it) leaves H undefined: no highlight rather than a full one. */
    for (int p = 0; p < n; p++) lb->term[p] = lb->fdir[p] * (h2[p] > 0.0f ? lb->term[p] : 0.0f);
    add_weighted(specular, p0, n, lb, lb->term);
}

/* v = scale * v / |v| at each of count points, 0 where v is 0. */
static void normalise(const soa3 *v, int count, float scale)
{
    float *restrict x = v->x, *restrict y = v->y, *restrict z = v->z;
    for (int p = 0; p < count; p++) {
        float inv = scale * coil_shader_inverse_sqrt(x[p] * x[p] + y[p] * y[p] + z[p] * z[p]);
        x[p] *= inv;
        y[p] *= inv;
        z[p] *= inv;
    }
}

/* Scratch use: vec3 slots 0 (unit T), 1 (V), 2 (unit T x V); color slots 0
 * (ambient), 1 (diffuse), 2 (specular); each as three arrays. T must not be
 * in vec3 slots 0-2. */
void coil_hair_model_shade(const coil_hair_model *model, const coil_shading_grid *grid,
                           const coil_shading_env *env, const coil_vec3 *T)
{
    int capacity = coil_scratch_capacity(env);
    int count = grid->count < capacity ? grid->count : capacity;
    if (count < 0) count = 0;
    const soa3 unit_T = soa_view(coil_scratch_vec3(env, 0), capacity);
    const soa3 V = soa_view(coil_scratch_vec3(env, 1), capacity);
    const soa3 TxV = soa_view(coil_scratch_vec3(env, 2), capacity);
    const soa3 ambient = soa_view(coil_scratch_color(env, 0), capacity);
    const soa3 diffuse = soa_view(coil_scratch_color(env, 1), capacity);
    const soa3 specular = soa_view(coil_scratch_color(env, 2), capacity);

    /* No tangent (a zero dPdv, or none given) leaves T zero: every light
     * then counts as perpendicular to the hair, with kappa 0. V =
     * -normalize(I), as coil_shading_normals gives it, but only over the
     * points the scratch buffers hold. */
    for (int p = 0; p < count; p++) {
        coil_vec3 t = T ? T[p] : (coil_vec3){0.0f, 0.0f, 0.0f};
        unit_T.x[p] = t.x;
        unit_T.y[p] = t.y;
        unit_T.z[p] = t.z;
        V.x[p] = grid->I[p].x;
        V.y[p] = grid->I[p].y;
        V.z[p] = grid->I[p].z;
    }
    normalise(&unit_T, count, 1.0f);
    normalise(&V, count, -1.0f);
    {
        const float *restrict tx = unit_T.x, *restrict ty = unit_T.y, *restrict tz = unit_T.z;
        const float *restrict vx = V.x, *restrict vy = V.y, *restrict vz = V.z;
        float *restrict cx = TxV.x, *restrict cy = TxV.y, *restrict cz = TxV.z;
        for (int p = 0; p < count; p++) {
            float x = ty[p] * vz[p] - tz[p] * vy[p], y = tz[p] * vx[p] - tx[p] * vz[p];
            float z = tx[p] * vy[p] - ty[p] * vx[p];
            float c2 = x * x + y * y + z * z;
            float inv = cross_inverse(c2);
            cx[p] = x * inv;
            cy[p] = y * inv;
            cz[p] = z * inv;
        }
    }
    const soa3 *sums[3] = {&ambient, &diffuse, &specular};
    for (int k = 0; k < 3; k++)
        for (int p = 0; p < count; p++) sums[k]->x[p] = sums[k]->y[p] = sums[k]->z[p] = 0.0f;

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
                ambient.x[p] += Cl[p].r;
                ambient.y[p] += Cl[p].g;
                ambient.z[p] += Cl[p].b;
            }
            continue;
        }
        for (int p0 = 0; p0 < count; p0 += HAIR_BLOCK) {
            const int n = count - p0 < HAIR_BLOCK ? count - p0 : HAIR_BLOCK;
            light_block lb;
            for (int p = 0; p < n; p++) {
                lb.lx[p] = L[p0 + p].x;
                lb.ly[p] = L[p0 + p].y;
                lb.lz[p] = L[p0 + p].z;
                lb.r[p] = Cl[p0 + p].r;
                lb.g[p] = Cl[p0 + p].g;
                lb.b[p] = Cl[p0 + p].b;
            }
            light_fdir(&k, &unit_T, &TxV, p0, n, &lb);
            if (wants_diffuse) add_light_diffuse(&k, &unit_T, p0, n, &lb, &diffuse);
            if (wants_specular) add_light_specular(&k, &unit_T, &V, p0, n, &lb, &specular);
        }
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
        Ci[p].r = Os[p].r * (Cs[p].r * (Ka * ambient.x[p] + Kd * diffuse.x[p]) + Ks.r * specular.x[p]);
        Ci[p].g = Os[p].g * (Cs[p].g * (Ka * ambient.y[p] + Kd * diffuse.y[p]) + Ks.g * specular.y[p]);
        Ci[p].b = Os[p].b * (Cs[p].b * (Ka * ambient.z[p] + Kd * diffuse.z[p]) + Ks.b * specular.z[p]);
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
