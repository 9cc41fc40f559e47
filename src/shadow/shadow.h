/* Shadows from lights: depth shadow maps with percentage-closer filtering
 * (Reeves, Salesin and Cook 1987; thesis 2.3.3, 5.3), composite scene and
 * hair maps (LeBlanc et al. 1991), and deep shadow maps (Lokovic and Veach
 * 2000) for light passing through semi-transparent hair.
 *
 * Maps are rendered through the same split/dice/shade/sample path as the
 * image, from a camera at the light (render/render.c), and read by the
 * shading environment after each light's illuminate() (shade/env.c). */
#ifndef COIL_SHADOW_SHADOW_H
#define COIL_SHADOW_SHADOW_H

#include <stdint.h>

#include "reyes/camera.h"
#include "scene/scene.h"

/* A depth map: the light-space depth of the nearest surface (or Woo's
 * midpoint between the two nearest) per texel; +inf where nothing is. */
typedef struct coil_depth_map {
    int width, height;
    float *depth;
} coil_depth_map;

/* What a lookup can know of a depth map without reading its texels: the
 * nearest and farthest depth in windows of COIL_BOUND_WINDOW^2 texels that
 * start every COIL_BOUND_STEP texels along x and y, so they overlap by half
 * and any square of up to STEP + 1 texels lies inside one. A PCF region
 * wholly in front of its window's depths is lit, wholly behind them in
 * shadow: one read gives the result of the full filter. */
#define COIL_BOUND_STEP 2
#define COIL_BOUND_WINDOW (2 * COIL_BOUND_STEP)

typedef struct coil_depth_bounds {
    int nx, ny;          /* windows along x and y */
    float *minmax;       /* nearest then farthest depth per window, row by row */
} coil_depth_bounds;

/* A deep shadow map: per texel a visibility function V(z), stored as the
 * depths where it steps down and the visibility after each step. */
typedef struct coil_deep_map {
    int width, height;
    uint32_t *start;      /* width*height+1 offsets into z/vis */
    float *z, *vis;
} coil_deep_map;

/* Everything a lookup needs for one light: its camera (render camera
 * space -> the map's raster space), up to two maps (scene, hair) and the
 * filter settings. */
typedef struct coil_light_shadows {
    int active;
    coil_camera camera;
    coil_depth_map scene_map, hair_map;   /* depth maps (either may be empty) */
    coil_depth_bounds scene_bounds, hair_bounds; /* their bounds (may be empty: lookups read every texel) */
    coil_deep_map deep;                   /* when the light asks for a deep map */
    int is_deep;
    int samples, regular;
    float blur, bias, slope_bias;
    double seconds_create;                /* time spent making the maps */
} coil_light_shadows;

void coil_depth_map_free(coil_depth_map *m);
void coil_depth_bounds_free(coil_depth_bounds *b);

/* Fills b with the bounds of map m; 0 when out of memory. */
int coil_depth_bounds_make(const coil_depth_map *m, coil_depth_bounds *b);
/* The same in pieces, so that the threads drawing a map can bound it as
 * they go: an array for m's cells (STEP x STEP texels, nearest and
 * farthest depth each; NULL if out of memory); the cells of the texels
 * [x0, x0 + w) x [y0, y0 + h), x0 and y0 multiples of COIL_BOUND_STEP (a
 * cell lies in one piece); then, once every cell is made, the windows.
 * The cells are freed by coil_depth_cells_free. */
float *coil_depth_cells_alloc(const coil_depth_map *m);
void coil_depth_cells_free(const coil_depth_map *m, float *cells);
void coil_depth_cells_make(const coil_depth_map *m, float *cells, int x0, int y0, int w, int h);
int coil_depth_bounds_from_cells(const coil_depth_map *m, const float *cells, coil_depth_bounds *b);
void coil_deep_map_free(coil_deep_map *m);
void coil_light_shadows_free(coil_light_shadows *s);

/* The fraction of light reaching camera-space point P (1 = lit). cos_theta
 * is |N.L| at the receiver (1 if unknown): the slope bias grows with the
 * angle so that surfaces lit at grazing angles do not shadow themselves.
 * `key` seeds stochastic PCF sample positions (the same P gives the same
 * result). */
float coil_shadow_visibility(const coil_light_shadows *s, coil_vec3 P, float cos_theta, uint64_t key);

/* The same for n points at once: vis[k] for P[k], cos_theta[k], key[k]. */
void coil_shadow_visibility_n(const coil_light_shadows *s, int n, const coil_vec3 *P, const float *cos_theta,
                              const uint64_t *key, float *vis);

/* Percentage-closer filtering on one depth map around raster (x, y) for a
 * receiver at depth z: the fraction of the region's samples whose stored
 * depth is nearer than z - bias (in shadow). Exposed for tests. */
float coil_pcf_shadowed(const coil_depth_map *m, float x, float y, float z, float radius, int samples,
                        int regular, float bias, uint64_t key);

/* The same result, taken from the bounds b of m (NULL: none) where they
 * decide it. */
float coil_pcf_shadowed_bounded(const coil_depth_map *m, const coil_depth_bounds *b, float x, float y, float z,
                                float radius, int samples, int regular, float bias, uint64_t key);

/* Deep map visibility at raster (x, y), depth z, filtered over radius texels. */
float coil_deep_visibility(const coil_deep_map *m, float x, float y, float z, float radius, int samples,
                           int regular, float bias, uint64_t key);

/* A view matrix (camera space -> light space, +z along the light) for a
 * light at `from` looking at `to`. */
coil_mat4 coil_light_view(coil_vec3 from, coil_vec3 to);

#endif
