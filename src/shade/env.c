/* The shading environment: per-thread buffers, and the lights of the grid
 * being shaded as a surface shader sees them (RI Spec 3.2, section 15.3
 * "illuminance"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "shade/shading.h"
#include "shadow/shadow.h"
#include "raytrace/raytrace.h"
#include "texture/texture.h"
#include "util/random.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* Grids hold a few hundred points; anything near this is a caller's bug. */
#define MAX_ENV_CAPACITY (1 << 24)

void coil_shading_env_free(coil_shading_env *env)
{
    if (!env) return;
    free(env->L);
    free(env->Cl);
    free(env->output);
    for (int s = 0; s < COIL_SCRATCH_SLOTS; s++) {
        free(env->vec_scratch[s]);
        free(env->color_scratch[s]);
        free(env->float_scratch[s]);
    }
    memset(env, 0, sizeof *env);
}

int coil_shading_env_init(coil_shading_env *env, const coil_scene *scene, int capacity)
{
    if (!env) return 0;
    memset(env, 0, sizeof *env);
    if (capacity <= 0 || capacity > MAX_ENV_CAPACITY) return 0;
    size_t n = (size_t)capacity;
    env->scene = scene;
    env->capacity = capacity;
    env->L = coil_alloc(n, sizeof *env->L);
    env->Cl = coil_alloc(n, sizeof *env->Cl);
    env->output = coil_alloc(n, sizeof *env->output);
    int ok = env->L && env->Cl && env->output;
    for (int s = 0; s < COIL_SCRATCH_SLOTS && ok; s++) {
        env->vec_scratch[s] = coil_alloc(n, sizeof(coil_vec3));
        env->color_scratch[s] = coil_alloc(n, sizeof(coil_color));
        env->float_scratch[s] = coil_alloc(n, sizeof(float));
        ok = env->vec_scratch[s] && env->color_scratch[s] && env->float_scratch[s];
    }
    if (!ok) {
        coil_shading_env_free(env);
        return 0;
    }
    return 1;
}

int coil_light_count(const coil_shading_env *env)
{
    if (!env || env->unlit || !env->attr || !env->attr->lights || env->attr->nlights < 0) return 0;
    return env->attr->nlights;
}

/* The scene light behind the grid's light i, or NULL if i or its index is
 * out of range or the light has no shader. */
static const coil_light *grid_light(const coil_shading_env *env, int i)
{
    if (i < 0 || i >= coil_light_count(env) || !env->scene) return NULL;
    int index = env->attr->lights[i];
    if (index < 0 || index >= env->scene->nlights) return NULL;
    const coil_light *light = &env->scene->lights[index];
    if (!light->desc || !light->desc->illuminate) return NULL;
    return light;
}

unsigned coil_light_flags(const coil_shading_env *env, int i)
{
    const coil_light *light = grid_light(env, i);
    return light ? light->flags : 0u;
}

/* 1/sqrt(len2), or 0 when len2 is not positive. The division is done on a
 * safe value and the result selected, so loops stay free of branches (a
 * guarded division might trap, which stops GCC from vectorising). */
static inline float inverse_length(float len2)
{
    float inv = 1.0f / sqrtf(len2 > 0.0f ? len2 : 1.0f);
    return len2 > 0.0f ? inv : 0.0f;
}

/* Makes every L a unit vector; zero vectors (a point at the light) stay
 * zero. A block at a time through local arrays, so the square roots and
 * divisions vectorise (GCC does not vectorise through xyz structures). */
