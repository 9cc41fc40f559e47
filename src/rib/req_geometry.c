/* Geometry (RenderMan Interface 3.2, section 5): Sphere, Polygon,
 * PointsPolygons, GeneralPolygon, PointsGeneralPolygons, Curves, and coil's Geometry "head" and "obj". Each
 * handler checks its counts against the memory limit before reading the
 * values, then hands object-space data to the builder (state/build.c). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <limits.h>

#include "geometry/mesh_data.h"
#include "geometry/polygon_holes.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "rib/source.h"
#include "util/mem.h"

/* ---- geometry ---------------------------------------------------------- */

coil_status coil_req_sphere(coil_parser *p, const coil_request *req)
{
    coil_state *state = &p->state;
    float radius = req->args[0].number;
    if (radius == 0.0f) return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "radius must not be 0");
    coil_status st = coil_read_params(p, req, NULL, NULL, 0, COIL_PARAMS_WARN);
    if (st != COIL_OK) return st;
    st = coil_state_add_sphere(state, radius, req->args[1].number, req->args[2].number, req->args[3].number);
    return coil_req_check(p, req, st);
}

/* Reads the shading variables of Polygon / PointsPolygons into `in`. */
static coil_status polygon_vars(coil_parser *p, const coil_request *req, coil_mesh_input *in)
{
    const int64_t counts[5] = {1, in->nfaces, in->npoints, in->npoints, in->ncorners};
    const coil_param_spec specs[] = {
        {"P", COIL_SPEC_OTHER, .dest = NULL}, /* coil_req_position_param */
        {"N", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in->N},
        {"Cs", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in->Cs},
        {"Os", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in->Os},
        {"st", COIL_SPEC_PRIMVAR, .count = 2, .class_counts = counts, .dest = &in->st},
        {"s", COIL_SPEC_PRIMVAR, .count = 1, .class_counts = counts, .dest = &in->s},
        {"t", COIL_SPEC_PRIMVAR, .count = 1, .class_counts = counts, .dest = &in->t},
    };
    return coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_WARN);
}

coil_status coil_req_position_param(coil_parser *p, const coil_request *req, const coil_param **out)
{
    const coil_param *P = coil_request_param(req, "P", NULL);
    if (!P) return coil_req_error(p, req, COIL_ERROR_INPUT, "missing \"P\"");
    if (P->type == COIL_PARAM_STRING || P->count % 3 != 0)
        return coil_req_param_error(p, req,
                                    "P", COIL_ERROR_INPUT, "\"P\" has %d values, not a multiple of 3", P->count);
    *out = P;
    return COIL_OK;
}

/* "P" and the point indices of argument `ai` (PointsPolygons,
 * PointsGeneralPolygons), each checked against the points, into `in`. */
static coil_status indexed_points(coil_parser *p, const coil_request *req, int ai, coil_mesh_input *in)
{
    const coil_arg *vi = &req->args[ai];
    const coil_param *P = NULL;
    coil_status st = coil_req_position_param(p, req, &P);
    if (st != COIL_OK) return st;
    int npoints = P->count / 3;
    for (int i = 0; i < vi->count; i++) {
        int v = vi->ints[i];
        if (v < 0) return coil_req_arg_error(p, req, ai, COIL_ERROR_INPUT, "negative vertex index %d", v);
        if (v >= npoints)
            return coil_req_arg_error(p, req, ai, COIL_ERROR_INPUT,
                                      "vertex index %d out of range (\"P\" has %d points)", v, npoints);
    }
    memset(in, 0, sizeof *in);
    in->npoints = npoints;
    in->P = P->floats;
    in->verts = vi->ints;
    in->ncorners = vi->count;
    return COIL_OK;
}

coil_status coil_req_polygon(coil_parser *p, const coil_request *req)
{
    coil_state *state = &p->state;
    const coil_param *P = NULL;
    coil_status st = coil_req_position_param(p, req, &P);
    if (st != COIL_OK) return st;
    int n = P->count / 3;
    if (n < 3) return coil_req_param_error(p, req,
                                           "P", COIL_ERROR_INPUT, "a polygon needs at least 3 vertices, got %d", n);
    int *verts = coil_alloc((size_t)n, sizeof *verts);
    if (!verts) return coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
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
        st = coil_state_add_mesh(state, &in, req->name);
        if (st != COIL_OK) st = coil_req_check(p, req, st);
    }
    free(verts);
    return st;
}

