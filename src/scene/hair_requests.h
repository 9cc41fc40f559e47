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

/* The open block as the cluster requests (scene/braid_requests.c) see it:
 * the head, its collision grid, the scalp and curves (NULL when there are
 * none yet), the transform at HairBegin and the collision settings. */
typedef struct coil_hair_view {
    const struct coil_mesh_data *mesh;
    const struct coil_head_sdf *sdf;
    const struct coil_scalp *scalp;
    const struct coil_hair_curves *curves;
    coil_mat4 ctm;
    int collide;
    float offset;
} coil_hair_view;

/* Hair a block emits is placed by the HairBegin transform and marked as
 * hair (it goes into the hair shadow maps): begin sets that up in the
 * graphics state, end puts the state back as it was. */
typedef struct coil_hair_placement {
    coil_mat4 ctm;
    int hair;
    const coil_attributes *snapshot;
} coil_hair_placement;
void coil_hair_place_begin(coil_state *state, coil_mat4 ctm, coil_hair_placement *saved);
void coil_hair_place_end(coil_state *state, const coil_hair_placement *saved);

/* Fails (at req) outside a hair block, as every hair request does. */
coil_status coil_hair_block_view(struct coil_parser *p, const struct coil_request *req, coil_hair_view *view);
/* Gives the block new curves (taken over; *curves is zeroed). */
void coil_hair_block_set_curves(struct coil_parser *p, struct coil_hair_curves *curves);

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
/* Braids, twists, cornrows and partings (scene/braid_requests.c). */
COIL_HANDLER(coil_req_hair_texture);
COIL_HANDLER(coil_req_hair_cornrow);
COIL_HANDLER(coil_req_hair_parting);
COIL_HANDLER(coil_req_hair_twist);
COIL_HANDLER(coil_req_hair_braid);

#endif
