/* The straight-hair requests (thesis ch. 3.2, 4.2.2-4.2.6; reference in
 * docs/scene-format.md "Hair", method in docs/hair-straight.md).
 *
 * A HairBegin / HairEnd block holds a hair state: the head mesh (object
 * space), its collision grid, the scalp and the current curves. Each
 * request inside runs one step of src/hair/ on that state; collision with
 * the head follows every step that moves points (unless HairCollision
 * "off"); HairEmit hands the strands to the same builder as the Curves
 * request, placed by the transform at HairBegin and marked as hair so they
 * go into the hair shadow maps (LeBlanc et al. 1991's composite maps).
 *
 * These are coil's own requests, so unknown parameters are errors: a typo
 * must be loud. Every size goes through the context's memory limit. */
#include "scene/hair_requests.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry/mesh_data.h"
#include "hair/control.h"
#include "hair/curves.h"
#include "hair/duplicate.h"
#include "hair/head_sdf.h"
#include "hair/interpolate.h"
#include "hair/polyline.h"
#include "hair/scalp.h"
#include "hair/strands.h"
#include "hair/stray.h"
#include "hair/style.h"
#include "image/image.h"
#include "scene/parser.h"
#include "util/mem.h"

/* Default clearance between hair and head, object units (docs/hair-straight.md). */
#define DEFAULT_OFFSET 0.002f

struct coil_hair_block {
    const char *path;              /* where HairBegin was, for messages (load arena) */
    int line, col;
    int depth;                     /* attribute/transform blocks open at HairBegin */
    coil_mat4 ctm;                 /* object to world at HairBegin: places head and hair */
    coil_mesh_data mesh;           /* the head, object space */
    coil_head_sdf sdf;
    int has_scalp;
    coil_scalp scalp;
    int has_curves;
    coil_hair_curves curves;
    int collide;                   /* HairCollision: on (default) or off */
    float offset;
};

void coil_hair_block_free(coil_hair_block *b)
{
    if (!b) return;
    coil_hair_curves_free(&b->curves);
    coil_scalp_free(&b->scalp);
    coil_head_sdf_free(&b->sdf);
    coil_mesh_data_free(&b->mesh);
    free(b);
}

/* ---- messages ------------------------------------------------------------ */

/* "path:line:col: error: Request: message" at a parameter (or the request). */
static coil_status fail_at(coil_parser *p, const coil_request *req, const char *param, coil_status status,
                           const char *fmt, ...) __attribute__((format(printf, 5, 6)));

static coil_status fail_at(coil_parser *p, const coil_request *req, const char *param, coil_status status,
                           const char *fmt, ...)
{
    char msg[COIL_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    coil_source_pos at = {req->line, req->col};
    if (param) at = coil_param_pos(req, param);
    return coil_parse_error(p, at.line, at.col, status, "%s: %s", req->name, msg);
}

static coil_status fail_arg(coil_parser *p, const coil_request *req, int i, coil_status status, const char *fmt,
                            ...) __attribute__((format(printf, 5, 6)));

static coil_status fail_arg(coil_parser *p, const coil_request *req, int i, coil_status status, const char *fmt,
                            ...)
{
    char msg[COIL_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return coil_parse_error(p, req->args[i].line, req->args[i].col, status, "%s: %s", req->name, msg);
}

/* A library step failed with `err`: report it at the request. */
static coil_status fail_lib(coil_parser *p, const coil_request *req, coil_status status, const char *err)
{
    return fail_at(p, req, NULL, status, "%s", err[0] ? err : "failed");
}

/* ---- parameters ------------------------------------------------------------ */

/* Every parameter must be in `known` (NULL-terminated); `kind` names the
 * variant for the message (HairStyle "gravity"), or NULL. */
static coil_status check_known(coil_parser *p, const coil_request *req, const char *kind,
                               const char *const *known)
{
    for (int i = 0; i < req->params.count; i++) {
        const char *name = req->params.items[i].name;
        int ok = 0;
        for (const char *const *k = known; *k && !ok; k++) ok = strcmp(*k, name) == 0;
        if (ok) continue;
        char list[512] = "";
        size_t n = 0;
        for (const char *const *k = known; *k && n < sizeof list; k++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s\"%s\"", k == known ? "" : ", ", *k);
        char variant[128] = "";
        if (kind) snprintf(variant, sizeof variant, " for \"%s\"", kind);
        coil_source_pos at = req->param_pos[i];
        if (!known[0])
            return coil_parse_error(p, at.line, at.col, COIL_ERROR_INPUT, "%s: unknown parameter \"%s\"%s (it takes none)",
                                    req->name, name, variant);
        return coil_parse_error(p, at.line, at.col, COIL_ERROR_INPUT, "%s: unknown parameter \"%s\"%s (it takes %s)",
                                req->name, name, variant, list);
    }
    return COIL_OK;
}

/* A numeric parameter with exactly n values (n 0: any count); *out NULL when absent. */
static coil_status get_numbers(coil_parser *p, const coil_request *req, const char *name, int n,
                               const coil_param **out)
{
    *out = NULL;
    const coil_param *prm = coil_request_param(req, name, NULL);
    if (!prm) return COIL_OK;
    if (prm->type == COIL_PARAM_STRING || !prm->floats)
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" should be numbers, not strings", name);
    if (n > 0 && prm->count != n)
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" needs %d number%s, got %d", name, n, n == 1 ? "" : "s",
                       prm->count);
    *out = prm;
    return COIL_OK;
}

