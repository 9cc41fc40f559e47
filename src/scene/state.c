/* The graphics state and the scene builder (RenderMan Interface 3.2, sections
 * 4 and 5): options, attributes, transforms, lights and primitives. Geometry
 * leaves here in camera space, ready for the renderer. */
#include "scene/state.h"

#include <ctype.h>
#include <stdarg.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry/mesh_data.h"
#include "scene/hair_requests.h"
#include "scene/parser.h"
#include "shade/shading.h"
#include "util/mem.h"

#define MAX_BLOCK_DEPTH 100000
#define MAX_RESOLUTION 65536

/* ---- state ------------------------------------------------------------- */

void coil_state_init(coil_state *s, coil_context *ctx, coil_scene *scene, coil_arena *work)
{
    memset(s, 0, sizeof *s);
    s->ctx = ctx;
    s->scene = scene;
    s->work = work;
    s->cur.ctm = mat4_identity();
    s->cur.attr.color = rgb(1.0f, 1.0f, 1.0f);
    s->cur.attr.opacity = rgb(1.0f, 1.0f, 1.0f);
    s->cur.attr.shading_rate = 1.0f;
    s->cur.attr.smooth = 0;
    s->cur.attr.two_sided = 1;
    s->cur.ubasis = s->cur.vbasis = COIL_BASIS_BEZIER;
    s->cur.ustep = s->cur.vstep = 3;
    s->world_to_camera = mat4_identity();
}

void coil_state_free(coil_state *s)
{
    free(s->blocks);
    free(s->handles);
    free(s->spaces);
    coil_hair_block_free(s->hair);
    s->hair = NULL;
    s->blocks = NULL;
    s->handles = NULL;
    s->spaces = NULL;
}

const char *coil_block_begin_name(coil_block_kind kind)
{
    switch (kind) {
    case COIL_BLOCK_FRAME: return "FrameBegin";
    case COIL_BLOCK_WORLD: return "WorldBegin";
    case COIL_BLOCK_ATTRIBUTE: return "AttributeBegin";
    case COIL_BLOCK_TRANSFORM: break;
    }
    return "TransformBegin";
}

coil_status coil_state_push(coil_state *s, coil_block_kind kind, const char *path, int line, int col)
{
    if (s->nblocks >= MAX_BLOCK_DEPTH)
        return coil_fail(s->ctx, COIL_ERROR_LIMIT, "blocks nested deeper than %d", MAX_BLOCK_DEPTH);
    if (s->nblocks == s->blocks_cap) {
        int cap = s->blocks_cap ? s->blocks_cap * 2 : 16;
        coil_block *b = coil_realloc(s->blocks, (size_t)cap, sizeof *b);
        if (!b) return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory");
        s->blocks = b;
        s->blocks_cap = cap;
    }
    coil_block *b = &s->blocks[s->nblocks++];
    b->kind = kind;
    b->path = path;
    b->line = line;
    b->col = col;
    b->saved = s->cur;
    return COIL_OK;
}

coil_status coil_state_pop(coil_state *s, coil_block_kind kind)
{
    if (s->nblocks == 0)
        return coil_fail(s->ctx, COIL_ERROR_INPUT, "no %s is open", coil_block_begin_name(kind));
    const coil_block *b = &s->blocks[s->nblocks - 1];
    if (b->kind != kind)
        return coil_fail(s->ctx, COIL_ERROR_INPUT, "%s at %d:%d is still open", coil_block_begin_name(b->kind),
                         b->line, b->col);
    if (kind == COIL_BLOCK_TRANSFORM) {
        s->cur.ctm = b->saved.ctm;
    } else {
        s->cur = b->saved;
    }
    if (kind == COIL_BLOCK_WORLD) s->in_world = 0;
    s->nblocks--;
    return COIL_OK;
}

void coil_state_concat(coil_state *s, coil_mat4 t) { s->cur.ctm = mat4_mul(t, s->cur.ctm); }

coil_mat4 coil_state_object_to_camera(const coil_state *s)
{
    return s->in_world ? mat4_mul(s->cur.ctm, s->world_to_camera) : s->cur.ctm;
}

coil_status coil_state_attributes(coil_state *s, const coil_attributes **out)
{
    if (!s->cur.snapshot) {
        if (!s->cur.attr.surface) {
            if (!s->default_surface) {
                if (!coil_find_surface_shader(s->ctx, "defaultsurface"))
                    return coil_fail(s->ctx, COIL_ERROR_INPUT, "no Surface given and the default surface shader "
                                                               "\"defaultsurface\" is not registered");
                coil_param_list none = {NULL, 0};
                coil_status st = coil_surface_instantiate(s->ctx, &s->scene->arena, "defaultsurface", &none,
                                                          &s->default_surface);
                if (st != COIL_OK) return st;
            }
            s->cur.attr.surface = s->default_surface;
        }
        coil_attributes *a = coil_arena_alloc(&s->scene->arena, 1, sizeof *a);
        if (!a) return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory");
        *a = s->cur.attr;
        s->cur.snapshot = a;
    }
    *out = s->cur.snapshot;
    return COIL_OK;
}

static coil_status add_prim(coil_state *s, coil_prim_kind kind, const void *data)
{
    const coil_attributes *attr = NULL; /* set when st is COIL_OK */
    coil_status st = coil_state_attributes(s, &attr);
    if (st != COIL_OK) return st;
    coil_primitive *prim = coil_scene_add_primitive(s->scene);
    if (!prim) return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory");
    prim->kind = kind;
    prim->attr = attr;
    if (kind == COIL_PRIM_SPHERE) prim->u.sphere = data;
    else if (kind == COIL_PRIM_MESH) prim->u.mesh = data;
    else prim->u.curves = data;
    return COIL_OK;
}

static coil_status nomem(coil_state *s) { return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory"); }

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
    coil_status st = coil_check_memory(s->ctx, (double)nv * per_vertex + (double)ntris * 12.0, request);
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
        return nomem(s);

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
static float average_scale(const coil_mat4 *m)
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
    float scale = average_scale(&m);
    coil_arena *a = &s->scene->arena;
    coil_curves *c = coil_arena_alloc(a, 1, sizeof *c);
    int *nverts = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *nverts);
    int *first_vertex = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *first_vertex);
    int *first_varying = coil_arena_alloc(a, (size_t)in->ncurves, sizeof *first_varying);
    coil_vec3 *P = coil_arena_alloc(a, (size_t)total_verts, sizeof *P);
    if (!c || !nverts || !first_vertex || !first_varying || !P) return nomem(s);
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
        if (!w) return nomem(s);
        curves_to_varying(in, first_vertex, first_varying, &in->width, 1, w);
        for (int64_t i = 0; i < total_varying; i++) w[i] *= scale;
        c->width = w;
    }
    if (in->Cs.data) {
        coil_color *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return nomem(s);
        curves_to_varying(in, first_vertex, first_varying, &in->Cs, 3, (float *)v);
        c->Cs = v;
    }
    if (in->Os.data) {
        coil_color *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return nomem(s);
        curves_to_varying(in, first_vertex, first_varying, &in->Os, 3, (float *)v);
        c->Os = v;
    }
    if (in->N.data) {
        coil_vec3 *v = coil_arena_alloc(a, (size_t)total_varying, sizeof *v);
        if (!v) return nomem(s);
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
    if (!sp) return nomem(s);
    sp->radius = radius;
    sp->zmin = zmin;
    sp->zmax = zmax;
    sp->thetamax = fmaxf(-360.0f, fminf(360.0f, thetamax));
    sp->to_camera = coil_state_object_to_camera(s);
    if (!mat4_invert(sp->to_camera, &sp->from_camera))
        return coil_fail(s->ctx, COIL_ERROR_INPUT, "the current transform is singular");
    return add_prim(s, COIL_PRIM_SPHERE, sp);
}

/* ---- request handlers: helpers ------------------------------------------ */

#define S (&p->state)

