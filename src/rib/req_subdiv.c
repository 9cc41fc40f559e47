/* SubdivisionMesh (RenderMan Interface 3.2, 5.5):
 *   SubdivisionMesh scheme [nvertices] [vertices] [tags] [nargs] [intargs] [floatargs] params
 * Everything the request says is checked here, before any allocation that
 * depends on it; OpenSubdiv (geometry/subdiv.h) then evaluates the limit
 * surface of each face on a uniform grid, and the triangles of those grids,
 * with the limit normals and the interpolated primitive variables, go to
 * the builder as a mesh. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry/subdiv.h"
#include "reyes/camera.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* Segments along an edge whose size on screen is unknown (behind the eye,
 * or before the camera is usable), the pixels per segment otherwise, and the
 * triangles a mesh may become before its rates are halved (scaled down by
 * --max-memory). */
enum { SUBDIV_RATE = 16, SUBDIV_SEGMENT_PIXELS = 4, SUBDIV_TRIANGLES = 1 << 20 };

enum { ARG_SCHEME, ARG_NVERTICES, ARG_VERTICES, ARG_TAGS, ARG_NARGS, ARG_INTARGS, ARG_FLOATARGS, ARG_STRINGARGS };

/* HierarchicalSubdivisionMesh (PRMan) adds [stringargs] and a third count
 * per tag; its string-using tags (vertexedit, edgeedit, faceedit) are
 * warned about and ignored like any other unknown tag. */
static int hierarchical(const coil_request *req) { return req->nargs > ARG_STRINGARGS; }

/* The tags, read into OpenSubdiv's terms. */
typedef struct subdiv_tags {
    int *crease_edges;
    float *crease_sharpness;
    int ncrease_edges;
    int *corners;
    float *corner_sharpness;
    int ncorners;
    int *holes;
    int nholes;
    coil_subdiv_boundary boundary;
} subdiv_tags;

static void tags_free(subdiv_tags *t)
{
    free(t->crease_edges);
    free(t->crease_sharpness);
    free(t->corners);
    free(t->corner_sharpness);
    free(t->holes);
}

static coil_status sharpness_ok(coil_parser *p, const coil_request *req, const char *tag, float s)
{
    if (isfinite(s) && s >= 0.0f) return COIL_OK;
    return coil_req_arg_error(p, req, ARG_FLOATARGS, COIL_ERROR_INPUT,
                              "\"%s\": sharpness %g is not a finite number >= 0", tag, (double)s);
}

/* Checks [tags] [nargs] [intargs] [floatargs] against each other and the
 * mesh, then copies what OpenSubdiv needs. */