coil_status coil_req_points_polygons(coil_parser *p, const coil_request *req)
{
    coil_state *state = &p->state;
    const coil_arg *nv = &req->args[0], *vi = &req->args[1];
    int64_t corners = 0;
    for (int f = 0; f < nv->count; f++) {
        if (nv->ints[f] < 3)
            return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                      "polygon %d has %d vertices (at least 3 needed)", f, nv->ints[f]);
        corners += nv->ints[f];
    }
    /* What [nvertices] asks for, refused before anything else is read from
     * it: a corner index and a camera-space point per corner, a triangle
     * per corner beyond the first two of each face. */
    double bytes = (double)corners * 16.0 + (double)(corners - 2 * (int64_t)nv->count) * 12.0;
    coil_status lim = coil_check_memory(p->ctx, bytes, "PointsPolygons");
    if (lim != COIL_OK) return coil_rib_context_error(p, nv->line, nv->col, lim, NULL);
    if (corners != vi->count)
        return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT,
                                  "[vertices] has %d indices, but [nvertices] adds up to %lld", vi->count,
                       (long long)corners);
    coil_mesh_input in;
    coil_status st = indexed_points(p, req, 1, &in);
    if (st != COIL_OK) return st;
    in.nfaces = nv->count;
    in.face_nverts = nv->ints;
    st = polygon_vars(p, req, &in);
    if (st != COIL_OK) return st;
    if (in.nfaces == 0) return COIL_OK;
    st = coil_state_add_mesh(state, &in, req->name);
    return coil_req_check(p, req, st);
}

/* ---- polygons with holes (RI 3.2, 5.2: GeneralPolygon, PointsGeneralPolygons) ---- */

/* One loop list: `npolys` polygons, polygon f with nloops[f] loops, loop l
 * with nverts[l] corners; read into `in` as Polygon does (uniform per
 * polygon, facevarying per corner), then handed to the builder as
 * triangles with their uniform and facevarying values spread over them. */
typedef struct holed_input {
    int npolys;
    const int *nloops, *nverts;
    int64_t ntris;
} holed_input;

static coil_status spread_var(const coil_prim_var *v, int n, const int *tri_poly, const int *tri_corner, int ntris,
                              float **out, coil_prim_var *dst)
{
    *dst = *v;
    if (!v->data || (v->storage != COIL_CLASS_UNIFORM && v->storage != COIL_CLASS_FACEVARYING)) return COIL_OK;
    int fv = v->storage == COIL_CLASS_FACEVARYING;
    float *d = coil_alloc((size_t)ntris * (fv ? 3 : 1) * (size_t)n, sizeof *d);
    if (!d) return COIL_ERROR_NOMEM;
    for (int t = 0; t < ntris; t++) {
        if (fv) {
            for (int k = 0; k < 3; k++)
                memcpy(d + ((size_t)t * 3 + k) * n, v->data + (size_t)tri_corner[t * 3 + k] * n, (size_t)n * sizeof *d);
        } else {
            memcpy(d + (size_t)t * n, v->data + (size_t)tri_poly[t] * n, (size_t)n * sizeof *d);
        }
    }
    *out = d;
    dst->data = d;
    return COIL_OK;
}

