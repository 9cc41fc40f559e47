/* MakeTexture (RI Spec 3.2, section 8.1): an image made into a tiled,
 * mip-mapped OpenEXR texture at once, while the scene loads
 * (coil_make_texture, texture/texfile.c; docs/textures.md). */
#include <math.h>
#include <string.h>

#include "coil/texture.h"
#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/params.h"

static const char *const filter_names[] = {"box", "triangle", "catmull-rom", "gaussian", "sinc",
                                           "RiBoxFilter", "RiTriangleFilter", "RiCatmullRomFilter",
                                           "RiGaussianFilter", "RiSincFilter"};

static int wrap_mode(const char *name, coil_texture_wrap *out)
{
    static const struct { const char *name; coil_texture_wrap wrap; } modes[] = {
        {"periodic", COIL_WRAP_PERIODIC}, {"clamp", COIL_WRAP_CLAMP}, {"black", COIL_WRAP_BLACK}};
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++)
        if (strcmp(name, modes[i].name) == 0) {
            *out = modes[i].wrap;
            return 1;
        }
    return 0;
}

coil_status coil_req_make_texture(coil_parser *p, const coil_request *req)
{
    const char *in = req->args[0].string, *out = req->args[1].string;
    if (!in[0] || !out[0]) return coil_req_arg_error(p, req, in[0] ? 1 : 0, COIL_ERROR_INPUT, "empty file name");
    coil_texture_wrap wrap[2];
    for (int k = 0; k < 2; k++)
        if (!wrap_mode(req->args[2 + k].string, &wrap[k]))
            return coil_req_arg_error(p, req, 2 + k, COIL_ERROR_INPUT,
                                      "%s is \"periodic\", \"clamp\" or \"black\", not \"%s\"", k ? "twrap" : "swrap",
                                      req->args[2 + k].string);
    const char *filter = req->args[4].string;
    int known = 0;
    for (size_t i = 0; i < sizeof filter_names / sizeof filter_names[0]; i++) known |= strcmp(filter, filter_names[i]) == 0;
    if (!known)
        return coil_req_arg_error(p, req, 4, COIL_ERROR_INPUT,
                                  "unknown filter \"%s\" (box, triangle, catmull-rom, gaussian, sinc)", filter);
    for (int k = 5; k < 7; k++)
        if (!(req->args[k].number >= 0.0f && req->args[k].number <= 64.0f))
            return coil_req_arg_error(p, req, k, COIL_ERROR_INPUT, "%s must be 0..64 (0: the filter's own width)",
                                      k == 5 ? "swidth" : "twidth");
    /* RenderMan's MakeTexture takes renderer-specific parameters: coil has none. */
    coil_status st = coil_read_params(p, req, NULL, NULL, 0, COIL_PARAMS_WARN);
    if (st != COIL_OK) return st;
    return coil_req_check(p, req,
                          coil_make_texture(p->ctx, in, out, wrap[0], wrap[1], filter, req->args[5].number,
                                            req->args[6].number));
}