static coil_status read_tags(coil_parser *p, const coil_request *req, int npoints, int nfaces, subdiv_tags *out)
{
    const coil_arg *tags = &req->args[ARG_TAGS], *nargs = &req->args[ARG_NARGS];
    const coil_arg *ia = &req->args[ARG_INTARGS], *fa = &req->args[ARG_FLOATARGS];
    memset(out, 0, sizeof *out);
    const int stride = hierarchical(req) ? 3 : 2;
    if (nargs->count != stride * tags->count)
        return coil_req_arg_error(p, req, ARG_NARGS, COIL_ERROR_INPUT,
                                  "[nargs] has %d values, but %d tags need %d (%s count each)", nargs->count,
                                  tags->count, stride * tags->count,
                                  stride == 3 ? "an integer, a float and a string" : "an integer and a float");
    /* First pass: the counts, and how much each kind of tag needs. */
    int64_t ni = 0, nf = 0, ns = 0, edges = 0, corners = 0, holes = 0;
    for (int t = 0; t < tags->count; t++) {
        const char *tag = tags->strings[t];
        int n = nargs->ints[stride * t], m = nargs->ints[stride * t + 1];
        int strs = stride == 3 ? nargs->ints[stride * t + 2] : 0;
        if (n < 0 || m < 0 || strs < 0)
            return coil_req_arg_error(p, req, ARG_NARGS, COIL_ERROR_INPUT, "\"%s\": negative argument count", tag);
        const char *need = NULL;
        if (strcmp(tag, "crease") == 0) {
            if (n < 2 || m != 1) need = "at least 2 points and 1 sharpness";
            edges += n - 1;
        } else if (strcmp(tag, "corner") == 0) {
            if (n < 1 || (m != 1 && m != n)) need = "at least 1 point and 1 sharpness or one per point";
            corners += n;
        } else if (strcmp(tag, "hole") == 0) {
            if (m != 0) need = "faces and no floats";
            holes += n;
        } else if (strcmp(tag, "interpolateboundary") == 0) {
            if (n > 1 || m != 0) need = "no float and at most 1 integer";
        }
        int known = strcmp(tag, "crease") == 0 || strcmp(tag, "corner") == 0 || strcmp(tag, "hole") == 0 ||
                    strcmp(tag, "interpolateboundary") == 0;
        if (!need && known && strs != 0) need = "no strings";
        if (need)
            return coil_req_arg_error(p, req, ARG_NARGS, COIL_ERROR_INPUT,
                                      "\"%s\" takes %s, got %d integers and %d floats", tag, need, n, m);
        ns += strs;
        ni += n;
        nf += m;
    }
    if (ni != ia->count)
        return coil_req_arg_error(p, req, ARG_INTARGS, COIL_ERROR_INPUT,
                                  "[intargs] has %d values, but [nargs] asks for %lld", ia->count, (long long)ni);
    if (nf != fa->count)
        return coil_req_arg_error(p, req, ARG_FLOATARGS, COIL_ERROR_INPUT,
                                  "[floatargs] has %d values, but [nargs] asks for %lld", fa->count, (long long)nf);
    if (stride == 3 && ns != req->args[ARG_STRINGARGS].count)
        return coil_req_arg_error(p, req, ARG_STRINGARGS, COIL_ERROR_INPUT,
                                  "[stringargs] has %d values, but [nargs] asks for %lld",
                                  req->args[ARG_STRINGARGS].count, (long long)ns);
    out->crease_edges = coil_alloc((size_t)edges * 2 + 1, sizeof *out->crease_edges);
    out->crease_sharpness = coil_alloc((size_t)edges + 1, sizeof *out->crease_sharpness);
    out->corners = coil_alloc((size_t)corners + 1, sizeof *out->corners);
    out->corner_sharpness = coil_alloc((size_t)corners + 1, sizeof *out->corner_sharpness);
    out->holes = coil_alloc((size_t)holes + 1, sizeof *out->holes);
    if (!out->crease_edges || !out->crease_sharpness || !out->corners || !out->corner_sharpness || !out->holes) {
        tags_free(out);
        return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    }
    /* Second pass: the values. */
    const int *iv = ia->ints;
    const float *fv = fa->floats;
    coil_status st = COIL_OK;
    for (int t = 0; t < tags->count && st == COIL_OK; t++) {
        const char *tag = tags->strings[t];
        int n = nargs->ints[stride * t], m = nargs->ints[stride * t + 1];
        int is_hole = strcmp(tag, "hole") == 0, known = 1;
        if (strcmp(tag, "crease") == 0 || strcmp(tag, "corner") == 0 || is_hole) {
            int limit = is_hole ? nfaces : npoints;
            for (int k = 0; k < n; k++)
                if (iv[k] < 0 || iv[k] >= limit) {
                    st = coil_req_arg_error(p, req, ARG_INTARGS, COIL_ERROR_INPUT,
                                            "\"%s\": %s %d out of range (the mesh has %d)", tag,
                                            is_hole ? "face" : "point", iv[k], limit);
                    break;
                }
            for (int k = 0; k < m && st == COIL_OK; k++) st = sharpness_ok(p, req, tag, fv[k]);
        }
        if (st != COIL_OK) break;
        if (strcmp(tag, "crease") == 0) {
            for (int k = 0; k + 1 < n; k++) {
                if (iv[k] == iv[k + 1]) {
                    st = coil_req_arg_error(p, req, ARG_INTARGS, COIL_ERROR_INPUT,
                                            "\"crease\": point %d follows itself", iv[k]);
                    break;
                }
                out->crease_edges[2 * out->ncrease_edges] = iv[k];
                out->crease_edges[2 * out->ncrease_edges + 1] = iv[k + 1];
                out->crease_sharpness[out->ncrease_edges++] = fv[0];
            }
        } else if (strcmp(tag, "corner") == 0) {
            for (int k = 0; k < n; k++) {
                out->corners[out->ncorners] = iv[k];
                out->corner_sharpness[out->ncorners++] = fv[m == 1 ? 0 : k];
            }
        } else if (is_hole) {
            for (int k = 0; k < n; k++) out->holes[out->nholes++] = iv[k];
        } else if (strcmp(tag, "interpolateboundary") == 0) {
            /* No integer: RISpec's tag (edges and corners); PRMan's 0, 1, 2. */
            int mode = n == 0 ? 1 : iv[0];
            if (mode < 0 || mode > 2)
                st = coil_req_arg_error(p, req, ARG_INTARGS, COIL_ERROR_INPUT,
                                        "\"interpolateboundary\" %d (0 none, 1 edges and corners, 2 edges)", mode);
            out->boundary = mode == 2 ? COIL_SUBDIV_BOUNDARY_EDGE : mode == 1 ? COIL_SUBDIV_BOUNDARY_EDGE_CORNER
                                                                              : COIL_SUBDIV_BOUNDARY_NONE;
        } else {
            known = 0;
        }
        if (!known) {
            char key[160];
            snprintf(key, sizeof key, "%s tag %s", req->name, tag);
            coil_req_warn_once(p, req, key, "%s: tag \"%s\" is not supported; ignored", req->name, tag);
        }
        iv += n;
        fv += m;
    }
    if (st != COIL_OK) tags_free(out);
    return st;
}

