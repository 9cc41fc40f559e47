/* The straight-hair block (docs/scene-format.md, "Hair"; the method is
 * docs/hair-straight.md): a HairBegin / HairEnd block inside the world names
 * the head the hair grows on, and the requests in it (rib/req_hair.c,
 * rib/req_hair_style.c) drive the modelling library of src/hair/ step by
 * step, ending in HairEmit, which adds the hair to the scene as a
 * Curves "linear" primitive marked as hair (coil_attributes.hair). */
#ifndef COIL_RIB_REQ_HAIR_H
#define COIL_RIB_REQ_HAIR_H

#include "geometry/mesh_data.h"
#include "hair/curves.h"
#include "hair/head_sdf.h"
#include "hair/scalp.h"
#include "rib/parser.h"
#include "state/state.h"

/* The open hair block: the head, its collision grid, scalp and curves. */
typedef struct coil_hair_block {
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
} coil_hair_block;

/* Frees a block and everything it holds (NULL is fine). */
void coil_hair_block_free(coil_hair_block *block);

/* At WorldEnd: fails if a HairBegin is still open. */
coil_status coil_hair_check_closed(coil_parser *p);

/* For the requests inside the block: the open block (an error outside one,
 * or when the block holding HairBegin was closed). */
coil_status coil_hair_open_block(coil_parser *p, const coil_request *req, coil_hair_block **out);
/* Errors when the block has no curves / no scalp yet. */
coil_status coil_hair_need_curves(coil_parser *p, const coil_request *req, const coil_hair_block *b);
coil_status coil_hair_need_scalp(coil_parser *p, const coil_request *req, const coil_hair_block *b);
/* Replaces the block's curves with *curves (taken over, *curves emptied). */
void coil_hair_replace_curves(coil_hair_block *b, coil_hair_curves *curves);
/* Keeps every point outside the head after a step that moved points. */
void coil_hair_collide(coil_hair_block *b);
/* Hair a block emits (HairEmit's strands, the clusters of rib/req_braid.c)
 * is placed by the HairBegin transform and marked as hair (it goes into the
 * hair shadow maps): begin sets that up in the graphics state, end puts it
 * back as it was. */
typedef struct coil_hair_placement {
    coil_mat4 ctm;
    int hair;
    const coil_attributes *snapshot;
} coil_hair_placement;
void coil_hair_place_begin(coil_state *state, coil_mat4 ctm, coil_hair_placement *saved);
void coil_hair_place_end(coil_state *state, const coil_hair_placement *saved);

/* A library step failed with message `err`: the error at the request. */
coil_status coil_hair_step_error(coil_parser *p, const coil_request *req, coil_status status, const char *err);

#endif
