/* HairLayers (docs/scene-format.md "Hair", method docs/hair-curly.md):
 * natural curly hair as concentric textured layers over the hair block's
 * scalp (thesis 3.1, 4.2.1, 5.4.1). The work is state/hair_layers.c's; this
 * reads the request. Counts are refused as limits before anything is
 * allocated, so the request's work is bounded by its numbers. */
#include <stdio.h>
#include <string.h>

#include "hair/curly_map.h"
#include "hair/layers.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"
#include "rib/req_hair.h"
#include "rib/source.h"
#include "state/hair_layers.h"
#include "util/mem.h"

coil_status coil_req_hair_layers(coil_parser *p, const coil_request *req)
{
    coil_hair_block *b = NULL;
    coil_status st = coil_hair_open_block(p, req, &b);
    if (st != COIL_OK) return st;
    coil_hair_layers_request r;
    coil_hair_layers_request_defaults(&r);
    coil_curly_params *m = &r.maps;
    int has_colourramp = 0, has_maps = 0;
    const coil_param *colors = NULL;
    const char *maps = NULL, *name = NULL;
    const coil_param_spec specs[] = {
        {"height", COIL_SPEC_FLOAT, .bound = COIL_BOUND_ABOVE_ZERO, .dest = &r.height},
        {"tile", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 1e-6, .hi = 1e6, .dest = &r.tile},
        {"density", COIL_SPEC_INT, .lo = 1, .hi = COIL_CURLY_MAX_DENSITY, .dest = &m->density},
        {"curlradius", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 0, .hi = 0.5, .dest = &m->curl_radius},
        {"curlfrequency", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 0, .hi = COIL_CURLY_MAX_TURNS,
         .dest = &m->curl_frequency},
        {"strandradius", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 1e-6, .hi = 0.05, .dest = &m->strand_radius},
        {"depth", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 1e-6, .hi = 100, .dest = &m->depth},
        {"slice", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 1e-6, .hi = 1, .dest = &m->slice},
        {"lengthvariation", COIL_SPEC_FLOAT, .bound = COIL_BOUND_RANGE, .lo = 0, .hi = 1, .dest = &m->length_variation},
        {"resolution", COIL_SPEC_INT, .lo = 8, .hi = COIL_CURLY_MAX_RESOLUTION, .dest = &m->resolution},
        {"seed", COIL_SPEC_SEED, .dest = &m->seed},
        {"colourramp", COIL_SPEC_FLOATS, .count = 2, .dest = r.ramp, .given = &has_colourramp},
        {"layercolors", COIL_SPEC_NUMBERS, .dest = &colors},
        {"maps", COIL_SPEC_STRING, .dest = &maps, .given = &has_maps},
        {"name", COIL_SPEC_STRING, .dest = &name},
        {"shapemap", COIL_SPEC_STRING, .dest = &r.shapemap},
        {"softedge", COIL_SPEC_FLAG, .dest = &r.soft_edge},
    };
    if ((st = coil_check_param_names(p, req, NULL, specs, COIL_SPECS(specs), COIL_PARAMS_REFUSE)) != COIL_OK) return st;
    /* The count first, before any parameter is read or anything made. */
    r.nlayers = req->args[0].integer;
    if (r.nlayers < 1)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_INPUT, "the number of layers must be at least 1, got %d",
                                  r.nlayers);
    if (r.nlayers > COIL_HAIR_LAYERS_MAX)
        return coil_req_arg_error(p, req, 0, COIL_ERROR_LIMIT, "%d layers is over coil's limit of %d", r.nlayers,
                                  COIL_HAIR_LAYERS_MAX);
    if ((st = coil_read_param_values(p, req, specs, COIL_SPECS(specs))) != COIL_OK) return st;
    if (has_colourramp && !(r.ramp[0] >= 0.0f && r.ramp[1] >= 0.0f))
        return coil_req_param_error(p, req, "colourramp", COIL_ERROR_INPUT, "\"colourramp\" factors must be >= 0");
    if (colors) {
        if (colors->count != 3 * r.nlayers)
            return coil_req_param_error(p, req, "layercolors", COIL_ERROR_INPUT,
                                        "\"layercolors\" needs 3 numbers per layer (%d), got %d", 3 * r.nlayers,
                                        colors->count);
        for (int i = 0; i < colors->count; i++)
            if (!(colors->floats[i] >= 0.0f))
                return coil_req_param_error(p, req, "layercolors", COIL_ERROR_INPUT,
                                            "\"layercolors\" must not be negative");
        r.colors = (const coil_color *)colors->floats;
    }
    if ((st = coil_hair_need_scalp(p, req, b)) != COIL_OK) return st;
    if (has_maps) {
        r.files = coil_rib_resolve_path(p, maps);
        if (!r.files) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    }
    if (r.shapemap) {
        r.shapemap = coil_rib_resolve_path(p, r.shapemap);
        if (!r.shapemap) return coil_req_error(p, req, COIL_ERROR_NOMEM, "out of memory");
    }
    /* Generated maps are named after the request's place, so that two
     * HairLayers in one scene keep theirs apart. */
    char unique[1024];
    if (!name) {
        snprintf(unique, sizeof unique, "curly:%s:%d:%d", p->path, req->line, req->col);
        name = unique;
    }
    r.name = name;
    char err[COIL_ERROR_MAX] = "";
    st = coil_hair_layers_add(&p->state, &b->ctm, &b->mesh, &b->scalp, &r, err, sizeof err);
    return st == COIL_OK ? st : coil_hair_step_error(p, req, st, err);
}
