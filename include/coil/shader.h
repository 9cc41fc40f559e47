/* coil shader API: write a surface or light shader in C and register it.
 *
 * A surface shader is called once per grid (a patch of nu x nv shading points
 * in camera space) with structure-of-arrays inputs and writes Ci and Oi for
 * every point. Lights are reached through the illuminance helpers below, which
 * give each light's unit direction L (from the surface point towards the
 * light) and colour Cl for the whole grid at once, and honour the lights'
 * __nondiffuse / __nonspecular flags.
 *
 * Parameters come from the scene (Surface "name" "Kd" 0.8 ...); a shader's
 * bind() reads them once per instance into its own struct with the
 * coil_param_* helpers, so shade() never looks names up.
 */
#ifndef COIL_SHADER_H
#define COIL_SHADER_H

#include <math.h>

#include "coil.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct { float x, y, z; } coil_vec3;
typedef struct { float r, g, b; } coil_color;

#define COIL_PI 3.14159265358979323846f

/* ---- small maths for shaders (inline: nothing to link) ----------------- */

static inline coil_vec3 coil_vec3_sub(coil_vec3 a, coil_vec3 b)
{
    coil_vec3 r = {a.x - b.x, a.y - b.y, a.z - b.z};
    return r;
}
static inline coil_vec3 coil_vec3_scale(coil_vec3 a, float s)
{
    coil_vec3 r = {a.x * s, a.y * s, a.z * s};
    return r;
}
static inline float coil_vec3_dot(coil_vec3 a, coil_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline float coil_vec3_length(coil_vec3 a) { return sqrtf(coil_vec3_dot(a, a)); }

/* Whether coil_pow multiplies (e a whole number 0 .. 16); the range is
 * tested before (int)e, so no conversion is out of range. */
static inline int coil_pow_by_multiplying(float e)
{
    return e >= 0.0f && e <= 16.0f && (float)(int)e == e;
}

/* x^e for x >= 0: whole exponents up to 16 by multiplication (shaders'
 * usual 2, 5, 10), others (and NaN) by powf. */
static inline float coil_pow(float x, float e)
{
    if (!coil_pow_by_multiplying(e)) return powf(x, e);
    int n = (int)e;
    float r = 1.0f, b = x;
    while (n) {
        if (n & 1) r *= b;
        b *= b;
        n >>= 1;
    }
    return r;
}

/* x[p] = coil_pow(x[p], e) for p < count, e the same for every point: the
 * same multiplications (so the same floats), a pass over the points per
 * bit of e, which lets the compiler vectorise what a loop of coil_pow
 * calls, with its data-dependent inner loop, cannot. */
static inline void coil_pow_array(float *x, int count, float e)
{
    if (!coil_pow_by_multiplying(e)) {
        for (int p = 0; p < count; p++) x[p] = powf(x[p], e);
        return;
    }
    const int n = (int)e;
    for (int p0 = 0; p0 < count; p0 += 64) {
        float r[64], *b = x + p0;
        int m = count - p0 < 64 ? count - p0 : 64;
        for (int i = 0; i < m; i++) r[i] = 1.0f;
        for (int k = n; k; k >>= 1) {
            if (k & 1)
                for (int i = 0; i < m; i++) r[i] *= b[i];
            if (k > 1)
                for (int i = 0; i < m; i++) b[i] *= b[i];
        }
        for (int i = 0; i < m; i++) b[i] = r[i];
    }
}

/* ---- parameters ------------------------------------------------------- */

typedef enum coil_param_type {
    COIL_PARAM_FLOAT, COIL_PARAM_INTEGER, COIL_PARAM_STRING,
    COIL_PARAM_COLOR, COIL_PARAM_POINT, COIL_PARAM_VECTOR, COIL_PARAM_NORMAL,
    COIL_PARAM_MATRIX
} coil_param_type;

typedef enum coil_param_class {
    COIL_CLASS_CONSTANT, COIL_CLASS_UNIFORM, COIL_CLASS_VARYING,
    COIL_CLASS_VERTEX, COIL_CLASS_FACEVARYING
} coil_param_class;

typedef struct coil_param {
    const char *name;           /* without its inline declaration */
    coil_param_type type;
    coil_param_class storage;
    int count;                  /* number of values (floats or strings) */
    const float *floats;        /* numeric values (integers stored as floats) */
    const char *const *strings; /* string values */
} coil_param;

typedef struct coil_param_list {
    const coil_param *items;
    int count;
} coil_param_list;

COIL_API const coil_param *coil_param_find(const coil_param_list *list, const char *name);
COIL_API float coil_param_float(const coil_param_list *list, const char *name, float fallback);
COIL_API coil_color coil_param_color(const coil_param_list *list, const char *name, coil_color fallback);
/* Points, vectors and normals: the raw values as written, in shader space. */
COIL_API coil_vec3 coil_param_vec3(const coil_param_list *list, const char *name, coil_vec3 fallback);
COIL_API const char *coil_param_string(const coil_param_list *list, const char *name, const char *fallback);

/* Checked readers for bind(). Each leaves *value as it is (the shader's
 * default) when `name` is absent, and otherwise fails with COIL_ERROR_INPUT
 * and a message naming the parameter in err when the value has the wrong
 * type or count or is not a finite number. Integers count as floats; a
 * single float is a grey colour. */
COIL_API coil_status coil_shader_read_float(const coil_param_list *params, const char *name, float *value,
                                            char *err, size_t errlen);
/* As coil_shader_read_float, and the value must be > 0: NaN, zero and
 * negative values fail with "NAME must be positive". */
COIL_API coil_status coil_shader_read_positive(const coil_param_list *params, const char *name, float *value,
                                               char *err, size_t errlen);
COIL_API coil_status coil_shader_read_color(const coil_param_list *params, const char *name, coil_color *value,
                                            char *err, size_t errlen);
/* Points as written, in shader space (three floats). */
COIL_API coil_status coil_shader_read_point(const coil_param_list *params, const char *name, coil_vec3 *value,
                                            char *err, size_t errlen);
/* intensity * lightcolor, the colour every standard light starts from. */
COIL_API coil_status coil_shader_read_light_color(const coil_param_list *params, coil_color *value, char *err,
                                                  size_t errlen);

/* A point from shader space to camera space with the transform a light's
 * bind() receives (row vectors, homogeneous divide; NULL is the identity). */
COIL_API coil_vec3 coil_shader_point(const float shader_to_camera[4][4], coil_vec3 p);

/* ---- grids ------------------------------------------------------------ */

/* One grid of shading points, camera space (the camera at the origin looking
 * down +z). Inputs are read-only; the shader writes Ci and Oi. */
typedef struct coil_shading_grid {
    int count;                  /* shading points: nu * nv */
    int nu, nv;
    const coil_vec3 *P;         /* position */
    const coil_vec3 *N;         /* shading normal (not normalised) */
    const coil_vec3 *Ng;        /* geometric normal (not normalised) */
    const coil_vec3 *I;         /* incident ray, eye to P (not normalised) */
    const coil_vec3 *dPdu, *dPdv; /* surface derivatives; for curves dPdv is the tangent */
    const float *u, *v;         /* surface parameters */
    const float *s, *t;         /* texture coordinates */
    const float *du, *dv;       /* parameter step between neighbouring points */
    const coil_color *Cs, *Os;  /* surface colour and opacity */
    coil_color *Ci, *Oi;        /* outputs */
} coil_shading_grid;

/* ---- lights as seen by a surface shader ------------------------------- */

typedef struct coil_shading_env coil_shading_env;

enum {
    COIL_LIGHT_AMBIENT = 1u << 0,      /* no direction: contributes to ambient() only */
    COIL_LIGHT_NONDIFFUSE = 1u << 1,   /* __nondiffuse 1 */
    COIL_LIGHT_NONSPECULAR = 1u << 2   /* __nonspecular 1 */
};

/* Lights that shine on this grid. */
COIL_API int coil_light_count(const coil_shading_env *env);
/* Flags (COIL_LIGHT_*) of light i. */
COIL_API unsigned coil_light_flags(const coil_shading_env *env, int i);
/* Evaluates light i over the grid. *L receives unit directions from each point
 * towards the light (zero for ambient lights), *Cl the light's colour there.
 * The arrays are scratch owned by env, valid until the next call. */
COIL_API unsigned coil_light_eval(const coil_shading_env *env, int i, const coil_shading_grid *grid,
                         const coil_vec3 **L, const coil_color **Cl);

/* Scratch memory for a shader's own temporaries: count values, valid for the
 * current shade() call. slot 0..7 name distinct buffers. */
/* Points each scratch buffer (and each light's L and Cl) holds: a shader
 * must not touch more than min(grid->count, coil_scratch_capacity(env)). */
COIL_API int coil_scratch_capacity(const coil_shading_env *env);
COIL_API coil_vec3 *coil_scratch_vec3(const coil_shading_env *env, int slot);
COIL_API coil_color *coil_scratch_color(const coil_shading_env *env, int slot);
COIL_API float *coil_scratch_float(const coil_shading_env *env, int slot);

/* Arbitrary output variables: a shader's "output varying color NAME", asked
 * for by a Display whose mode is NAME (declared with DisplayChannel). NULL
 * when this render does not want NAME (the shader then skips the work);
 * else count colours to fill, black where the shader writes nothing. A
 * float output fills .r. */
COIL_API coil_color *coil_shader_output_color(const coil_shading_env *env, const char *name);

/* The RenderMan Shading Language built-ins, over a whole grid.
 * Nf: unit normals facing the viewer; V: unit vectors towards the viewer.
 * Results are written to out[count]. */
COIL_API void coil_ambient(const coil_shading_env *env, const coil_shading_grid *grid, coil_color *out);
COIL_API void coil_diffuse(const coil_shading_env *env, const coil_shading_grid *grid,
                  const coil_vec3 *Nf, coil_color *out);
COIL_API void coil_specular(const coil_shading_env *env, const coil_shading_grid *grid,
                   const coil_vec3 *Nf, const coil_vec3 *V, float roughness, coil_color *out);
/* phong(Nf, V, size): sum of Cl * max(0, R . L)^size, R = reflect(-V, Nf),
 * over the lights specular() uses. */
COIL_API void coil_phong(const coil_shading_env *env, const coil_shading_grid *grid, const coil_vec3 *Nf,
                         const coil_vec3 *V, float size, coil_color *out);
/* specularbrdf(L, N, V, roughness): the lobe specular() sums, for one unit
 * L, N, V: max(0, N . normalize(L + V))^(8/roughness). */
COIL_API float coil_specularbrdf(coil_vec3 L, coil_vec3 N, coil_vec3 V, float roughness);
/* faceforward(normalize(N), I) and -normalize(I) for every point. */
COIL_API void coil_shading_normals(const coil_shading_grid *grid, coil_vec3 *Nf, coil_vec3 *V);

/* ---- shader descriptors ----------------------------------------------- */

/* bind() reads the parameters into `instance` (instance_size bytes, zeroed).
 * On bad parameters it writes a message into err and returns COIL_ERROR_INPUT. */
typedef struct coil_surface_shader_desc {
    const char *name;
    size_t instance_size;
    coil_status (*bind)(void *instance, const coil_param_list *params, char *err, size_t errlen);
    void (*shade)(const void *instance, const coil_shading_grid *grid, const coil_shading_env *env);
    /* Optional, NULL-terminated: the names of string parameters that name
     * textures (coil/texture.h). The loader opens each one given when the
     * shader is bound, so a missing or corrupt file is an error at its
     * request's file:line:col rather than during the render. */
    const char *const *texture_params;
    /* Optional: whether this bound instance can make Oi differ from Os (an
     * opacity map). Ray tracing then runs the shader, unlit (no lights: only
     * Oi matters), at the hits of shadow rays to learn how much light the
     * surface lets through, and the ray-traced hider collects every layer of
     * the surface along a ray. NULL: Oi is Os for shadow rays. */
    int (*opacity_varies)(const void *instance);
} coil_surface_shader_desc;

/* A light. bind() also receives the shader-to-camera transform (row-vector
 * convention: p_camera = p_shader * m, m[row][col]) to place from/to, and sets
 * *flags to COIL_LIGHT_AMBIENT for ambient lights (the core adds the
 * __nondiffuse/__nonspecular flags from the parameters itself).
 * illuminate() fills, for count points P (camera space), the UNNORMALISED
 * vector L from each point towards the light and the colour Cl arriving there
 * (zero outside a spotlight's cone). Ambient lights leave L zero. */
typedef struct coil_light_shader_desc {
    const char *name;
    size_t instance_size;
    coil_status (*bind)(void *instance, const coil_param_list *params,
                        const float shader_to_camera[4][4], unsigned *flags,
                        char *err, size_t errlen);
    void (*illuminate)(const void *instance, int count, const coil_vec3 *P,
                       coil_vec3 *L, coil_color *Cl);
} coil_light_shader_desc;

/* Register a shader under desc->name (a later one replaces an earlier one of
 * the same name). desc must outlive the context. */
COIL_API coil_status coil_register_surface_shader(coil_context *ctx, const coil_surface_shader_desc *desc);
COIL_API coil_status coil_register_light_shader(coil_context *ctx, const coil_light_shader_desc *desc);

#ifdef __cplusplus
}
#endif

/* Texture lookups for shaders. */
#include "texture.h"

#endif