static int compare_keys(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static uint64_t edge_key(int a, int b)
{
    return a < b ? (uint64_t)(uint32_t)a << 32 | (uint32_t)b : (uint64_t)(uint32_t)b << 32 | (uint32_t)a;
}

/* Every creased pair must be an edge of the mesh (OpenSubdiv would only
 * print a warning and drop it): the mesh's edges sorted, each pair looked up. */
static coil_status check_crease_edges(coil_parser *p, const coil_request *req, const subdiv_tags *t)
{
    if (t->ncrease_edges == 0) return COIL_OK;
    const coil_arg *nv = &req->args[ARG_NVERTICES], *vi = &req->args[ARG_VERTICES];
    uint64_t *keys = coil_alloc((size_t)vi->count + 1, sizeof *keys);
    if (!keys) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    for (int f = 0, c = 0; f < nv->count; c += nv->ints[f], f++)
        for (int k = 0; k < nv->ints[f]; k++)
            keys[c + k] = edge_key(vi->ints[c + k], vi->ints[c + (k + 1) % nv->ints[f]]);
    qsort(keys, (size_t)vi->count, sizeof *keys, compare_keys);
    coil_status st = COIL_OK;
    for (int e = 0; e < t->ncrease_edges; e++) {
        int a = t->crease_edges[2 * e], b = t->crease_edges[2 * e + 1];
        uint64_t key = edge_key(a, b);
        if (!bsearch(&key, keys, (size_t)vi->count, sizeof *keys, compare_keys)) {
            st = coil_req_arg_error(p, req, ARG_INTARGS, COIL_ERROR_INPUT,
                                    "\"crease\": points %d and %d are not joined by an edge of the mesh", a, b);
            break;
        }
    }
    free(keys);
    return st;
}

/* One side of a face's edge, for the topology check. */
typedef struct edge_side {
    uint64_t key;               /* the edge (edge_key) */
    int face, forward;          /* forward: drawn from the smaller point */
} edge_side;

static int compare_sides(const void *a, const void *b)
{
    const edge_side *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

static int compare_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* What OpenSubdiv's limit surfaces (Bfr) are not given: an edge of more
 * than two faces, one drawn twice the same way round (faces that disagree
 * on which side is out), or two faces sharing more than one edge (a fold;
 * its irregular patches read uninitialised memory inside the library).
 * Writes what it found into why and returns 1. */
static int unsupported_topology(const coil_arg *nv, const coil_arg *vi, char *why, size_t len, int *oom)
{
    *oom = 0;
    size_t n = (size_t)vi->count;
    edge_side *sides = coil_alloc(n + 1, sizeof *sides);
    uint64_t *pairs = coil_alloc(n + 1, sizeof *pairs);
    if (!sides || !pairs) {
        free(sides);
        free(pairs);
        *oom = 1;
        return 0;
    }
    for (int f = 0, c = 0; f < nv->count; c += nv->ints[f], f++)
        for (int k = 0; k < nv->ints[f]; k++) {
            int a = vi->ints[c + k], b = vi->ints[c + (k + 1) % nv->ints[f]];
            sides[c + k] = (edge_side){edge_key(a, b), f, a < b};
        }
    qsort(sides, n, sizeof *sides, compare_sides);
    int found = 0;
    size_t npairs = 0;
    for (size_t i = 0; i < n && !found;) {
        size_t j = i;
        while (j < n && sides[j].key == sides[i].key) j++;
        unsigned a = (unsigned)(sides[i].key >> 32), b = (unsigned)(sides[i].key & 0xffffffffu);
        if (j - i > 2) {
            snprintf(why, len, "the edge of points %u and %u is in %zu faces", a, b, j - i);
            found = 1;
        } else if (j - i == 2 && sides[i].forward == sides[i + 1].forward) {
            snprintf(why, len, "faces %d and %d run the same way along the edge of points %u and %u", sides[i].face,
                     sides[i + 1].face, a, b);
            found = 1;
        } else if (j - i == 2) {
            pairs[npairs++] = (uint64_t)(uint32_t)sides[i].face << 32 | (uint32_t)sides[i + 1].face;
        }
        i = j;
    }
    if (!found) {
        qsort(pairs, npairs, sizeof *pairs, compare_u64);
        for (size_t i = 1; i < npairs && !found; i++)
            if (pairs[i] == pairs[i - 1]) {
                snprintf(why, len, "faces %u and %u share more than one edge", (unsigned)(pairs[i] >> 32),
                         (unsigned)(pairs[i] & 0xffffffffu));
                found = 1;
            }
    }
    free(sides);
    free(pairs);
    return found;
}

/* A primitive variable and where it goes: vertex-class data follows the limit
 * surface, varying data the face linearly, and face-varying, uniform and
 * constant data (spread over each face's corners) bilinearly per face. */
typedef struct subdiv_var {
    coil_prim_var v;
    int n;          /* floats per value */
    int channel;    /* 0 vertex, 1 varying, 2 face-varying */
    int offset;     /* within the channel's values */
} subdiv_var;

static int var_channel(coil_param_class c)
{
    return c == COIL_CLASS_VERTEX ? 0 : c == COIL_CLASS_VARYING ? 1 : 2;
}

/* Packs each channel's values: per point (vertex, varying) or per corner. */
static float *pack_channel(subdiv_var *vars, int nvars, int channel, int width, int nvalues, const int *face_of_corner,
                           const int *verts)
{
    if (width == 0) return NULL;
    float *out = coil_alloc((size_t)nvalues * (size_t)width, sizeof *out);
    if (!out) return NULL;
    for (int i = 0; i < nvars; i++) {
        const subdiv_var *sv = &vars[i];
        if (!sv->v.data || sv->channel != channel) continue;
        for (int k = 0; k < nvalues; k++) {
            int src = k;
            if (channel == 2) {
                switch (sv->v.storage) {
                case COIL_CLASS_CONSTANT: src = 0; break;
                case COIL_CLASS_UNIFORM: src = face_of_corner[k]; break;
                case COIL_CLASS_FACEVARYING: src = k; break;
                default: src = verts[k]; break;
                }
            }
            memcpy(out + (size_t)k * (size_t)width + (size_t)sv->offset, sv->v.data + (size_t)src * (size_t)sv->n,
                   (size_t)sv->n * sizeof *out);
        }
    }
    return out;
}

/* The tessellation's values, unpacked into per-vertex arrays for the builder. */
static const float *unpack(const coil_subdiv_output *o, const coil_subdiv_input *in, const subdiv_var *sv, float *dst)
{
    if (!sv->v.data) return NULL;
    int width = sv->channel == 0 ? in->nvertex : sv->channel == 1 ? in->nvarying : in->nfacevarying;
    const float *src = sv->channel == 0 ? o->vertex : sv->channel == 1 ? o->varying : o->facevarying;
    for (int v = 0; v < o->nverts; v++)
        memcpy(dst + (size_t)v * (size_t)sv->n, src + (size_t)v * (size_t)width + (size_t)sv->offset,
               (size_t)sv->n * sizeof *dst);
    return dst;
}

/* Checks [nvertices] and [vertices]; returns the corner count in *ncorners. */
static coil_status check_faces(coil_parser *p, const coil_request *req, int loop, int npoints, int64_t *ncorners)
{
    const coil_arg *nv = &req->args[ARG_NVERTICES], *vi = &req->args[ARG_VERTICES];
    int64_t corners = 0;
    for (int f = 0; f < nv->count; f++) {
        int n = nv->ints[f];
        if (n < 3 || n > 65535 || (loop && n != 3))
            return coil_req_arg_error(p, req, ARG_NVERTICES, COIL_ERROR_INPUT,
                                      "face %d has %d vertices (%s)", f, n,
                                      loop ? "\"loop\" takes triangles only" : "3 to 65535");
        corners += n;
    }
    if (corners != vi->count)
        return coil_req_arg_error(p, req, ARG_VERTICES, COIL_ERROR_INPUT,
                                  "[vertices] has %d indices, but [nvertices] adds up to %lld", vi->count,
                                  (long long)corners);
    int *valence = coil_calloc((size_t)npoints + 1, sizeof *valence);
    if (!valence) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    coil_status st = COIL_OK;
    int c = 0;
    for (int f = 0; f < nv->count && st == COIL_OK; f++) {
        int n = nv->ints[f];
        for (int k = 0; k < n && st == COIL_OK; k++) {
            int v = vi->ints[c + k];
            if (v < 0 || v >= npoints) {
                st = coil_req_arg_error(p, req, ARG_VERTICES, COIL_ERROR_INPUT,
                                        "vertex index %d out of range (\"P\" has %d points)", v, npoints);
                break;
            }
            /* OpenSubdiv's limit on the faces around a point (Far::VALENCE_LIMIT). */
            if (++valence[v] > 65535)
                st = coil_req_arg_error(p, req, ARG_VERTICES, COIL_ERROR_INPUT,
                                        "point %d is in more than 65535 faces", v);
            /* A face that visits a point twice has no limit surface of its own
             * (checked pairwise on faces of up to 64 corners, next neighbours on
             * longer ones, where pairs would be quadratic). */
            for (int j = n <= 64 ? 0 : k - 1; j >= 0 && j < k && st == COIL_OK; j++)
                if (vi->ints[c + j] == v)
                    st = coil_req_arg_error(p, req, ARG_VERTICES, COIL_ERROR_INPUT,
                                            "face %d uses point %d twice", f, v);
        }
        c += n;
    }
    free(valence);
    *ncorners = corners;
    return st;
}

static double triangle_budget(coil_parser *p)
{
    double budget = SUBDIV_TRIANGLES, by_memory = (double)coil_context_memory_limit(p->ctx) / 1024.0;
    return by_memory > 0.0 && by_memory < budget ? by_memory : budget;
}

/* Segments along each edge from its length on screen: one per
 * SUBDIV_SEGMENT_PIXELS of its control edge's projection, at least 2 (the
 * limit curve bends even where the control edge is short), at most
 * COIL_SUBDIV_RATE_MAX; SUBDIV_RATE where an end is behind the eye. The
 * rates are computed from the edge's two points in index order, so both
 * faces of an edge agree and their grids meet. Halved until the mesh fits
 * the triangle budget. Returns NULL (uniform in->rate) when the camera is
 * not usable yet; the render reports it. */
static int *choose_rates(coil_parser *p, coil_subdiv_input *in, const float *P, int *nomem)
{
    *nomem = 0;
    double budget = triangle_budget(p);
    coil_camera cam;
    memset(&cam, 0, sizeof cam); /* no light view */
    char keep[COIL_ERROR_MAX];
    snprintf(keep, sizeof keep, "%s", coil_context_error(p->ctx));
    int camera_ok = coil_camera_init(p->ctx, &cam, &p->state.scene->options, p->state.scene->options.crop) == COIL_OK;
    if (!camera_ok) coil_fail(p->ctx, COIL_ERROR_INPUT, "%s", keep); /* leave the context as it was */
    int *rates = camera_ok ? coil_alloc((size_t)in->ncorners + 1, sizeof *rates) : NULL;
    float *len = camera_ok ? coil_alloc((size_t)in->ncorners + 1, sizeof *len) : NULL;
    coil_vec3 *raster = camera_ok ? coil_alloc((size_t)in->npoints + 1, sizeof *raster) : NULL;
    if (camera_ok && (!rates || !len || !raster)) {
        free(rates), free(len), free(raster);
        *nomem = 1;
        return NULL;
    }
    if (!camera_ok) {
        for (in->rate = SUBDIV_RATE; in->rate > 1; in->rate /= 2) {
            int64_t nv, nt;
            coil_subdiv_count(in, &nv, &nt);
            if ((double)nt <= budget) break;
        }
        return NULL;
    }
    coil_mat4 m = coil_state_object_to_camera(&p->state);
    for (int i = 0; i < in->npoints; i++) {
        coil_vec3 c = mat4_point(&m, v3(P[3 * i], P[3 * i + 1], P[3 * i + 2]));
        raster[i] = cam.perspective && !(c.z >= COIL_EYE_EPSILON) ? v3(NAN, NAN, NAN) : coil_camera_project(&cam, c);
    }
    for (int f = 0, c = 0; f < in->nfaces; c += in->face_nverts[f], f++)
        for (int k = 0; k < in->face_nverts[f]; k++) {
            int a = in->verts[c + k], b = in->verts[c + (k + 1) % in->face_nverts[f]];
            if (a > b) {
                int t = a;
                a = b, b = t;
            }
            double dx = (double)raster[a].x - raster[b].x, dy = (double)raster[a].y - raster[b].y;
            double l = sqrt(dx * dx + dy * dy) / SUBDIV_SEGMENT_PIXELS;
            len[c + k] = isfinite(l) ? (float)fmin(l, COIL_SUBDIV_RATE_MAX) : (float)SUBDIV_RATE;
        }
    free(raster);
    in->edge_rates = rates;
    for (double scale = 1.0;; scale *= 2.0) {
        int all_one = 1;
        for (int i = 0; i < in->ncorners; i++) {
            double r = ceil(len[i] / scale);
            rates[i] = r < 2.0 && scale == 1.0 ? 2 : r < 1.0 ? 1 : (int)r;
            all_one &= rates[i] == 1;
        }
        int64_t nv, nt;
        coil_subdiv_count(in, &nv, &nt);
        if ((double)nt <= budget || all_one) break;
    }
    free(len);
    return rates;
}

coil_status coil_req_subdivision_mesh(coil_parser *p, const coil_request *req)
{
    const char *scheme = req->args[ARG_SCHEME].string;
    coil_subdiv_scheme sch;
    if (strcmp(scheme, "catmull-clark") == 0) sch = COIL_SUBDIV_CATMULL_CLARK;
    else if (strcmp(scheme, "loop") == 0) sch = COIL_SUBDIV_LOOP;
    else if (strcmp(scheme, "bilinear") == 0) sch = COIL_SUBDIV_BILINEAR;
    else return coil_req_arg_error(p, req, ARG_SCHEME, COIL_ERROR_INPUT,
                                   "unknown scheme \"%s\" (\"catmull-clark\", \"loop\" or \"bilinear\")", scheme);
    const coil_arg *nv = &req->args[ARG_NVERTICES], *vi = &req->args[ARG_VERTICES];
    /* What the counts alone ask for, refused before anything is read: a
     * corner index and a tessellated quad's worth of points per corner. */
    double ask = (double)vi->count * 16.0 + (double)nv->count * 64.0;
    coil_status st = coil_check_memory(p->ctx, ask, req->name);
    if (st != COIL_OK) return coil_rib_context_error(p, nv->line, nv->col, st, NULL);
    const coil_param *P;
    st = coil_req_position_param(p, req, &P);
    if (st != COIL_OK) return st;
    int npoints = P->count / 3;
    for (int i = 0; i < P->count; i++)
        if (!isfinite(P->floats[i]))
            return coil_req_param_error(p, req, "P", COIL_ERROR_INPUT, "\"P\" value %d is not a finite number", i);
    int64_t ncorners = 0;
    st = check_faces(p, req, sch == COIL_SUBDIV_LOOP, npoints, &ncorners);
    if (st != COIL_OK) return st;
    char why[160];
    int oom;
    if (unsupported_topology(nv, &req->args[ARG_VERTICES], why, sizeof why, &oom)) {
        coil_rib_warn(p, req->line, req->col, "SubdivisionMesh: %s, which coil cannot subdivide; skipped", why);
        return COIL_OK;
    }
    if (oom) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    subdiv_tags tags;
    st = read_tags(p, req, npoints, nv->count, &tags);
    if (st != COIL_OK) return st;
    st = check_crease_edges(p, req, &tags);
    if (st != COIL_OK) {
        tags_free(&tags);
        return st;
    }

    enum { V_CS, V_OS, V_ST, V_S, V_T, NVARS };
    subdiv_var vars[NVARS];
    memset(vars, 0, sizeof vars);
    const int64_t counts[5] = {1, nv->count, npoints, npoints, ncorners};
    const coil_param_spec specs[] = {
        {"P", COIL_SPEC_OTHER, .dest = NULL},
        {"Cs", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &vars[V_CS].v},
        {"Os", COIL_SPEC_PRIMVAR, .count = 3, .class_counts = counts, .dest = &vars[V_OS].v},
        {"st", COIL_SPEC_PRIMVAR, .count = 2, .class_counts = counts, .dest = &vars[V_ST].v},
        {"s", COIL_SPEC_PRIMVAR, .count = 1, .class_counts = counts, .dest = &vars[V_S].v},
        {"t", COIL_SPEC_PRIMVAR, .count = 1, .class_counts = counts, .dest = &vars[V_T].v},
    };
    st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_WARN);
    if (st != COIL_OK) {
        tags_free(&tags);
        return st;
    }
    if (nv->count == 0) {
        tags_free(&tags);
        return COIL_OK;
    }
    const int widths[NVARS] = {3, 3, 2, 1, 1};
    int width[3] = {3, 0, 0}; /* the vertex channel starts with P */
    for (int i = 0; i < NVARS; i++) {
        vars[i].n = widths[i];
        if (!vars[i].v.data) continue;
        vars[i].channel = var_channel(vars[i].v.storage);
        vars[i].offset = width[vars[i].channel];
        width[vars[i].channel] += widths[i];
    }

    coil_subdiv_input in;
    memset(&in, 0, sizeof in);
    in.scheme = sch;
    in.npoints = npoints;
    in.nfaces = nv->count;
    in.ncorners = (int)ncorners;
    in.face_nverts = nv->ints;
    in.verts = vi->ints;
    in.ncrease_edges = tags.ncrease_edges;
    in.crease_edges = tags.crease_edges;
    in.crease_sharpness = tags.crease_sharpness;
    in.ncorner_tags = tags.ncorners;
    in.corner_points = tags.corners;
    in.corner_sharpness = tags.corner_sharpness;
    in.nholes = tags.nholes;
    in.holes = tags.holes;
    in.boundary = tags.boundary;
    in.nvertex = width[0];
    in.nvarying = width[1];
    in.nfacevarying = width[2];
    in.rate = SUBDIV_RATE;
    int nomem = 0;
    int *edge_rates = choose_rates(p, &in, P->floats, &nomem);
    if (nomem) {
        tags_free(&tags);
        return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    }

    /* The tessellation and the builder's copy of it, before any of it exists. */
    int64_t count_v, count_t;
    coil_subdiv_count(&in, &count_v, &count_t);
    double per_vertex = 4.0 * (in.nvertex + in.nvarying + in.nfacevarying + 6) + 4.0 + 56.0;
    st = coil_check_memory(p->ctx, (double)count_v * per_vertex + (double)count_t * 24.0 +
                                       (double)npoints * 4.0 * (in.nvertex + in.nvarying) +
                                       (double)ncorners * 4.0 * (in.nfacevarying + 1),
                           req->name);
    if (st != COIL_OK) {
        free(edge_rates);
        tags_free(&tags);
        return coil_req_check(p, req, st);
    }

    float *packed[3] = {NULL, NULL, NULL};
    int *face_of_corner = coil_alloc((size_t)ncorners + 1, sizeof *face_of_corner);
    float *vertex = coil_alloc((size_t)npoints * (size_t)width[0] + 1, sizeof *vertex);
    coil_subdiv_output out;
    memset(&out, 0, sizeof out);
    float *buf = NULL;
    if (!face_of_corner || !vertex) goto nomem;
    for (int f = 0, c = 0; f < nv->count; f++)
        for (int k = 0; k < nv->ints[f]; k++) face_of_corner[c++] = f;
    for (int i = 0; i < npoints; i++) memcpy(vertex + (size_t)i * (size_t)width[0], P->floats + 3 * (size_t)i, 12);
    for (int i = 0; i < NVARS; i++)
        if (vars[i].v.data && vars[i].channel == 0)
            for (int k = 0; k < npoints; k++)
                memcpy(vertex + (size_t)k * (size_t)width[0] + (size_t)vars[i].offset,
                       vars[i].v.data + (size_t)k * (size_t)vars[i].n, (size_t)vars[i].n * sizeof *vertex);
    packed[1] = pack_channel(vars, NVARS, 1, width[1], npoints, face_of_corner, vi->ints);
    packed[2] = pack_channel(vars, NVARS, 2, width[2], (int)ncorners, face_of_corner, vi->ints);
    if ((width[1] && !packed[1]) || (width[2] && !packed[2])) goto nomem;
    in.vertex = vertex;
    in.varying = packed[1];
    in.facevarying = packed[2];

    st = coil_subdiv_tessellate(p->ctx, &in, &out);
    if (st != COIL_OK) {
        st = coil_req_check(p, req, st);
        goto done;
    }
    if (out.ntris > 0) {
        /* P, N, st, Cs, Os per vertex: 3 + 3 + 2 + 3 + 3 floats. */
        buf = coil_alloc((size_t)out.nverts * 14, sizeof *buf);
        if (!buf) goto nomem;
        float *Pv = buf, *Nv = buf + (size_t)out.nverts * 3, *stv = buf + (size_t)out.nverts * 6;
        float *Cs = buf + (size_t)out.nverts * 8, *Os = buf + (size_t)out.nverts * 11;
        for (int v = 0; v < out.nverts; v++) memcpy(Pv + 3 * (size_t)v, out.vertex + (size_t)v * (size_t)in.nvertex, 12);
        memcpy(Nv, out.N, (size_t)out.nverts * 12);
        /* s, t: "st", else "s" and "t", else the face's own (u,v) (RISpec's default). */
        for (int v = 0; v < out.nverts; v++) stv[2 * v] = out.uv[2 * v], stv[2 * v + 1] = out.uv[2 * v + 1];
        for (int k = 0; k < 2; k++) {
            const subdiv_var *sv = vars[V_ST].v.data ? &vars[V_ST] : &vars[k == 0 ? V_S : V_T];
            if (!sv->v.data) continue;
            int w = sv->channel == 0 ? in.nvertex : sv->channel == 1 ? in.nvarying : in.nfacevarying;
            const float *src = sv->channel == 0 ? out.vertex : sv->channel == 1 ? out.varying : out.facevarying;
            int off = sv->offset + (sv == &vars[V_ST] ? k : 0);
            for (int v = 0; v < out.nverts; v++) stv[2 * v + k] = src[(size_t)v * (size_t)w + (size_t)off];
        }
        coil_mesh_input mi;
        memset(&mi, 0, sizeof mi);
        mi.npoints = out.nverts;
        mi.P = Pv;
        mi.nfaces = out.ntris;
        mi.verts = out.tris;
        mi.ncorners = out.ntris * 3;
        mi.N.data = Nv, mi.N.storage = COIL_CLASS_VERTEX;
        mi.st.data = stv, mi.st.storage = COIL_CLASS_VERTEX;
        mi.Cs.data = unpack(&out, &in, &vars[V_CS], Cs), mi.Cs.storage = COIL_CLASS_VERTEX;
        mi.Os.data = unpack(&out, &in, &vars[V_OS], Os), mi.Os.storage = COIL_CLASS_VERTEX;
        st = coil_req_check(p, req, coil_state_add_mesh(&p->state, &mi, req->name));
    }
    goto done;
nomem:
    st = coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
done:
    free(buf);
    coil_subdiv_output_free(&out);
    free(packed[1]);
    free(packed[2]);
    free(vertex);
    free(face_of_corner);
    free(edge_rates);
    tags_free(&tags);
    return st;
}
