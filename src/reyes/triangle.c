/* A mesh triangle (a, b, c) as a degenerate bilinear patch:
 *   P(u, v) = (1-v) ((1-u) a + u b) + v c,
 * which covers the triangle exactly and lets triangles split and dice like
 * any other patch. A quad face (a, b, c, d) in winding order (two triangles
 * paired by coil_mesh_faces) is the bilinear patch
 *   P(u, v) = (1-u)(1-v) a + u(1-v) b + u v c + (1-u) v d,
 * and a triangle is the quad whose d is its c. Vertex data (N, st, Cs, Os)
 * is interpolated the same way.
 *
 * Dicing goes row by row: a row at v has its two ends on the straight
 * edges a-d and b-c, L = lerp(a, d, v) and R = lerp(b, c, v), once per row
 * and attribute, and each point is one lerp between them, P = lerp(L, R, u)
 * (the same bilinear formula, grouped so that a point costs one blend
 * instead of four corner weights per float). */
#include <math.h>

#include "reyes/patch.h"

/* A face's corner indices a, b, c, d: a triangle's d is its c. */
typedef struct face {
    int a, b, c, d;
    int quad;
} face;

static face face_of(const coil_patch *p)
{
    const coil_mesh *m = p->prim->u.mesh;
    face f;
    if (p->mesh_face && m->faces) {
        const int *q = m->faces + 4 * (size_t)p->element;
        f.a = q[0];
        f.b = q[1];
        f.c = q[2];
        f.quad = q[3] >= 0;
        f.d = f.quad ? q[3] : q[2];
        return f;
    }
    const int *t = m->tris + 3 * (size_t)p->element;
    f.a = t[0];
    f.b = t[1];
    f.c = t[2];
    f.d = t[2];
    f.quad = 0;
    return f;
}

/* (1-t) x + t y: exact at both ends, so edges shared by neighbouring
 * pieces get the same end points. */
static inline float lerpf(float x, float y, float t) { return (1.0f - t) * x + t * y; }

static inline coil_vec3 lerp3(coil_vec3 x, coil_vec3 y, float t)
{
    return v3(lerpf(x.x, y.x, t), lerpf(x.y, y.y, t), lerpf(x.z, y.z, t));
}

static inline coil_color lerpc(coil_color x, coil_color y, float t)
{
    return rgb(lerpf(x.r, y.r, t), lerpf(x.g, y.g, t), lerpf(x.b, y.b, t));
}

/* A row's two ends: on edge a-d (u = 0) and edge b-c (u = 1) at v. */
static inline void row_ends3(const coil_vec3 *x, const face *f, float v, coil_vec3 *l, coil_vec3 *r)
{
    *l = lerp3(x[f->a], x[f->d], v);
    *r = lerp3(x[f->b], x[f->c], v);
}

static inline void row_endsc(const coil_color *x, const face *f, float v, coil_color *l, coil_color *r)
{
    *l = lerpc(x[f->a], x[f->d], v);
    *r = lerpc(x[f->b], x[f->c], v);
}

/* One row of a vec3 attribute at the columns' parameters u[0..n). */
static void fill_row3(coil_vec3 *out, coil_vec3 l, coil_vec3 r, const float *u, int n)
{
    for (int i = 0; i < n; i++) out[i] = lerp3(l, r, u[i]);
}

static void fill_rowc(coil_color *out, coil_color l, coil_color r, const float *u, int n)
{
    for (int i = 0; i < n; i++) out[i] = lerpc(l, r, u[i]);
}

/* One row of a colour: the vertex colours x blended, or the constant c
 * where the mesh has none. */
static void color_row(coil_color *out, const coil_color *x, coil_color c, const face *f, float v, const float *u, int n)
{
    if (!x) {
        for (int i = 0; i < n; i++) out[i] = c;
        return;
    }
    coil_color l, r;
    row_endsc(x, f, v, &l, &r);
    fill_rowc(out, l, r, u, n);
}

/* The corners as the dicer makes its points: row ends at v0 and v1, then
 * the lerp at u0 and u1. */
void coil_triangle_corners(const coil_patch *p, coil_vec3 c[4])
{
    const coil_mesh *m = p->prim->u.mesh;
    face f = face_of(p);
    coil_vec3 l0, r0, l1, r1;
    row_ends3(m->P, &f, p->v0, &l0, &r0);
    row_ends3(m->P, &f, p->v1, &l1, &r1);
    c[0] = lerp3(l0, r0, p->u0);
    c[1] = lerp3(l0, r0, p->u1);
    c[2] = lerp3(l1, r1, p->u0);
    c[3] = lerp3(l1, r1, p->u1);
}

