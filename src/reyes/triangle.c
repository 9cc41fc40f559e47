/* A mesh triangle (a, b, c) as a degenerate bilinear patch:
 *   P(u, v) = (1-v) ((1-u) a + u b) + v c,
 * which covers the triangle exactly and lets triangles split and dice like
 * any other patch. Vertex data (N, st, Cs, Os) is interpolated the same way. */
#include <math.h>

#include "reyes/patch.h"

static void corner_weights(float u, float v, float w[3])
{
    w[0] = (1.0f - v) * (1.0f - u);
    w[1] = (1.0f - v) * u;
    w[2] = v;
}

static coil_vec3 mix3(const coil_vec3 *x, const int *idx, const float w[3])
{
    return v3(x[idx[0]].x * w[0] + x[idx[1]].x * w[1] + x[idx[2]].x * w[2],
              x[idx[0]].y * w[0] + x[idx[1]].y * w[1] + x[idx[2]].y * w[2],
              x[idx[0]].z * w[0] + x[idx[1]].z * w[1] + x[idx[2]].z * w[2]);
}

static coil_color mixc(const coil_color *x, const int *idx, const float w[3])
{
    return rgb(x[idx[0]].r * w[0] + x[idx[1]].r * w[1] + x[idx[2]].r * w[2],
               x[idx[0]].g * w[0] + x[idx[1]].g * w[1] + x[idx[2]].g * w[2],
               x[idx[0]].b * w[0] + x[idx[1]].b * w[1] + x[idx[2]].b * w[2]);
}

void coil_triangle_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P)
{
    const coil_mesh *m = p->prim->u.mesh;
    const int *idx = &m->tris[3 * p->element];
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + (p->v1 - p->v0) * (float)j / (float)nv;
        for (int i = 0; i <= nu; i++) {
            float w[3];
            corner_weights(p->u0 + (p->u1 - p->u0) * (float)i / (float)nu, v, w);
            P[j * (nu + 1) + i] = mix3(m->P, idx, w);
        }
    }
}

/* The patch is bilinear, so its four corners bound it exactly. */
void coil_triangle_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi)
{
    coil_vec3 c[4];
    coil_triangle_positions(p, 1, 1, c);
    *lo = v3_min(v3_min(c[0], c[1]), v3_min(c[2], c[3]));
    *hi = v3_max(v3_max(c[0], c[1]), v3_max(c[2], c[3]));
}

void coil_triangle_dice(const coil_patch *p, int nu, int nv, coil_grid *g)
{
    const coil_mesh *m = p->prim->u.mesh;
    const coil_attributes *a = p->prim->attr;
    const int *idx = &m->tris[3 * p->element];
    coil_vec3 A = m->P[idx[0]], B = m->P[idx[1]], C = m->P[idx[2]];
    coil_vec3 face = v3_cross(v3_sub(B, A), v3_sub(C, A));
    if (m->N) {
        /* Keep Ng on the side of the shading normals, whatever the handedness
         * of the transform that placed the mesh. */
        coil_vec3 nsum = v3_add(v3_add(m->N[idx[0]], m->N[idx[1]]), m->N[idx[2]]);
        if (v3_dot(face, nsum) < 0.0f) face = v3_neg(face);
    }
    float du = (p->u1 - p->u0) / (float)nu, dv = (p->v1 - p->v0) / (float)nv;
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + dv * (float)j;
        for (int i = 0; i <= nu; i++) {
            int k = j * (nu + 1) + i;
            float u = p->u0 + du * (float)i;
            float w[3];
            corner_weights(u, v, w);
            g->P[k] = mix3(m->P, idx, w);
            /* dP/du = (1-v)(B-A), dP/dv = C - ((1-u)A + uB) */
            g->dPdu[k] = v3_scale(v3_sub(B, A), 1.0f - v);
            g->dPdv[k] = v3_sub(C, v3_lerp(A, B, u));
            g->Ng[k] = face;
            g->N[k] = m->N ? mix3(m->N, idx, w) : face;
            g->u[k] = u;
            g->v[k] = v;
            if (m->st) {
                g->s[k] = m->st[2 * idx[0]] * w[0] + m->st[2 * idx[1]] * w[1] + m->st[2 * idx[2]] * w[2];
                g->t[k] = m->st[2 * idx[0] + 1] * w[0] + m->st[2 * idx[1] + 1] * w[1] + m->st[2 * idx[2] + 1] * w[2];
            } else {
                g->s[k] = u;
                g->t[k] = v;
            }
            g->du[k] = du;
            g->dv[k] = dv;
            g->Cs[k] = m->Cs ? mixc(m->Cs, idx, w) : a->color;
            g->Os[k] = m->Os ? mixc(m->Os, idx, w) : a->opacity;
        }
    }
}