static coil_status add_holed(coil_parser *p, const coil_request *req, const holed_input *h, coil_mesh_input *in)
{
    size_t nt = (size_t)h->ntris;
    int *tri_corner = coil_alloc(nt * 3, sizeof *tri_corner), *tri_poly = coil_alloc(nt, sizeof *tri_poly);
    int *verts = coil_alloc(nt * 3, sizeof *verts);
    float *bufs[6] = {NULL, NULL, NULL, NULL, NULL, NULL};
    coil_status st = tri_corner && tri_poly && verts ? COIL_OK : COIL_ERROR_NOMEM;
    int t = 0;
    for (int f = 0, loop = 0, corner = 0; st == COIL_OK && f < h->npolys; f++) {
        int got = coil_polygon_holes_triangulate(in->P, in->verts + corner, h->nverts + loop, h->nloops[f],
                                                 tri_corner + (size_t)t * 3);
        if (got < 0) st = COIL_ERROR_NOMEM;
        for (int i = 0; i < got; i++) {
            for (int k = 0; k < 3; k++) tri_corner[(t + i) * 3 + k] += corner;
            tri_poly[t + i] = f;
        }
        t += got > 0 ? got : 0;
        for (int l = 0; l < h->nloops[f]; l++) corner += h->nverts[loop + l];
        loop += h->nloops[f];
    }
    coil_mesh_input out = *in;
    const coil_prim_var *src[6] = {&in->N, &in->Cs, &in->Os, &in->st, &in->s, &in->t};
    coil_prim_var *dst[6] = {&out.N, &out.Cs, &out.Os, &out.st, &out.s, &out.t};
    const int width[6] = {3, 3, 3, 2, 1, 1};
    for (int i = 0; i < 6 && st == COIL_OK; i++) st = spread_var(src[i], width[i], tri_poly, tri_corner, t, &bufs[i], dst[i]);
    if (st == COIL_OK) {
        for (int i = 0; i < t * 3; i++) verts[i] = in->verts[tri_corner[i]];
        out.nfaces = t;
        out.face_nverts = NULL;
        out.verts = verts;
        out.ncorners = t * 3;
        st = t > 0 ? coil_state_add_mesh(&p->state, &out, req->name) : COIL_OK;
        if (st != COIL_OK) st = coil_req_check(p, req, st);
    } else {
        st = coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    }
    for (int i = 0; i < 6; i++) free(bufs[i]);
    free(tri_corner);
    free(tri_poly);
    free(verts);
    return st;
}

/* Checks the loops of the polygons in [nloops] (arg `ai` of the request),
 * counts their corners and triangles, and refuses what the counts alone
 * would take past the memory limit. */
static coil_status check_loops(coil_parser *p, const coil_request *req, int ai, const coil_arg *nv, holed_input *h,
                               int64_t *corners)
{
    int64_t c = 0, tris = 0;
    for (int f = 0, loop = 0; f < h->npolys; f++) {
        if (h->nloops[f] < 1)
            return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "polygon %d has %d loops (at least 1 needed)", f,
                                      h->nloops[f]);
        int64_t pc = 0;
        for (int l = 0; l < h->nloops[f]; l++, loop++) {
            if (nv->ints[loop] < 3)
                return coil_req_arg_error(p, req, ai, COIL_ERROR_INPUT, "loop %d has %d vertices (at least 3 needed)",
                                          loop, nv->ints[loop]);
            pc += nv->ints[loop];
        }
        c += pc;
        tris += pc + 2 * (int64_t)(h->nloops[f] - 1) - 2;
    }
    /* Per corner: its index, plane coordinates, ring and loop slots; per
     * triangle: three corners, their points and a camera-space vertex each. */
    double bytes = (double)c * 40.0 + (double)tris * 64.0;
    coil_status lim = coil_check_memory(p->ctx, bytes, req->name);
    if (lim != COIL_OK) return coil_rib_context_error(p, nv->line, nv->col, lim, NULL);
    if (tris > INT_MAX / 3)
        return coil_req_arg_error(p, req, ai, COIL_ERROR_LIMIT, "%lld triangles is more than coil can hold",
                                  (long long)tris);
    h->ntris = tris;
    *corners = c;
    return COIL_OK;
}

coil_status coil_req_general_polygon(coil_parser *p, const coil_request *req)
{
    const coil_arg *nv = &req->args[0];
    int one = nv->count;
    holed_input h = {1, &one, nv->ints, 0};
    if (nv->count < 1) return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "[nvertices] has no loops");
    int64_t corners = 0;
    coil_status st = check_loops(p, req, 0, nv, &h, &corners);
    if (st != COIL_OK) return st;
    const coil_param *P = NULL;
    st = coil_req_position_param(p, req, &P);
    if (st != COIL_OK) return st;
    if (P->count / 3 != corners)
        return coil_req_param_error(p, req, "P", COIL_ERROR_INPUT,
                                    "\"P\" has %d points, but [nvertices] adds up to %lld", P->count / 3,
                                    (long long)corners);
    int n = (int)corners;
    int *verts = coil_alloc((size_t)n, sizeof *verts);
    if (!verts) return coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    for (int i = 0; i < n; i++) verts[i] = i;
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = n;
    in.P = P->floats;
    in.nfaces = 1;
    in.verts = verts;
    in.ncorners = n;
    st = polygon_vars(p, req, &in);
    if (st == COIL_OK) st = add_holed(p, req, &h, &in);
    free(verts);
    return st;
}

