/* The straight-hair requests of the scene format (docs/scene-format.md,
 * "Hair"; the method is docs/hair-straight.md): a HairBegin / HairEnd block
 * inside the world names the head the hair grows on, and the requests in it
 * drive the modelling library of src/hair/ step by step, ending in
 * HairEmit, which adds the hair to the scene as a Curves "linear"
 * primitive marked as hair (coil_attributes.hair). */
#ifndef COIL_SCENE_HAIR_REQUESTS_H
#define COIL_SCENE_HAIR_REQUESTS_H

#include "scene/state.h"

/* The open hair block: the head, its collision grid, scalp and curves. */
typedef struct coil_hair_block coil_hair_block;

/* Frees a block and everything it holds (NULL is fine). */
void coil_hair_block_free(coil_hair_block *block);

/* At WorldEnd: fails if a HairBegin is still open. */
coil_status coil_hair_check_closed(struct coil_parser *p);

/* Attribute "coil" "hair" [0|1]: marks later primitives as hair (or not). */
COIL_HANDLER(coil_req_attribute_coil);

COIL_HANDLER(coil_req_hair_begin);
COIL_HANDLER(coil_req_hair_end);
COIL_HANDLER(coil_req_hair_collision);
COIL_HANDLER(coil_req_hair_scalp);
COIL_HANDLER(coil_req_hair_control_curves);
COIL_HANDLER(coil_req_hair_style);
COIL_HANDLER(coil_req_hair_duplicate);
COIL_HANDLER(coil_req_hair_interpolate);
COIL_HANDLER(coil_req_hair_stray);
COIL_HANDLER(coil_req_hair_polyline);
COIL_HANDLER(coil_req_hair_emit);

#endif
