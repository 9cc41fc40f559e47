/* The request handlers, by family: one file of src/rib/ per family. Each
 * handler gets the parser (for messages, paths and the graphics state
 * p->state) and the request as read; it checks its arguments, reads its
 * parameters with coil_read_params (rib/params.h), and works on the graphics
 * state. The table in rib/requests.c points at these. */
#ifndef COIL_RIB_HANDLERS_H
#define COIL_RIB_HANDLERS_H

#include "geometry/mesh_data.h"
#include "rib/request.h"

/* rib/req_frames.c: frames, world and attribute blocks, MakeShadow, archives, Declare */
/* A request's "P": present, numbers, a multiple of 3 (file:line:col errors). */
coil_status coil_req_position_param(coil_parser *p, const coil_request *req, const coil_param **out);

coil_status coil_req_frame_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_frame_end(coil_parser *p, const coil_request *req);
coil_status coil_req_make_shadow(coil_parser *p, const coil_request *req);
coil_status coil_req_world_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_world_end(coil_parser *p, const coil_request *req);
coil_status coil_req_attribute_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_attribute_end(coil_parser *p, const coil_request *req);
coil_status coil_req_transform_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_transform_end(coil_parser *p, const coil_request *req);
coil_status coil_req_read_archive(coil_parser *p, const coil_request *req);
coil_status coil_req_procedural(coil_parser *p, const coil_request *req);
coil_status coil_req_declare(coil_parser *p, const coil_request *req);
coil_status coil_req_version(coil_parser *p, const coil_request *req);
/* An option request after a world has ended (the parser calls it instead of
 * the request's handler): outside frames it changes the options every later
 * frame starts from; inside a frame, after its world, it can change nothing
 * (the frame's options revert at FrameEnd) and warns. */
coil_status coil_req_option_after_world(coil_parser *p, const coil_request *req);

/* rib/req_texture.c: MakeTexture */
coil_status coil_req_make_texture(coil_parser *p, const coil_request *req);

/* rib/req_options.c: options (camera, image, displays, Option, Hider) */
coil_status coil_req_format(coil_parser *p, const coil_request *req);
coil_status coil_req_frame_aspect_ratio(coil_parser *p, const coil_request *req);
coil_status coil_req_screen_window(coil_parser *p, const coil_request *req);
coil_status coil_req_crop_window(coil_parser *p, const coil_request *req);
coil_status coil_req_projection(coil_parser *p, const coil_request *req);
coil_status coil_req_clipping(coil_parser *p, const coil_request *req);
coil_status coil_req_pixel_samples(coil_parser *p, const coil_request *req);
coil_status coil_req_pixel_filter(coil_parser *p, const coil_request *req);
coil_status coil_req_display(coil_parser *p, const coil_request *req);
coil_status coil_req_option(coil_parser *p, const coil_request *req);
coil_status coil_req_hider(coil_parser *p, const coil_request *req);
coil_status coil_req_exposure(coil_parser *p, const coil_request *req);
coil_status coil_req_quantize(coil_parser *p, const coil_request *req);
coil_status coil_req_imager(coil_parser *p, const coil_request *req);
coil_status coil_req_display_channel(coil_parser *p, const coil_request *req);

/* rib/req_attributes.c: attributes and transforms */
coil_status coil_req_shading_rate(coil_parser *p, const coil_request *req);
coil_status coil_req_shading_interpolation(coil_parser *p, const coil_request *req);
coil_status coil_req_sides(coil_parser *p, const coil_request *req);
coil_status coil_req_color(coil_parser *p, const coil_request *req);
coil_status coil_req_opacity(coil_parser *p, const coil_request *req);
coil_status coil_req_attribute(coil_parser *p, const coil_request *req);
coil_status coil_req_orientation(coil_parser *p, const coil_request *req);
coil_status coil_req_reverse_orientation(coil_parser *p, const coil_request *req);
coil_status coil_req_basis(coil_parser *p, const coil_request *req);
coil_status coil_req_identity(coil_parser *p, const coil_request *req);
coil_status coil_req_transform(coil_parser *p, const coil_request *req);
coil_status coil_req_concat_transform(coil_parser *p, const coil_request *req);
coil_status coil_req_translate(coil_parser *p, const coil_request *req);
coil_status coil_req_rotate(coil_parser *p, const coil_request *req);
coil_status coil_req_scale(coil_parser *p, const coil_request *req);
coil_status coil_req_perspective(coil_parser *p, const coil_request *req);
coil_status coil_req_coordinate_system(coil_parser *p, const coil_request *req);
coil_status coil_req_coord_sys_transform(coil_parser *p, const coil_request *req);