/* A state function failed: add the request's position to its message. */
static coil_status fail_here(coil_parser *p, const coil_request *req, coil_status st)
{
    return coil_parse_error_ctx(p, req->line, req->col, st, req->name);
}

static coil_status bad_arg(coil_parser *p, const coil_request *req, int i, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static coil_status bad_arg(coil_parser *p, const coil_request *req, int i, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return coil_parse_error(p, req->args[i].line, req->args[i].col, COIL_ERROR_INPUT, "%s: %s", req->name, msg);
}

static coil_status bad_param(coil_parser *p, const coil_request *req, const char *name, coil_status status,
                             const char *fmt, ...) __attribute__((format(printf, 5, 6)));

static coil_status bad_param(coil_parser *p, const coil_request *req, const char *name, coil_status status,
                             const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    coil_source_pos at = coil_param_pos(req, name);
    return coil_parse_error(p, at.line, at.col, status, "%s: %s", req->name, msg);
}

static void warn_once(coil_parser *p, const coil_request *req, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static void warn_once(coil_parser *p, const coil_request *req, const char *key, const char *fmt, ...)
{
    if (!coil_parse_first_time(p, key)) return;
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    coil_parse_warn(p, req->line, req->col, "%s", msg);
}

/* Warns once per request and name about parameters a request does not use. */
static void warn_unknown_params(coil_parser *p, const coil_request *req, const char *const *known)
{
    for (int i = 0; i < req->params.count; i++) {
        const char *name = req->params.items[i].name;
        int ok = 0;
        for (const char *const *k = known; *k && !ok; k++) ok = strcmp(*k, name) == 0;
        if (ok) continue;
        char key[300];
        snprintf(key, sizeof key, "param:%s:%s", req->name, name);
        if (coil_parse_first_time(p, key))
            coil_parse_warn(p, req->param_pos[i].line, req->param_pos[i].col,
                            "%s: parameter \"%s\" is not used by coil; ignored", req->name, name);
    }
}

static const char *storage_name(coil_param_class c)
{
    static const char *const names[] = {"constant", "uniform", "varying", "vertex", "facevarying"};
    return names[c];
}

/* Looks up a numeric primitive variable and checks its count for its storage
 * class: counts[class] values of k floats each. */
static coil_status get_var(coil_parser *p, const coil_request *req, const char *name, int k,
                           const int64_t counts[5], coil_prim_var *out)
{
    out->data = NULL;
    out->storage = COIL_CLASS_CONSTANT;
    const coil_param *prm = coil_request_param(req, name, NULL);
    if (!prm) return COIL_OK;
    if (prm->type == COIL_PARAM_STRING)
        return bad_param(p, req, name, COIL_ERROR_INPUT, "\"%s\" should be numbers", name);
    int64_t need = counts[prm->storage] * k;
    if (prm->count != need)
        return bad_param(p, req, name, COIL_ERROR_INPUT, "%s \"%s\" needs %lld values, got %d",
                         storage_name(prm->storage), name, (long long)need, prm->count);
    out->data = prm->floats;
    out->storage = prm->storage;
    return COIL_OK;
}

static int str_ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
    return *a == *b;
}

/* ---- blocks ------------------------------------------------------------ */

static coil_status fail_here_if(coil_parser *p, const coil_request *req, coil_status st)
{
    return st == COIL_OK ? st : fail_here(p, req, st);
}

/* Hands the waiting MakeShadow requests to a frame's list. */
static coil_status take_pending(coil_state *s, coil_scene *frame, int after)
{
    if (s->npending == 0) return COIL_OK;
    coil_make_shadow_step *list = coil_arena_alloc(&frame->arena, (size_t)s->npending, sizeof *list);
    if (!list) return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory");
    for (int i = 0; i < s->npending; i++) {
        list[i].zfile = coil_arena_strdup(&frame->arena, s->pending[i].zfile);
        list[i].map = coil_arena_strdup(&frame->arena, s->pending[i].map);
        if (!list[i].zfile || !list[i].map) return coil_fail(s->ctx, COIL_ERROR_NOMEM, "out of memory");
    }
    if (after) {
        frame->after = list;
        frame->nafter = s->npending;
    } else {
        frame->before = list;
        frame->nbefore = s->npending;
    }
    s->npending = 0;
    return COIL_OK;
}

coil_status coil_state_finish_frames(coil_state *s) { return take_pending(s, s->scene, 1); }

/* A second frame (or a second world outside frames): a new coil_scene
 * chained after the current one, starting from the options given outside
 * frames, with no lights and a fresh world. */
static coil_status start_next_frame(coil_parser *p)
{
    coil_scene *next = coil_scene_alloc();
    if (!next) return coil_fail(p->ctx, COIL_ERROR_NOMEM, "out of memory for a frame");
    next->options = S->frame_options;
    S->scene->next_frame = next;
    S->scene = next;
    p->scene = next;
    S->in_world = S->world_seen = 0;
    S->nhandles = 0;
    S->cur.attr.nlights = 0;
    S->cur.attr.lights = NULL;
    coil_state_touch(S);
    return take_pending(S, next, 0);
}

COIL_HANDLER(coil_req_frame_begin)
{
    if (S->in_frame)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT, "FrameBegin: frames cannot nest");
    if (S->frame_seen || S->world_seen) {
        coil_status st = start_next_frame(p);
        if (st != COIL_OK) return fail_here(p, req, st);
    } else {
        S->frame_options = p->scene->options;
        coil_status st = take_pending(S, p->scene, 0);
        if (st != COIL_OK) return fail_here(p, req, st);
    }
    S->frame_seen = 1;
    coil_status st = coil_state_push(S, COIL_BLOCK_FRAME, p->path, req->line, req->col);
    if (st != COIL_OK) return fail_here(p, req, st);
    S->in_frame = 1;
    return COIL_OK;
}

COIL_HANDLER(coil_req_frame_end)
{
    coil_status st = coil_state_pop(S, COIL_BLOCK_FRAME);
    if (st != COIL_OK) return fail_here(p, req, st);
    S->in_frame = 0;
    return COIL_OK;
}

COIL_HANDLER(coil_req_make_shadow)
{
    if (S->in_world)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT, "MakeShadow: not allowed inside a world block");
    const char *in = req->args[0].string, *out = req->args[1].string;
    if (!in[0] || !out[0]) return bad_arg(p, req, in[0] ? 1 : 0, "empty file name");
    if (S->npending == S->pending_cap) {
        int cap = S->pending_cap ? S->pending_cap * 2 : 4;
        coil_make_shadow_step *list = coil_arena_alloc(S->work, (size_t)cap, sizeof *list);
        if (!list) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        if (S->npending) memcpy(list, S->pending, (size_t)S->npending * sizeof *list);
        S->pending = list;
        S->pending_cap = cap;
    }
    coil_make_shadow_step *step = &S->pending[S->npending];
    step->zfile = coil_arena_strdup(S->work, in);
    step->map = coil_arena_strdup(S->work, out);
    if (!step->zfile || !step->map) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    S->npending++;
    /* Before any frame has begun, it runs before the first one. */
    if (!S->frame_seen && !S->world_seen) return fail_here_if(p, req, take_pending(S, p->scene, 0));
    return COIL_OK;
}

COIL_HANDLER(coil_req_world_begin)
{
    if (S->in_world)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT, "WorldBegin: already inside a world block");
    if (S->world_seen) {
        if (S->in_frame)
            return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                    "WorldBegin: only one world per frame");
        coil_status st = start_next_frame(p); /* RenderMan: each world outside frames is a frame */
        if (st != COIL_OK) return fail_here(p, req, st);
    } else if (!S->frame_seen) {
        S->frame_options = p->scene->options;
    }
    coil_status st = coil_state_push(S, COIL_BLOCK_WORLD, p->path, req->line, req->col);
    if (st != COIL_OK) return fail_here(p, req, st);
    S->world_to_camera = S->cur.ctm;
    p->scene->options.world_to_camera = S->cur.ctm;
    S->cur.ctm = mat4_identity();
    S->in_world = 1;
    S->world_seen = 1;
    return COIL_OK;
}

