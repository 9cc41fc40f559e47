/* The scene builder (RenderMan Interface 3.2, section 5): meshes, curves and
 * spheres given in object space leave here in camera space, with the current
 * attribute snapshot, as coil_scene primitives ready for the renderer. */
#include "state/state.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "util/mem.h"

static coil_status add_prim(coil_state *s, coil_prim_kind kind, const void *data)
{
    const coil_attributes *attr;
    coil_status st = coil_state_attributes(s, &attr);
    if (st != COIL_OK) return st;
    coil_primitive *prim = coil_scene_add_primitive(s->scene);
    if (!prim) return coil_fail_nomem(s->ctx, NULL);
    prim->kind = kind;
    prim->attr = attr;
    if (kind == COIL_PRIM_SPHERE) prim->u.sphere = data;
    else if (kind == COIL_PRIM_MESH) prim->u.mesh = data;
    else if (kind == COIL_PRIM_QUADRIC) prim->u.quadric = data;
    else if (kind == COIL_PRIM_PATCHES) prim->u.patches = data;
    else if (kind == COIL_PRIM_POINTS) prim->u.points = data;
    else prim->u.curves = data;
    return COIL_OK;
}

coil_status coil_state_add_primitive(coil_state *s, coil_prim_kind kind, const void *data)
{
    return add_prim(s, kind, data);
}

/* ---- meshes ------------------------------------------------------------ */

static int var_index(coil_param_class storage, int point, int face, int corner)
{
    switch (storage) {
    case COIL_CLASS_CONSTANT: return 0;
    case COIL_CLASS_UNIFORM: return face;
    case COIL_CLASS_FACEVARYING: return corner;
    default: return point;
    }
}

static int needs_split(const coil_prim_var *v, int nfaces)
{
    return v->data && (v->storage == COIL_CLASS_FACEVARYING || (v->storage == COIL_CLASS_UNIFORM && nfaces > 1));
}

typedef struct mesh_fill {
    const coil_mesh_input *in;
    coil_mat4 m, inv;
    coil_vec3 *P, *N;
    float *st;
    coil_color *Cs, *Os;
} mesh_fill;

static void fill_vertex(const mesh_fill *mf, int out, int point, int face, int corner)
{
    const coil_mesh_input *in = mf->in;
    const float *pp = in->P + (size_t)point * 3;
    mf->P[out] = mat4_point(&mf->m, v3(pp[0], pp[1], pp[2]));
    if (mf->N) {
        const float *n = in->N.data + (size_t)var_index(in->N.storage, point, face, corner) * 3;
        mf->N[out] = mat4_normal(&mf->inv, v3(n[0], n[1], n[2]));
    }
    if (mf->Cs) {
        const float *c = in->Cs.data + (size_t)var_index(in->Cs.storage, point, face, corner) * 3;
        mf->Cs[out] = rgb(c[0], c[1], c[2]);
    }
    if (mf->Os) {
        const float *c = in->Os.data + (size_t)var_index(in->Os.storage, point, face, corner) * 3;
        mf->Os[out] = rgb(c[0], c[1], c[2]);
    }
    if (mf->st) {
        float sv = 0.0f, tv = 0.0f;
        if (in->st.data) {
            const float *q = in->st.data + (size_t)var_index(in->st.storage, point, face, corner) * 2;
            sv = q[0];
            tv = q[1];
        }
        if (in->s.data) sv = in->s.data[var_index(in->s.storage, point, face, corner)];
        if (in->t.data) tv = in->t.data[var_index(in->t.storage, point, face, corner)];
        mf->st[(size_t)out * 2] = sv;
        mf->st[(size_t)out * 2 + 1] = tv;
    }
}