coil_status coil_req_points_general_polygons(coil_parser *p, const coil_request *req)
{
    const coil_arg *nl = &req->args[0], *nv = &req->args[1], *vi = &req->args[2];
    int64_t loops = 0;
    for (int f = 0; f < nl->count; f++) loops += nl->ints[f] > 0 ? nl->ints[f] : 0;
    for (int f = 0; f < nl->count; f++)
        if (nl->ints[f] < 1)
            return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "polygon %d has %d loops (at least 1 needed)", f,
                                      nl->ints[f]);
    if (loops != nv->count)
        return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT, "[nvertices] has %d loops, but [nloops] adds up to %lld",
                                  nv->count, (long long)loops);
    holed_input h = {nl->count, nl->ints, nv->ints, 0};
    int64_t corners = 0;
    coil_status st = check_loops(p, req, 1, nv, &h, &corners);
    if (st != COIL_OK) return st;
    if (corners != vi->count)
        return coil_req_arg_error(p, req, 2, COIL_ERROR_INPUT,
                                  "[vertices] has %d indices, but [nvertices] adds up to %lld", vi->count,
                                  (long long)corners);
    coil_mesh_input in;
    st = indexed_points(p, req, 2, &in);
    if (st != COIL_OK) return st;
    in.nfaces = nl->count;
    st = polygon_vars(p, req, &in);
    if (st != COIL_OK || nl->count == 0) return st;
    return add_holed(p, req, &h, &in);
}

coil_status coil_req_curves(coil_parser *p, const coil_request *req)
{
    coil_state *state = &p->state;
    const char *type = req->args[0].string, *wrap = req->args[2].string;
    const coil_arg *nv = &req->args[1];
    coil_curves_input in;
    memset(&in, 0, sizeof in);
    if (strcmp(type, "linear") == 0) in.cubic = 0;
    else if (strcmp(type, "cubic") == 0) in.cubic = 1;
    else return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                   "unknown type \"%s\" (use \"linear\" or \"cubic\")", type);
    if (strcmp(wrap, "nonperiodic") == 0) in.periodic = 0;
    else if (strcmp(wrap, "periodic") == 0) in.periodic = 1;
    else return coil_req_arg_error(p, req, 2, COIL_ERROR_INPUT,
                                   "unknown wrap \"%s\" (use \"nonperiodic\" or \"periodic\")", wrap);
    in.basis = state->cur.vbasis;
    in.vstep = state->cur.vstep;
    in.ncurves = nv->count;
    in.nverts = nv->ints;
    int64_t total_verts = 0, total_varying = 0;
    for (int i = 0; i < nv->count; i++) {
        int n = nv->ints[i];
        int vary = coil_curve_varying(n, in.cubic, in.periodic, in.vstep);
        if (vary < 0) {
            if (!in.cubic) return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT,
                                                     "curve %d has %d vertices (linear curves need at least 2)", i, n);
            if (in.periodic)
                return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT,
                                          "curve %d has %d vertices (periodic cubic curves with step %d need "
                               "at least 4, a multiple of %d)", i, n, in.vstep, in.vstep);
            return coil_req_arg_error(p, req, 1, COIL_ERROR_INPUT,
                                      "curve %d has %d vertices (cubic curves with step %d need 4 + %d k)", i, n,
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
    if (st != COIL_OK) return coil_rib_context_error(p, nv->line, nv->col, st, NULL);
    const coil_param *P = NULL;
    st = coil_req_position_param(p, req, &P);
    if (st != COIL_OK) return st;
    if (P->count / 3 != total_verts)
        return coil_req_param_error(p, req,
                                    "P", COIL_ERROR_INPUT, "\"P\" has %d points, but [nvertices] adds up to %lld",
                         P->count / 3, (long long)total_verts);
    in.P = P->floats;
    const int64_t counts[5] = {1, nv->count, total_varying, total_verts, total_varying};
    in.constant_width = 1.0f;
    const coil_param_spec specs[] = {
        {"P", COIL_SPEC_OTHER, .dest = NULL}, /* coil_req_position_param */
        {"width", COIL_SPEC_PRIMVAR, .count = 1, .class_counts = counts, .dest = &in.width},
        {"Cs", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in.Cs},
        {"Os", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in.Os},
        {"N", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &in.N},
        {"constantwidth", COIL_SPEC_FLOAT, .dest = &in.constant_width},
    };
    st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_WARN);
    if (st != COIL_OK) return st;
    st = coil_state_add_curves(state, &in, req->name);
    return coil_req_check(p, req, st);
}

