/* A set of hair curves: the data every straight-hair step reads and writes
 * (thesis ch. 3.2). Control curves, styled curves, duplicates, interpolated
 * hairs and polylines are all coil_hair_curves; only the final emission
 * (strands.h) turns them into renderable strands.
 *
 * Everything is in the head mesh's object space. Curve i owns the points
 * P[first_point[i]] .. P[first_point[i] + npoints[i] - 1]; point 0 is the
 * root, on the scalp. Curves are stored back to back in order, so
 * first_point[i+1] == first_point[i] + npoints[i]. */
#ifndef COIL_HAIR_CURVES_H
#define COIL_HAIR_CURVES_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "util/random.h"

/* Random streams of the hair operations (util/random.h coil_random4): each
 * operation draws from its own, so adding one leaves the others' draws. */
enum {
    COIL_HAIR_STREAM_DUPLICATE = 1,
    COIL_HAIR_STREAM_INTERPOLATE,
    COIL_HAIR_STREAM_PHASE,
    COIL_HAIR_STREAM_LENGTH,
    COIL_HAIR_STREAM_JITTER,
    COIL_HAIR_STREAM_COLOUR
};

typedef struct coil_hair_curves {
    int ncurves;
    int total_points;
    int *npoints;            /* per curve, >= 2 */
    int *first_point;        /* per curve: index of its root in P */
    coil_vec3 *P;            /* total_points positions */
    int *root_tri;           /* per curve: index into the coil_scalp triangles, or -1 if unattached */
    coil_vec3 *root_bary;    /* per curve: barycentric weights (A, B, C) of the root in root_tri */
    coil_vec3 *root_N;       /* per curve: unit surface normal at the root */
    int *part;               /* per curve: part id (see coil_scalp.part); blending stays within a part */
} coil_hair_curves;

/* Bytes a set of ncurves curves with total_points points needs; SIZE_MAX if
 * that does not fit in size_t. Every step checks this against the caller's
 * memory limit before allocating. */
size_t coil_hair_curves_bytes(size_t ncurves, size_t total_points);

/* Allocates a zeroed set of ncurves curves and total_points points (npoints
 * and first_point are left for the caller to fill). Refuses counts beyond
 * INT_MAX and sizes beyond memory_limit (COIL_ERROR_LIMIT). */
coil_status coil_hair_curves_alloc(int ncurves, size_t total_points, size_t memory_limit,
                                   coil_hair_curves *out, char *err, size_t errlen);

/* Frees the arrays and zeroes the struct (safe on a zeroed struct). */
void coil_hair_curves_free(coil_hair_curves *curves);

/* Checks the layout invariants (sizes, npoints >= 2, contiguous
 * first_point, finite points). Every step validates its input with it. */
coil_status coil_hair_curves_check(const coil_hair_curves *curves, char *err, size_t errlen);

/* A deep copy of src into out. */
coil_status coil_hair_curves_copy(const coil_hair_curves *src, size_t memory_limit,
                                  coil_hair_curves *out, char *err, size_t errlen);

/* Appends a copy of every curve of src to dst (dst may be empty/zeroed). On
 * failure dst is unchanged. */
coil_status coil_hair_curves_append(coil_hair_curves *dst, const coil_hair_curves *src,
                                    size_t memory_limit, char *err, size_t errlen);

/* Arc length of curve i (sum of its segment lengths). */
float coil_hair_curve_length(const coil_hair_curves *curves, int i);

#endif
