#include "reyes/camera.h"

#include "core/error.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

coil_status coil_camera_init(coil_context *ctx, coil_camera *cam, const coil_options *opt, const float crop[4])
{
    cam->perspective = opt->projection == COIL_PROJECTION_PERSPECTIVE;
    cam->has_view = 0; /* the render's own camera: no view beyond camera space */
    cam->xres = opt->xres;
    cam->yres = opt->yres;
    float l, r, b, t;
    if (opt->has_screen_window) {
        l = opt->screen_window[0];
        r = opt->screen_window[1];
        b = opt->screen_window[2];
        t = opt->screen_window[3];
    } else {
        /* RI spec: the shorter image side spans [-1, 1]. */
        float aspect = (float)opt->xres * opt->pixel_aspect / (float)opt->yres;
        if (aspect >= 1.0f) {
            l = -aspect; r = aspect; b = -1.0f; t = 1.0f;
        } else {
            l = -1.0f; r = 1.0f; b = -1.0f / aspect; t = 1.0f / aspect;
        }
    }
    if (!(r != l) || !(t != b) || !isfinite(l + r + b + t)) {
        return coil_fail(ctx, COIL_ERROR_INPUT, "degenerate ScreenWindow %g %g %g %g", l, r, b, t);
    }
    cam->scale_x = (float)opt->xres / (r - l);
    cam->offset_x = -l * cam->scale_x;
    cam->scale_y = -(float)opt->yres / (t - b);
    cam->offset_y = t * (float)opt->yres / (t - b);
    if (cam->perspective) {
        float fov = opt->fov;
        if (!(fov > 0.0f && fov < 180.0f)) {
            return coil_fail(ctx, COIL_ERROR_INPUT, "field of view %g is outside (0, 180) degrees", fov);
        }
        cam->focal = 1.0f / tanf(fov * 0.5f * COIL_PI / 180.0f);
        /* A pixel's angle against what 32-bit camera-space positions can
         * tell apart (2^-24 relative): below about 16 steps a pixel,
         * neighbouring pixels see the same positions and every piece
         * splits to the limit without shrinking (fov 1e-7 never finished). */
        double pixel_angle = 1.0 / ((double)cam->focal * fabs((double)cam->scale_x));
        double pixel_angle_y = 1.0 / ((double)cam->focal * fabs((double)cam->scale_y));
        if (pixel_angle_y < pixel_angle) pixel_angle = pixel_angle_y;
        if (!(pixel_angle >= COIL_MIN_PIXEL_ANGLE)) {
            return coil_fail(ctx, COIL_ERROR_INPUT, "degenerate camera: fov %g with ScreenWindow %g %g %g %g "
                             "makes a pixel %.2g radians wide, below the %.0e that 32-bit positions "
                             "resolve; widen the field of view or the ScreenWindow",
                             fov, l, r, b, t, pixel_angle, COIL_MIN_PIXEL_ANGLE);
        }
    } else {
        cam->focal = 1.0f;
    }
    cam->near_clip = opt->near_clip;
    cam->far_clip = opt->far_clip;
    /* RI spec CropWindow rounding: ceil(res*min) .. ceil(res*max)-1 inclusive. */
    float cx0 = fminf(crop[0], crop[1]), cx1 = fmaxf(crop[0], crop[1]);
    float cy0 = fminf(crop[2], crop[3]), cy1 = fmaxf(crop[2], crop[3]);
    cam->x0 = (int)ceilf((float)opt->xres * fmaxf(cx0, 0.0f));
    cam->x1 = (int)ceilf((float)opt->xres * fminf(cx1, 1.0f));
    cam->y0 = (int)ceilf((float)opt->yres * fmaxf(cy0, 0.0f));
    cam->y1 = (int)ceilf((float)opt->yres * fminf(cy1, 1.0f));
    if (cam->x1 <= cam->x0 || cam->y1 <= cam->y0) {
        return coil_fail(ctx, COIL_ERROR_INPUT, "crop window %g %g %g %g contains no pixels", crop[0], crop[1], crop[2], crop[3]);
    }
    return COIL_OK;
}

void coil_camera_init_view(coil_camera *cam, const coil_mat4 *view, int perspective, float fov,
                           float half_width, int res_x, int res_y, float near_clip, float far_clip)
{
    memset(cam, 0, sizeof *cam);
    cam->perspective = perspective;
    cam->xres = res_x;
    cam->yres = res_y;
    float half = perspective ? 1.0f : half_width;
    cam->scale_x = (float)res_x / (2.0f * half);
    cam->offset_x = half * cam->scale_x;
    cam->scale_y = -(float)res_y / (2.0f * half);
    cam->offset_y = half * (float)res_y / (2.0f * half);
    cam->focal = perspective ? 1.0f / tanf(fov * 0.5f * COIL_PI / 180.0f) : 1.0f;
    cam->near_clip = near_clip;
    cam->far_clip = far_clip;
    cam->x0 = 0;
    cam->x1 = res_x;
    cam->y0 = 0;
    cam->y1 = res_y;
    cam->has_view = 1;
    cam->view = *view;
}