COIL_HANDLER(coil_req_world_end)
{
    coil_status st = coil_hair_check_closed(p);
    if (st != COIL_OK) return st;
    st = coil_rig_resolve(p);
    if (st != COIL_OK) return st;
    st = coil_state_pop(S, COIL_BLOCK_WORLD);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

COIL_HANDLER(coil_req_attribute_begin)
{
    return fail_here_if(p, req, coil_state_push(S, COIL_BLOCK_ATTRIBUTE, p->path, req->line, req->col));
}

COIL_HANDLER(coil_req_attribute_end)
{
    return fail_here_if(p, req, coil_state_pop(S, COIL_BLOCK_ATTRIBUTE));
}

COIL_HANDLER(coil_req_transform_begin)
{
    return fail_here_if(p, req, coil_state_push(S, COIL_BLOCK_TRANSFORM, p->path, req->line, req->col));
}

COIL_HANDLER(coil_req_transform_end)
{
    return fail_here_if(p, req, coil_state_pop(S, COIL_BLOCK_TRANSFORM));
}

/* ---- options ----------------------------------------------------------- */

COIL_HANDLER(coil_req_format)
{
    int x = req->args[0].integer, y = req->args[1].integer;
    float aspect = req->args[2].number;
    if (x < 1 || y < 1)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "Format: resolution %d x %d must be positive", x, y);
    if (x > MAX_RESOLUTION || y > MAX_RESOLUTION)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_LIMIT,
                                "Format: resolution %d x %d is over coil's limit of %d pixels per side", x, y,
                                MAX_RESOLUTION);
    p->scene->options.xres = x;
    p->scene->options.yres = y;
    if (aspect > 0.0f) p->scene->options.pixel_aspect = aspect; /* RI: <= 0 keeps the default */
    return COIL_OK;
}

COIL_HANDLER(coil_req_frame_aspect_ratio)
{
    float a = req->args[0].number;
    if (!(a > 0.0f)) return bad_arg(p, req, 0, "aspect ratio must be positive, got %g", (double)a);
    if (!S->screen_window_set) {
        /* RI 3.2 section 4.1.1: the default screen window for this frame aspect. */
        coil_options *o = &p->scene->options;
        o->has_screen_window = 1;
        if (a >= 1.0f) {
            o->screen_window[0] = -a, o->screen_window[1] = a;
            o->screen_window[2] = -1.0f, o->screen_window[3] = 1.0f;
        } else {
            o->screen_window[0] = -1.0f, o->screen_window[1] = 1.0f;
            o->screen_window[2] = -1.0f / a, o->screen_window[3] = 1.0f / a;
        }
    }
    return COIL_OK;
}

COIL_HANDLER(coil_req_screen_window)
{
    float l = req->args[0].number, r = req->args[1].number, b = req->args[2].number, t = req->args[3].number;
    if (l == r || b == t)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "ScreenWindow: empty window %g %g %g %g", (double)l, (double)r, (double)b, (double)t);
    coil_options *o = &p->scene->options;
    o->has_screen_window = 1;
    o->screen_window[0] = l, o->screen_window[1] = r, o->screen_window[2] = b, o->screen_window[3] = t;
    S->screen_window_set = 1;
    return COIL_OK;
}

COIL_HANDLER(coil_req_crop_window)
{
    float v[4];
    for (int i = 0; i < 4; i++) v[i] = fmaxf(0.0f, fminf(1.0f, req->args[i].number)); /* RI clamps */
    if (!(v[0] < v[1]) || !(v[2] < v[3]))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "CropWindow: empty window %g %g %g %g", (double)req->args[0].number,
                                (double)req->args[1].number, (double)req->args[2].number, (double)req->args[3].number);
    memcpy(p->scene->options.crop, v, sizeof v);
    return COIL_OK;
}

static int is_identity(const coil_mat4 *m)
{
    coil_mat4 id = mat4_identity();
    return memcmp(m, &id, sizeof id) == 0;
}

COIL_HANDLER(coil_req_projection)
{
    const char *name = req->args[0].string;
    coil_options *o = &p->scene->options;
    if (strcmp(name, "perspective") == 0) {
        float fov = coil_param_float(&req->params, "fov", 90.0f);
        if (!(fov > 0.0f && fov < 180.0f))
            return bad_param(p, req, "fov", COIL_ERROR_INPUT, "\"fov\" must be between 0 and 180 degrees, got %g",
                             (double)fov);
        o->projection = COIL_PROJECTION_PERSPECTIVE;
        o->fov = fov;
        static const char *const known[] = {"fov", NULL};
        warn_unknown_params(p, req, known);
    } else if (strcmp(name, "orthographic") == 0) {
        o->projection = COIL_PROJECTION_ORTHOGRAPHIC;
    } else {
        return bad_arg(p, req, 0, "unknown projection \"%s\" (coil has \"perspective\" and \"orthographic\")", name);
    }
    /* RI 3.2: the CTM so far becomes part of the screen transform, and the
     * CTM restarts from the identity; coil has no screen transform. */
    if (!is_identity(&S->cur.ctm))
        warn_once(p, req, "Projection:ctm", "Projection: transforms before Projection are ignored by coil");
    S->cur.ctm = mat4_identity();
    return COIL_OK;
}

COIL_HANDLER(coil_req_clipping)
{
    float n = req->args[0].number, f = req->args[1].number;
    if (!(n > 0.0f) || !(f > n))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "Clipping: need 0 < near < far, got %g %g", (double)n, (double)f);
    p->scene->options.near_clip = n;
    p->scene->options.far_clip = f;
    return COIL_OK;
}

COIL_HANDLER(coil_req_pixel_samples)
{
    float x = req->args[0].number, y = req->args[1].number;
    /* 64 is the renderer's limit (render.c, and --samples): refused here,
     * with the request's position, rather than when rendering. */
    if (!(x >= 1.0f && x <= 64.0f) || !(y >= 1.0f && y <= 64.0f))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "PixelSamples: %g %g out of range (1 to 64 each)", (double)x, (double)y);
    p->scene->options.xsamples = (int)ceilf(x);
    p->scene->options.ysamples = (int)ceilf(y);
    return COIL_OK;
}

COIL_HANDLER(coil_req_pixel_filter)
{
    static const struct { const char *name; coil_filter_kind kind; } filters[] = {
        {"box", COIL_FILTER_BOX}, {"triangle", COIL_FILTER_TRIANGLE}, {"catmull-rom", COIL_FILTER_CATMULL_ROM},
        {"gaussian", COIL_FILTER_GAUSSIAN}, {"sinc", COIL_FILTER_SINC},
    };
    const char *name = req->args[0].string;
    int found = -1;
    for (int i = 0; i < 5; i++)
        if (strcmp(filters[i].name, name) == 0) found = i;
    if (found < 0)
        return bad_arg(p, req, 0, "unknown filter \"%s\" (coil has box, triangle, catmull-rom, gaussian, sinc)", name);
    float xw = req->args[1].number, yw = req->args[2].number;
    if (!(xw > 0.0f && xw <= 64.0f) || !(yw > 0.0f && yw <= 64.0f))
        return bad_arg(p, req, 1, "filter widths %g %g out of range (0 to 64 pixels)", (double)xw, (double)yw);
    p->scene->options.filter = filters[found].kind;
    p->scene->options.filter_xwidth = xw;
    p->scene->options.filter_ywidth = yw;
    return COIL_OK;
}

static int has_extension(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    return n >= e && str_ieq(path + n - e, ext);
}

/* The file name with its extension (if any) replaced by ".png". */
static const char *png_name(coil_arena *a, const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    size_t base = (dot && (!slash || dot > slash) && dot != path) ? (size_t)(dot - path) : strlen(path);
    char *r = coil_arena_alloc(a, base + 5, 1);
    if (!r) return NULL;
    memcpy(r, path, base);
    memcpy(r + base, ".png", 5);
    return r;
}

