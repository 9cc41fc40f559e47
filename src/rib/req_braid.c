/* The cluster requests of the scene format (docs/hair-braids.md; reference
 * in docs/scene-format.md "Braids, twists and cornrows"): HairTexture
 * registers generated textures, and inside a HairBegin block HairCornrow
 * lays guides across the scalp, HairParting draws a parted scalp layer and
 * puts guides at its cells' centres, and HairTwist / HairBraid turn the
 * block's curves into wisps and emit their clusters as one triangle mesh
 * (thesis ch. 3.3, 4.2.4-4.2.7, 5.4.3). The mesh is placed by the HairBegin
 * transform, takes the current attributes and is marked as hair, like
 * HairEmit's strands.
 *
 * Parameters are read through one table per request (name, kind, bounds,
 * destination) by the checked reader (rib/params.h); unknown parameters are
 * errors, and every count is bounded and every size checked against the
 * memory limit before allocating. */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "hair/control.h"
#include "hair/cornrow.h"
#include "hair/cylinder.h"
#include "hair/parting.h"
#include "hair/wisp.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "rib/req_hair.h"
#include "state/state.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* ---- the parameter table ---------------------------------------------------- */

typedef enum spec_kind { SPEC_INT, SPEC_FLOAT, SPEC_FLAG, SPEC_VEC3, SPEC_COLOR, SPEC_STRING, SPEC_FLOATS } spec_kind;

typedef struct spec {
    const char *name;
    spec_kind kind;
    double lo, hi;          /* SPEC_INT, SPEC_FLOAT: inclusive bounds; SPEC_FLOATS: count bounds */
    void *out;              /* int, float, int, coil_vec3, coil_color, const char *, const coil_param * */
    int *given;             /* optional: set to 1 when present */
} spec;

#define fail(p, req, param, st, ...) coil_req_param_error(p, req, param, st, __VA_ARGS__)

/* Reads every parameter of req through specs (n of them) with the checked
 * reader (rib/params.h); any other parameter is an error. Absent
 * parameters keep their defaults. Integers above their bound are limits
 * (COIL_ERROR_LIMIT: 10^8 segments), colours must not be negative, and
 * number lists must have lo..hi values. */
static coil_status read_specs(coil_parser *p, const coil_request *req, const spec *specs, int n)
{
    coil_param_spec rows[32];
    const coil_param *lists[32];
    if (n > 32) return coil_req_error(p, req, COIL_ERROR_INPUT, "too many parameters in a table");
    for (int k = 0; k < n; k++) {
        const spec *s = &specs[k];
        coil_param_spec r = {.name = s->name, .dest = s->out, .given = s->given};
        switch (s->kind) {
        case SPEC_INT: {
            const coil_param *prm = coil_request_param(req, s->name, NULL);
            if (prm && prm->floats && prm->count == 1 && prm->floats[0] > s->hi)
                return fail(p, req, s->name, COIL_ERROR_LIMIT, "\"%s\" must be an integer from %g to %g, got %g",
                            s->name, s->lo, s->hi, (double)prm->floats[0]);
            r.kind = COIL_SPEC_INT, r.lo = s->lo, r.hi = s->hi;
            break;
        }
        case SPEC_FLOAT: r.kind = COIL_SPEC_FLOAT, r.bound = COIL_BOUND_RANGE, r.lo = s->lo, r.hi = s->hi; break;
        case SPEC_FLAG: r.kind = COIL_SPEC_FLAG; break;
        case SPEC_VEC3: r.kind = COIL_SPEC_VEC3; break;
        case SPEC_COLOR: r.kind = COIL_SPEC_FLOATS, r.count = 3; break; /* coil_color is three floats */
        case SPEC_STRING: r.kind = COIL_SPEC_STRING; break;
        case SPEC_FLOATS: r.kind = COIL_SPEC_NUMBERS, r.dest = &lists[k], lists[k] = NULL; break;
        }
        rows[k] = r;
    }
    coil_status st = coil_read_params(p, req, NULL, rows, n, COIL_PARAMS_REFUSE);
    if (st != COIL_OK) return st;
    for (int k = 0; k < n; k++) {
        const spec *s = &specs[k];
        if (s->kind == SPEC_COLOR) {
            const coil_color *c = s->out;
            if (c->r < 0 || c->g < 0 || c->b < 0)
                return fail(p, req, s->name, COIL_ERROR_INPUT, "\"%s\" must not be negative", s->name);
        } else if (s->kind == SPEC_FLOATS && lists[k]) {
            if (lists[k]->count < s->lo || lists[k]->count > s->hi)
                return fail(p, req, s->name, COIL_ERROR_INPUT, "\"%s\" needs %g to %g numbers, got %d", s->name, s->lo,
                            s->hi, lists[k]->count);
            *(const coil_param **)s->out = lists[k];
        }
    }
    return COIL_OK;
}