void coil_triangle_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P)
{
    const coil_mesh *m = p->prim->u.mesh;
    face f = face_of(p);
    const int row = nu + 1;
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + (p->v1 - p->v0) * (float)j / (float)nv;
        coil_vec3 l, r;
        row_ends3(m->P, &f, v, &l, &r);
        for (int i = 0; i <= nu; i++) {
            float u = p->u0 + (p->u1 - p->u0) * (float)i / (float)nu;
            P[j * row + i] = lerp3(l, r, u);
        }
    }
}

void coil_triangle_corners_bound(const coil_vec3 c[4], coil_vec3 *lo, coil_vec3 *hi)
{
    *lo = v3_min(v3_min(c[0], c[1]), v3_min(c[2], c[3]));
    *hi = v3_max(v3_max(c[0], c[1]), v3_max(c[2], c[3]));
}

void coil_triangle_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi)
{
    coil_vec3 c[4];
    coil_triangle_corners(p, c);
    coil_triangle_corners_bound(c, lo, hi);
}

void coil_triangle_dice(const coil_patch *p, int nu, int nv, coil_grid *g)
{
    const coil_mesh *m = p->prim->u.mesh;
    const coil_attributes *a = p->prim->attr;
    face f = face_of(p);
    coil_vec3 A = m->P[f.a], B = m->P[f.b], C = m->P[f.c], D = m->P[f.d];
    coil_vec3 face_n = f.quad ? v3_cross(v3_sub(B, A), v3_sub(D, A)) : v3_cross(v3_sub(B, A), v3_sub(C, A));
    if (m->N) {
        /* Keep Ng on the side of the shading normals, whatever the handedness
         * of the transform that placed the mesh. */
        coil_vec3 nsum = v3_add(v3_add(m->N[f.a], m->N[f.b]), m->N[f.c]);
        if (f.quad) nsum = v3_add(nsum, m->N[f.d]);
        if (v3_dot(face_n, nsum) < 0.0f) face_n = v3_neg(face_n);
    }
    const int row = nu + 1;
    const float du = (p->u1 - p->u0) / (float)nu, dv = (p->v1 - p->v0) / (float)nv;
    /* Along a row only u changes, down a column only v:
     *   dP/du = (1-v)(B-A) + v(C-D)   (one value a row),
     *   dP/dv = (1-u)(D-A) + u(C-B)   (one value a column, the same in every row);
     * a triangle's D is C, which gives (1-v)(B-A) and C - lerp(A, B, u). */
    const coil_vec3 BA = v3_sub(B, A), CD = v3_sub(C, D), DA = v3_sub(D, A), CB = v3_sub(C, B);
    /* The first row's u (and dP/dv) serve every row. */
    const float *uc = g->u;
    for (int i = 0; i < row; i++) {
        float u = p->u0 + du * (float)i;
        g->u[i] = u;
        g->dPdv[i] = v3_add(v3_scale(DA, 1.0f - u), v3_scale(CB, u));
    }
    for (int j = 0; j <= nv; j++) {
        const int k0 = j * row;
        const float v = p->v0 + dv * (float)j;
        coil_vec3 l, r;
        row_ends3(m->P, &f, v, &l, &r);
        fill_row3(g->P + k0, l, r, uc, row);
        if (m->N) {
            row_ends3(m->N, &f, v, &l, &r);
            fill_row3(g->N + k0, l, r, uc, row);
        } else {
            for (int i = 0; i < row; i++) g->N[k0 + i] = face_n;
        }
        const coil_vec3 dPdu = v3_add(v3_scale(BA, 1.0f - v), v3_scale(CD, v));
        for (int i = 0; i < row; i++) {
            g->Ng[k0 + i] = face_n;
            g->dPdu[k0 + i] = dPdu;
            g->v[k0 + i] = v;
            g->du[k0 + i] = du;
            g->dv[k0 + i] = dv;
        }
        if (j > 0)
            for (int i = 0; i < row; i++) {
                g->u[k0 + i] = uc[i];
                g->dPdv[k0 + i] = g->dPdv[i];
            }
        if (m->st) {
            const float *st = m->st;
            float sl = lerpf(st[2 * f.a], st[2 * f.d], v), sr = lerpf(st[2 * f.b], st[2 * f.c], v);
            float tl = lerpf(st[2 * f.a + 1], st[2 * f.d + 1], v), tr = lerpf(st[2 * f.b + 1], st[2 * f.c + 1], v);
            for (int i = 0; i < row; i++) {
                g->s[k0 + i] = lerpf(sl, sr, uc[i]);
                g->t[k0 + i] = lerpf(tl, tr, uc[i]);
            }
        } else {
            for (int i = 0; i < row; i++) {
                g->s[k0 + i] = uc[i];
                g->t[k0 + i] = v;
            }
        }
        color_row(g->Cs + k0, m->Cs, a->color, &f, v, uc, row);
        color_row(g->Os + k0, m->Os, a->opacity, &f, v, uc, row);
    }
}