typedef enum float_bound { ANY_VALUE, AT_LEAST_ZERO, ABOVE_ZERO } float_bound;

/* One number; *v keeps its default when the parameter is absent. */
static coil_status get_float(coil_parser *p, const coil_request *req, const char *name, float_bound bound, float *v)
{
    const coil_param *prm;
    coil_status st = get_numbers(p, req, name, 1, &prm);
    if (st != COIL_OK || !prm) return st;
    float x = prm->floats[0];
    if (bound == AT_LEAST_ZERO && !(x >= 0.0f))
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be >= 0, got %g", name, (double)x);
    if (bound == ABOVE_ZERO && !(x > 0.0f))
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be > 0, got %g", name, (double)x);
    *v = x;
    return COIL_OK;
}

static int integer_in(double x, double lo, double hi) { return x >= lo && x <= hi && x == floor(x); }

static coil_status get_int(coil_parser *p, const coil_request *req, const char *name, int lo, int hi, int *v)
{
    const coil_param *prm;
    coil_status st = get_numbers(p, req, name, 1, &prm);
    if (st != COIL_OK || !prm) return st;
    double x = prm->floats[0];
    if (!integer_in(x, lo, hi))
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be an integer from %d to %d, got %g", name, lo, hi,
                       x);
    *v = (int)x;
    return COIL_OK;
}

static coil_status get_flag(coil_parser *p, const coil_request *req, const char *name, int *v)
{
    const coil_param *prm;
    coil_status st = get_numbers(p, req, name, 1, &prm);
    if (st != COIL_OK || !prm) return st;
    if (prm->floats[0] != 0.0f && prm->floats[0] != 1.0f)
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" must be 0 or 1, got %g", name, (double)prm->floats[0]);
    *v = prm->floats[0] != 0.0f;
    return COIL_OK;
}

static coil_status get_seed(coil_parser *p, const coil_request *req, uint64_t *seed)
{
    int v = (int)*seed;
    coil_status st = get_int(p, req, "seed", 0, INT_MAX, &v);
    if (st == COIL_OK) *seed = (uint64_t)v;
    return st;
}

/* Exactly n numbers into out; *given says whether the parameter was there. */
static coil_status get_floats(coil_parser *p, const coil_request *req, const char *name, int n, float *out,
                              int *given)
{
    const coil_param *prm;
    coil_status st = get_numbers(p, req, name, n, &prm);
    *given = prm != NULL;
    if (st == COIL_OK && prm) memcpy(out, prm->floats, (size_t)n * sizeof *out);
    return st;
}

static coil_status get_vec3(coil_parser *p, const coil_request *req, const char *name, coil_vec3 *v)
{
    float f[3];
    int given;
    coil_status st = get_floats(p, req, name, 3, f, &given);
    if (st == COIL_OK && given) *v = v3(f[0], f[1], f[2]);
    return st;
}

static coil_status get_strings(coil_parser *p, const coil_request *req, const char *name, const coil_param **out)
{
    *out = NULL;
    const coil_param *prm = coil_request_param(req, name, NULL);
    if (!prm) return COIL_OK;
    if (prm->type != COIL_PARAM_STRING || !prm->strings)
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" should be strings, not numbers", name);
    if (prm->count < 1) return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" is empty", name);
    *out = prm;
    return COIL_OK;
}

static coil_status get_string(coil_parser *p, const coil_request *req, const char *name, const char **v)
{
    const coil_param *prm;
    coil_status st = get_strings(p, req, name, &prm);
    if (st != COIL_OK || !prm) return st;
    if (prm->count != 1)
        return fail_at(p, req, name, COIL_ERROR_INPUT, "\"%s\" needs 1 string, got %d", name, prm->count);
    *v = prm->strings[0];
    return COIL_OK;
}

/* ---- the block --------------------------------------------------------------- */

static coil_status open_block(coil_parser *p, const coil_request *req, coil_hair_block **out)
{
    coil_hair_block *b = p->state.hair;
    if (!b) return fail_at(p, req, NULL, COIL_ERROR_INPUT, "outside a hair block (HairBegin ... HairEnd)");
    if (p->state.nblocks < b->depth)
        return fail_at(p, req, NULL, COIL_ERROR_INPUT,
                       "the block holding HairBegin (%s:%d:%d) was closed before HairEnd", b->path, b->line, b->col);
    *out = b;
    return COIL_OK;
}

static coil_status need_curves(coil_parser *p, const coil_request *req, const coil_hair_block *b)
{
    if (b->has_curves) return COIL_OK;
    return fail_at(p, req, NULL, COIL_ERROR_INPUT, "no hair curves yet (HairControlCurves makes them)");
}

static coil_status need_scalp(coil_parser *p, const coil_request *req, const coil_hair_block *b)
{
    if (b->has_scalp) return COIL_OK;
    return fail_at(p, req, NULL, COIL_ERROR_INPUT, "no scalp yet (HairScalp selects it)");
}

static void replace_curves(coil_hair_block *b, coil_hair_curves *curves)
{
    coil_hair_curves_free(&b->curves);
    b->curves = *curves;
    b->has_curves = 1;
    memset(curves, 0, sizeof *curves);
}

coil_status coil_hair_block_view(coil_parser *p, const coil_request *req, coil_hair_view *view)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    view->mesh = &b->mesh;
    view->sdf = &b->sdf;
    view->scalp = b->has_scalp ? &b->scalp : NULL;
    view->curves = b->has_curves ? &b->curves : NULL;
    view->ctm = b->ctm;
    view->collide = b->collide;
    view->offset = b->offset;
    return COIL_OK;
}

