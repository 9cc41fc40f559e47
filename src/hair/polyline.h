/* Curves to polylines (thesis 3.2.3, 4.2.6 HPPolyline): m straight
 * segments between each pair of control points, on the Hermite curve
 * through them.
 *
 * Between control points p1 = P[i] and p2 = P[i+1], with tangents r1, r2
 * (4.2.6.1, after Wright's LightWave SDK):
 *     t2 = t*t; t3 = t2*t; h2 = 3*t2 - 2*t3; h1 = 1 - h2; h4 = t3 - t2;
 *     h3 = h4 - t2 + t;  p(t) = h1*p1 + h2*p2 + h3*r1 + h4*r2,  0 <= t <= 1.
 * The thesis takes the tangents "from the neighbouring control points"
 * without printing the formula; we use the Catmull-Rom tangent
 * r_i = (P[i+1] - P[i-1]) / 2, the usual choice for a curve that passes
 * through its control points. At the ends the thesis creates imaginary
 * points "using the closest three existing points" (4.2.6.1): we take the
 * quadratic through them, P[-1] = 3P[0] - 3P[1] + P[2] (and the mirror at
 * the tip), so r_0 is that parabola's derivative; a two-point curve uses
 * the straight line, P[-1] = 2P[0] - P[1].
 *
 * The thesis notes (4.2.6.3) that a fixed m wastes segments on straight
 * curves and "a more advanced approach would be to consider the tangents
 * or angles between control points and create extra segments only when
 * needed": the adaptive mode does that. */
#ifndef COIL_HAIR_POLYLINE_H
#define COIL_HAIR_POLYLINE_H

#include <stddef.h>
#include "coil/coil.h"
#include "hair/curves.h"

#define COIL_POLYLINE_MAX_SEGMENTS 1024

typedef struct coil_polyline_params {
    int segments;        /* m per span in the fixed mode, 1..COIL_POLYLINE_MAX_SEGMENTS; default 5 (fig 6.9) */
    float max_angle;     /* degrees, 0 < max_angle < 180 selects the adaptive mode; default 0 (fixed) */
    int max_segments;    /* adaptive mode: cap per span, 1..COIL_POLYLINE_MAX_SEGMENTS; default 16 */
    int threads;         /* <= 0 (default): every core; the result is the same for any count */
} coil_polyline_params;

void coil_polyline_params_defaults(coil_polyline_params *params);

/* The Hermite point p(t) of the span p1..p2 with tangents r1, r2. */
coil_vec3 coil_hermite_point(coil_vec3 p1, coil_vec3 p2, coil_vec3 r1, coil_vec3 r2, float t);

/* The tangents r[0..n-1] of the n >= 2 control points p, as described above. */
void coil_polyline_tangents(const coil_vec3 *p, int n, coil_vec3 *r);

/* Converts every curve into a polyline. Fixed mode: each span gets m
 * segments at t = k/m, so a curve of n points becomes (n-1)m + 1 points.
 * Adaptive mode: each span gets the fewest segments (at least 1, at most
 * max_segments) such that the angle between any two consecutive segments
 * of the whole polyline, control points included, is at most max_angle;
 * where the cap is reached the bound may not hold. Control points are
 * always kept, the root fields copied. Errors: bad parameters, invalid
 * curves (COIL_ERROR_INPUT); over memory_limit (COIL_ERROR_LIMIT). */
coil_status coil_hair_polyline(const coil_hair_curves *curves, const coil_polyline_params *params,
                               size_t memory_limit, coil_hair_curves *out, char *err, size_t errlen);

/* Resamples n >= 2 control points p onto the Hermite curve at m >= 2 points
 * equally spaced in arc length (measured on a fine polyline of the curve);
 * the first and last points are p[0] and p[n-1]. scratch must hold
 * coil_polyline_resample_scratch(n) vectors. Used by interpolation
 * (appendix C.2) and by curl and wave. */
size_t coil_polyline_resample_scratch(int n);
void coil_polyline_resample(const coil_vec3 *p, int n, int m, coil_vec3 *out, coil_vec3 *scratch);

#endif