/* Most cell-by-triangle tests HairParting "guides" may make (well under a second). */
#define MAX_CELL_WORK 5e7

#define NSPECS(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* ---- the head map ------------------------------------------------------------ */

/* "centre", "axis", "front": the head map (cornrow.h), the built-in head's by default. */
#define MAP_SPECS(c, a, f)                                                                                             \
    {"centre", SPEC_VEC3, 0, 0, &(c), NULL}, {"axis", SPEC_VEC3, 0, 0, &(a), NULL}, {"front", SPEC_VEC3, 0, 0, &(f), NULL}

static coil_status make_map(coil_parser *p, const coil_request *req, coil_vec3 c, coil_vec3 a, coil_vec3 f,
                            coil_head_map *map)
{
    char err[COIL_ERROR_MAX] = "";
    coil_status st = coil_head_map_set(map, c, a, f, err, sizeof err);
    return st == COIL_OK ? st : fail(p, req, "axis", st, "%s", err);
}

/* ---- emitting a mesh ----------------------------------------------------------- */

/* Adds the mesh as PointsPolygons would, placed and marked as hair as
 * HairEmit's strands are. */
static coil_status add_mesh(coil_parser *p, const coil_request *req, const coil_hair_block *b, const coil_hair_mesh *m,
                            int vertex_colour)
{
    if (m->ntris == 0) return COIL_OK;
    coil_mesh_input in;
    memset(&in, 0, sizeof in);
    in.npoints = m->nverts;
    in.P = (const float *)m->P;
    in.nfaces = m->ntris;
    in.verts = m->tris;
    in.ncorners = 3 * m->ntris;
    in.N.data = (const float *)m->N;
    in.N.storage = COIL_CLASS_VERTEX;
    in.st.data = m->st;
    in.st.storage = COIL_CLASS_VERTEX;
    if (vertex_colour) {
        in.Cs.data = (const float *)m->Cs;
        in.Cs.storage = COIL_CLASS_VERTEX;
    }
    coil_hair_placement saved;
    coil_hair_place_begin(&p->state, b->ctm, &saved);
    coil_status st = coil_state_add_mesh(&p->state, &in, req->name);
    coil_hair_place_end(&p->state, &saved);
    return coil_req_check(p, req, st);
}

/* ---- HairTexture ------------------------------------------------------------------ */