void coil_hair_block_set_curves(coil_parser *p, coil_hair_curves *curves) { replace_curves(p->state.hair, curves); }

void coil_hair_place_begin(coil_state *s, coil_mat4 ctm, coil_hair_placement *saved)
{
    saved->ctm = s->cur.ctm;
    saved->hair = s->cur.attr.hair;
    saved->snapshot = s->cur.snapshot;
    s->cur.ctm = ctm;
    if (!saved->hair) {
        s->cur.attr.hair = 1;
        coil_state_touch(s);
    }
}

void coil_hair_place_end(coil_state *s, const coil_hair_placement *saved)
{
    s->cur.ctm = saved->ctm;
    if (!saved->hair) {
        s->cur.attr.hair = 0;
        s->cur.snapshot = saved->snapshot; /* still the snapshot of the unchanged attributes */
    }
}

/* Keeps every point outside the head after a step that moved points. */
static void collide(coil_hair_block *b)
{
    if (b->collide && b->curves.ncurves > 0) coil_style_push_outside(&b->curves, &b->sdf, b->offset);
}

coil_status coil_hair_check_closed(struct coil_parser *p)
{
    const coil_hair_block *b = p->state.hair;
    if (!b) return COIL_OK;
    return coil_fail(p->ctx, COIL_ERROR_INPUT, "%s:%d:%d: error: HairBegin is never closed (no HairEnd before WorldEnd)",
                     b->path, b->line, b->col);
}

static coil_status read_head(coil_parser *p, const coil_request *req, coil_hair_block *b)
{
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    coil_status st;
    if (strcmp(kind, "builtin") == 0) {
        static const char *const known[] = {"detail", NULL};
        int detail = 4;
        if ((st = check_known(p, req, kind, known)) != COIL_OK) return st;
        if ((st = get_int(p, req, "detail", 1, 8, &detail)) != COIL_OK) return st;
        st = coil_head_build(detail, &b->mesh, err, sizeof err);
        if (st != COIL_OK) return fail_lib(p, req, st, err);
    } else if (strcmp(kind, "obj") == 0) {
        /* "filename" as Geometry "obj" spells it, "file" as the hair docs do. */
        static const char *const known[] = {"file", "filename", NULL};
        const char *file = NULL;
        if ((st = check_known(p, req, kind, known)) != COIL_OK) return st;
        if ((st = get_string(p, req, "filename", &file)) != COIL_OK) return st;
        if ((st = get_string(p, req, "file", &file)) != COIL_OK) return st;
        if (!file) return fail_at(p, req, NULL, COIL_ERROR_INPUT, "\"obj\" needs \"file\"");
        const char *path = coil_parse_resolve_path(p, file);
        if (!path) return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
        FILE *f = fopen(path, "rb");
        if (!f) {
            char reason[256];
            if (strerror_r(errno, reason, sizeof reason) != 0) snprintf(reason, sizeof reason, "error %d", errno);
            return fail_at(p, req, coil_request_param(req, "file", NULL) ? "file" : "filename", COIL_ERROR_INPUT,
                           "cannot open '%s': %s", file, reason);
        }
        fclose(f);
        st = coil_obj_read(path, coil_context_memory_limit(p->ctx), &b->mesh, err, sizeof err);
        if (st != COIL_OK) return fail_lib(p, req, st, err);
    } else {
        return fail_arg(p, req, 0, COIL_ERROR_INPUT, "unknown head \"%s\" (coil has \"builtin\" and \"obj\")", kind);
    }
    if (!b->mesh.N && !coil_mesh_compute_normals(&b->mesh))
        return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory for the head's normals");
    st = coil_head_sdf_build(&b->mesh, coil_context_memory_limit(p->ctx), &b->sdf, err, sizeof err);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_begin)
{
    coil_state *s = &p->state;
    if (s->hair)
        return fail_at(p, req, NULL, COIL_ERROR_INPUT, "hair blocks do not nest (HairBegin at %s:%d:%d is open)",
                       s->hair->path, s->hair->line, s->hair->col);
    coil_hair_block *b = coil_calloc(1, sizeof *b);
    const char *path = coil_arena_strdup(s->work, p->path);
    if (!b || !path) {
        free(b);
        return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
    }
    coil_status st = read_head(p, req, b);
    if (st != COIL_OK) {
        coil_hair_block_free(b);
        return st;
    }
    b->path = path;
    b->line = req->line;
    b->col = req->col;
    b->depth = s->nblocks;
    b->ctm = s->cur.ctm;
    b->collide = 1;
    b->offset = DEFAULT_OFFSET;
    s->hair = b;
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_end)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_state *s = &p->state;
    if (s->nblocks > b->depth) {
        const coil_block *open = &s->blocks[s->nblocks - 1];
        return fail_at(p, req, NULL, COIL_ERROR_INPUT, "%s at %d:%d inside the hair block is still open",
                       coil_block_begin_name(open->kind), open->line, open->col);
    }
    coil_hair_block_free(b);
    s->hair = NULL;
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_collision)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    const char *mode = req->args[0].string;
    int on = strcmp(mode, "on") == 0;
    if (!on && strcmp(mode, "off") != 0)
        return fail_arg(p, req, 0, COIL_ERROR_INPUT, "unknown mode \"%s\" (use \"on\" or \"off\")", mode);
    static const char *const known[] = {"offset", NULL};
    if ((st = check_known(p, req, mode, known)) != COIL_OK) return st;
    float offset = b->offset;
    if ((st = get_float(p, req, "offset", AT_LEAST_ZERO, &offset)) != COIL_OK) return st;
    b->collide = on;
    b->offset = offset;
    return COIL_OK;
}

