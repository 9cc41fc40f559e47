/* The graphics state of a scene being loaded (RenderMan Interface 3.2,
 * section 4): the attribute and transform stacks, the camera, light handles,
 * named coordinate systems, and the builder that places primitives and lights
 * into the coil_scene in camera space.
 *
 * Matrices are row-vector (util/vecmath.h): p_camera = p_object * CTM * W2C,
 * and every transform request concatenates in front: CTM' = T * CTM. Before
 * WorldBegin the CTM is the camera transform being built; WorldBegin stores it
 * as options.world_to_camera and resets the CTM to the identity.
 *
 * State functions that fail leave a message without file position in the
 * context; the request handlers add the position. */
#ifndef COIL_SCENE_STATE_H
#define COIL_SCENE_STATE_H

#include "core/context.h"
#include "scene/scene.h"

typedef enum coil_block_kind {
    COIL_BLOCK_FRAME, COIL_BLOCK_WORLD, COIL_BLOCK_ATTRIBUTE, COIL_BLOCK_TRANSFORM
} coil_block_kind;

/* What AttributeBegin saves and AttributeEnd restores. */
typedef struct coil_gstate {
    coil_mat4 ctm;
    coil_attributes attr;              /* attr.lights is an immutable arena array */
    const coil_attributes *snapshot;   /* arena copy of attr shared by primitives; NULL after a change */
    coil_curve_basis ubasis, vbasis;   /* Basis; default bezier 3 bezier 3 */
    int ustep, vstep;
} coil_gstate;

typedef struct coil_block {
    coil_block_kind kind;
    const char *path;                  /* where it was opened, for messages */
    int line, col;
    coil_gstate saved;
} coil_block;

typedef struct coil_light_handle {
    const char *name;                  /* string handle, or NULL for a numeric one */
    int number;
    int light;                         /* index into scene->lights */
} coil_light_handle;

typedef struct coil_named_space {
    const char *name;
    coil_mat4 to_camera;
} coil_named_space;

/* LightRig "threepoint": three spotlights reserved when the request is read
 * (so they are on for what follows) and placed at WorldEnd, when the
 * subject's bounds are known (scene/rig.c). */
typedef struct coil_light_rig {
    int active;
    int lights[3];                     /* key, fill, back: indices into scene->lights */
    int first_prim;                    /* the subject: primitives from here to WorldEnd */
    const char *path;
    int line, col;
    float intensity, distance;         /* distance 0: four subject radii */
    int shadows, resolution, samples;
    float blur;
} coil_light_rig;

typedef struct coil_state {
    coil_context *ctx;
    coil_scene *scene;
    coil_arena *work;                  /* scratch that lives as long as the load */
    coil_gstate cur;
    coil_block *blocks;
    int nblocks, blocks_cap;
    int in_world, world_seen, frame_seen;
    int in_frame;                      /* inside FrameBegin/FrameEnd */
    coil_options frame_options;        /* options outside frames: each new frame starts from them */
    coil_make_shadow_step *pending;    /* MakeShadow requests waiting for the next frame */
    int npending, pending_cap;
    int screen_window_set;             /* an explicit ScreenWindow (FrameAspectRatio must not override) */
    coil_mat4 world_to_camera;
    coil_light_handle *handles;
    int nhandles, handles_cap;
    coil_named_space *spaces;
    int nspaces, spaces_cap;
    const coil_surface_instance *default_surface;
    coil_light_rig rig;
    struct coil_hair_block *hair;      /* the open HairBegin block (scene/hair_requests.c), or NULL */
} coil_state;

void coil_state_init(coil_state *state, coil_context *ctx, coil_scene *scene, coil_arena *work);
/* Turns scene light `index` on or off in the current attributes. */
coil_status coil_state_set_light(coil_state *state, int index, int on);
/* At the end of the file: MakeShadow requests after the last frame run after it. */
coil_status coil_state_finish_frames(coil_state *state);
void coil_state_free(coil_state *state);

/* ---- stack and transforms -------------------------------------------- */

coil_status coil_state_push(coil_state *state, coil_block_kind kind, const char *path, int line, int col);
/* Pops a block of `kind`; fails (message in ctx) when the innermost open
 * block is another kind or none is open. */
coil_status coil_state_pop(coil_state *state, coil_block_kind kind);
const char *coil_block_begin_name(coil_block_kind kind);
void coil_state_concat(coil_state *state, coil_mat4 transform);
/* The current object-to-camera transform (before WorldBegin: the CTM). */
coil_mat4 coil_state_object_to_camera(const coil_state *state);
/* Marks the attributes changed: the next primitive gets a new snapshot. */
static inline void coil_state_touch(coil_state *state) { state->cur.snapshot = NULL; }

/* ---- building --------------------------------------------------------- */

/* The attribute snapshot for the next primitive (copy-on-write: one arena
 * copy shared until an attribute changes). Fails when no Surface was given
 * and "defaultsurface" is not registered, or out of memory. */
coil_status coil_state_attributes(coil_state *state, const coil_attributes **out);

/* One primitive variable of a mesh or curves, object space; data NULL when
 * absent. `storage` decides how many values there are (RI 3.2, 5.1). */
