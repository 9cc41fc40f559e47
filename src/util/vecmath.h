/* Small vector and matrix helpers shared by every stage.
 *
 * Matrices follow the RenderMan convention: points are row vectors and are
 * transformed as p' = p * M, so M[3][0..2] holds the translation and
 * ConcatTransform(T) makes CTM' = T * CTM. */
#ifndef COIL_UTIL_VECMATH_H
#define COIL_UTIL_VECMATH_H

#include <math.h>
#include "coil/shader.h" /* coil_vec3, coil_color, COIL_PI, coil_pow */

typedef struct { float m[4][4]; } coil_mat4;

static inline coil_vec3 v3(float x, float y, float z) { coil_vec3 r = {x, y, z}; return r; }
static inline coil_vec3 v3_add(coil_vec3 a, coil_vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline coil_vec3 v3_sub(coil_vec3 a, coil_vec3 b) { return coil_vec3_sub(a, b); }
static inline coil_vec3 v3_scale(coil_vec3 a, float s) { return coil_vec3_scale(a, s); }
static inline coil_vec3 v3_neg(coil_vec3 a) { return v3(-a.x, -a.y, -a.z); }
static inline float v3_dot(coil_vec3 a, coil_vec3 b) { return coil_vec3_dot(a, b); }
static inline coil_vec3 v3_cross(coil_vec3 a, coil_vec3 b) {
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float v3_length(coil_vec3 a) { return coil_vec3_length(a); }
static inline coil_vec3 v3_normalize(coil_vec3 a) {
    float l = v3_length(a);
    return l > 0.0f ? v3_scale(a, 1.0f / l) : a;
}
static inline coil_vec3 v3_lerp(coil_vec3 a, coil_vec3 b, float t) {
    return v3(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t);
}
static inline coil_vec3 v3_min(coil_vec3 a, coil_vec3 b) {
    return v3(a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z);
}
static inline coil_vec3 v3_max(coil_vec3 a, coil_vec3 b) {
    return v3(a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z);
}

static inline coil_color rgb(float r, float g, float b) { coil_color c = {r, g, b}; return c; }
static inline coil_color rgb_add(coil_color a, coil_color b) { return rgb(a.r + b.r, a.g + b.g, a.b + b.b); }
static inline coil_color rgb_mul(coil_color a, coil_color b) { return rgb(a.r * b.r, a.g * b.g, a.b * b.b); }
static inline coil_color rgb_scale(coil_color a, float s) { return rgb(a.r * s, a.g * s, a.b * s); }

/* min and max without libm's NaN rules, so hot loops inline them. */
static inline float coil_minf(float a, float b) { return a < b ? a : b; }
static inline float coil_maxf(float a, float b) { return a > b ? a : b; }

coil_mat4 mat4_identity(void);
coil_mat4 mat4_mul(coil_mat4 a, coil_mat4 b);          /* a then b: p * a * b */
coil_mat4 mat4_translate(float x, float y, float z);
coil_mat4 mat4_scale(float x, float y, float z);
coil_mat4 mat4_rotate(float degrees, float ax, float ay, float az);
coil_mat4 mat4_from_floats(const float v[16]);         /* RIB order: row by row */
/* Returns 0 if the matrix is singular (then *out is the identity). */
int mat4_invert(coil_mat4 m, coil_mat4 *out);
coil_mat4 mat4_transpose(coil_mat4 m);

coil_vec3 mat4_point(const coil_mat4 *m, coil_vec3 p);   /* with the homogeneous divide */
coil_vec3 mat4_vector(const coil_mat4 *m, coil_vec3 v);  /* no translation */
/* Normals transform by the inverse transpose: pass the INVERSE of the point matrix. */
coil_vec3 mat4_normal(const coil_mat4 *inverse, coil_vec3 n);

#endif