/* ---- HairScalp ------------------------------------------------------------------ */

/* The pixels of an image read into a caller's struct (coil_image_free
 * frees the struct itself, for images the renderer allocates). */
static void free_pixels(coil_image *img)
{
    free(img->rgba);
    free(img->z);
    img->rgba = NULL;
    img->z = NULL;
}

/* A grey mask image as floats, row 0 at the top of the file (t = 0). PNG
 * values are compared as stored (sRGB-encoded, 0..1), EXR values as linear. */
static coil_status read_mask(coil_parser *p, const coil_request *req, const char *file, float **out, int *width,
                             int *height)
{
    *out = NULL;
    const char *path = coil_parse_resolve_path(p, file);
    if (!path) return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
    size_t n = strlen(path);
    int exr = n > 4 && (strcmp(path + n - 4, ".exr") == 0 || strcmp(path + n - 4, ".EXR") == 0);
    coil_image img;
    memset(&img, 0, sizeof img);
    char err[COIL_ERROR_MAX] = "";
    coil_status st = exr ? coil_image_read_exr(path, &img, err, sizeof err) : coil_image_read_png(path, &img, err, sizeof err);
    if (st != COIL_OK) {
        free_pixels(&img);
        return fail_at(p, req, "mask", st, "mask '%s': %s", file, err);
    }
    size_t pixels = (size_t)img.width * (size_t)img.height;
    if ((double)pixels * sizeof(float) > (double)coil_context_memory_limit(p->ctx)) {
        free_pixels(&img);
        return fail_at(p, req, "mask", COIL_ERROR_LIMIT, "mask '%s' is over the memory limit", file);
    }
    float *mask = coil_alloc(pixels ? pixels : 1, sizeof *mask);
    if (!mask) {
        free_pixels(&img);
        return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory for the mask");
    }
    for (size_t i = 0; i < pixels; i++) {
        const float *px = img.rgba + i * 4;
        float a = px[3] > 0.0f ? px[3] : 1.0f;
        float lum = (0.2126f * px[0] + 0.7152f * px[1] + 0.0722f * px[2]) / a;
        mask[i] = exr ? lum : coil_linear_to_srgb(lum);
    }
    *width = img.width;
    *height = img.height;
    free_pixels(&img);
    *out = mask;
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_scalp)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"group", "material", "plane", "cone", "conecentre",
                                        "mask", "parts", "parting", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const coil_param *groups, *materials, *parting;
    if ((st = get_strings(p, req, "group", &groups)) != COIL_OK) return st;
    if ((st = get_strings(p, req, "material", &materials)) != COIL_OK) return st;
    if (groups) sel.groups = groups->strings, sel.ngroups = groups->count;
    if (materials) sel.materials = materials->strings, sel.nmaterials = materials->count;
    float plane[6], cone[4];
    int has_plane, has_cone, has_centre;
    if ((st = get_floats(p, req, "plane", 6, plane, &has_plane)) != COIL_OK) return st;
    if (has_plane) {
        sel.use_plane = 1;
        sel.plane_point = v3(plane[0], plane[1], plane[2]);
        sel.plane_normal = v3(plane[3], plane[4], plane[5]);
    }
    if ((st = get_floats(p, req, "cone", 4, cone, &has_cone)) != COIL_OK) return st;
    if (has_cone) {
        sel.use_cone = 1;
        sel.cone_direction = v3(cone[0], cone[1], cone[2]);
        sel.cone_angle = cone[3];
    }
    float centre[3];
    if ((st = get_floats(p, req, "conecentre", 3, centre, &has_centre)) != COIL_OK) return st;
    if (has_centre) {
        if (!has_cone) return fail_at(p, req, "conecentre", COIL_ERROR_INPUT, "\"conecentre\" needs \"cone\"");
        sel.cone_mode = COIL_SCALP_CONE_FROM_CENTRE;
        sel.cone_centre = v3(centre[0], centre[1], centre[2]);
    }
    const char *parts = "none";
    if ((st = get_string(p, req, "parts", &parts)) != COIL_OK) return st;
    if (strcmp(parts, "group") == 0) sel.part_source = COIL_SCALP_PART_GROUP;
    else if (strcmp(parts, "material") == 0) sel.part_source = COIL_SCALP_PART_MATERIAL;
    else if (strcmp(parts, "none") != 0)
        return fail_at(p, req, "parts", COIL_ERROR_INPUT,
                       "unknown part source \"%s\" (use \"none\", \"group\" or \"material\")", parts);
    if ((st = get_numbers(p, req, "parting", 0, &parting)) != COIL_OK) return st;
    if (parting && (parting->count == 0 || parting->count % 6 != 0))
        return fail_at(p, req, "parting", COIL_ERROR_INPUT,
                       "\"parting\" needs 6 numbers per plane (point, normal), got %d", parting->count);
    const char *mask_file = NULL;
    if ((st = get_string(p, req, "mask", &mask_file)) != COIL_OK) return st;
    float *mask = NULL;
    if (mask_file) {
        st = read_mask(p, req, mask_file, &mask, &sel.mask_width, &sel.mask_height);
        if (st != COIL_OK) return st;
        sel.mask = mask;
    }
    char err[COIL_ERROR_MAX] = "";
    coil_scalp scalp;
    st = coil_scalp_select(&b->mesh, &sel, coil_context_memory_limit(p->ctx), &scalp, err, sizeof err);
    free(mask);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    for (int k = 0; parting && k < parting->count / 6 && st == COIL_OK; k++) {
        const float *q = parting->floats + k * 6;
        st = coil_scalp_split_parts(&scalp, v3(q[0], q[1], q[2]), v3(q[3], q[4], q[5]), err, sizeof err);
    }
    if (st != COIL_OK) {
        coil_scalp_free(&scalp);
        return fail_at(p, req, "parting", st, "%s", err);
    }
    /* Curves name triangles of the old scalp: a new scalp starts over. */
    coil_scalp_free(&b->scalp);
    coil_hair_curves_free(&b->curves);
    b->has_curves = 0;
    b->scalp = scalp;
    b->has_scalp = 1;
    return COIL_OK;
}