COIL_HANDLER(coil_req_display)
{
    const char *name = req->args[0].string, *type = req->args[1].string, *mode = req->args[2].string;
    int add = name[0] == '+';
    const char *path = add ? name + 1 : name;
    if (!path[0]) return bad_arg(p, req, 0, "empty file name");
    coil_arena *arena = &p->scene->arena;
    coil_display d;
    memset(&d, 0, sizeof d);
    if (strcmp(type, "file") == 0) {
        d.format = has_extension(path, ".exr") ? COIL_DISPLAY_EXR : COIL_DISPLAY_PNG;
        d.path = coil_arena_strdup(arena, path);
    } else if (strcmp(type, "png") == 0) {
        d.format = COIL_DISPLAY_PNG;
        d.path = coil_arena_strdup(arena, path);
    } else if (strcmp(type, "exr") == 0 || strcmp(type, "openexr") == 0) {
        d.format = COIL_DISPLAY_EXR;
        d.path = coil_arena_strdup(arena, path);
    } else if (strcmp(type, "zfile") == 0 || strcmp(type, "shadow") == 0) {
        /* A depth map for shadows: an EXR with Z and its camera, whatever
         * the extension (see docs/shadows.md). */
        d.format = COIL_DISPLAY_EXR;
        d.zfile = 1;
        d.path = coil_arena_strdup(arena, path);
    } else {
        d.format = COIL_DISPLAY_PNG;
        d.path = png_name(arena, path);
        if (d.path)
            coil_parse_warn(p, req->args[1].line, req->args[1].col,
                            "Display: type \"%s\" is not supported by coil; writing the PNG file '%s'", type, d.path);
    }
    if (!d.path) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    static const struct { const char *name; unsigned channels; } modes[] = {
        {"rgb", COIL_CHANNEL_RGB}, {"rgba", COIL_CHANNEL_RGB | COIL_CHANNEL_A}, {"z", COIL_CHANNEL_Z},
        {"rgbz", COIL_CHANNEL_RGB | COIL_CHANNEL_Z}, {"rgbaz", COIL_CHANNEL_RGB | COIL_CHANNEL_A | COIL_CHANNEL_Z},
    };
    int found = -1;
    for (int i = 0; i < 5; i++)
        if (strcmp(modes[i].name, mode) == 0) found = i;
    if (found < 0) return bad_arg(p, req, 2, "unknown mode \"%s\" (coil has rgb, rgba, z, rgbz, rgbaz)", mode);
    d.channels = modes[found].channels;
    if (d.zfile) d.channels = COIL_CHANNEL_Z;
    float bits = coil_param_float(&req->params, "bits", 8.0f);
    if (bits != 8.0f && bits != 16.0f)
        return bad_param(p, req, "bits", COIL_ERROR_INPUT, "\"bits\" must be 8 or 16, got %g", (double)bits);
    d.bits = (int)bits;
    static const char *const known[] = {"bits", NULL};
    warn_unknown_params(p, req, known);

    coil_options *o = &p->scene->options;
    int n = add ? o->ndisplays : 0; /* without '+' a Display replaces the list (RI 3.2, 4.1.2) */
    coil_display *list = coil_arena_alloc(arena, (size_t)n + 1, sizeof *list);
    if (!list) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    if (n) memcpy(list, o->displays, (size_t)n * sizeof *list);
    list[n] = d;
    o->displays = list;
    o->ndisplays = n + 1;
    return COIL_OK;
}

static coil_status int_param(coil_parser *p, const coil_request *req, const coil_param *prm, int i, int lo,
                             int hi, int *out)
{
    if (prm->type == COIL_PARAM_STRING || prm->count <= i)
        return bad_param(p, req, prm->name, COIL_ERROR_INPUT, "\"%s\" needs %d number%s", prm->name, i + 1,
                         i ? "s" : "");
    float v = prm->floats[i];
    if (!(v >= (float)lo && v <= (float)hi) || v != floorf(v))
        return bad_param(p, req, prm->name, COIL_ERROR_INPUT, "\"%s\" must be an integer from %d to %d, got %g",
                         prm->name, lo, hi, (double)v);
    *out = (int)v;
    return COIL_OK;
}

COIL_HANDLER(coil_req_option)
{
    const char *name = req->args[0].string;
    coil_options *o = &p->scene->options;
    char key[300];
    if (strcmp(name, "shadow") == 0) {
        /* Shadow bias: "bias"/"slopebias", and Aqsis's "bias0"/"bias1". */
        for (int i = 0; i < req->params.count; i++) {
            const coil_param *prm = &req->params.items[i];
            int constant = strcmp(prm->name, "bias") == 0 || strcmp(prm->name, "bias0") == 0;
            int slope = strcmp(prm->name, "slopebias") == 0 || strcmp(prm->name, "bias1") == 0;
            if (!constant && !slope) {
                snprintf(key, sizeof key, "Option:shadow:%s", prm->name);
                if (coil_parse_first_time(p, key))
                    coil_parse_warn(p, req->param_pos[i].line, req->param_pos[i].col,
                                    "Option \"shadow\" \"%s\" is not known to coil; ignored", prm->name);
                continue;
            }
            if (prm->type == COIL_PARAM_STRING || prm->count < 1 || !isfinite(prm->floats[0]) || prm->floats[0] < 0)
                return bad_param(p, req, prm->name, COIL_ERROR_INPUT, "\"%s\" must be a number >= 0", prm->name);
            if (constant) o->shadow_bias = prm->floats[0];
            else o->shadow_slope_bias = prm->floats[0];
        }
        return COIL_OK;
    }
    if (strcmp(name, "limits") == 0 || strcmp(name, "render") == 0) {
        int limits = name[0] == 'l';
        for (int i = 0; i < req->params.count; i++) {
            const coil_param *prm = &req->params.items[i];
            coil_status st = COIL_OK;
            if (limits && strcmp(prm->name, "bucketsize") == 0) {
                int w, h = 0;
                st = int_param(p, req, prm, 0, 1, 1024, &w);
                if (st == COIL_OK && prm->count > 1) st = int_param(p, req, prm, 1, 1, 1024, &h);
                if (st != COIL_OK) return st;
                if (h && h != w)
                    coil_parse_warn(p, req->param_pos[i].line, req->param_pos[i].col,
                                    "Option: coil's buckets are square; \"bucketsize\" [%d %d] gives %d x %d", w, h,
                                    w, w);
                o->bucket_size = w;
            } else if (limits && strcmp(prm->name, "gridsize") == 0) {
                st = int_param(p, req, prm, 0, 1, 1 << 20, &o->grid_size);
            } else if (!limits && strcmp(prm->name, "seed") == 0) {
                int seed;
                st = int_param(p, req, prm, 0, 0, INT_MAX, &seed);
                o->seed = (uint64_t)seed;
            } else {
                snprintf(key, sizeof key, "Option:%s:%s", name, prm->name);
                if (coil_parse_first_time(p, key))
                    coil_parse_warn(p, req->param_pos[i].line, req->param_pos[i].col,
                                    "Option \"%s\" \"%s\" is not known to coil; ignored", name, prm->name);
            }
            if (st != COIL_OK) return st;
        }
        return COIL_OK;
    }
    snprintf(key, sizeof key, "Option:%s", name);
    warn_once(p, req, key, "Option \"%s\" is not known to coil; ignored", name);
    return COIL_OK;
}

