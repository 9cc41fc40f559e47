/* The camera: camera space (eye at the origin looking down +z, RenderMan's
 * left-handed convention) to raster space (pixels, y down). */
#ifndef COIL_REYES_CAMERA_H
#define COIL_REYES_CAMERA_H

#include "scene/scene.h"

typedef struct coil_camera {
    int perspective;
    int xres, yres;
    float scale_x, scale_y;     /* screen to raster: rx = sx * scale_x + offset_x */
    float offset_x, offset_y;
    float focal;                /* perspective: 1 / tan(fov/2) */
    float near_clip, far_clip;
    /* The pixels to render (crop window), half-open: [x0, x1) x [y0, y1). */
    int x0, x1, y0, y1;
    /* Shadow cameras look from a light: points in the render's camera space
     * are first taken into the light's space by `view`. */
    int has_view;
    coil_mat4 view;
} coil_camera;

/* Narrowest pixel a perspective camera may have, in radians: 16 steps of
 * a 32-bit float's 2^-24 relative precision. */
#define COIL_MIN_PIXEL_ANGLE 1e-6

/* Fails with COIL_ERROR_INPUT on a degenerate screen window, fov or crop,
 * including a perspective view too narrow for 32-bit positions. */
coil_status coil_camera_init(coil_context *ctx, coil_camera *cam, const coil_options *opt, const float crop[4]);

/* A camera-space point in a shadow camera's view space, as mat4_point
 * gives it. Inline for affine views (lights' are), where mat4_point's w is
 * 1 and no divide is done: the same sums in the same order, so the same
 * floats for finite points, without a call a vertex. */
/* Whether a view matrix is affine: w is 1 for every point, no divide. */
static inline int coil_view_is_affine(const coil_mat4 *view)
{
    const float (*m)[4] = view->m;
    return m[0][3] == 0.0f && m[1][3] == 0.0f && m[2][3] == 0.0f && m[3][3] == 1.0f;
}

static inline coil_vec3 coil_camera_view_point(const coil_camera *cam, coil_vec3 p)
{
    const float (*m)[4] = cam->view.m;
    if (!coil_view_is_affine(&cam->view)) return mat4_point(&cam->view, p);
    return v3(p.x * m[0][0] + p.y * m[1][0] + p.z * m[2][0] + m[3][0],
              p.x * m[0][1] + p.y * m[1][1] + p.z * m[2][1] + m[3][1],
              p.x * m[0][2] + p.y * m[1][2] + p.z * m[2][2] + m[3][2]);
}

/* Projects a camera-space point; z stays camera-space depth. Perspective
 * projection needs p.z > 0. */
static inline coil_vec3 coil_camera_project(const coil_camera *cam, coil_vec3 p)
{
    if (cam->has_view) p = coil_camera_view_point(cam, p);
    float sx = p.x, sy = p.y;
    if (cam->perspective) {
        float iz = cam->focal / p.z;
        sx *= iz;
        sy *= iz;
    }
    return v3(sx * cam->scale_x + cam->offset_x, sy * cam->scale_y + cam->offset_y, p.z);
}

/* A camera of res_x x res_y pixels looking down +z of the space that `view`
 * maps camera space into: perspective with the given fov (degrees), or
 * orthographic over the screen window [-half_width, half_width]^2. */
void coil_camera_init_view(coil_camera *cam, const coil_mat4 *view, int perspective, float fov,
                           float half_width, int res_x, int res_y, float near_clip, float far_clip);

/* The smallest depth at which perspective projection is still done; nearer
 * geometry is split or culled (the eye-split problem). */
#define COIL_EYE_EPSILON 1e-4f

#endif
