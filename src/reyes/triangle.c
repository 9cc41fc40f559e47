/* A mesh triangle (a, b, c) as a degenerate bilinear patch:
 *   P(u, v) = (1-v) ((1-u) a + u b) + v c,
 * which covers the triangle exactly and lets triangles split and dice like
 * any other patch. A quad face (a, b, c, d) in winding order (two triangles
 * paired by coil_mesh_faces) is the bilinear patch
 *   P(u, v) = (1-u)(1-v) a + u(1-v) b + u v c + (1-u) v d.
 * Vertex data (N, st, Cs, Os) is interpolated the same way. */
#include <math.h>

#include "reyes/patch.h"

/* A patch's corners: 3 vertex indices and -1 for a triangle, 4 for a quad. */
static void face_corners(const coil_patch *p, int idx[4])
{
    const coil_mesh *m = p->prim->u.mesh;
    if (p->mesh_face && m->faces) {
        for (int k = 0; k < 4; k++) idx[k] = m->faces[4 * p->element + k];
        return;
    }
    for (int k = 0; k < 3; k++) idx[k] = m->tris[3 * p->element + k];
    idx[3] = -1;
}

/* The corners' weights at (u, v): a triangle's three, or a quad's four. */
static int corner_weights(const int idx[4], float u, float v, float w[4])
{
    if (idx[3] < 0) {
        w[0] = (1.0f - v) * (1.0f - u);
        w[1] = (1.0f - v) * u;
        w[2] = v;
        w[3] = 0.0f;
        return 3;
    }
    w[0] = (1.0f - u) * (1.0f - v);
    w[1] = u * (1.0f - v);
    w[2] = u * v;
    w[3] = (1.0f - u) * v;
    return 4;
}

/* The corners' values of one float of stride-wide vertex data, mixed. */
static float mixf(const float *x, int stride, int offset, const int *idx, int n, const float *w)
{
    float r = x[stride * idx[0] + offset] * w[0] + x[stride * idx[1] + offset] * w[1] +
              x[stride * idx[2] + offset] * w[2];
    if (n == 4) r += x[stride * idx[3] + offset] * w[3];
    return r;
}

/* Points, normals and colours are three floats a vertex. */
_Static_assert(sizeof(coil_vec3) == 3 * sizeof(float) && sizeof(coil_color) == 3 * sizeof(float),
               "vertex data is packed floats");

static coil_vec3 mix3(const coil_vec3 *x, const int *idx, int n, const float *w)
{
    const float *f = &x[0].x;
    return v3(mixf(f, 3, 0, idx, n, w), mixf(f, 3, 1, idx, n, w), mixf(f, 3, 2, idx, n, w));
}

static coil_color mixc(const coil_color *x, const int *idx, int n, const float *w)
{
    const float *f = &x[0].r;
    return rgb(mixf(f, 3, 0, idx, n, w), mixf(f, 3, 1, idx, n, w), mixf(f, 3, 2, idx, n, w));
}

void coil_triangle_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P)
{
    const coil_mesh *m = p->prim->u.mesh;
    int idx[4];
    face_corners(p, idx);
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + (p->v1 - p->v0) * (float)j / (float)nv;
        for (int i = 0; i <= nu; i++) {
            float w[4];
            int n = corner_weights(idx, p->u0 + (p->u1 - p->u0) * (float)i / (float)nu, v, w);
            P[j * (nu + 1) + i] = mix3(m->P, idx, n, w);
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
    int idx[4];
    face_corners(p, idx);
    const int quad = idx[3] >= 0;
    coil_vec3 A = m->P[idx[0]], B = m->P[idx[1]], C = m->P[idx[2]], D = quad ? m->P[idx[3]] : C;
    coil_vec3 face = quad ? v3_cross(v3_sub(B, A), v3_sub(D, A)) : v3_cross(v3_sub(B, A), v3_sub(C, A));
    if (m->N) {
        /* Keep Ng on the side of the shading normals, whatever the handedness
         * of the transform that placed the mesh. */
        coil_vec3 nsum = v3_add(v3_add(m->N[idx[0]], m->N[idx[1]]), m->N[idx[2]]);
        if (quad) nsum = v3_add(nsum, m->N[idx[3]]);
        if (v3_dot(face, nsum) < 0.0f) face = v3_neg(face);
    }
    float du = (p->u1 - p->u0) / (float)nu, dv = (p->v1 - p->v0) / (float)nv;
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + dv * (float)j;
        for (int i = 0; i <= nu; i++) {
            int k = j * (nu + 1) + i;
            float u = p->u0 + du * (float)i;
            float w[4];
            int n = corner_weights(idx, u, v, w);
            g->P[k] = mix3(m->P, idx, n, w);
            if (quad) {
                /* dP/du = (1-v)(B-A) + v(C-D), dP/dv = (1-u)(D-A) + u(C-B) */
                g->dPdu[k] = v3_add(v3_scale(v3_sub(B, A), 1.0f - v), v3_scale(v3_sub(C, D), v));
                g->dPdv[k] = v3_add(v3_scale(v3_sub(D, A), 1.0f - u), v3_scale(v3_sub(C, B), u));
            } else {
                /* dP/du = (1-v)(B-A), dP/dv = C - ((1-u)A + uB) */
                g->dPdu[k] = v3_scale(v3_sub(B, A), 1.0f - v);
                g->dPdv[k] = v3_sub(C, v3_lerp(A, B, u));
            }
            g->Ng[k] = face;
            g->N[k] = m->N ? mix3(m->N, idx, n, w) : face;
            g->u[k] = u;
            g->v[k] = v;
            if (m->st) {
                g->s[k] = mixf(m->st, 2, 0, idx, n, w);
                g->t[k] = mixf(m->st, 2, 1, idx, n, w);
            } else {
                g->s[k] = u;
                g->t[k] = v;
            }
            g->du[k] = du;
            g->dv[k] = dv;
            g->Cs[k] = m->Cs ? mixc(m->Cs, idx, n, w) : a->color;
            g->Os[k] = m->Os ? mixc(m->Os, idx, n, w) : a->opacity;
        }
    }
}
