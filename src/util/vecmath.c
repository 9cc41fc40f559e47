#include "util/vecmath.h"

#include <string.h>

coil_mat4 mat4_identity(void)
{
    coil_mat4 r;
    memset(&r, 0, sizeof r);
    for (int i = 0; i < 4; i++) r.m[i][i] = 1.0f;
    return r;
}

coil_mat4 mat4_mul(coil_mat4 a, coil_mat4 b)
{
    coil_mat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += (double)a.m[i][k] * b.m[k][j];
            r.m[i][j] = (float)s;
        }
    return r;
}

coil_mat4 mat4_translate(float x, float y, float z)
{
    coil_mat4 r = mat4_identity();
    r.m[3][0] = x;
    r.m[3][1] = y;
    r.m[3][2] = z;
    return r;
}

coil_mat4 mat4_scale(float x, float y, float z)
{
    coil_mat4 r = mat4_identity();
    r.m[0][0] = x;
    r.m[1][1] = y;
    r.m[2][2] = z;
    return r;
}

/* Rotation about an arbitrary axis, in the RenderMan sense (row vectors). */
coil_mat4 mat4_rotate(float degrees, float ax, float ay, float az)
{
    coil_mat4 r = mat4_identity();
    double len = sqrt((double)ax * ax + (double)ay * ay + (double)az * az);
    if (len == 0.0) return r;
    double x = ax / len, y = ay / len, z = az / len;
    double a = degrees * (3.14159265358979323846 / 180.0);
    double c = cos(a), s = sin(a), t = 1.0 - c;
    r.m[0][0] = (float)(t * x * x + c);
    r.m[0][1] = (float)(t * x * y + s * z);
    r.m[0][2] = (float)(t * x * z - s * y);
    r.m[1][0] = (float)(t * x * y - s * z);
    r.m[1][1] = (float)(t * y * y + c);
    r.m[1][2] = (float)(t * y * z + s * x);
    r.m[2][0] = (float)(t * x * z + s * y);
    r.m[2][1] = (float)(t * y * z - s * x);
    r.m[2][2] = (float)(t * z * z + c);
    return r;
}

coil_mat4 mat4_from_floats(const float v[16])
{
    coil_mat4 r;
    for (int i = 0; i < 16; i++) r.m[i / 4][i % 4] = v[i];
    return r;
}

coil_mat4 mat4_transpose(coil_mat4 m)
{
    coil_mat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) r.m[i][j] = m.m[j][i];
    return r;
}

/* Gauss-Jordan elimination with partial pivoting, in double precision. */
int mat4_invert(coil_mat4 m, coil_mat4 *out)
{
    double a[4][8];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            a[i][j] = m.m[i][j];
            a[i][j + 4] = (i == j) ? 1.0 : 0.0;
        }
    for (int col = 0; col < 4; col++) {
        int pivot = col;
        for (int r = col + 1; r < 4; r++)
            if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
        if (fabs(a[pivot][col]) < 1e-30) {
            *out = mat4_identity();
            return 0;
        }
        if (pivot != col)
            for (int j = 0; j < 8; j++) {
                double t = a[col][j];
                a[col][j] = a[pivot][j];
                a[pivot][j] = t;
            }
        double inv = 1.0 / a[col][col];
        for (int j = 0; j < 8; j++) a[col][j] *= inv;
        for (int r = 0; r < 4; r++) {
            if (r == col) continue;
            double f = a[r][col];
            if (f == 0.0) continue;
            for (int j = 0; j < 8; j++) a[r][j] -= f * a[col][j];
        }
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) out->m[i][j] = (float)a[i][j + 4];
    return 1;
}

coil_vec3 mat4_point(const coil_mat4 *m, coil_vec3 p)
{
    float x = p.x * m->m[0][0] + p.y * m->m[1][0] + p.z * m->m[2][0] + m->m[3][0];
    float y = p.x * m->m[0][1] + p.y * m->m[1][1] + p.z * m->m[2][1] + m->m[3][1];
    float z = p.x * m->m[0][2] + p.y * m->m[1][2] + p.z * m->m[2][2] + m->m[3][2];
    float w = p.x * m->m[0][3] + p.y * m->m[1][3] + p.z * m->m[2][3] + m->m[3][3];
    if (w != 1.0f && w != 0.0f) {
        float iw = 1.0f / w;
        x *= iw;
        y *= iw;
        z *= iw;
    }
    return v3(x, y, z);
}

coil_vec3 mat4_vector(const coil_mat4 *m, coil_vec3 v)
{
    return v3(v.x * m->m[0][0] + v.y * m->m[1][0] + v.z * m->m[2][0],
              v.x * m->m[0][1] + v.y * m->m[1][1] + v.z * m->m[2][1],
              v.x * m->m[0][2] + v.y * m->m[1][2] + v.z * m->m[2][2]);
}

/* n' = n * (M^-1)^T, i.e. component j = sum_k inverse[j][k] * n_k. */
coil_vec3 mat4_normal(const coil_mat4 *inverse, coil_vec3 n)
{
    const float (*a)[4] = inverse->m;
    return v3(a[0][0] * n.x + a[0][1] * n.y + a[0][2] * n.z,
              a[1][0] * n.x + a[1][1] * n.y + a[1][2] * n.z,
              a[2][0] * n.x + a[2][1] * n.y + a[2][2] * n.z);
}