typedef struct coil_prim_var {
    const float *data;
    coil_param_class storage;
} coil_prim_var;

/* Polygons in object space. Faces are triangulated as fans. Counts per
 * storage class: constant 1, uniform nfaces, varying/vertex npoints,
 * facevarying ncorners. Uniform (nfaces > 1) or facevarying variables make
 * the builder give every face corner its own vertex. */
typedef struct coil_mesh_input {
    int npoints;
    const float *P;                    /* 3 per point */
    int nfaces;
    const int *face_nverts;            /* corners of each face; NULL: all triangles */
    const int *verts;                  /* ncorners point indices, already range-checked */
    int ncorners;
    coil_prim_var N, Cs, Os, st, s, t; /* N, Cs, Os: 3 floats; st: 2; s, t: 1 */
} coil_mesh_input;

coil_status coil_state_add_mesh(coil_state *state, const coil_mesh_input *in, const char *request);

/* RenderMan curves in object space (RI 3.2, 5.6). Counts per storage class:
 * constant 1, uniform ncurves, varying/facevarying the curves' varying
 * count, vertex the total control points (converted to varying values by
 * evaluating the basis at the segment ends). A constant `width` becomes the
 * constant width. Widths are scaled by the transform's average scale (cube
 * root of |det| of its 3x3 part) so they stay in camera-space units. */
typedef struct coil_curves_input {
    int ncurves;
    const int *nverts;
    int cubic, periodic;
    coil_curve_basis basis;
    int vstep;
    const float *P;                    /* 3 per control point */
    float constant_width;              /* used when width.data is NULL */
    coil_prim_var width, Cs, Os, N;    /* width: 1 float; Cs, Os, N: 3 */
} coil_curves_input;

/* Segments of one curve, or -1 if nverts is not valid for the type/step. */
int coil_curve_segments(int nverts, int cubic, int periodic, int vstep);
/* Varying values of one curve (segments + 1, or segments if periodic cubic). */
int coil_curve_varying(int nverts, int cubic, int periodic, int vstep);

coil_status coil_state_add_curves(coil_state *state, const coil_curves_input *in, const char *request);

coil_status coil_state_add_sphere(coil_state *state, float radius, float zmin, float zmax, float thetamax);

/* ---- request handlers (the table in scene/parser.c refers to these) --- */

struct coil_parser;
struct coil_request;
#define COIL_HANDLER(fn) coil_status fn(struct coil_parser *p, const struct coil_request *req)

COIL_HANDLER(coil_req_frame_begin);
COIL_HANDLER(coil_req_frame_end);
COIL_HANDLER(coil_req_make_shadow);
COIL_HANDLER(coil_req_light_rig);
/* Places a pending LightRig at WorldEnd. */
coil_status coil_rig_resolve(struct coil_parser *p);
COIL_HANDLER(coil_req_world_begin);
COIL_HANDLER(coil_req_world_end);
COIL_HANDLER(coil_req_attribute_begin);
COIL_HANDLER(coil_req_attribute_end);
COIL_HANDLER(coil_req_transform_begin);
COIL_HANDLER(coil_req_transform_end);
COIL_HANDLER(coil_req_format);
COIL_HANDLER(coil_req_frame_aspect_ratio);
COIL_HANDLER(coil_req_screen_window);
COIL_HANDLER(coil_req_crop_window);
COIL_HANDLER(coil_req_projection);
COIL_HANDLER(coil_req_clipping);
COIL_HANDLER(coil_req_pixel_samples);
COIL_HANDLER(coil_req_pixel_filter);
COIL_HANDLER(coil_req_display);
COIL_HANDLER(coil_req_option);
COIL_HANDLER(coil_req_hider);
COIL_HANDLER(coil_req_exposure);
COIL_HANDLER(coil_req_quantize);
COIL_HANDLER(coil_req_imager);
COIL_HANDLER(coil_req_shading_rate);
COIL_HANDLER(coil_req_shading_interpolation);
COIL_HANDLER(coil_req_sides);
COIL_HANDLER(coil_req_color);
COIL_HANDLER(coil_req_opacity);
COIL_HANDLER(coil_req_surface);
COIL_HANDLER(coil_req_atmosphere);
COIL_HANDLER(coil_req_light_source);
COIL_HANDLER(coil_req_illuminate);
COIL_HANDLER(coil_req_attribute);
COIL_HANDLER(coil_req_orientation);
COIL_HANDLER(coil_req_reverse_orientation);
COIL_HANDLER(coil_req_basis);
COIL_HANDLER(coil_req_identity);
COIL_HANDLER(coil_req_transform);
COIL_HANDLER(coil_req_concat_transform);
COIL_HANDLER(coil_req_translate);
COIL_HANDLER(coil_req_rotate);
COIL_HANDLER(coil_req_scale);
COIL_HANDLER(coil_req_perspective);
COIL_HANDLER(coil_req_coordinate_system);
COIL_HANDLER(coil_req_coord_sys_transform);
COIL_HANDLER(coil_req_sphere);
COIL_HANDLER(coil_req_polygon);
COIL_HANDLER(coil_req_points_polygons);
COIL_HANDLER(coil_req_curves);
COIL_HANDLER(coil_req_geometry);

#endif
