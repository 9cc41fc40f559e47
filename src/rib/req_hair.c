/* The straight-hair requests (thesis ch. 3.2, 4.2.2-4.2.6; reference in
 * docs/scene-format.md "Hair", method in docs/hair-straight.md): the block
 * (HairBegin, HairEnd, HairCollision), the scalp, the control curves and
 * HairEmit. The steps that reshape curves are in rib/req_hair_style.c.
 *
 * A HairBegin / HairEnd block holds a hair state: the head mesh (object
 * space), its collision grid, the scalp and the current curves. Each
 * request inside runs one step of src/hair/ on that state; collision with
 * the head follows every step that moves points (unless HairCollision
 * "off"); HairEmit hands the strands to the same builder as the Curves
 * request, placed by the transform at HairBegin and marked as hair so they
 * go into the hair shadow maps (LeBlanc et al. 1991's composite maps).
 *
 * These are coil's own requests, so unknown parameters are errors
 * (COIL_PARAMS_REFUSE): a typo must be loud. Every size goes through the
 * context's memory limit. */
#include "rib/req_hair.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hair/control.h"
#include "hair/strands.h"
#include "hair/style.h"
#include "image/image.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "rib/source.h"
#include "util/mem.h"

/* Default clearance between hair and head, object units (docs/hair-straight.md). */
#define DEFAULT_OFFSET 0.002f

void coil_hair_block_free(coil_hair_block *b)
{
    if (!b) return;
    coil_hair_curves_free(&b->curves);
    coil_scalp_free(&b->scalp);
    coil_head_sdf_free(&b->sdf);
    coil_mesh_data_free(&b->mesh);
    free(b);
}

coil_status coil_hair_step_error(coil_parser *p, const coil_request *req, coil_status status, const char *err)
{
    return coil_req_error(p, req, status, "%s", err[0] ? err : "failed");
}

coil_status coil_hair_open_block(coil_parser *p, const coil_request *req, coil_hair_block **out)
{
    coil_hair_block *b = p->hair;
    if (!b) return coil_req_error(p, req, COIL_ERROR_INPUT, "outside a hair block (HairBegin ... HairEnd)");
    if (p->state.nblocks < b->depth)
        return coil_req_error(p, req, COIL_ERROR_INPUT,
                              "the block holding HairBegin (%s:%d:%d) was closed before HairEnd", b->path, b->line,
                              b->col);
    *out = b;
    return COIL_OK;
}

coil_status coil_hair_need_curves(coil_parser *p, const coil_request *req, const coil_hair_block *b)
{
    if (b->has_curves) return COIL_OK;
    return coil_req_error(p, req, COIL_ERROR_INPUT, "no hair curves yet (HairControlCurves makes them)");
}

coil_status coil_hair_need_scalp(coil_parser *p, const coil_request *req, const coil_hair_block *b)
{
    if (b->has_scalp) return COIL_OK;
    return coil_req_error(p, req, COIL_ERROR_INPUT, "no scalp yet (HairScalp selects it)");
}

void coil_hair_replace_curves(coil_hair_block *b, coil_hair_curves *curves)
{
    coil_hair_curves_free(&b->curves);
    b->curves = *curves;
    b->has_curves = 1;
    memset(curves, 0, sizeof *curves);
}

void coil_hair_collide(coil_hair_block *b)
{
    if (b->collide && b->curves.ncurves > 0) coil_style_push_outside(&b->curves, &b->sdf, b->offset);
}

coil_status coil_hair_check_closed(coil_parser *p)
{
    const coil_hair_block *b = p->hair;
    if (!b) return COIL_OK;
    return coil_fail_at(p->ctx, COIL_ERROR_INPUT, b->path, b->line, b->col,
                        "HairBegin is never closed (no HairEnd before WorldEnd)");
}

/* ---- HairBegin, HairEnd, HairCollision --------------------------------------- */