/* ---- HairControlCurves ------------------------------------------------------------ */

static coil_status explicit_controls(coil_parser *p, const coil_request *req, coil_hair_block *b,
                                     coil_hair_curves *out)
{
    const coil_param *nv, *P;
    coil_status st = get_numbers(p, req, "nvertices", 0, &nv);
    if (st == COIL_OK) st = get_numbers(p, req, "P", 0, &P);
    if (st != COIL_OK) return st;
    if (nv->count < 1) return fail_at(p, req, "nvertices", COIL_ERROR_INPUT, "\"nvertices\" is empty");
    if (!P) return fail_at(p, req, NULL, COIL_ERROR_INPUT, "\"nvertices\" needs \"P\"");
    int *counts = coil_alloc((size_t)nv->count, sizeof *counts);
    if (!counts) return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
    int64_t total = 0;
    for (int i = 0; i < nv->count; i++) {
        if (!integer_in(nv->floats[i], 2, INT_MAX)) {
            free(counts);
            return fail_at(p, req, "nvertices", COIL_ERROR_INPUT, "curve %d has %g points (each needs at least 2)", i,
                           (double)nv->floats[i]);
        }
        counts[i] = (int)nv->floats[i];
        total += counts[i];
    }
    if (P->count % 3 != 0 || P->count / 3 != total) {
        free(counts);
        return fail_at(p, req, "P", COIL_ERROR_INPUT, "\"P\" has %d numbers, but [nvertices] needs %lld points", P->count,
                       (long long)total);
    }
    char err[COIL_ERROR_MAX] = "";
    st = coil_control_from_points(b->has_scalp ? &b->scalp : NULL, nv->count, counts, (const coil_vec3 *)P->floats,
                                  coil_context_memory_limit(p->ctx), out, err, sizeof err);
    free(counts);
    return st == COIL_OK ? st : fail_lib(p, req, st, err);
}

COIL_HANDLER(coil_req_hair_control_curves)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"length", "segments", "normal", "nvertices", "P", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_hair_curves curves;
    memset(&curves, 0, sizeof curves);
    if (coil_request_param(req, "nvertices", NULL)) {
        static const char *const generated[] = {"length", "segments", "normal"};
        for (int i = 0; i < 3; i++)
            if (coil_request_param(req, generated[i], NULL))
                return fail_at(p, req, generated[i], COIL_ERROR_INPUT,
                               "\"%s\" is for generated curves, not with \"nvertices\"", generated[i]);
        st = explicit_controls(p, req, b, &curves);
        if (st != COIL_OK) return st;
    } else {
        if (coil_request_param(req, "P", NULL))
            return fail_at(p, req, "P", COIL_ERROR_INPUT, "\"P\" needs \"nvertices\"");
        if ((st = need_scalp(p, req, b)) != COIL_OK) return st;
        coil_control_params cp;
        coil_control_params_defaults(&cp);
        const char *normal = "face";
        if ((st = get_float(p, req, "length", ABOVE_ZERO, &cp.length)) != COIL_OK) return st;
        if ((st = get_int(p, req, "segments", 1, COIL_CONTROL_MAX_SEGMENTS, &cp.segments)) != COIL_OK) return st;
        if ((st = get_string(p, req, "normal", &normal)) != COIL_OK) return st;
        if (strcmp(normal, "smooth") == 0) cp.smooth_normal = 1;
        else if (strcmp(normal, "face") != 0)
            return fail_at(p, req, "normal", COIL_ERROR_INPUT, "unknown normal \"%s\" (use \"face\" or \"smooth\")",
                           normal);
        char err[COIL_ERROR_MAX] = "";
        st = coil_control_from_scalp(&b->scalp, &cp, coil_context_memory_limit(p->ctx), &curves, err, sizeof err);
        if (st != COIL_OK) return fail_lib(p, req, st, err);
    }
    replace_curves(b, &curves);
    return COIL_OK;
}

/* ---- HairStyle ------------------------------------------------------------------------ */