/* Places an object-space mesh from geometry/ (the head, OBJ files). */
static coil_status add_mesh_data(coil_parser *p, const coil_request *req, const coil_mesh_data *md,
                                 const int *tris, int ntris)
{
    coil_state *state = &p->state;
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = md->nverts;
    in.P = (const float *)md->P;
    in.nfaces = ntris;
    in.verts = tris;
    in.ncorners = ntris * 3;
    if (md->N) in.N.data = (const float *)md->N, in.N.storage = COIL_CLASS_VERTEX;
    if (md->st) in.st.data = md->st, in.st.storage = COIL_CLASS_VERTEX;
    coil_status st = coil_state_add_mesh(state, &in, req->name);
    return coil_req_check(p, req, st);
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
    if (!remap) return coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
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
        coil_rib_warn(p, req->line, req->col, "Geometry: no triangles of \"obj\" are in the listed groups");
    return COIL_OK;
}

coil_status coil_rib_builtin_head(coil_parser *p, int detail, coil_mesh_data *out)
{
    if (detail < 1 || detail > 8) return coil_head_build(p->ctx, detail, out); /* its own message */
    if (!p->head_built[detail]) {
        coil_status st = coil_head_build(p->ctx, detail, &p->heads[detail]);
        if (st != COIL_OK) return st;
        p->head_built[detail] = 1;
    }
    if (!coil_mesh_data_copy(&p->heads[detail], out)) return coil_fail_nomem(p->ctx, "copying the built-in head");
    return COIL_OK;
}

coil_status coil_req_geometry(coil_parser *p, const coil_request *req)
{
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    coil_mesh_data md;
    memset(&md, 0, sizeof md);
    coil_status st;
    if (strcmp(kind, "teapot") == 0) return coil_req_teapot(p, req);
    if (strcmp(kind, "head") == 0) {
        /* coil's own geometry: unknown parameters are errors. */
        int detail = 4;
        const coil_param_spec specs[] = {{"detail", COIL_SPEC_INT, .lo = 1, .hi = 8, .dest = &detail}};
        st = coil_read_params(p, req, kind, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE);
        if (st != COIL_OK) return st;
        st = coil_rib_builtin_head(p, detail, &md);
        if (st != COIL_OK) {
            snprintf(err, sizeof err, "%s", coil_context_error(p->ctx));
            coil_mesh_data_free(&md);
            return coil_rib_error(p, req->line, req->col, st, "Geometry \"head\": %s", err);
        }
    } else if (strcmp(kind, "obj") == 0) {
        const char *file = NULL;
        const coil_param *groups = NULL;
        const coil_param_spec specs[] = {
            {"filename", COIL_SPEC_STRING, .dest = &file},
            {"groups", COIL_SPEC_STRINGS, .dest = &groups},
        };
        st = coil_read_params(p, req, kind, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE);
        if (st != COIL_OK) return st;
        if (!file)
            return coil_rib_error(p, req->line, req->col, COIL_ERROR_INPUT, "Geometry \"obj\": missing \"filename\"");
        const char *path = coil_rib_resolve_path(p, file);
        if (!path) return coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        st = coil_obj_read(p->ctx, path, &md);
        if (st == COIL_OK && !coil_scene_note_input(p->state.scene, path)) st = coil_fail_nomem(p->ctx, "Geometry");
        if (st != COIL_OK) {
            snprintf(err, sizeof err, "%s", coil_context_error(p->ctx));
            coil_mesh_data_free(&md);
            /* The reader's "<resolved path>[:line:col]: error: what" becomes
             * "<filename as written>[:line:col]: what" after this request's
             * own "path:line:col: error:". */
            size_t n = strlen(path);
            const char *rest = strncmp(err, path, n) == 0 ? err + n : NULL;
            const char *tag = rest ? strstr(rest, ": error: ") : NULL;
            if (tag)
                return coil_rib_error(p, req->line, req->col, st, "Geometry \"obj\": %s%.*s: %s", file,
                                        (int)(tag - rest), rest, tag + 9);
            return coil_rib_error(p, req->line, req->col, st, "Geometry \"obj\": %s", err);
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
            return coil_rib_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
        }
    } else {
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                  "unknown geometry \"%s\" (coil has \"head\", \"obj\" and \"teapot\")", kind);
    }
    st = md.ntris > 0 ? add_mesh_data(p, req, &md, md.tris, md.ntris) : COIL_OK;
    coil_mesh_data_free(&md);
    return st;
}