coil_status coil_req_hair_texture(coil_parser *p, const coil_request *req)
{
    const char *kind = req->args[0].string, *name = req->args[1].string;
    if (!name[0]) return fail(p, req, NULL, COIL_ERROR_INPUT, "the texture needs a name");
    char err[COIL_ERROR_MAX] = "";
    int width, height, channels;
    float *pixels = NULL;
    coil_status st;
    if (strcmp(kind, "strands") == 0) {
        coil_strand_texture_params tp;
        coil_strand_texture_defaults(&tp);
        int seed = 0;
        const coil_param *res = NULL;
        spec specs[] = {
            {"resolution", SPEC_FLOATS, 2, 2, &res, NULL},
            {"strands", SPEC_INT, 1, 100000, &tp.strands, NULL},
            {"minwidth", SPEC_FLOAT, 0.25, 64, &tp.min_width, NULL},
            {"maxwidth", SPEC_FLOAT, 0.25, 64, &tp.max_width, NULL},
            {"brightness", SPEC_FLOAT, 0, 1, &tp.brightness, NULL},
            {"Cs", SPEC_COLOR, 0, 0, &tp.colour, NULL},
            {"colourvariation", SPEC_FLOAT, 0, 1, &tp.colour_variation, NULL},
            {"wave", SPEC_FLOAT, 0, 64, &tp.wave, NULL},
            {"seed", SPEC_INT, 0, INT_MAX, &seed, NULL},
        };
        if ((st = read_specs(p, req, specs, NSPECS(specs))) != COIL_OK) return st;
        if (res) tp.width = (int)fminf(res->floats[0], 1e6f), tp.height = (int)fminf(res->floats[1], 1e6f);
        tp.seed = (unsigned long long)seed;
        if ((st = coil_strand_texture_check(&tp, err, sizeof err)) != COIL_OK) return fail(p, req, NULL, st, "%s", err);
        width = tp.width, height = tp.height, channels = COIL_STRAND_TEXTURE_CHANNELS;
        if ((st = coil_check_memory(p->ctx, (double)width * height * channels * 4.0 * 2.0, req->name)) != COIL_OK)
            return coil_req_check(p, req, st);
        pixels = coil_alloc((size_t)width * height * channels, sizeof *pixels);
        if (!pixels) return fail(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
        coil_strand_texture(&tp, pixels);
    } else if (strcmp(kind, "parting") == 0) {
        coil_parting pt;
        coil_parting_defaults(&pt);
        const char *pattern = "squares";
        const coil_param *cells = NULL, *res = NULL;
        coil_color hair = rgb(0.05f, 0.035f, 0.025f);
        float softness = 0.02f;
        spec specs[] = {
            {"pattern", SPEC_STRING, 0, 0, &pattern, NULL},
            {"cells", SPEC_FLOATS, 2, 2, &cells, NULL},
            {"width", SPEC_FLOAT, 0, 1, &pt.width, NULL},
            {"softness", SPEC_FLOAT, 0, 0.5, &softness, NULL},
            {"Cs", SPEC_COLOR, 0, 0, &hair, NULL},
            {"resolution", SPEC_FLOATS, 2, 2, &res, NULL},
        };
        if ((st = read_specs(p, req, specs, NSPECS(specs))) != COIL_OK) return st;
        if (!coil_parting_kind_from_name(pattern, &pt.kind))
            return fail(p, req, "pattern", COIL_ERROR_INPUT,
                        "unknown pattern \"%s\" (use \"squares\", \"diamonds\", \"hexagons\" or \"strips\")", pattern);
        if (cells) pt.cells_u = (int)fminf(fmaxf(cells->floats[0], 0), 1e6f), pt.cells_v = (int)fminf(fmaxf(cells->floats[1], 0), 1e6f);
        width = 1024, height = 512;
        if (res) width = (int)fminf(fmaxf(res->floats[0], 0), 1e6f), height = (int)fminf(fmaxf(res->floats[1], 0), 1e6f);
        if ((st = coil_parting_check(&pt, err, sizeof err)) != COIL_OK) return fail(p, req, NULL, st, "%s", err);
        if (width < 4 || height < 4 || width > COIL_TEXTURE_MAX_SIZE || height > COIL_TEXTURE_MAX_SIZE)
            return fail(p, req, "resolution", COIL_ERROR_INPUT, "\"resolution\" must be 4..%d pixels each way",
                        COIL_TEXTURE_MAX_SIZE);
        channels = 4;
        if ((st = coil_check_memory(p->ctx, (double)width * height * channels * 4.0 * 2.0, req->name)) != COIL_OK)
            return coil_req_check(p, req, st);
        pixels = coil_alloc((size_t)width * height * channels, sizeof *pixels);
        if (!pixels) return fail(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
        coil_parting_texture(&pt, hair, softness, width, height, pixels);
    } else {
        return fail(p, req, NULL, COIL_ERROR_INPUT, "unknown texture \"%s\" (use \"strands\" or \"parting\")", kind);
    }
    st = coil_texture_register(p->ctx, name, width, height, channels, pixels, COIL_WRAP_PERIODIC, COIL_WRAP_PERIODIC);
    free(pixels);
    return coil_req_check(p, req, st);
}

/* ---- HairCornrow ------------------------------------------------------------------- */

coil_status coil_req_hair_cornrow(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_cornrow_params cp;
    coil_cornrow_params_defaults(&cp);
    coil_head_map map;
    coil_head_map_defaults(&map);
    coil_vec3 c = map.centre, a = map.axis, f = map.front;
    const coil_param *start = NULL, *end = NULL, *us = NULL, *vs = NULL;
    int rows = 0;
    spec specs[] = {
        {"start", SPEC_FLOATS, 3, 3.0 * COIL_CORNROW_MAX_ROWS, &start, NULL},
        {"end", SPEC_FLOATS, 3, 3.0 * COIL_CORNROW_MAX_ROWS, &end, NULL},
        {"u", SPEC_FLOATS, 2, 2, &us, NULL},
        {"v", SPEC_FLOATS, 2, 2, &vs, NULL},
        {"rows", SPEC_INT, 1, COIL_CORNROW_MAX_ROWS, &rows, NULL},
        {"points", SPEC_INT, 2, COIL_CORNROW_MAX_POINTS, &cp.points, NULL},
        {"height", SPEC_FLOAT, 0, 10, &cp.height, NULL},
        MAP_SPECS(c, a, f),
    };
    if ((st = read_specs(p, req, specs, NSPECS(specs))) != COIL_OK) return st;
    if ((st = make_map(p, req, c, a, f, &map)) != COIL_OK) return st;
    int by_map = us || vs;
    if (by_map && (start || end))
        return fail(p, req, us ? "u" : "v", COIL_ERROR_INPUT, "give rows by \"start\"/\"end\" points or by \"u\"/\"v\", not both");
    if (by_map && (!us || !vs || !rows))
        return fail(p, req, NULL, COIL_ERROR_INPUT, "rows on the map need \"u\" [from to], \"v\" [first last] and \"rows\"");
    if (!by_map && (!start || !end))
        return fail(p, req, NULL, COIL_ERROR_INPUT, "needs \"start\" and \"end\" points (or \"u\", \"v\" and \"rows\")");
    int given = 0;
    if (!by_map) {
        if (start->count % 3 || end->count % 3 || start->count != end->count)
            return fail(p, req, "end", COIL_ERROR_INPUT,
                        "\"start\" and \"end\" need the same number of points (3 numbers each)");
        given = start->count / 3;
        if (rows && given != 2)
            return fail(p, req, "rows", COIL_ERROR_INPUT,
                        "with \"rows\", \"start\" and \"end\" are two points each (the ends of the first and last rows)");
        if (!rows) rows = given;
    }
    float *buf = coil_alloc((size_t)rows * 12, sizeof *buf);
    if (!buf) return fail(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
    coil_vec3 *s0 = (coil_vec3 *)buf, *e0 = s0 + rows;
    float *uv0 = buf + 6 * rows, *uv1 = uv0 + 2 * rows;
    for (int r = 0; r < rows; r++) {
        /* Parallel rows: evenly between the first and the last. */
        float t = rows > 1 ? (float)r / (float)(rows - 1) : 0.5f;
        if (by_map) {
            uv0[2 * r] = us->floats[0], uv1[2 * r] = us->floats[1];
            uv0[2 * r + 1] = uv1[2 * r + 1] = vs->floats[0] + (vs->floats[1] - vs->floats[0]) * t;
        } else if (given == rows) {
            s0[r] = ((const coil_vec3 *)start->floats)[r], e0[r] = ((const coil_vec3 *)end->floats)[r];
        } else {
            const coil_vec3 *S = (const coil_vec3 *)start->floats, *E = (const coil_vec3 *)end->floats;
            s0[r] = v3_lerp(S[0], S[1], t);
            e0[r] = v3_lerp(E[0], E[1], t);
        }
    }
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves guides;
    size_t limit = coil_context_memory_limit(p->ctx);
    st = by_map ? coil_cornrow_guides_uv(&b->sdf, &map, uv0, uv1, rows, &cp, limit, &guides, err, sizeof err)
                : coil_cornrow_guides(&b->sdf, &map, s0, e0, rows, &cp, limit, &guides, err, sizeof err);
    free(buf);
    if (st != COIL_OK) return fail(p, req, NULL, st, "%s", err);
    coil_hair_replace_curves(b, &guides);
    return COIL_OK;
}

/* ---- HairParting ------------------------------------------------------------------------ */

/* Straight guides along the head's normal at the cell centres that fall on
 * the scalp, attached to it as HairControlCurves attaches given points. */
static coil_status cell_guides(coil_parser *p, const coil_request *req, coil_hair_block *b,
                               const coil_parting *pt, const coil_head_map *map, float length, int segments)
{
    int n = coil_parting_cell_count(pt);
    size_t limit = coil_context_memory_limit(p->ctx);
    /* Each centre is looked up on the head and against every scalp triangle. */
    if ((double)n * (b->scalp.ntris + 64.0) > MAX_CELL_WORK)
        return fail(p, req, "cells", COIL_ERROR_LIMIT, "%d cells on a scalp of %d triangles are over coil's limit of %g tests",
                    n, b->scalp.ntris, MAX_CELL_WORK);
    double bytes = (double)n * (2 * sizeof(float) + sizeof(int) + (segments + 1.0) * sizeof(coil_vec3));
    if (bytes > (double)limit) return fail(p, req, "cells", COIL_ERROR_LIMIT, "%d cells are over the memory limit", n);
    float *uv = coil_alloc((size_t)n * 2, sizeof *uv);
    int *counts = coil_alloc((size_t)n, sizeof *counts);
    coil_vec3 *P = coil_alloc((size_t)n * (size_t)(segments + 1), sizeof *P);
    if (!uv || !counts || !P) {
        free(uv), free(counts), free(P);
        return fail(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
    }
    coil_parting_cell_centres(pt, uv);
    int kept = 0;
    /* A centre is on the scalp when the nearest scalp point is on the head
     * surface where the ray meets it (within a small fraction of a cell). */
    float tolerance = 0.25f * COIL_PI / (float)(pt->cells_v > pt->cells_u / 2 ? pt->cells_v : pt->cells_u / 2);
    for (int c = 0; c < n; c++) {
        float cu = uv[2 * c], cv = uv[2 * c + 1];
        coil_vec3 q, nrm, bary;
        if (!coil_head_surface_point(&b->sdf, map, coil_head_map_direction(map, cu, cv), &q, &nrm)) continue;
        int tri = coil_scalp_closest(&b->scalp, q, &bary);
        if (tri < 0) continue;
        coil_vec3 on = coil_scalp_point(&b->scalp, tri, bary);
        if (v3_length(v3_sub(on, q)) > tolerance * v3_length(v3_sub(q, map->centre))) continue;
        coil_vec3 root = on, dir = coil_scalp_normal(&b->scalp, tri, bary);
        for (int j = 0; j <= segments; j++)
            P[kept * (segments + 1) + j] = v3_add(root, v3_scale(dir, length * (float)j / (float)segments));
        counts[kept++] = segments + 1;
    }
    free(uv);
    coil_status st = COIL_OK;
    if (kept == 0) st = fail(p, req, NULL, COIL_ERROR_INPUT, "no cell centre falls on the scalp");
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves guides;
    if (st == COIL_OK) {
        st = coil_control_from_points(&b->scalp, kept, counts, P, limit, &guides, err, sizeof err);
        if (st != COIL_OK) st = fail(p, req, NULL, st, "%s", err);
        else coil_hair_replace_curves(b, &guides);
    }
    free(counts), free(P);
    return st;
}

coil_status coil_req_hair_parting(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_parting pt;
    coil_parting_defaults(&pt);
    if (!coil_parting_kind_from_name(req->args[0].string, &pt.kind))
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT,
                                  "unknown pattern \"%s\" (use \"squares\", \"diamonds\", \"hexagons\" or \"strips\")",
                                  req->args[0].string);
    coil_head_map map;
    coil_head_map_defaults(&map);
    coil_vec3 c = map.centre, a = map.axis, f = map.front;
    const coil_param *cells = NULL;
    int layer = 1, guides = 0, segments = 4;
    float lift = 0.002f, length = 0.3f;
    spec specs[] = {
        {"cells", SPEC_FLOATS, 2, 2, &cells, NULL},
        {"layer", SPEC_FLAG, 0, 0, &layer, NULL},
        {"lift", SPEC_FLOAT, 0, 1, &lift, NULL},
        {"guides", SPEC_FLAG, 0, 0, &guides, NULL},
        {"length", SPEC_FLOAT, 1e-6, 100, &length, NULL},
        {"segments", SPEC_INT, 1, COIL_CONTROL_MAX_SEGMENTS, &segments, NULL},
        MAP_SPECS(c, a, f),
    };
    if ((st = read_specs(p, req, specs, NSPECS(specs))) != COIL_OK) return st;
    if ((st = make_map(p, req, c, a, f, &map)) != COIL_OK) return st;
    if (cells) pt.cells_u = (int)fminf(fmaxf(cells->floats[0], 0), 1e6f), pt.cells_v = (int)fminf(fmaxf(cells->floats[1], 0), 1e6f);
    char err[COIL_ERROR_MAX] = "";
    if ((st = coil_parting_check(&pt, err, sizeof err)) != COIL_OK) return fail(p, req, "cells", st, "%s", err);
    if (!b->has_scalp) return fail(p, req, NULL, COIL_ERROR_INPUT, "no scalp yet (HairScalp selects it)");
    if (layer) {
        coil_hair_mesh m;
        memset(&m, 0, sizeof m);
        st = coil_parting_layer((b->has_scalp ? &b->scalp : NULL), &map, lift, coil_context_memory_limit(p->ctx), &m, err, sizeof err);
        if (st == COIL_OK) st = add_mesh(p, req, b, &m, 0);
        else st = fail(p, req, NULL, st, "%s", err);
        coil_hair_mesh_free(&m);
        if (st != COIL_OK) return st;
    }
    if (guides) return cell_guides(p, req, b, &pt, &map, length, segments);
    return COIL_OK;
}

/* ---- HairTwist, HairBraid ------------------------------------------------------------------ */

static coil_status clusters(coil_parser *p, const coil_request *req, coil_wisp_kind kind)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_wisp_params wp;
    coil_wisp_params_defaults(&wp, kind);
    coil_gc_params gc;
    coil_gc_params_defaults(&gc);
    coil_cluster_layers layers;
    coil_cluster_layers_defaults(&layers);
    const coil_param *radii = NULL;
    int seed = 0, angle_given = 0, has_cs = 0;
    float taper = 0.0f, taper_start = 0.0f;
    coil_color colour = p->state.cur.attr.color;
    spec specs[] = {
        {"clusters", SPEC_INT, 1, COIL_WISP_MAX_CURVES, &wp.curves, NULL},
        {"radius", SPEC_FLOAT, 0, 10, &wp.radius, NULL},
        {"twist", SPEC_FLOAT, -360, 360, &wp.twist, NULL},
        {"angle", SPEC_FLOAT, -360, 360, &wp.angle, &angle_given},
        {"samples", SPEC_INT, 1, COIL_WISP_MAX_SAMPLES, &wp.samples, NULL},
        {"flatness", SPEC_FLOAT, 1, 3, &wp.flatness, NULL},
        {"invert", SPEC_FLAG, 0, 0, &wp.invert, NULL},
        {"phase", SPEC_FLOAT, -360, 360, &wp.phase, NULL},
        {"randomphase", SPEC_FLAG, 0, 0, &wp.random_phase, NULL},
        {"seed", SPEC_INT, 0, INT_MAX, &seed, NULL},
        {"taper", SPEC_FLOAT, 0, 1, &taper, NULL},
        {"taperstart", SPEC_FLOAT, 0, 0.999, &taper_start, NULL},
        {"sides", SPEC_INT, 2, COIL_GC_MAX_SIDES, &gc.sides, NULL},
        {"segments", SPEC_INT, 1, COIL_GC_MAX_SEGMENTS, &gc.segments, NULL},
        {"clusterradius", SPEC_FLOAT, 1e-6, 10, &gc.radius, NULL},
        {"layers", SPEC_INT, 1, COIL_CLUSTER_MAX_LAYERS, &layers.count, NULL},
        {"layerradii", SPEC_FLOATS, 1, COIL_CLUSTER_MAX_LAYERS, &radii, NULL},
        {"darkening", SPEC_FLOAT, 0, 1, &layers.darkening, NULL},
        {"Cs", SPEC_COLOR, 0, 0, &colour, &has_cs},
    };
    /* Braids only: flatness and invert. */
    int nspecs = NSPECS(specs);
    if (kind == COIL_WISP_TWIST)
        for (int i = 0; i < req->params.count; i++)
            if (strcmp(req->params.items[i].name, "flatness") == 0 || strcmp(req->params.items[i].name, "invert") == 0)
                return fail(p, req, req->params.items[i].name, COIL_ERROR_INPUT,
                            "\"%s\" is for HairBraid (a twist's wisps are round)", req->params.items[i].name);
    if ((st = read_specs(p, req, specs, nspecs)) != COIL_OK) return st;
    (void)has_cs;
    if (!angle_given) wp.angle = 360.0f / (float)wp.curves;
    wp.seed = (uint64_t)seed;
    wp.taper = gc.taper = taper;
    wp.taper_start = gc.taper_start = taper_start;
    if (radii) {
        if (radii->count != layers.count)
            return fail(p, req, "layerradii", COIL_ERROR_INPUT, "\"layerradii\" needs one radius per layer (%d), got %d",
                        layers.count, radii->count);
        for (int k = 0; k < radii->count; k++) layers.radii[k] = radii->floats[k];
    }
    char err[COIL_ERROR_MAX] = "";
    if ((st = coil_cluster_layers_check(&layers, err, sizeof err)) != COIL_OK) return fail(p, req, "layerradii", st, "%s", err);
    if (!b->has_curves) return fail(p, req, NULL, COIL_ERROR_INPUT, "no guide curves yet (HairControlCurves, HairCornrow or HairParting make them)");
    size_t limit = coil_context_memory_limit(p->ctx);
    coil_hair_curves wisps;
    st = coil_wisp_curves((b->has_curves ? &b->curves : NULL), &wp, limit, &wisps, err, sizeof err);
    if (st != COIL_OK) return fail(p, req, NULL, st, "%s", err);
    coil_hair_mesh m;
    memset(&m, 0, sizeof m);
    st = coil_cluster_build(&wisps, &gc, &layers, colour, b->collide ? &b->sdf : NULL, b->offset, limit, &m, err, sizeof err);
    coil_hair_curves_free(&wisps);
    if (st == COIL_OK) st = add_mesh(p, req, b, &m, 1);
    else st = fail(p, req, NULL, st, "%s", err);
    coil_hair_mesh_free(&m);
    return st;
}

coil_status coil_req_hair_twist(coil_parser *p, const coil_request *req) { return clusters(p, req, COIL_WISP_TWIST); }
coil_status coil_req_hair_braid(coil_parser *p, const coil_request *req) { return clusters(p, req, COIL_WISP_BRAID); }