coil_status coil_state_add_mesh(coil_state *s, const coil_mesh_input *in, const char *request)
{
    const coil_prim_var *vars[] = {&in->N, &in->Cs, &in->Os, &in->st, &in->s, &in->t};
    int split = 0;
    for (int i = 0; i < 6; i++) split |= needs_split(vars[i], in->nfaces);
    int64_t ntris = 0;
    for (int f = 0; f < in->nfaces; f++) ntris += in->face_nverts ? in->face_nverts[f] - 2 : 1;
    int64_t nv = split ? in->ncorners : in->npoints;
    if (ntris <= 0 || nv <= 0) return COIL_OK;
    if (ntris > INT_MAX / 3 || nv > INT_MAX)
        return coil_fail(s->ctx, COIL_ERROR_LIMIT, "%lld triangles is more than coil can hold", (long long)ntris);
    int has_st = in->st.data || in->s.data || in->t.data;
    double per_vertex = 12.0 + (in->N.data ? 12.0 : 0.0) + (has_st ? 8.0 : 0.0) + (in->Cs.data ? 12.0 : 0.0) +
                        (in->Os.data ? 12.0 : 0.0);
    coil_status st = coil_check_memory(s->ctx, (double)nv * per_vertex + (double)ntris * 28.0, request);
    if (st != COIL_OK) return st;

    mesh_fill mf;
    memset(&mf, 0, sizeof mf);
    mf.in = in;
    mf.m = coil_state_object_to_camera(s);
    if (!mat4_invert(mf.m, &mf.inv)) return coil_fail(s->ctx, COIL_ERROR_INPUT, "the current transform is singular");
    coil_arena *a = &s->scene->arena;
    coil_mesh *mesh = coil_arena_alloc(a, 1, sizeof *mesh);
    mf.P = coil_arena_alloc(a, (size_t)nv, sizeof *mf.P);
    mf.N = in->N.data ? coil_arena_alloc(a, (size_t)nv, sizeof *mf.N) : NULL;
    mf.st = has_st ? coil_arena_alloc(a, (size_t)nv * 2, sizeof *mf.st) : NULL;
    mf.Cs = in->Cs.data ? coil_arena_alloc(a, (size_t)nv, sizeof *mf.Cs) : NULL;
    mf.Os = in->Os.data ? coil_arena_alloc(a, (size_t)nv, sizeof *mf.Os) : NULL;
    int *tris = coil_arena_alloc(a, (size_t)ntris * 3, sizeof *tris);
    if (!mesh || !mf.P || !tris || (in->N.data && !mf.N) || (has_st && !mf.st) || (in->Cs.data && !mf.Cs) ||
        (in->Os.data && !mf.Os))
        return coil_fail_nomem(s->ctx, NULL);

    if (split) {
        /* Every face corner gets its own vertex, so per-face and per-corner
         * values need no special case downstream. */
        int corner = 0;
        for (int f = 0; f < in->nfaces; f++) {
            int k = in->face_nverts ? in->face_nverts[f] : 3;
            for (int c = 0; c < k; c++, corner++) fill_vertex(&mf, corner, in->verts[corner], f, corner);
        }
    } else {
        for (int v = 0; v < in->npoints; v++) fill_vertex(&mf, v, v, 0, 0);
    }
    /* Fan triangulation (RI polygons are planar and convex). */
    int corner = 0, t = 0;
    for (int f = 0; f < in->nfaces; f++) {
        int k = in->face_nverts ? in->face_nverts[f] : 3;
        for (int c = 1; c + 1 < k; c++, t++) {
            int a0 = corner, a1 = corner + c, a2 = corner + c + 1;
            tris[t * 3 + 0] = split ? a0 : in->verts[a0];
            tris[t * 3 + 1] = split ? a1 : in->verts[a1];
            tris[t * 3 + 2] = split ? a2 : in->verts[a2];
        }
        corner += k;
    }
    mesh->nverts = (int)nv;
    mesh->ntris = (int)ntris;
    mesh->P = mf.P;
    mesh->N = mf.N;
    mesh->st = mf.st;
    mesh->Cs = mf.Cs;
    mesh->Os = mf.Os;
    mesh->tris = tris;
    if (!coil_mesh_faces(a, mesh)) return coil_fail_nomem(s->ctx, NULL);
    return add_prim(s, COIL_PRIM_MESH, mesh);
}

/* ---- curves ------------------------------------------------------------ */

int coil_curve_segments(int nverts, int cubic, int periodic, int vstep)
{
    if (!cubic) {
        if (nverts < 2) return -1;
        return periodic ? nverts : nverts - 1;
    }
    if (vstep < 1 || nverts < 4) return -1;
    if (periodic) return nverts % vstep == 0 ? nverts / vstep : -1;
    return (nverts - 4) % vstep == 0 ? (nverts - 4) / vstep + 1 : -1;
}

int coil_curve_varying(int nverts, int cubic, int periodic, int vstep)
{
    int segs = coil_curve_segments(nverts, cubic, periodic, vstep);
    if (segs < 0) return -1;
    if (!cubic) return nverts;
    return periodic ? segs : segs + 1;
}