/* rib/req_shading.c: shaders and lights */
coil_status coil_req_surface(coil_parser *p, const coil_request *req);
coil_status coil_req_atmosphere(coil_parser *p, const coil_request *req);
coil_status coil_req_light_source(coil_parser *p, const coil_request *req);
coil_status coil_req_illuminate(coil_parser *p, const coil_request *req);
coil_status coil_req_area_light_source(coil_parser *p, const coil_request *req);

/* rib/req_geometry.c: geometry */
coil_status coil_req_sphere(coil_parser *p, const coil_request *req);
/* quadrics, patches, points, the teapot (rib/req_prims.c) */
coil_status coil_req_cylinder(coil_parser *p, const coil_request *req);
coil_status coil_req_cone(coil_parser *p, const coil_request *req);
coil_status coil_req_disk(coil_parser *p, const coil_request *req);
coil_status coil_req_paraboloid(coil_parser *p, const coil_request *req);
coil_status coil_req_hyperboloid(coil_parser *p, const coil_request *req);
coil_status coil_req_torus(coil_parser *p, const coil_request *req);
coil_status coil_req_patch(coil_parser *p, const coil_request *req);
coil_status coil_req_patch_mesh(coil_parser *p, const coil_request *req);
coil_status coil_req_nu_patch(coil_parser *p, const coil_request *req);
coil_status coil_req_points(coil_parser *p, const coil_request *req);
coil_status coil_req_teapot(coil_parser *p, const coil_request *req);
coil_status coil_req_polygon(coil_parser *p, const coil_request *req);
coil_status coil_req_points_polygons(coil_parser *p, const coil_request *req);
/* retained geometry (rib/req_objects.c) */
coil_status coil_req_object_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_object_end(coil_parser *p, const coil_request *req);
coil_status coil_req_object_instance(coil_parser *p, const coil_request *req);
coil_status coil_req_archive_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_archive_end(coil_parser *p, const coil_request *req);
coil_status coil_req_read_inline_archive(coil_parser *p, const coil_request *req);
coil_status coil_req_general_polygon(coil_parser *p, const coil_request *req);
coil_status coil_req_points_general_polygons(coil_parser *p, const coil_request *req);
coil_status coil_req_curves(coil_parser *p, const coil_request *req);
coil_status coil_req_geometry(coil_parser *p, const coil_request *req);
/* The built-in head at `detail` into out (a copy: the load builds each
 * detail once). */
coil_status coil_rib_builtin_head(coil_parser *p, int detail, coil_mesh_data *out);

/* rib/req_subdiv.c: SubdivisionMesh through OpenSubdiv */
coil_status coil_req_subdivision_mesh(coil_parser *p, const coil_request *req);

/* rib/req_hair.c: the hair block, scalp, control curves and HairEmit (docs/hair-straight.md) */
coil_status coil_req_hair_begin(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_end(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_collision(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_scalp(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_control_curves(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_emit(coil_parser *p, const coil_request *req);
/* rib/req_hair_layers.c: natural curly hair as textured layers */
coil_status coil_req_hair_layers(coil_parser *p, const coil_request *req);
/* rib/req_braid.c: braids, twists, cornrows, partings, generated textures */
coil_status coil_req_hair_texture(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_cornrow(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_parting(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_twist(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_braid(coil_parser *p, const coil_request *req);

/* rib/req_hair_style.c: the hair steps that reshape curves */
coil_status coil_req_hair_style(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_duplicate(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_interpolate(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_stray(coil_parser *p, const coil_request *req);
coil_status coil_req_hair_polyline(coil_parser *p, const coil_request *req);

/* rib/rig.c: LightRig */
coil_status coil_req_light_rig(coil_parser *p, const coil_request *req);

#endif
