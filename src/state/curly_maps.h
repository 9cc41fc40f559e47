/* The curly maps of a stack of layers as textures (docs/hair-curly.md):
 * generated in memory and registered in the context's texture cache, or
 * written once to OpenEXR files (`coil curlymap`) and read back by name.
 * Both routes hold the same pixels for the same parameters. */
#ifndef COIL_STATE_CURLY_MAPS_H
#define COIL_STATE_CURLY_MAPS_H

#include <stddef.h>
#include "coil/coil.h"
#include "hair/curly_map.h"

typedef enum coil_curly_map_kind { COIL_CURLY_OPACITY, COIL_CURLY_TANGENT } coil_curly_map_kind;

/* The name of layer k's (1..n) map: "<prefix>.opacity.<k>" or
 * "<prefix>.tangent.<k>", with ".exr" when `file` is set (k has at least
 * two digits). Returns 0 when it does not fit in buf. */
int coil_curly_map_name(char *buf, size_t size, const char *prefix, coil_curly_map_kind kind, int k, int file);

/* Generates the maps of layers 1..nlayers and registers them in ctx's
 * texture cache under coil_curly_map_name(prefix, kind, k, 0): opacity one
 * channel, tangent three ((T + 1) / 2), both periodic. Refuses before any
 * work: bad parameters, nlayers outside 1..256 (COIL_ERROR_INPUT/LIMIT);
 * maps over ctx's memory limit (COIL_ERROR_LIMIT). Messages in err. */
coil_status coil_curly_maps_register(coil_context *ctx, const char *prefix, const coil_curly_params *params,
                                     int nlayers, char *err, size_t errlen);

/* The same maps written as OpenEXR files coil_curly_map_name(prefix, kind,
 * k, 1): the opacity map grey in R, G and B; the tangent map (T + 1) / 2 in
 * R, G, B (HALF, which the maps are rounded to); ctx's memory limit. A file
 * that cannot be written is COIL_ERROR_IO. */
coil_status coil_curly_maps_write(coil_context *ctx, const char *prefix, const coil_curly_params *params,
                                  int nlayers, char *err, size_t errlen);

#endif
