/* RenderMan's two-pass shadows: a depth render to a zfile (Display "x.z"
 * "zfile" "z"), MakeShadow turning it into a shadow map, and a light with
 * "shadowname" reading it. coil's zfiles and shadow maps are both OpenEXR
 * files with a float Z channel and the camera that made them, so a map can
 * be saved once and reused (and timed apart from its lookups). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/context.h"
#include "image/image.h"
#include "shadow/shadow_file.h"
#include "shadow/shadow.h"

/* Layout of the camera attribute: world-to-camera matrix (16 floats, row
 * by row), then the projection. */
enum { CAM_W2C = 0, CAM_PERSPECTIVE = 16, CAM_FOCAL, CAM_SCALE_X, CAM_OFFSET_X, CAM_SCALE_Y, CAM_OFFSET_Y,
       CAM_XRES, CAM_YRES, CAM_NEAR, CAM_FAR, CAM_COUNT };

void coil_shadow_camera_store(const coil_camera *cam, const coil_mat4 *world_to_camera, coil_display *d)
{
    for (int i = 0; i < 16; i++) d->shadow_camera[CAM_W2C + i] = world_to_camera->m[i / 4][i % 4];
    d->shadow_camera[CAM_PERSPECTIVE] = (float)cam->perspective;
    d->shadow_camera[CAM_FOCAL] = cam->focal;
    d->shadow_camera[CAM_SCALE_X] = cam->scale_x;
    d->shadow_camera[CAM_OFFSET_X] = cam->offset_x - (float)cam->x0; /* the file starts at the crop origin */
    d->shadow_camera[CAM_SCALE_Y] = cam->scale_y;
    d->shadow_camera[CAM_OFFSET_Y] = cam->offset_y - (float)cam->y0;
    d->shadow_camera[CAM_XRES] = (float)(cam->x1 - cam->x0);
    d->shadow_camera[CAM_YRES] = (float)(cam->y1 - cam->y0);
    d->shadow_camera[CAM_NEAR] = cam->near_clip;
    d->shadow_camera[CAM_FAR] = cam->far_clip;
    d->shadow_camera_count = CAM_COUNT;
}

/* Reads a zfile or shadow map: its depths and its camera. */
static coil_status read_map(coil_context *ctx, const char *path, coil_image *img, float cam[CAM_COUNT])
{
    char err[COIL_ERROR_MAX];
    int n = 0;
    coil_status st = coil_image_read_exr(ctx, path, img);
    if (st != COIL_OK) return coil_fail_prefix(ctx, st, "shadow map ");
    st = coil_image_read_exr_floats(ctx, path, COIL_EXR_SHADOW_CAMERA, cam, CAM_COUNT, &n);
    if (st != COIL_OK) snprintf(err, sizeof err, "%s", coil_context_error(ctx));
    if (st == COIL_OK && (n != CAM_COUNT || !img->z))
        snprintf(err, sizeof err, "%s: not a coil zfile or shadow map (no depth or camera)", path), st = COIL_ERROR_INPUT;
    for (int i = 0; st == COIL_OK && i < CAM_COUNT; i++)
        if (!isfinite(cam[i]) && i != CAM_FAR)
            snprintf(err, sizeof err, "%s: corrupt shadow camera", path), st = COIL_ERROR_INPUT;
    if (st == COIL_OK && ((int)cam[CAM_XRES] != img->width || (int)cam[CAM_YRES] != img->height))
        snprintf(err, sizeof err, "%s: shadow camera does not match the image size", path), st = COIL_ERROR_INPUT;
    if (st != COIL_OK) {
        free(img->rgba);
        free(img->z);
        memset(img, 0, sizeof *img);
        return coil_fail(ctx, st, "shadow map %s", err);
    }
    return COIL_OK;
}

coil_status coil_make_shadow(coil_context *ctx, const char *zfile, const char *shadow_map)
{
    coil_image img;
    float cam[CAM_COUNT];
    coil_status st = read_map(ctx, zfile, &img, cam);
    if (st != COIL_OK) return st;
    coil_display d;
    memset(&d, 0, sizeof d);
    d.path = shadow_map;
    d.format = COIL_DISPLAY_EXR;
    d.channels = COIL_CHANNEL_Z;
    d.zfile = 1;
    memcpy(d.shadow_camera, cam, sizeof cam);
    d.shadow_camera_count = CAM_COUNT;
    coil_image_sink *sink = NULL;
    st = coil_sink_open(ctx, &d, img.width, img.height, &sink);
    if (st == COIL_OK) {
        st = coil_sink_write_rows(ctx, sink, img.height, img.rgba, img.z);
        if (st == COIL_OK) st = coil_sink_finish(ctx, sink);
        else coil_sink_abort(sink);
    }
    if (st != COIL_OK) st = coil_fail_prefix(ctx, st, "MakeShadow: ");
    free(img.rgba);
    free(img.z);
    return st;
}

coil_status coil_load_shadow_files(coil_context *ctx, const coil_scene *scene, coil_light_shadows *shadows)
{
    coil_mat4 camera_to_world;
    if (!mat4_invert(scene->options.world_to_camera, &camera_to_world))
        return coil_fail(ctx, COIL_ERROR_INPUT, "the camera transform is singular");
    for (int i = 0; i < scene->nlights; i++) {
        const coil_light *l = &scene->lights[i];
        if (l->shadow.source != COIL_SHADOW_FILE) continue;
        coil_image img;
        float cam[CAM_COUNT];
        coil_status st = read_map(ctx, l->shadow.file, &img, cam);
        if (st != COIL_OK) return st;
        coil_light_shadows *s = &shadows[i];
        coil_mat4 map_w2c = mat4_from_floats(cam + CAM_W2C);
        coil_camera *c = &s->camera;
        memset(c, 0, sizeof *c);
        c->has_view = 1;
        c->view = mat4_mul(camera_to_world, map_w2c); /* this camera -> world -> the map's camera */
        c->perspective = cam[CAM_PERSPECTIVE] != 0.0f;
        c->focal = cam[CAM_FOCAL];
        c->scale_x = cam[CAM_SCALE_X];
        c->offset_x = cam[CAM_OFFSET_X];
        c->scale_y = cam[CAM_SCALE_Y];
        c->offset_y = cam[CAM_OFFSET_Y];
        c->xres = c->x1 = img.width;
        c->yres = c->y1 = img.height;
        c->near_clip = cam[CAM_NEAR];
        c->far_clip = cam[CAM_FAR];
        s->scene_map.width = img.width;
        s->scene_map.height = img.height;
        s->scene_map.depth = img.z;
        free(img.rgba);
        st = coil_check_memory(ctx, (double)img.width * (double)img.height * 4.0, "a shadow map's depth bounds");
        if (st != COIL_OK) return st;
        if (!coil_depth_bounds_make(&s->scene_map, &s->scene_bounds))
            return coil_fail_nomem(ctx, "for a shadow map's depth bounds");
        s->samples = l->shadow.samples;
        s->regular = l->shadow.regular;
        s->blur = l->shadow.blur;
        s->bias = isnan(l->shadow.bias) ? scene->options.shadow_bias : l->shadow.bias;
        s->slope_bias = isnan(l->shadow.slope_bias) ? scene->options.shadow_slope_bias : l->shadow.slope_bias;
        s->active = 1;
    }
    return COIL_OK;
}