static coil_status style_params(coil_parser *p, const coil_request *req, coil_style_op *op)
{
    static const char *const gravity[] = {"direction", "strength", "stiffness", NULL};
    static const char *const comb[] = {"direction", "strength", "falloff", NULL};
    static const char *const curl[] = {"amplitude", "wavelength", "phase", "randomphase", "samples", "seed", NULL};
    static const char *const wave[] = {"direction", "amplitude", "wavelength", "phase", "randomphase",
                                       "samples", "seed", NULL};
    static const char *const length[] = {"range", "seed", NULL};
    static const char *const cut[] = {"length", "plane", "minlength", NULL};
    static const char *const jitter[] = {"amount", "seed", NULL};
    const char *const *known[] = {gravity, comb, curl, wave, length, cut, jitter};
    const char *kind = coil_style_kind_name(op->kind);
    coil_status st = check_known(p, req, kind, known[op->kind]);
    if (st != COIL_OK) return st;
    switch (op->kind) {
    case COIL_STYLE_GRAVITY:
    case COIL_STYLE_COMB:
        if ((st = get_vec3(p, req, "direction", &op->direction)) != COIL_OK) return st;
        if ((st = get_float(p, req, "strength", AT_LEAST_ZERO, &op->strength)) != COIL_OK) return st;
        if ((st = get_float(p, req, "stiffness", AT_LEAST_ZERO, &op->stiffness)) != COIL_OK) return st;
        if ((st = get_float(p, req, "falloff", ABOVE_ZERO, &op->falloff)) != COIL_OK) return st;
        if (op->kind == COIL_STYLE_COMB && !(op->falloff <= 1.0f))
            return fail_at(p, req, "falloff", COIL_ERROR_INPUT, "\"falloff\" must be in (0, 1], got %g",
                           (double)op->falloff);
        break;
    case COIL_STYLE_CURL:
    case COIL_STYLE_WAVE:
        if ((st = get_vec3(p, req, "direction", &op->direction)) != COIL_OK) return st;
        if ((st = get_float(p, req, "amplitude", AT_LEAST_ZERO, &op->amplitude)) != COIL_OK) return st;
        if ((st = get_float(p, req, "wavelength", ABOVE_ZERO, &op->wavelength)) != COIL_OK) return st;
        if ((st = get_float(p, req, "phase", ANY_VALUE, &op->phase)) != COIL_OK) return st;
        if ((st = get_flag(p, req, "randomphase", &op->random_phase)) != COIL_OK) return st;
        if ((st = get_int(p, req, "samples", 4, 64, &op->samples)) != COIL_OK) return st;
        break;
    case COIL_STYLE_LENGTH: {
        float range[2];
        int given;
        if ((st = get_floats(p, req, "range", 2, range, &given)) != COIL_OK) return st;
        if (given && !(range[0] > 0.0f && range[0] <= range[1]))
            return fail_at(p, req, "range", COIL_ERROR_INPUT, "\"range\" [%g %g] must have 0 < min <= max",
                           (double)range[0], (double)range[1]);
        if (given) op->min_factor = range[0], op->max_factor = range[1];
        break;
    }
    case COIL_STYLE_CUT: {
        float plane[6];
        int given;
        if ((st = get_float(p, req, "length", AT_LEAST_ZERO, &op->max_length)) != COIL_OK) return st;
        if ((st = get_float(p, req, "minlength", AT_LEAST_ZERO, &op->min_length)) != COIL_OK) return st;
        if ((st = get_floats(p, req, "plane", 6, plane, &given)) != COIL_OK) return st;
        if (given) {
            op->use_plane = 1;
            op->plane_point = v3(plane[0], plane[1], plane[2]);
            op->plane_normal = v3(plane[3], plane[4], plane[5]);
        }
        break;
    }
    case COIL_STYLE_JITTER:
        if ((st = get_float(p, req, "amount", AT_LEAST_ZERO, &op->amount)) != COIL_OK) return st;
        break;
    }
    return get_seed(p, req, &op->seed);
}