static void normalize_directions(coil_vec3 *L, int count)
{
    enum { BLOCK = 64 };
    for (int p0 = 0; p0 < count; p0 += BLOCK) {
        const int m = count - p0 < BLOCK ? count - p0 : BLOCK;
        float x[BLOCK], y[BLOCK], z[BLOCK], inv[BLOCK];
        for (int i = 0; i < m; i++) {
            x[i] = L[p0 + i].x;
            y[i] = L[p0 + i].y;
            z[i] = L[p0 + i].z;
        }
        for (int i = 0; i < m; i++) inv[i] = inverse_length(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
        for (int i = 0; i < m; i++) L[p0 + i] = v3(x[i] * inv[i], y[i] * inv[i], z[i] * inv[i]);
    }
}

/* Scales Cl by the fraction of the light that reaches each point. The PCF
 * key comes from the point's position, so a point's shadow does not depend
 * on which grid or bucket it was shaded in. Points the light reaches at all
 * are gathered in runs and looked up together. */
#define SHADOW_RUN 64

static void apply_shadows(const coil_light_shadows *sh, const coil_shading_grid *grid, int count,
                          const coil_vec3 *L, coil_color *Cl)
{
    if (!sh->active) return;
    const coil_vec3 *P = grid->P, *Ng = grid->Ng ? grid->Ng : grid->N;
    for (int k0 = 0; k0 < count; k0 += SHADOW_RUN) {
        int end = count - k0 < SHADOW_RUN ? count : k0 + SHADOW_RUN, n = 0;
        int index[SHADOW_RUN];
        coil_vec3 p[SHADOW_RUN];
        float cos_theta[SHADOW_RUN], vis[SHADOW_RUN];
        uint64_t key[SHADOW_RUN];
        for (int k = k0; k < end; k++) {
            if (Cl[k].r == 0.0f && Cl[k].g == 0.0f && Cl[k].b == 0.0f) continue;
            uint32_t bits[3];
            memcpy(bits, &P[k], sizeof bits);
            key[n] = coil_mix64(((uint64_t)bits[0] << 32) ^ bits[1] ^ ((uint64_t)bits[2] << 16));
            cos_theta[n] = 1.0f;
            if (Ng) {
                float len = v3_length(Ng[k]);
                if (len > 0.0f) cos_theta[n] = v3_dot(Ng[k], L[k]) / len;
            }
            p[n] = P[k];
            index[n++] = k;
        }
        coil_shadow_visibility_n(sh, n, p, cos_theta, key, vis);
        for (int j = 0; j < n; j++) Cl[index[j]] = rgb_scale(Cl[index[j]], vis[j]);
    }
}

unsigned coil_light_eval(const coil_shading_env *env, int i, const coil_shading_grid *grid,
                         const coil_vec3 **L, const coil_color **Cl)
{
    if (L) *L = env ? env->L : NULL;
    if (Cl) *Cl = env ? env->Cl : NULL;
    if (!env || !env->L || !grid) return 0u;
    /* The renderer never hands over a grid larger than the env; if it did,
     * only the first `capacity` points are lit rather than overrunning. */
    int count = grid->count < env->capacity ? grid->count : env->capacity;
    if (count < 0) count = 0;
    memset(env->L, 0, (size_t)count * sizeof *env->L);
    memset(env->Cl, 0, (size_t)count * sizeof *env->Cl);
    const coil_light *light = grid_light(env, i);
    if (!light || count == 0 || !grid->P) return light ? light->flags : 0u;
    light->desc->illuminate(light->data, count, grid->P, env->L, env->Cl);
    if (light->flags & COIL_LIGHT_AMBIENT) {
        memset(env->L, 0, (size_t)count * sizeof *env->L);
    } else {
        normalize_directions(env->L, count);
        int by_rays = light->shadow.source == COIL_SHADOW_RAYTRACE ||
                      (env->raytrace_all_shadows && light->shadow.source != COIL_SHADOW_NONE);
        if (by_rays && env->raytrace)
            coil_rt_light_shadows(env->raytrace, env->rt_opacity, light, grid, count, env->L, env->Cl, !env->attr->hair,
                                  env->shadow_quads);
        else if (env->shadows)
            apply_shadows(&env->shadows[env->attr->lights[i]], grid, count, env->L, env->Cl);
    }
    return light->flags;
}

int coil_scratch_capacity(const coil_shading_env *env) { return env->capacity; }

coil_vec3 *coil_scratch_vec3(const coil_shading_env *env, int slot)
{
    if (!env || slot < 0 || slot >= COIL_SCRATCH_SLOTS) return NULL;
    return env->vec_scratch[slot];
}

coil_color *coil_scratch_color(const coil_shading_env *env, int slot)
{
    if (!env || slot < 0 || slot >= COIL_SCRATCH_SLOTS) return NULL;
    return env->color_scratch[slot];
}

coil_color *coil_shader_output_color(const coil_shading_env *env, const char *name)
{
    if (!env || !env->output_name || !name || strcmp(env->output_name, name) != 0) return NULL;
    return env->output;
}

float *coil_scratch_float(const coil_shading_env *env, int slot)
{
    if (!env || slot < 0 || slot >= COIL_SCRATCH_SLOTS) return NULL;
    return env->float_scratch[slot];
}

const coil_texture *coil_texture_find(const coil_shading_env *env, const char *name)
{
    return env ? coil_texture_cache_render_get(env->textures, name) : NULL;
}
