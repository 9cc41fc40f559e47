/* HairLayers: natural curly hair as concentric textured layers over the
 * scalp of a hair block (thesis 3.1, 4.2.1, 5.4.1; docs/hair-curly.md).
 * Builds the layers (hair/layers.h), makes or finds their curly maps
 * (state/curly_maps.h) and adds one mesh per layer to the scene, each with
 * its own "hairlayer" surface (its maps) and colour (the ramp), placed by
 * the hair block's transform and marked as hair, so the layers go into
 * the hair shadow maps with their opacity. */
#ifndef COIL_STATE_HAIR_LAYERS_H
#define COIL_STATE_HAIR_LAYERS_H

#include "geometry/mesh_data.h"
#include "hair/curly_map.h"
#include "hair/scalp.h"
#include "state/state.h"

typedef struct coil_hair_layers_request {
    int nlayers;               /* n; default 20 */
    float height;              /* h, object units; default 0.05 */
    float tile;                /* map repeats over s and t; default 16 */
    coil_curly_params maps;    /* the maps' splines */
    float ramp[2];             /* colour factor of the lowest and the top layer; default 0.3 1 */
    const coil_color *colors;  /* NULL, or nlayers explicit layer colours (the ramp is then unused) */
    const char *files;         /* NULL: generate; else the maps' file prefix (resolved), see coil curlymap */
    const char *name;          /* texture-name prefix of generated maps (unique per request) */
    const char *shapemap;      /* NULL: the surface's own "shapemap" */
    int soft_edge;             /* 1 (default): opacity fades to 0 at the scalp's border */
} coil_hair_layers_request;

void coil_hair_layers_request_defaults(coil_hair_layers_request *req);

/* Adds the layers over `scalp` of `mesh` (object space), placed by
 * `object_to_world` (the hair block's transform). The current surface must
 * be a bound "hairlayer"; its parameters are every layer's, with the maps
 * replaced. Errors (message in err, no primitive added): bad parameters, a
 * head without texture coordinates, a current surface that is not
 * "hairlayer", a map file that cannot be read (COIL_ERROR_INPUT); counts or
 * sizes over the limits (COIL_ERROR_LIMIT), refused before any work. */
coil_status coil_hair_layers_add(coil_state *state, const coil_mat4 *object_to_world, const coil_mesh_data *mesh,
                                 const coil_scalp *scalp, const coil_hair_layers_request *req, char *err,
                                 size_t errlen);

#endif