/* RI 3.2 section 4.2.14 (RiBezierBasis, ...): p(t) = [t^3 t^2 t 1] M G. */
static const float basis_matrices[5][4][4] = {
    {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}},
    {{-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6}, {3.f / 6, -6.f / 6, 3.f / 6, 0}, {-3.f / 6, 0, 3.f / 6, 0},
     {1.f / 6, 4.f / 6, 1.f / 6, 0}},
    {{-0.5f, 1.5f, -1.5f, 0.5f}, {1, -2.5f, 2, -0.5f}, {-0.5f, 0, 0.5f, 0}, {0, 1, 0, 0}},
    {{2, 1, -2, 1}, {-3, -2, 3, -1}, {0, 1, 0, 0}, {1, 0, 0, 0}},
    {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}},
};

static void basis_weights(coil_curve_basis basis, float t, float w[4])
{
    const float tp[4] = {t * t * t, t * t, t, 1.0f};
    for (int j = 0; j < 4; j++) {
        w[j] = 0.0f;
        for (int r = 0; r < 4; r++) w[j] += tp[r] * basis_matrices[basis][r][j];
    }
}

/* Expands a primitive variable of k floats per value to one value per
 * varying position of the curves. Vertex values of cubic curves are
 * evaluated at the segment ends, where the varying values sit (RI 3.2, 5.6). */
static void curves_to_varying(const coil_curves_input *in, const int *first_vertex, const int *first_varying,
                              const coil_prim_var *var, int k, float *out)
{
    for (int i = 0; i < in->ncurves; i++) {
        int nv = in->nverts[i];
        int nvary = coil_curve_varying(nv, in->cubic, in->periodic, in->vstep);
        int segs = coil_curve_segments(nv, in->cubic, in->periodic, in->vstep);
        for (int j = 0; j < nvary; j++) {
            float *o = out + (size_t)(first_varying[i] + j) * (size_t)k;
            const float *src = NULL;
            switch (var->storage) {
            case COIL_CLASS_CONSTANT: src = var->data; break;
            case COIL_CLASS_UNIFORM: src = var->data + (size_t)i * (size_t)k; break;
            case COIL_CLASS_VARYING:
            case COIL_CLASS_FACEVARYING: src = var->data + (size_t)(first_varying[i] + j) * (size_t)k; break;
            case COIL_CLASS_VERTEX:
                if (!in->cubic) {
                    src = var->data + (size_t)(first_vertex[i] + j) * (size_t)k;
                    break;
                }
                {
                    int seg = j < segs ? j : segs - 1;
                    float w[4];
                    basis_weights(in->basis, j < segs ? 0.0f : 1.0f, w);
                    for (int c = 0; c < k; c++) o[c] = 0.0f;
                    for (int q = 0; q < 4; q++) {
                        int idx = seg * in->vstep + q;
                        if (idx >= nv) idx -= nv; /* periodic wrap */
                        const float *cv = var->data + (size_t)(first_vertex[i] + idx) * (size_t)k;
                        for (int c = 0; c < k; c++) o[c] += w[q] * cv[c];
                    }
                }
                break;
            }
            if (src)
                for (int c = 0; c < k; c++) o[c] = src[c];
        }
    }
}

/* The average scale of a transform: the cube root of the volume change. */
float coil_state_average_scale(const coil_mat4 *m)
{
    const float (*a)[4] = m->m;
    double det = (double)a[0][0] * ((double)a[1][1] * a[2][2] - (double)a[1][2] * a[2][1]) -
                 (double)a[0][1] * ((double)a[1][0] * a[2][2] - (double)a[1][2] * a[2][0]) +
                 (double)a[0][2] * ((double)a[1][0] * a[2][1] - (double)a[1][1] * a[2][0]);
    return (float)cbrt(fabs(det));
}