COIL_HANDLER(coil_req_hider)
{
    const char *name = req->args[0].string;
    /* "hidden" is coil's only hider; its parameters change nothing here. */
    if (strcmp(name, "hidden") != 0)
        warn_once(p, req, "Hider", "Hider \"%s\" is not supported by coil; using \"hidden\"", name);
    const char *filter = coil_param_string(&req->params, "depthfilter", NULL);
    if (filter) {
        if (strcmp(filter, "midpoint") == 0) p->scene->options.depth_midpoint = 1;
        else if (strcmp(filter, "min") == 0) p->scene->options.depth_midpoint = 0;
        else
            warn_once(p, req, "Hider:depthfilter",
                      "Hider: \"depthfilter\" \"%s\" is not supported by coil (min, midpoint); using \"min\"", filter);
    }
    return COIL_OK;
}

COIL_HANDLER(coil_req_exposure)
{
    if (req->args[0].number != 1.0f || req->args[1].number != 1.0f)
        warn_once(p, req, "Exposure", "Exposure is ignored by coil (images are written linear)");
    return COIL_OK;
}

COIL_HANDLER(coil_req_quantize)
{
    const char *type = req->args[0].string;
    int is_default = req->args[1].integer == 255 && req->args[2].integer == 0 && req->args[3].integer == 255 &&
                     req->args[4].number == 0.5f;
    if (strcmp(type, "rgba") == 0 && !is_default)
        warn_once(p, req, "Quantize",
                  "Quantize is ignored by coil (use Display \"int bits\" 16 for 16-bit PNG, or an EXR file)");
    return COIL_OK;
}

COIL_HANDLER(coil_req_imager)
{
    const char *name = req->args[0].string;
    if (name[0] && strcmp(name, "null") != 0)
        warn_once(p, req, "Imager", "Imager \"%s\" is not supported by coil; ignored", name);
    return COIL_OK;
}

/* ---- attributes -------------------------------------------------------- */