static coil_status read_head(coil_parser *p, const coil_request *req, coil_hair_block *b)
{
    const char *kind = req->args[0].string;
    char err[COIL_ERROR_MAX] = "";
    coil_status st;
    if (strcmp(kind, "builtin") == 0) {
        int detail = 4;
        const coil_param_spec specs[] = {{"detail", COIL_SPEC_INT, .lo = 1, .hi = 8, .dest = &detail}};
        if ((st = coil_read_params(p, req, kind, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
        st = coil_rib_builtin_head(p, detail, &b->mesh);
        if (st != COIL_OK) return coil_req_check(p, req, st);
    } else if (strcmp(kind, "obj") == 0) {
        /* "filename" as Geometry "obj" spells it, "file" as the hair docs do. */
        const char *file = NULL;
        const coil_param_spec specs[] = {
            {"filename", COIL_SPEC_STRING, .dest = &file},
            {"file", COIL_SPEC_STRING, .dest = &file},
        };
        if ((st = coil_read_params(p, req, kind, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
        if (!file) return coil_req_error(p, req, COIL_ERROR_INPUT, "\"obj\" needs \"file\"");
        const char *path = coil_rib_resolve_path(p, file);
        if (!path) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
        FILE *f = fopen(path, "rb");
        if (!f) {
            char reason[256];
            if (strerror_r(errno, reason, sizeof reason) != 0) snprintf(reason, sizeof reason, "error %d", errno);
            return coil_req_param_error(p, req, coil_request_param(req, "file", NULL) ? "file" : "filename",
                                        COIL_ERROR_INPUT, "cannot open '%s': %s", file, reason);
        }
        fclose(f);
        st = coil_obj_read(p->ctx, path, &b->mesh);
        if (st == COIL_OK && !coil_scene_note_input(p->state.scene, path)) st = coil_fail_nomem(p->ctx, "HairBegin");
        if (st != COIL_OK) return coil_req_check(p, req, st);
    } else {
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "unknown head \"%s\" (coil has \"builtin\" and \"obj\")",
                                  kind);
    }
    if (!b->mesh.N && !coil_mesh_compute_normals(&b->mesh))
        return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory for the head's normals");
    st = coil_head_sdf_build(&b->mesh, coil_context_memory_limit(p->ctx), &b->sdf, err, sizeof err);
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    b->sdf.threads = coil_context_threads(p->ctx); /* collision on the render's threads */
    return COIL_OK;
}

coil_status coil_req_hair_begin(coil_parser *p, const coil_request *req)
{
    if (p->hair)
        return coil_req_error(p, req, COIL_ERROR_INPUT, "hair blocks do not nest (HairBegin at %s:%d:%d is open)",
                              p->hair->path, p->hair->line, p->hair->col);
    coil_hair_block *b = coil_calloc(1, sizeof *b);
    const char *path = coil_arena_strdup(&p->work, p->path);
    if (!b || !path) {
        free(b);
        return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    }
    coil_status st = read_head(p, req, b);
    if (st != COIL_OK) {
        coil_hair_block_free(b);
        return st;
    }
    b->path = path;
    b->line = req->line;
    b->col = req->col;
    b->depth = p->state.nblocks;
    b->ctm = p->state.cur.ctm;
    b->collide = 1;
    b->offset = DEFAULT_OFFSET;
    p->hair = b;
    return COIL_OK;
}

coil_status coil_req_hair_end(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    if ((st = coil_read_params(p, req, NULL, NULL, 0, COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    const coil_state *s = &p->state;
    if (s->nblocks > b->depth) {
        const coil_block *open = &s->blocks[s->nblocks - 1];
        return coil_req_error(p, req, COIL_ERROR_INPUT, "%s at %d:%d inside the hair block is still open",
                              coil_block_begin_name(open->kind), open->line, open->col);
    }
    coil_hair_block_free(b);
    p->hair = NULL;
    return COIL_OK;
}

coil_status coil_req_hair_collision(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    const char *mode = req->args[0].string;
    int on = strcmp(mode, "on") == 0;
    if (!on && strcmp(mode, "off") != 0)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "unknown mode \"%s\" (use \"on\" or \"off\")", mode);
    float offset = b->offset;
    const coil_param_spec specs[] = {{"offset", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &offset}};
    if ((st = coil_read_params(p, req, mode, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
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
    const char *path = coil_rib_resolve_path(p, file);
    if (!path) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    coil_display_format format = COIL_DISPLAY_PNG;
    (void)coil_display_format_for_path(path, &format); /* anything else is read as PNG */
    coil_image img;
    memset(&img, 0, sizeof img);
    char err[COIL_ERROR_MAX] = "";
    coil_status st = format == COIL_DISPLAY_EXR ? coil_image_read_exr(p->ctx, path, &img)
                                                : coil_image_read_png(p->ctx, path, &img);
    if (st == COIL_OK && !coil_scene_note_input(p->state.scene, path)) st = coil_fail_nomem(p->ctx, "mask");
    if (st != COIL_OK) {
        snprintf(err, sizeof err, "%s", coil_context_error(p->ctx));
        free_pixels(&img);
        return coil_req_param_error(p, req, "mask", st, "mask '%s': %s", file, err);
    }
    size_t pixels = (size_t)img.width * (size_t)img.height;
    if ((double)pixels * sizeof(float) > (double)coil_context_memory_limit(p->ctx)) {
        free_pixels(&img);
        return coil_req_param_error(p, req, "mask", COIL_ERROR_LIMIT, "mask '%s' is over the memory limit", file);
    }
    float *mask = coil_alloc(pixels ? pixels : 1, sizeof *mask);
    if (!mask) {
        free_pixels(&img);
        return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory for the mask");
    }
    for (size_t i = 0; i < pixels; i++) {
        const float *px = img.rgba + i * 4;
        float a = px[3] > 0.0f ? px[3] : 1.0f;
        float lum = (0.2126f * px[0] + 0.7152f * px[1] + 0.0722f * px[2]) / a;
        mask[i] = format == COIL_DISPLAY_EXR ? lum : coil_linear_to_srgb(lum);
    }
    *width = img.width;
    *height = img.height;
    free_pixels(&img);
    *out = mask;
    return COIL_OK;
}

coil_status coil_req_hair_scalp(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const coil_param *groups = NULL, *materials = NULL, *parting = NULL;
    float plane[6], cone[4], centre[3];
    int has_plane = 0, has_cone = 0, has_centre = 0;
    const char *parts = "none", *mask_file = NULL;
    const coil_param_spec specs[] = {
        {"group", COIL_SPEC_STRINGS, .dest = &groups},
        {"material", COIL_SPEC_STRINGS, .dest = &materials},
        {"plane", COIL_SPEC_FLOATS, .count = 6, .dest = plane, .given = &has_plane},
        {"cone", COIL_SPEC_FLOATS, .count = 4, .dest = cone, .given = &has_cone},
        {"conecentre", COIL_SPEC_FLOATS, .count = 3, .dest = centre, .given = &has_centre},
        {"mask", COIL_SPEC_STRING, .dest = &mask_file},
        {"parts", COIL_SPEC_STRING, .dest = &parts},
        {"parting", COIL_SPEC_NUMBERS, .dest = &parting},
    };
    if ((st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    if (groups) sel.groups = groups->strings, sel.ngroups = groups->count;
    if (materials) sel.materials = materials->strings, sel.nmaterials = materials->count;
    if (has_plane) {
        sel.use_plane = 1;
        sel.plane_point = v3(plane[0], plane[1], plane[2]);
        sel.plane_normal = v3(plane[3], plane[4], plane[5]);
    }
    if (has_cone) {
        sel.use_cone = 1;
        sel.cone_direction = v3(cone[0], cone[1], cone[2]);
        sel.cone_angle = cone[3];
    }
    if (has_centre) {
        if (!has_cone)
            return coil_req_param_error(p, req, "conecentre", COIL_ERROR_INPUT, "\"conecentre\" needs \"cone\"");
        sel.cone_mode = COIL_SCALP_CONE_FROM_CENTRE;
        sel.cone_centre = v3(centre[0], centre[1], centre[2]);
    }
    if (strcmp(parts, "group") == 0) sel.part_source = COIL_SCALP_PART_GROUP;
    else if (strcmp(parts, "material") == 0) sel.part_source = COIL_SCALP_PART_MATERIAL;
    else if (strcmp(parts, "none") != 0)
        return coil_req_param_error(p, req, "parts", COIL_ERROR_INPUT,
                                    "unknown part source \"%s\" (use \"none\", \"group\" or \"material\")", parts);
    if (parting && (parting->count == 0 || parting->count % 6 != 0))
        return coil_req_param_error(p, req, "parting", COIL_ERROR_INPUT,
                                    "\"parting\" needs 6 numbers per plane (point, normal), got %d", parting->count);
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
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    for (int k = 0; parting && k < parting->count / 6 && st == COIL_OK; k++) {
        const float *q = parting->floats + k * 6;
        st = coil_scalp_split_parts(&scalp, v3(q[0], q[1], q[2]), v3(q[3], q[4], q[5]), err, sizeof err);
    }
    if (st != COIL_OK) {
        coil_scalp_free(&scalp);
        return coil_req_param_error(p, req, "parting", st, "%s", err);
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

static int integer_in(double x, double lo, double hi) { return x >= lo && x <= hi && x == floor(x); }

static coil_status explicit_controls(coil_parser *p, const coil_request *req, coil_hair_block *b,
                                     const coil_param *nv, const coil_param *P, coil_hair_curves *out)
{
    if (nv->count < 1) return coil_req_param_error(p, req, "nvertices", COIL_ERROR_INPUT, "\"nvertices\" is empty");
    if (!P) return coil_req_error(p, req, COIL_ERROR_INPUT, "\"nvertices\" needs \"P\"");
    int *counts = coil_alloc((size_t)nv->count, sizeof *counts);
    if (!counts) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    int64_t total = 0;
    for (int i = 0; i < nv->count; i++) {
        if (!integer_in(nv->floats[i], 2, INT_MAX)) {
            free(counts);
            return coil_req_param_error(p, req, "nvertices", COIL_ERROR_INPUT,
                                        "curve %d has %g points (each needs at least 2)", i, (double)nv->floats[i]);
        }
        counts[i] = (int)nv->floats[i];
        total += counts[i];
    }
    if (P->count % 3 != 0 || P->count / 3 != total) {
        free(counts);
        return coil_req_param_error(p, req,
                                    "P", COIL_ERROR_INPUT, "\"P\" has %d numbers, but [nvertices] needs %lld points",
                                    P->count, (long long)total);
    }
    char err[COIL_ERROR_MAX] = "";
    coil_status st = coil_control_from_points(b->has_scalp ? &b->scalp : NULL, nv->count, counts,
                                              (const coil_vec3 *)P->floats, coil_context_memory_limit(p->ctx), out,
                                              err, sizeof err);
    free(counts);
    return st == COIL_OK ? st : coil_hair_step_error(p, req, st, err);
}

coil_status coil_req_hair_control_curves(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_control_params cp;
    coil_control_params_defaults(&cp);
    const char *normal = "face";
    const coil_param *nv = NULL, *P = NULL;
    const coil_param_spec specs[] = {
        {"length", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &cp.length},
        {"segments", COIL_SPEC_INT, .lo = 1, .hi = COIL_CONTROL_MAX_SEGMENTS, .dest = &cp.segments},
        {"normal", COIL_SPEC_STRING, .dest = &normal},
        {"nvertices", COIL_SPEC_NUMBERS, .dest = &nv},
        {"P", COIL_SPEC_NUMBERS, .dest = &P},
    };
    if ((st = coil_check_param_names(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    coil_hair_curves curves;
    memset(&curves, 0, sizeof curves);
    if (coil_request_param(req, "nvertices", NULL)) {
        static const char *const generated[] = {"length", "segments", "normal"};
        for (int i = 0; i < 3; i++)
            if (coil_request_param(req, generated[i], NULL))
                return coil_req_param_error(p, req, generated[i], COIL_ERROR_INPUT,
                                            "\"%s\" is for generated curves, not with \"nvertices\"", generated[i]);
        if ((st = coil_read_param_values(p, req, specs + 3, 2)) != COIL_OK) return st;
        st = explicit_controls(p, req, b, nv, P, &curves);
        if (st != COIL_OK) return st;
    } else {
        if (coil_request_param(req, "P", NULL))
            return coil_req_param_error(p, req, "P", COIL_ERROR_INPUT, "\"P\" needs \"nvertices\"");
        if ((st = coil_hair_need_scalp(p, req, b)) != COIL_OK) return st;
        if ((st = coil_read_param_values(p, req, specs, 3)) != COIL_OK) return st;
        if (strcmp(normal, "smooth") == 0) cp.smooth_normal = 1;
        else if (strcmp(normal, "face") != 0)
            return coil_req_param_error(p, req, "normal", COIL_ERROR_INPUT,
                                        "unknown normal \"%s\" (use \"face\" or \"smooth\")", normal);
        char err[COIL_ERROR_MAX] = "";
        st = coil_control_from_scalp(&b->scalp, &cp, coil_context_memory_limit(p->ctx), &curves, err, sizeof err);
        if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    }
    coil_hair_replace_curves(b, &curves);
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
    return coil_req_check(p, req, st);
}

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

coil_status coil_req_hair_emit(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_emit_params ep;
    coil_emit_params_defaults(&ep);
    float cs[3];
    int has_variation = 0;
    const coil_param_spec specs[] = {
        {"rootwidth", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &ep.root_width},
        {"tipwidth", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &ep.tip_width},
        {"Cs", COIL_SPEC_FLOATS, .count = 3, .dest = cs, .given = &ep.use_colour},
        {"colourvariation", COIL_SPEC_FLOAT, .bound = COIL_BOUND_AT_LEAST_ZERO, .dest = &ep.colour_variation,
         .given = &has_variation},
        {"seed", COIL_SPEC_SEED, .dest = &ep.seed},
    };
    if ((st = coil_read_params(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    if (ep.use_colour) {
        if (!(cs[0] >= 0.0f && cs[1] >= 0.0f && cs[2] >= 0.0f))
            return coil_req_param_error(p, req, "Cs", COIL_ERROR_INPUT, "\"Cs\" must not be negative");
        ep.colour = rgb(cs[0], cs[1], cs[2]);
    }
    if (!(ep.colour_variation <= 1.0f))
        return coil_req_param_error(p, req, "colourvariation", COIL_ERROR_INPUT,
                                    "\"colourvariation\" must be in 0..1, got %g", (double)ep.colour_variation);
    if (has_variation && !ep.use_colour)
        return coil_req_param_error(p, req, "colourvariation", COIL_ERROR_INPUT, "\"colourvariation\" needs \"Cs\"");
    if ((st = coil_hair_need_curves(p, req, b)) != COIL_OK) return st;
    char err[COIL_ERROR_MAX] = "";
    coil_hair_strands strands;
    st = coil_hair_emit(&b->curves, &ep, coil_context_memory_limit(p->ctx), &strands, err, sizeof err);
    if (st != COIL_OK) return coil_hair_step_error(p, req, st, err);
    st = add_strands(p, req, b, &strands);
    coil_hair_strands_free(&strands);
    return st;
}