coil_status coil_state_add_curves(coil_state *s, const coil_curves_input *in, const char *request)
{
    if (in->ncurves <= 0) return COIL_OK;
    int64_t total_verts = 0, total_varying = 0;
    for (int i = 0; i < in->ncurves; i++) {
        int nvary = coil_curve_varying(in->nverts[i], in->cubic, in->periodic, in->vstep);
        if (nvary < 0)
            return coil_fail(s->ctx, COIL_ERROR_INPUT, "curve %d has %d vertices, not valid for %s curves", i,
                             in->nverts[i], in->cubic ? "these cubic" : "linear");
        total_verts += in->nverts[i];
        total_varying += nvary;
    }
    if (total_verts > INT_MAX || total_varying > INT_MAX)
        return coil_fail(s->ctx, COIL_ERROR_LIMIT, "%lld curve vertices is more than coil can hold",
                         (long long)total_verts);
    double bytes = (double)in->ncurves * 12.0 + (double)total_verts * 12.0 +
                   (double)total_varying * ((in->width.data ? 4.0 : 0.0) + (in->Cs.data ? 12.0 : 0.0) +
                                            (in->Os.data ? 12.0 : 0.0) + (in->N.data ? 12.0 : 0.0));
    coil_status st = coil_check_memory(s->ctx, bytes, request);
    if (st != COIL_OK) return st;

    coil_mat4 m = coil_state_object_to_camera(s), inv;
    if (!mat4_invert(m, &inv)) return coil_fail(s->ctx, COIL_ERROR_INPUT, "the current transform is singular");
    float scale = coil_state_average_scale(&m);
    coil_arena *a = &s->scene->arena;
    coil_curves *c = coil_arena_alloc(a, 1, sizeof *c);
    int *nverts = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *nverts);
    int *first_vertex = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *first_vertex);
    int *first_varying = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *first_varying);
    coil_vec3 *P = coil_arena_alloc(a, (size_t)total_verts, sizeof *P);
    if (!c || !nverts || !first_vertex || !first_varying || !P) return coil_fail_nomem(s->ctx, NULL);
    int fv = 0, fy = 0;
    for (int i = 0; i < in->ncurves; i++) {
        nverts[i] = in->nverts[i];
        first_vertex[i] = fv;
        first_varying[i] = fy;
        fv += in->nverts[i];
        fy += coil_curve_varying(in->nverts[i], in->cubic, in->periodic, in->vstep);
    }
    for (int64_t v = 0; v < total_verts; v++) {
        const float *q = in->P + v * 3;
        P[v] = mat4_point(&m, v3(q[0], q[1], q[2]));
    }
    c->ncurves = in->ncurves;
    c->cubic = in->cubic;
    c->periodic = in->periodic;
    c->basis = in->basis;
    c->vstep = in->vstep;
    c->nverts = nverts;
    c->first_vertex = first_vertex;
    c->first_varying = first_varying;
    c->total_verts = (int)total_verts;
    c->total_varying = (int)total_varying;
    c->P = P;
    c->constant_width = in->constant_width * scale;
    if (in->width.data && in->width.storage == COIL_CLASS_CONSTANT) {
        c->constant_width = in->width.data[0] * scale;
    } else if (in->width.data) {
        float *w = coil_arena_alloc(a, (size_t)total_varying, sizeof *w);
        if (!w) return coil_fail_nomem(s->ctx, NULL);
        curves_to_varying(in, first_vertex, first_varying, &in->width, 1, w);
        for (int64_t i = 0; i < total_varying; i++) w[i] *= scale;
        c->width = w;
    }
    if (in->Cs.data) {
        coil_color *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return coil_fail_nomem(s->ctx, NULL);
        curves_to_varying(in, first_vertex, first_varying, &in->Cs, 3, (float *)v);
        c->Cs = v;
    }
    if (in->Os.data) {
        coil_color *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return coil_fail_nomem(s->ctx, NULL);
        curves_to_varying(in, first_vertex, first_varying, &in->Os, 3, (float *)v);
        c->Os = v;
    }
    if (in->N.data) {
        coil_vec3 *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return coil_fail_nomem(s->ctx, NULL);
        curves_to_varying(in, first_vertex, first_varying, &in->N, 3, (float *)v);
        for (int64_t i = 0; i < total_varying; i++) v[i] = mat4_normal(&inv, v[i]);
        c->N = v;
    }
    return add_prim(s, COIL_PRIM_CURVES, c);
}

/* ---- spheres ----------------------------------------------------------- */

coil_status coil_state_add_sphere(coil_state *s, float radius, float zmin, float zmax, float thetamax)
{
    float r = fabsf(radius);
    /* RI 3.2 section 5.3: zmin and zmax are clamped to the sphere. */
    zmin = fmaxf(-r, fminf(r, zmin));
    zmax = fmaxf(-r, fminf(r, zmax));
    if (zmin > zmax) {
        float t = zmin;
        zmin = zmax;
        zmax = t;
    }
    if (zmin == zmax || thetamax == 0.0f) return COIL_OK; /* nothing to draw */
    coil_sphere *sp = coil_arena_alloc(&s->scene->arena, 1, sizeof *sp);
    if (!sp) return coil_fail_nomem(s->ctx, NULL);
    sp->radius = radius;
    sp->zmin = zmin;
    sp->zmax = zmax;
    sp->thetamax = fmaxf(-360.0f, fminf(360.0f, thetamax));
    sp->to_camera = coil_state_object_to_camera(s);
    if (!mat4_invert(sp->to_camera, &sp->from_camera))
        return coil_fail(s->ctx, COIL_ERROR_INPUT, "the current transform is singular");
    return add_prim(s, COIL_PRIM_SPHERE, sp);
}
