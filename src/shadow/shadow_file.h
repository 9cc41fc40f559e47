/* Shadow maps in files (shadow/shadow_file.c). */
#ifndef COIL_SHADOW_SHADOW_FILE_H
#define COIL_SHADOW_SHADOW_FILE_H

#include "reyes/camera.h"
#include "scene/scene.h"
#include "shadow/shadow.h"

/* Records the camera of a depth render in a zfile Display. */
void coil_shadow_camera_store(const coil_camera *cam, const coil_mat4 *world_to_camera, coil_display *d);
/* MakeShadow: a zfile becomes a shadow map file. */
coil_status coil_make_shadow(coil_context *ctx, const char *zfile, const char *shadow_map);
/* Loads the map of every light whose "shadowname" names a file. */
coil_status coil_load_shadow_files(coil_context *ctx, const coil_scene *scene, coil_light_shadows *shadows);

#endif
