/* The render driver (render/render.c): see coil_render in coil/coil.h. */
#ifndef COIL_RENDER_RENDER_H
#define COIL_RENDER_RENDER_H

#include "coil/coil.h"
#include "util/random.h"
#include "scene/scene.h"
#include "shadow/shadow.h"

/* Makes the shadow maps of every light with "shadowname" "auto" into
 * shadows[light index] (scene->nlights entries, zeroed), through the same
 * split/dice/shade/sample path as the image. Times go to stats. */
coil_status coil_render_shadow_maps(coil_context *ctx, const coil_scene *scene, int threads,
                                    coil_light_shadows *shadows, coil_render_stats *stats);

#endif
