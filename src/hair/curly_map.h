/* The opacity and tangent maps of natural curly hair's layers (thesis 3.1,
 * 4.2.1, appendix A; docs/hair-curly.md).
 *
 * A tile is a toroidal box, 1 x 1 tile widths across (x along s, y along
 * t) and `depth` tile widths high (z along the layers' normal, from the
 * scalp at 0 to the top layer at depth). It holds `density` random curly
 * splines: each a Catmull-Rom spline through control points a quarter
 * turn apart on a helix about a leaning axis, with its own radius,
 * frequency, handedness, phase and length. Layer k of n sees the tile's
 * slab of thickness `slice` (a fraction of the height) about z = k / n:
 * every spline piece inside the slab is drawn, anti-aliased, as a strand
 * of `strand_radius` into the opacity map (1 = hair, 0 = gap; overlapping
 * strands combine as 1 - prod(1 - a)), and its unit tangent (x, y, z in
 * the layer's frame s, t, N; z >= 0, growing away from the scalp) into the
 * tangent map, stored as (T + 1) / 2 (0.5 where no strand is), where that
 * strand covers the pixel most. Pieces are drawn
 * with wrap-around, so a map is periodic: its left edge continues its
 * right edge and its top its bottom, and tiles repeat without seams.
 *
 * Values are rounded to OpenEXR's half precision, as the maps' files hold
 * them, so a map generated in memory and the same map written to EXR and
 * read back are the same pixels. Everything depends only on the
 * parameters (seed included). */
#ifndef COIL_HAIR_CURLY_MAP_H
#define COIL_HAIR_CURLY_MAP_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "coil/shader.h"

#define COIL_CURLY_MAX_DENSITY 100000
#define COIL_CURLY_MAX_RESOLUTION 4096
#define COIL_CURLY_MAX_TURNS 64
/* Pixel visits (an estimate, coil_curly_work) the maps of one request may
 * cost: about a second of drawing at most, so that the work of a
 * request is bounded by its counts. */
#define COIL_CURLY_MAX_WORK 1e8

typedef struct coil_curly_params {
    int density;             /* splines per tile; default 600 */
    float curl_radius;       /* helix radius, tile widths; default 0.03 */
    float curl_frequency;    /* turns of a full-length spline over the tile's height; default 3 */
    float strand_radius;     /* tile widths; default 0.004 */
    float depth;             /* the tile's height in tile widths (h / tile width); default 0.3 */
    float slice;             /* each layer's slab, fraction of the height; default 0.05 */
    float length_variation;  /* splines end at a height fraction uniform in [1 - v, 1]; default 0.3 */
    int resolution;          /* pixels per tile side; default 256 */
    uint64_t seed;           /* default 0 */
} coil_curly_params;

void coil_curly_params_defaults(coil_curly_params *params);

/* Checks the parameters' ranges (COIL_ERROR_INPUT with the parameter's
 * name, or COIL_ERROR_LIMIT for a density, resolution or curl frequency
 * above the maxima above). */
coil_status coil_curly_params_check(const coil_curly_params *params, char *err, size_t errlen);

/* The tile's splines, sampled as polylines. */
typedef struct coil_curly_tile {
    coil_curly_params params;
    int nsplines;
    int points;              /* samples per spline */
    coil_vec3 *P;            /* nsplines * points; x, y in tile widths (not wrapped), z in height fractions */
} coil_curly_tile;

/* Bytes of the maps of nlayers layers: what a caller checks against its
 * memory limit before asking for them. 0 on overflow. */
size_t coil_curly_maps_bytes(const coil_curly_params *params, int nlayers);

/* The estimated pixel visits of slicing nlayers layers (used against
 * COIL_CURLY_MAX_WORK before any work). */
double coil_curly_work(const coil_curly_params *params, int nlayers);

/* Builds the splines; refuses (COIL_ERROR_LIMIT) parameters whose single
 * slice would be over COIL_CURLY_MAX_WORK. */
coil_status coil_curly_tile_build(const coil_curly_params *params, size_t memory_limit, coil_curly_tile *out,
                                  char *err, size_t errlen);
void coil_curly_tile_free(coil_curly_tile *tile);

/* Slices the tile at height fraction `height` (k / n for layer k of n):
 * opacity receives resolution^2 values and tangent 3 per pixel ((T + 1) / 2;
 * 0.5, that is T = 0, where no strand is), row 0 at t = 0. */
void coil_curly_slice(const coil_curly_tile *tile, float height, float *opacity, float *tangent);

/* The nearest half-precision value (round to nearest even; OpenEXR HALF). */
float coil_round_to_half(float v);

#endif