COIL_HANDLER(coil_req_hair_style)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_style_kind kind;
    if (!coil_style_kind_from_name(req->args[0].string, &kind))
        return fail_arg(p, req, 0, COIL_ERROR_INPUT,
                        "unknown style \"%s\" (coil has \"gravity\", \"comb\", \"curl\", \"wave\", \"length\", "
                        "\"cut\", \"jitter\")",
                        req->args[0].string);
    coil_style_op op = coil_style_op_defaults(kind);
    if ((st = style_params(p, req, &op)) != COIL_OK) return st;
    if ((st = need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    st = coil_style_apply(&b->curves, &op, 1, b->collide ? &b->sdf : NULL, b->offset,
                          coil_context_memory_limit(p->ctx), err, sizeof err);
    return st == COIL_OK ? st : fail_lib(p, req, st, err);
}

/* ---- HairDuplicate, HairInterpolate ------------------------------------------------------ */

COIL_HANDLER(coil_req_hair_duplicate)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"seed", "keepcontrols", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_duplicate_params dp;
    coil_duplicate_params_defaults(&dp);
    dp.copies = req->args[0].integer;
    if (dp.copies < 0) return fail_arg(p, req, 0, COIL_ERROR_INPUT, "the number of copies must be >= 0, got %d", dp.copies);
    /* Refused here, before anything is allocated. */
    if (dp.copies > COIL_DUPLICATE_MAX_COPIES)
        return fail_arg(p, req, 0, COIL_ERROR_LIMIT, "%d copies per control curve is over coil's limit of %d",
                        dp.copies, COIL_DUPLICATE_MAX_COPIES);
    if ((st = get_seed(p, req, &dp.seed)) != COIL_OK) return st;
    if ((st = get_flag(p, req, "keepcontrols", &dp.keep_controls)) != COIL_OK) return st;
    if ((st = need_curves(p, req, b)) != COIL_OK) return st;
    if ((st = need_scalp(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_duplicate(&b->curves, &b->scalp, &dp, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    replace_curves(b, &out);
    collide(b);
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_interpolate)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"neighbours", "power", "points", "seed", "keepcontrols", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_interpolate_params ip;
    coil_interpolate_params_defaults(&ip);
    ip.count = req->args[0].integer;
    if (ip.count < 0) return fail_arg(p, req, 0, COIL_ERROR_INPUT, "the number of hairs must be >= 0, got %d", ip.count);
    if ((st = get_int(p, req, "neighbours", 1, COIL_INTERPOLATE_MAX_NEIGHBOURS, &ip.neighbours)) != COIL_OK) return st;
    if ((st = get_float(p, req, "power", ABOVE_ZERO, &ip.power)) != COIL_OK) return st;
    if ((st = get_int(p, req, "points", 0, COIL_INTERPOLATE_MAX_POINTS, &ip.points)) != COIL_OK) return st;
    if (ip.points == 1)
        return fail_at(p, req, "points", COIL_ERROR_INPUT, "\"points\" must be 0 (the controls' most) or at least 2");
    if ((st = get_seed(p, req, &ip.seed)) != COIL_OK) return st;
    if ((st = get_flag(p, req, "keepcontrols", &ip.keep_controls)) != COIL_OK) return st;
    if ((st = need_curves(p, req, b)) != COIL_OK) return st;
    if ((st = need_scalp(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_interpolate(&b->curves, &b->scalp, &ip, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    replace_curves(b, &out);
    collide(b);
    return COIL_OK;
}

/* ---- HairStray --------------------------------------------------------------------------- */

/* Argument i as one hair index. */
static coil_status hair_index(coil_parser *p, const coil_request *req, int i, int *index)
{
    if (req->nargs <= i || req->args[i].count != 1)
        return fail_at(p, req, NULL, COIL_ERROR_INPUT, "\"%s\" needs one hair number after it", req->args[0].string);
    double x = req->args[i].floats[0];
    if (!integer_in(x, 0, INT_MAX))
        return fail_arg(p, req, i, COIL_ERROR_INPUT, "hair number %g is not an integer >= 0", x);
    *index = (int)x;
    return COIL_OK;
}

COIL_HANDLER(coil_req_hair_stray)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    size_t limit = coil_context_memory_limit(p->ctx);
    if (strcmp(kind, "delete") == 0) {
        static const char *const known[] = {NULL};
        if ((st = check_known(p, req, kind, known)) != COIL_OK) return st;
        if (req->nargs != 2)
            return fail_at(p, req, NULL, COIL_ERROR_INPUT, "\"delete\" needs one array of hair numbers");
        if ((st = need_curves(p, req, b)) != COIL_OK) return st;
        const coil_arg *list = &req->args[1];
        int *indices = coil_alloc(list->count > 0 ? (size_t)list->count : 1, sizeof *indices);
        if (!indices) return fail_at(p, req, NULL, COIL_ERROR_NOMEM, "out of memory");
        for (int i = 0; i < list->count; i++) {
            if (!integer_in(list->floats[i], 0, INT_MAX)) {
                free(indices);
                return fail_arg(p, req, 1, COIL_ERROR_INPUT, "hair number %g is not an integer >= 0",
                                (double)list->floats[i]);
            }
            indices[i] = (int)list->floats[i];
        }
        st = coil_hair_delete(&b->curves, indices, list->count, err, sizeof err);
        free(indices);
    } else if (strcmp(kind, "reshape") == 0) {
        static const char *const known[] = {"P", NULL};
        int index = 0;
        const coil_param *P;
        if ((st = check_known(p, req, kind, known)) != COIL_OK) return st;
        if ((st = hair_index(p, req, 1, &index)) != COIL_OK) return st;
        if (req->nargs > 2) return fail_arg(p, req, 2, COIL_ERROR_INPUT, "\"reshape\" takes the points as \"P\"");
        if ((st = get_numbers(p, req, "P", 0, &P)) != COIL_OK) return st;
        if (!P || P->count % 3 != 0)
            return fail_at(p, req, P ? "P" : NULL, COIL_ERROR_INPUT, "\"reshape\" needs \"P\" with 3 numbers per point");
        if ((st = need_curves(p, req, b)) != COIL_OK) return st;
        st = coil_hair_reshape(&b->curves, index, P->count / 3, (const coil_vec3 *)P->floats, limit, err, sizeof err);
    } else if (strcmp(kind, "offset") == 0) {
        static const char *const known[] = {"ramp", NULL};
        int index = 0, ramp = 1;
        if ((st = check_known(p, req, kind, known)) != COIL_OK) return st;
        if ((st = hair_index(p, req, 1, &index)) != COIL_OK) return st;
        if (req->nargs != 3 || req->args[2].count != 3)
            return fail_at(p, req, NULL, COIL_ERROR_INPUT, "\"offset\" needs a hair number and a vector [x y z]");
        if ((st = get_flag(p, req, "ramp", &ramp)) != COIL_OK) return st;
        if ((st = need_curves(p, req, b)) != COIL_OK) return st;
        const float *o = req->args[2].floats;
        st = coil_hair_offset(&b->curves, index, v3(o[0], o[1], o[2]), ramp, err, sizeof err);
    } else {
        return fail_arg(p, req, 0, COIL_ERROR_INPUT, "unknown operation \"%s\" (use \"delete\", \"reshape\" or \"offset\")",
                        kind);
    }
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    collide(b);
    return COIL_OK;
}

/* ---- HairPolyline ------------------------------------------------------------------------ */

COIL_HANDLER(coil_req_hair_polyline)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"segments", "maxangle", "maxsegments", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_polyline_params pp;
    coil_polyline_params_defaults(&pp);
    if ((st = get_int(p, req, "segments", 1, COIL_POLYLINE_MAX_SEGMENTS, &pp.segments)) != COIL_OK) return st;
    if ((st = get_float(p, req, "maxangle", ANY_VALUE, &pp.max_angle)) != COIL_OK) return st;
    if (coil_request_param(req, "maxangle", NULL) && !(pp.max_angle > 0.0f && pp.max_angle < 180.0f))
        return fail_at(p, req, "maxangle", COIL_ERROR_INPUT, "\"maxangle\" must be in (0, 180) degrees, got %g",
                       (double)pp.max_angle);
    if ((st = get_int(p, req, "maxsegments", 1, COIL_POLYLINE_MAX_SEGMENTS, &pp.max_segments)) != COIL_OK) return st;
    if ((st = need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_curves out;
    st = coil_hair_polyline(&b->curves, &pp, coil_context_memory_limit(p->ctx), &out, err, sizeof err);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    replace_curves(b, &out);
    collide(b);
    return COIL_OK;
}

/* ---- HairEmit ------------------------------------------------------------------------------ */

/* Adds the strands as Curves "linear" "nonperiodic" through the Curves
 * builder, placed by the HairBegin transform and marked as hair; the
 * graphics state is as before afterwards. */
static coil_status add_strands(coil_parser *p, const coil_request *req, const coil_hair_block *b,
                               const coil_hair_strands *strands)
{
    coil_curves_input in;
    memset(&in, 0, sizeof in);
    in.ncurves = strands->nstrands;
    in.nverts = strands->npoints;
    in.cubic = 0;
    in.periodic = 0;
    in.basis = COIL_BASIS_BEZIER;
    in.vstep = 1;
    in.P = (const float *)strands->P;
    in.constant_width = 1.0f;
    in.width.data = strands->width; /* linear curves: one varying value per point */
    in.width.storage = COIL_CLASS_VARYING;
    if (strands->Cs) {
        in.Cs.data = (const float *)strands->Cs;
        in.Cs.storage = COIL_CLASS_UNIFORM;
    }
    coil_hair_placement saved;
    coil_hair_place_begin(&p->state, b->ctm, &saved);
    coil_status st = coil_state_add_curves(&p->state, &in, req->name);
    coil_hair_place_end(&p->state, &saved);
    return st == COIL_OK ? st : coil_parse_error_ctx(p, req->line, req->col, st, req->name);
}

COIL_HANDLER(coil_req_hair_emit)
{
    coil_hair_block *b = NULL;
    coil_status st = open_block(p, req, &b);
    if (st != COIL_OK) return st;
    static const char *const known[] = {"rootwidth", "tipwidth", "Cs", "colourvariation", "seed", NULL};
    if ((st = check_known(p, req, NULL, known)) != COIL_OK) return st;
    coil_emit_params ep;
    coil_emit_params_defaults(&ep);
    float cs[3];
    if ((st = get_float(p, req, "rootwidth", AT_LEAST_ZERO, &ep.root_width)) != COIL_OK) return st;
    if ((st = get_float(p, req, "tipwidth", AT_LEAST_ZERO, &ep.tip_width)) != COIL_OK) return st;
    if ((st = get_floats(p, req, "Cs", 3, cs, &ep.use_colour)) != COIL_OK) return st;
    if (ep.use_colour) {
        if (!(cs[0] >= 0.0f && cs[1] >= 0.0f && cs[2] >= 0.0f))
            return fail_at(p, req, "Cs", COIL_ERROR_INPUT, "\"Cs\" must not be negative");
        ep.colour = rgb(cs[0], cs[1], cs[2]);
    }
    if ((st = get_float(p, req, "colourvariation", AT_LEAST_ZERO, &ep.colour_variation)) != COIL_OK) return st;
    if (!(ep.colour_variation <= 1.0f))
        return fail_at(p, req, "colourvariation", COIL_ERROR_INPUT, "\"colourvariation\" must be in 0..1, got %g",
                       (double)ep.colour_variation);
    if (coil_request_param(req, "colourvariation", NULL) && !ep.use_colour)
        return fail_at(p, req, "colourvariation", COIL_ERROR_INPUT, "\"colourvariation\" needs \"Cs\"");
    if ((st = get_seed(p, req, &ep.seed)) != COIL_OK) return st;
    if ((st = need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_strands strands;
    st = coil_hair_emit(&b->curves, &ep, coil_context_memory_limit(p->ctx), &strands, err, sizeof err);
    if (st != COIL_OK) return fail_lib(p, req, st, err);
    st = add_strands(p, req, b, &strands);
    coil_hair_strands_free(&strands);
    return st;
}

/* ---- Attribute "coil" ------------------------------------------------------------------------ */

COIL_HANDLER(coil_req_attribute_coil)
{
    static const char *const known[] = {"hair", NULL};
    coil_status st = check_known(p, req, "coil", known);
    if (st != COIL_OK) return st;
    int hair = p->state.cur.attr.hair;
    if ((st = get_flag(p, req, "hair", &hair)) != COIL_OK) return st;
    if (hair != p->state.cur.attr.hair) {
        p->state.cur.attr.hair = hair;
        coil_state_touch(&p->state);
    }
    return COIL_OK;
}