COIL_HANDLER(coil_req_shading_rate)
{
    float r = req->args[0].number;
    if (!(r > 0.0f)) return bad_arg(p, req, 0, "shading rate must be positive, got %g", (double)r);
    S->cur.attr.shading_rate = r;
    coil_state_touch(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_shading_interpolation)
{
    const char *mode = req->args[0].string;
    if (strcmp(mode, "smooth") == 0) S->cur.attr.smooth = 1;
    else if (strcmp(mode, "constant") == 0) S->cur.attr.smooth = 0;
    else return bad_arg(p, req, 0, "unknown interpolation \"%s\" (use \"constant\" or \"smooth\")", mode);
    coil_state_touch(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_sides)
{
    int n = req->args[0].integer;
    if (n != 1 && n != 2) return bad_arg(p, req, 0, "sides must be 1 or 2, got %d", n);
    S->cur.attr.two_sided = n == 2;
    coil_state_touch(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_color)
{
    S->cur.attr.color = rgb(req->args[0].number, req->args[1].number, req->args[2].number);
    coil_state_touch(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_opacity)
{
    S->cur.attr.opacity = rgb(req->args[0].number, req->args[1].number, req->args[2].number);
    coil_state_touch(S);
    return COIL_OK;
}

/* Shaders keep what bind() reads; a copy in the scene arena keeps any
 * pointers they hold valid after the request buffers are reused. */
static int copy_params(coil_arena *a, const coil_param_list *in, coil_param_list *out)
{
    out->count = in->count;
    out->items = NULL;
    if (in->count == 0) return 1;
    coil_param *items = coil_arena_alloc(a, (size_t)in->count, sizeof *items);
    if (!items) return 0;
    for (int i = 0; i < in->count; i++) {
        const coil_param *src = &in->items[i];
        items[i] = *src;
        items[i].name = coil_arena_strdup(a, src->name);
        if (!items[i].name) return 0;
        if (src->floats) {
            float *f = coil_arena_alloc(a, (size_t)src->count, sizeof *f);
            if (!f) return 0;
            if (src->count) memcpy(f, src->floats, (size_t)src->count * sizeof *f);
            items[i].floats = f;
        }
        if (src->strings) {
            const char **s = coil_arena_alloc(a, (size_t)src->count, sizeof *s);
            if (!s) return 0;
            for (int k = 0; k < src->count; k++)
                if (!(s[k] = coil_arena_strdup(a, src->strings[k]))) return 0;
            items[i].strings = s;
        }
    }
    out->items = items;
    return 1;
}

COIL_HANDLER(coil_req_surface)
{
    const char *name = req->args[0].string;
    if (!coil_find_surface_shader(p->ctx, name)) {
        /* As RenderMan renderers do for a shader they cannot find (RIB files
         * name RSL shaders coil does not have): warn, use the default. */
        char key[300];
        snprintf(key, sizeof key, "Surface:missing:%s", name);
        if (coil_parse_first_time(p, key))
            coil_parse_warn(p, req->args[0].line, req->args[0].col,
                            "surface shader \"%s\" not found; using defaultsurface", name);
        S->cur.attr.surface = NULL; /* the snapshot binds defaultsurface */
        coil_state_touch(S);
        return COIL_OK;
    }
    coil_param_list params;
    if (!copy_params(&p->scene->arena, &req->params, &params))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    const coil_surface_instance *inst;
    coil_status st = coil_surface_instantiate(p->ctx, &p->scene->arena, req->args[0].string, &params, &inst);
    if (st != COIL_OK) return coil_parse_error_ctx(p, req->args[0].line, req->args[0].col, st, req->name);
    S->cur.attr.surface = inst;
    coil_state_touch(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_atmosphere)
{
    const char *name = req->args[0].string;
    if (name[0] && strcmp(name, "null") != 0)
        warn_once(p, req, "Atmosphere", "Atmosphere \"%s\" is not supported by coil; ignored", name);
    return COIL_OK;
}

static coil_light_handle *find_handle(coil_state *s, const coil_arg *a)
{
    for (int i = 0; i < s->nhandles; i++) {
        coil_light_handle *h = &s->handles[i];
        if (a->kind == COIL_ARG_STRING ? (h->name && strcmp(h->name, a->string) == 0)
                                       : (!h->name && h->number == a->integer))
            return h;
    }
    return NULL;
}

/* Turns light `index` on or off in the current attributes. The light list
 * is copied, never changed in place: snapshots share it. */
static coil_status set_light(coil_state *s, int index, int on)
{
    const coil_attributes *at = &s->cur.attr;
    int pos = -1;
    for (int i = 0; i < at->nlights; i++)
        if (at->lights[i] == index) pos = i;
    if ((pos >= 0) == (on != 0)) return COIL_OK;
    int n = at->nlights + (on ? 1 : -1);
    int *list = coil_arena_alloc(&s->scene->arena, (size_t)(n > 0 ? n : 1), sizeof *list);
    if (!list) return nomem(s);
    int k = 0;
    for (int i = 0; i < at->nlights; i++)
        if (i != pos) list[k++] = at->lights[i];
    if (on) list[k++] = index;
    s->cur.attr.lights = list;
    s->cur.attr.nlights = n;
    coil_state_touch(s);
    return COIL_OK;
}

coil_status coil_state_set_light(coil_state *state, int index, int on) { return set_light(state, index, on); }

/* Finds or adds the handle `a`; NULL if out of memory. */
static coil_light_handle *add_handle(coil_state *s, const coil_arg *a)
{
    coil_light_handle *h = find_handle(s, a);
    if (h) return h;
    if (s->nhandles == s->handles_cap) {
        int cap = s->handles_cap ? s->handles_cap * 2 : 8;
        coil_light_handle *hs = coil_realloc(s->handles, (size_t)cap, sizeof *hs);
        if (!hs) return NULL;
        s->handles = hs;
        s->handles_cap = cap;
    }
    h = &s->handles[s->nhandles];
    h->name = NULL;
    h->number = 0;
    h->light = -1;
    if (a->kind == COIL_ARG_STRING) {
        h->name = coil_arena_strdup(s->work, a->string);
        if (!h->name) return NULL;
    } else {
        h->number = a->integer;
    }
    s->nhandles++;
    return h;
}

COIL_HANDLER(coil_req_light_source)
{
    const coil_arg *handle = &req->args[1];
    const char *name = req->args[0].string;
    if (!coil_find_light_shader(p->ctx, name)) {
        /* A light shader coil does not have: warn and leave the light out.
         * Its handle stays known (naming no light), so Illuminate on it is
         * accepted and does nothing. */
        char key[300];
        snprintf(key, sizeof key, "LightSource:missing:%s", name);
        if (coil_parse_first_time(p, key))
            coil_parse_warn(p, req->args[0].line, req->args[0].col,
                            "light shader \"%s\" not found; the light is skipped", name);
        coil_light_handle *h = add_handle(S, handle);
        if (!h) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        h->light = -1;
        return COIL_OK;
    }
    coil_param_list params;
    if (!copy_params(&p->scene->arena, &req->params, &params))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    coil_mat4 to_camera = coil_state_object_to_camera(S);
    int index = p->scene->nlights;
    coil_light *light = coil_scene_add_light(p->scene);
    if (!light) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    coil_status st = coil_light_instantiate(p->ctx, &p->scene->arena, req->args[0].string, &params, &to_camera, light);
    if (st != COIL_OK) return coil_parse_error_ctx(p, req->args[0].line, req->args[0].col, st, req->name);
    if (light->shadow.source == COIL_SHADOW_AUTO) {
        /* The renderer's estimate for the light's map (render.c): 4 bytes a
         * texel for depth maps (two with composite hair maps), 64 for deep
         * maps. Refused here, where the request can be named. */
        double texels = (double)light->shadow.resolution * (double)light->shadow.resolution;
        double bytes = texels * (light->shadow.deep ? 64.0 : light->shadow.composite ? 8.0 : 4.0);
        st = coil_check_memory(p->ctx, bytes, "the shadow map");
        if (st != COIL_OK) {
            coil_source_pos at = coil_param_pos(req, "shadowmapsize");
            return coil_parse_error_ctx(p, at.line, at.col, st, req->name);
        }
    }
    light->handle = handle->kind == COIL_ARG_NUMBER ? handle->integer : -1;
    coil_light_handle *h = add_handle(S, handle);
    if (!h) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    h->light = index; /* a handle used again names the new light */
    st = set_light(S, index, 1);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

COIL_HANDLER(coil_req_illuminate)
{
    const coil_arg *handle = &req->args[0];
    coil_light_handle *h = find_handle(S, handle);
    if (!h) {
        if (handle->kind == COIL_ARG_STRING) return bad_arg(p, req, 0, "unknown light handle \"%s\"", handle->string);
        return bad_arg(p, req, 0, "unknown light handle %d", handle->integer);
    }
    if (h->light < 0) return COIL_OK; /* its light shader was not found */
    coil_status st = set_light(S, h->light, req->args[1].integer != 0);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

COIL_HANDLER(coil_req_attribute)
{
    const char *name = req->args[0].string;
    char key[300];
    if (strcmp(name, "identifier") == 0) {
        static const char *const known[] = {"name", NULL};
        warn_unknown_params(p, req, known);
        return COIL_OK;
    }
    if (strcmp(name, "coil") == 0) return coil_req_attribute_coil(p, req);
    snprintf(key, sizeof key, "Attribute:%s", name);
    warn_once(p, req, key, "Attribute \"%s\" is not known to coil; ignored", name);
    return COIL_OK;
}

COIL_HANDLER(coil_req_orientation)
{
    const char *o = req->args[0].string;
    if (strcmp(o, "outside") == 0 || strcmp(o, "lh") == 0) return COIL_OK;
    if (strcmp(o, "inside") == 0 || strcmp(o, "rh") == 0) {
        warn_once(p, req, "Orientation", "Orientation \"%s\" is ignored by coil (surfaces are shaded from both sides)", o);
        return COIL_OK;
    }
    return bad_arg(p, req, 0, "unknown orientation \"%s\" (use outside, inside, lh or rh)", o);
}

COIL_HANDLER(coil_req_reverse_orientation)
{
    warn_once(p, req, "ReverseOrientation", "ReverseOrientation is ignored by coil (surfaces are shaded from both sides)");
    return COIL_OK;
}

static coil_status read_basis(coil_parser *p, const coil_request *req, int i, coil_curve_basis *basis, int *step)
{
    static const struct { const char *name; coil_curve_basis basis; } names[] = {
        {"bezier", COIL_BASIS_BEZIER}, {"b-spline", COIL_BASIS_BSPLINE}, {"catmull-rom", COIL_BASIS_CATMULL_ROM},
        {"hermite", COIL_BASIS_HERMITE}, {"power", COIL_BASIS_POWER},
    };
    int s = req->args[i + 1].integer;
    if (s < 1) return bad_arg(p, req, i + 1, "basis step must be at least 1, got %d", s);
    if (req->args[i].kind == COIL_ARG_NUMBERS) {
        warn_once(p, req, "Basis:matrix", "Basis: explicit basis matrices are not supported by coil; "
                                          "keeping the current basis");
        return COIL_OK;
    }
    const char *name = req->args[i].string;
    for (int k = 0; k < 5; k++)
        if (strcmp(names[k].name, name) == 0) {
            *basis = names[k].basis;
            *step = s;
            return COIL_OK;
        }
    return bad_arg(p, req, i, "unknown basis \"%s\" (use bezier, b-spline, catmull-rom, hermite or power)", name);
}

COIL_HANDLER(coil_req_basis)
{
    coil_status st = read_basis(p, req, 0, &S->cur.ubasis, &S->cur.ustep);
    if (st == COIL_OK) st = read_basis(p, req, 2, &S->cur.vbasis, &S->cur.vstep);
    return st;
}

/* ---- transforms -------------------------------------------------------- */

COIL_HANDLER(coil_req_identity)
{
    (void)req;
    S->cur.ctm = mat4_identity();
    return COIL_OK;
}

COIL_HANDLER(coil_req_transform)
{
    S->cur.ctm = mat4_from_floats(req->args[0].floats);
    return COIL_OK;
}

COIL_HANDLER(coil_req_concat_transform)
{
    coil_state_concat(S, mat4_from_floats(req->args[0].floats));
    return COIL_OK;
}

COIL_HANDLER(coil_req_translate)
{
    coil_state_concat(S, mat4_translate(req->args[0].number, req->args[1].number, req->args[2].number));
    return COIL_OK;
}

COIL_HANDLER(coil_req_rotate)
{
    coil_state_concat(S, mat4_rotate(req->args[0].number, req->args[1].number, req->args[2].number,
                                     req->args[3].number));
    return COIL_OK;
}

COIL_HANDLER(coil_req_scale)
{
    coil_state_concat(S, mat4_scale(req->args[0].number, req->args[1].number, req->args[2].number));
    return COIL_OK;
}

COIL_HANDLER(coil_req_perspective)
{
    float fov = req->args[0].number;
    /* The one use coil can honour: the camera transform starting with a
     * perspective, which is Projection "perspective" in disguise. */
    if (!S->in_world && !S->world_seen && is_identity(&S->cur.ctm) &&
        p->scene->options.projection == COIL_PROJECTION_ORTHOGRAPHIC && fov > 0.0f && fov < 180.0f) {
        p->scene->options.projection = COIL_PROJECTION_PERSPECTIVE;
        p->scene->options.fov = fov;
        return COIL_OK;
    }
    warn_once(p, req, "Perspective", "Perspective is only supported as the first camera transform; ignored");
    return COIL_OK;
}

static coil_named_space *find_space(coil_state *s, const char *name)
{
    for (int i = 0; i < s->nspaces; i++)
        if (strcmp(s->spaces[i].name, name) == 0) return &s->spaces[i];
    return NULL;
}

COIL_HANDLER(coil_req_coordinate_system)
{
    const char *name = req->args[0].string;
    coil_named_space *sp = find_space(S, name);
    if (!sp) {
        if (S->nspaces == S->spaces_cap) {
            int cap = S->spaces_cap ? S->spaces_cap * 2 : 8;
            coil_named_space *n = coil_realloc(S->spaces, (size_t)cap, sizeof *n);
            if (!n) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
            S->spaces = n;
            S->spaces_cap = cap;
        }
        sp = &S->spaces[S->nspaces++];
        sp->name = coil_arena_strdup(S->work, name);
        if (!sp->name) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    }
    sp->to_camera = coil_state_object_to_camera(S);
    return COIL_OK;
}

COIL_HANDLER(coil_req_coord_sys_transform)
{
    const char *name = req->args[0].string;
    coil_mat4 to_camera;
    coil_named_space *sp = find_space(S, name);
    if (sp) {
        to_camera = sp->to_camera;
    } else if (strcmp(name, "camera") == 0) {
        to_camera = mat4_identity();
    } else if (strcmp(name, "world") == 0 && S->world_seen) {
        to_camera = S->world_to_camera;
    } else if (strcmp(name, "object") == 0 || strcmp(name, "shader") == 0) {
        return COIL_OK;
    } else if (strcmp(name, "screen") == 0 || strcmp(name, "raster") == 0 || strcmp(name, "NDC") == 0) {
        warn_once(p, req, "CoordSysTransform:screen",
                  "CoordSysTransform: \"%s\" space is not supported by coil; ignored", name);
        return COIL_OK;
    } else {
        return bad_arg(p, req, 0, "unknown coordinate system \"%s\"", name);
    }
    if (!S->in_world) {
        S->cur.ctm = to_camera;
        return COIL_OK;
    }
    coil_mat4 camera_to_world;
    if (!mat4_invert(S->world_to_camera, &camera_to_world))
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "CoordSysTransform: the camera transform is singular");
    S->cur.ctm = mat4_mul(to_camera, camera_to_world);
    return COIL_OK;
}

/* ---- geometry ---------------------------------------------------------- */

COIL_HANDLER(coil_req_sphere)
{
    float radius = req->args[0].number;
    if (radius == 0.0f) return bad_arg(p, req, 0, "radius must not be 0");
    static const char *const known[] = {NULL};
    warn_unknown_params(p, req, known);
    coil_status st = coil_state_add_sphere(S, radius, req->args[1].number, req->args[2].number, req->args[3].number);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

static const char *const polygon_params[] = {"P", "N", "Cs", "Os", "st", "s", "t", NULL};

/* Reads the shading variables of Polygon / PointsPolygons into `in`. */
static coil_status polygon_vars(coil_parser *p, const coil_request *req, coil_mesh_input *in)
{
    const int64_t counts[5] = {1, in->nfaces, in->npoints, in->npoints, in->ncorners};
    coil_status st = get_var(p, req, "N", 3, counts, &in->N);
    if (st == COIL_OK) st = get_var(p, req, "Cs", 3, counts, &in->Cs);
    if (st == COIL_OK) st = get_var(p, req, "Os", 3, counts, &in->Os);
    if (st == COIL_OK) st = get_var(p, req, "st", 2, counts, &in->st);
    if (st == COIL_OK) st = get_var(p, req, "s", 1, counts, &in->s);
    if (st == COIL_OK) st = get_var(p, req, "t", 1, counts, &in->t);
    if (st == COIL_OK) warn_unknown_params(p, req, polygon_params);
    return st;
}

static coil_status get_points(coil_parser *p, const coil_request *req, const coil_param **out)
{
    const coil_param *P = coil_request_param(req, "P", NULL);
    if (!P) return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT, "%s: missing \"P\"", req->name);
    if (P->type == COIL_PARAM_STRING || P->count % 3 != 0)
        return bad_param(p, req, "P", COIL_ERROR_INPUT, "\"P\" has %d values, not a multiple of 3", P->count);
    *out = P;
    return COIL_OK;
}

COIL_HANDLER(coil_req_polygon)
{
    const coil_param *P = NULL;
    coil_status st = get_points(p, req, &P);
    if (st != COIL_OK) return st;
    int n = P->count / 3;
    if (n < 3) return bad_param(p, req, "P", COIL_ERROR_INPUT, "a polygon needs at least 3 vertices, got %d", n);
    int *verts = coil_alloc((size_t)n, sizeof *verts);
    if (!verts) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    for (int i = 0; i < n; i++) verts[i] = i;
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = n;
    in.P = P->floats;
    in.nfaces = 1;
    in.face_nverts = &n;
    in.verts = verts;
    in.ncorners = n;
    st = polygon_vars(p, req, &in);
    if (st == COIL_OK) {
        st = coil_state_add_mesh(S, &in, req->name);
        if (st != COIL_OK) st = fail_here(p, req, st);
    }
    free(verts);
    return st;
}

COIL_HANDLER(coil_req_points_polygons)
{
    const coil_arg *nv = &req->args[0], *vi = &req->args[1];
    int64_t corners = 0;
    for (int f = 0; f < nv->count; f++) {
        if (nv->ints[f] < 3)
            return bad_arg(p, req, 0, "polygon %d has %d vertices (at least 3 needed)", f, nv->ints[f]);
        corners += nv->ints[f];
    }
    /* What [nvertices] asks for, refused before anything else is read from
     * it: a corner index and a camera-space point per corner, a triangle
     * per corner beyond the first two of each face. */
    coil_status lim = coil_check_memory(p->ctx, (double)corners * 16.0 + (double)(corners - 2 * (int64_t)nv->count) * 12.0,
                                        "PointsPolygons");
    if (lim != COIL_OK) return coil_parse_error_ctx(p, nv->line, nv->col, lim, NULL);
    if (corners != vi->count)
        return bad_arg(p, req, 1, "[vertices] has %d indices, but [nvertices] adds up to %lld", vi->count,
                       (long long)corners);
    const coil_param *P = NULL;
    coil_status st = get_points(p, req, &P);
    if (st != COIL_OK) return st;
    int npoints = P->count / 3;
    for (int i = 0; i < vi->count; i++) {
        int v = vi->ints[i];
        if (v < 0) return bad_arg(p, req, 1, "negative vertex index %d", v);
        if (v >= npoints)
            return bad_arg(p, req, 1, "vertex index %d out of range (\"P\" has %d points)", v, npoints);
    }
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = npoints;
    in.P = P->floats;
    in.nfaces = nv->count;
    in.face_nverts = nv->ints;
    in.verts = vi->ints;
    in.ncorners = vi->count;
    st = polygon_vars(p, req, &in);
    if (st != COIL_OK) return st;
    if (in.nfaces == 0) return COIL_OK;
    st = coil_state_add_mesh(S, &in, req->name);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

COIL_HANDLER(coil_req_curves)
{
    const char *type = req->args[0].string, *wrap = req->args[2].string;
    const coil_arg *nv = &req->args[1];
    coil_curves_input in;
    memset(&in, 0, sizeof in);
    if (strcmp(type, "linear") == 0) in.cubic = 0;
    else if (strcmp(type, "cubic") == 0) in.cubic = 1;
    else return bad_arg(p, req, 0, "unknown type \"%s\" (use \"linear\" or \"cubic\")", type);
    if (strcmp(wrap, "nonperiodic") == 0) in.periodic = 0;
    else if (strcmp(wrap, "periodic") == 0) in.periodic = 1;
    else return bad_arg(p, req, 2, "unknown wrap \"%s\" (use \"nonperiodic\" or \"periodic\")", wrap);
    in.basis = S->cur.vbasis;
    in.vstep = S->cur.vstep;
    in.ncurves = nv->count;
    in.nverts = nv->ints;
    int64_t total_verts = 0, total_varying = 0;
    for (int i = 0; i < nv->count; i++) {
        int n = nv->ints[i];
        int vary = coil_curve_varying(n, in.cubic, in.periodic, in.vstep);
        if (vary < 0) {
            if (!in.cubic) return bad_arg(p, req, 1, "curve %d has %d vertices (linear curves need at least 2)", i, n);
            if (in.periodic)
                return bad_arg(p, req, 1, "curve %d has %d vertices (periodic cubic curves with step %d need "
                               "at least 4, a multiple of %d)", i, n, in.vstep, in.vstep);
            return bad_arg(p, req, 1, "curve %d has %d vertices (cubic curves with step %d need 4 + %d k)", i, n,
                           in.vstep, in.vstep);
        }
        total_verts += n;
        total_varying += vary;
    }
    /* The declared counts alone can ask for more than the limit: refuse
     * them before looking at "P" (a camera-space point per vertex, a
     * width per varying value, three ints per curve). */
    coil_status st = coil_check_memory(p->ctx, (double)total_verts * 12.0 + (double)total_varying * 4.0 +
                                                   (double)nv->count * 12.0, "Curves");
    if (st != COIL_OK) return coil_parse_error_ctx(p, nv->line, nv->col, st, NULL);
    const coil_param *P = NULL;
    st = get_points(p, req, &P);
    if (st != COIL_OK) return st;
    if (P->count / 3 != total_verts)
        return bad_param(p, req, "P", COIL_ERROR_INPUT, "\"P\" has %d points, but [nvertices] adds up to %lld",
                         P->count / 3, (long long)total_verts);
    in.P = P->floats;
    const int64_t counts[5] = {1, nv->count, total_varying, total_verts, total_varying};
    st = get_var(p, req, "width", 1, counts, &in.width);
    if (st == COIL_OK) st = get_var(p, req, "Cs", 3, counts, &in.Cs);
    if (st == COIL_OK) st = get_var(p, req, "Os", 3, counts, &in.Os);
    if (st == COIL_OK) st = get_var(p, req, "N", 3, counts, &in.N);
    if (st != COIL_OK) return st;
    in.constant_width = 1.0f;
    const coil_param *cw = coil_request_param(req, "constantwidth", NULL);
    if (cw) {
        if (cw->type == COIL_PARAM_STRING || cw->count != 1)
            return bad_param(p, req, "constantwidth", COIL_ERROR_INPUT, "\"constantwidth\" needs 1 value, got %d",
                             cw->count);
        in.constant_width = cw->floats[0];
    }
    static const char *const known[] = {"P", "width", "constantwidth", "Cs", "Os", "N", NULL};
    warn_unknown_params(p, req, known);
    st = coil_state_add_curves(S, &in, req->name);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

/* Places an object-space mesh from geometry/ (the head, OBJ files). */
static coil_status add_mesh_data(coil_parser *p, const coil_request *req, const coil_mesh_data *md,
                                 const int *tris, int ntris)
{
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = md->nverts;
    in.P = (const float *)md->P;
    in.nfaces = ntris;
    in.verts = tris;
    in.ncorners = ntris * 3;
    if (md->N) in.N.data = (const float *)md->N, in.N.storage = COIL_CLASS_VERTEX;
    if (md->st) in.st.data = md->st, in.st.storage = COIL_CLASS_VERTEX;
    coil_status st = coil_state_add_mesh(S, &in, req->name);
    return st == COIL_OK ? st : fail_here(p, req, st);
}

static int name_listed(const coil_param *groups, const char *name)
{
    for (int i = 0; i < groups->count; i++)
        if (strcmp(groups->strings[i], name) == 0) return 1;
    return 0;
}

/* Keeps the triangles whose OBJ group or material is listed in `groups`,
 * and only the vertices they use. */
static coil_status filter_groups(coil_parser *p, const coil_request *req, coil_mesh_data *md,
                                 const coil_param *groups)
{
    int *remap = coil_alloc((size_t)md->nverts + 1, sizeof *remap);
    if (!remap) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    for (int v = 0; v < md->nverts; v++) remap[v] = -1;
    int kept = 0, nv = 0;
    for (int t = 0; t < md->ntris; t++) {
        int g = md->tri_group ? md->tri_group[t] : 0;
        int m = md->tri_material ? md->tri_material[t] : 0;
        int keep = (md->group_names && g >= 0 && g < md->ngroups && name_listed(groups, md->group_names[g])) ||
                   (md->material_names && m >= 0 && m < md->nmaterials && name_listed(groups, md->material_names[m]));
        if (!keep) continue;
        for (int k = 0; k < 3; k++) {
            int v = md->tris[t * 3 + k];
            if (remap[v] < 0) remap[v] = nv++;
            md->tris[kept * 3 + k] = remap[v];
        }
        kept++;
    }
    /* Compact the vertex arrays in place: remap[] only moves vertices down. */
    for (int v = 0; v < md->nverts; v++) {
        int to = remap[v];
        if (to < 0) continue;
        md->P[to] = md->P[v];
        if (md->N) md->N[to] = md->N[v];
        if (md->st) md->st[to * 2] = md->st[v * 2], md->st[to * 2 + 1] = md->st[v * 2 + 1];
    }
    free(remap);
    md->nverts = nv;
    md->ntris = kept;
    if (kept == 0)
        coil_parse_warn(p, req->line, req->col, "Geometry: no triangles of \"obj\" are in the listed groups");
    return COIL_OK;
}

COIL_HANDLER(coil_req_geometry)
{
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    coil_mesh_data md;
    memset(&md, 0, sizeof md);
    coil_status st;
    if (strcmp(kind, "head") == 0) {
        int detail = 4;
        const coil_param *d = coil_request_param(req, "detail", NULL);
        if (d && (st = int_param(p, req, d, 0, 1, 8, &detail)) != COIL_OK) return st;
        static const char *const known[] = {"detail", NULL};
        warn_unknown_params(p, req, known);
        st = coil_head_build(detail, &md, err, sizeof err);
        if (st != COIL_OK) {
            coil_mesh_data_free(&md);
            return coil_parse_error(p, req->line, req->col, st, "Geometry \"head\": %s", err);
        }
    } else if (strcmp(kind, "obj") == 0) {
        const char *file = coil_param_string(&req->params, "filename", NULL);
        if (!file)
            return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                    "Geometry \"obj\": missing \"filename\"");
        const coil_param *groups = coil_request_param(req, "groups", NULL);
        if (groups && groups->type != COIL_PARAM_STRING)
            return bad_param(p, req, "groups", COIL_ERROR_INPUT, "\"groups\" should be strings");
        static const char *const known[] = {"filename", "groups", NULL};
        warn_unknown_params(p, req, known);
        const char *path = coil_parse_resolve_path(p, file);
        if (!path) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        st = coil_obj_read(path, p->ctx->memory_limit, &md, err, sizeof err);
        if (st != COIL_OK) {
            coil_mesh_data_free(&md);
            /* The reader's "<resolved path>[:line:col]: error: what" becomes
             * "<filename as written>[:line:col]: what" after this request's
             * own "path:line:col: error:". */
            size_t n = strlen(path);
            const char *rest = strncmp(err, path, n) == 0 ? err + n : NULL;
            const char *tag = rest ? strstr(rest, ": error: ") : NULL;
            if (tag)
                return coil_parse_error(p, req->line, req->col, st, "Geometry \"obj\": %s%.*s: %s", file,
                                        (int)(tag - rest), rest, tag + 9);
            return coil_parse_error(p, req->line, req->col, st, "Geometry \"obj\": %s", err);
        }
        if (groups) {
            st = filter_groups(p, req, &md, groups);
            if (st != COIL_OK) {
                coil_mesh_data_free(&md);
                return st;
            }
        }
        /* Scans and most exported meshes are smooth surfaces: without vn
         * they get area-weighted vertex normals rather than flat facets. */
        if (!md.N && !coil_mesh_compute_normals(&md)) {
            coil_mesh_data_free(&md);
            return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        }
    } else {
        return bad_arg(p, req, 0, "unknown geometry \"%s\" (coil has \"head\" and \"obj\")", kind);
    }
    st = md.ntris > 0 ? add_mesh_data(p, req, &md, md.tris, md.ntris) : COIL_OK;
    coil_mesh_data_free(&md);
    return st;
}
