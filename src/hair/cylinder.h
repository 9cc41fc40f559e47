/* Generalized cylinders (thesis 3.3, 4.2.7 HPGeneralizedCylinder; notes
 * 1.3): a circular cross-section swept along a curve on rotation-minimising
 * frames (frames.h), emitted as a triangle mesh.
 *
 * The curve's n control points are joined by `segments` straight pieces
 * per span on their Hermite curve (polyline.h), so the tube has
 * S = (n - 1) * segments segments and S + 1 rings. Ring i has sides + 1
 * vertices c_i + r_i (cos phi N_i + sin phi B_i), phi = 2 pi j / sides,
 * j = 0..sides: the seam is duplicated (j = 0 and j = sides share a
 * position but not their s), so one image maps once round the tube. Each
 * quad between neighbouring rings is two triangles: exactly
 * sides * S * 2 triangles per cylinder (the thesis's n x 16 x 8 x 2 for
 * fig 6.17). Texture coordinates: s = j / sides around, t = arc length /
 * length along (fig 5.11-5.13). Vertex normals are the ring's radial
 * direction, tilted by the taper's slope, so smooth shading reads the tube
 * as round (fig 6.18).
 *
 * Taper: r(a) = radius * (1 - taper * ramp(a)) at the fraction a of the
 * length, ramp 0 before taper_start and rising linearly to 1 at the tip;
 * taper 1 closes the tube to a point. */
#ifndef COIL_HAIR_CYLINDER_H
#define COIL_HAIR_CYLINDER_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "hair/head_sdf.h"

#define COIL_GC_MAX_SIDES 256
#define COIL_GC_MAX_SEGMENTS 1024

/* Triangles in object space with smooth normals, texture coordinates and a
 * colour per vertex: what the cluster generators emit (as a
 * PointsPolygons mesh). */
typedef struct coil_hair_mesh {
    int nverts, ntris;
    int cap_verts, cap_tris;
    coil_vec3 *P;
    coil_vec3 *N;            /* unit, per vertex */
    float *st;               /* 2 per vertex */
    coil_color *Cs;          /* per vertex */
    int *tris;               /* 3 per triangle, counter-clockwise seen from outside */
    size_t pages[5];         /* each array's pages, or 0 (util/mem.h's blocks): for coil_hair_mesh_free */
} coil_hair_mesh;

/* Bytes for a mesh of verts vertices and tris triangles; SIZE_MAX if it
 * does not fit. */
size_t coil_hair_mesh_bytes(size_t verts, size_t tris);

/* Makes room for verts more vertices and tris more triangles. Refuses
 * counts past INT_MAX and totals over memory_limit (COIL_ERROR_LIMIT)
 * before allocating. On failure the mesh is unchanged. */
coil_status coil_hair_mesh_reserve(coil_hair_mesh *mesh, size_t verts, size_t tris, size_t memory_limit,
                                   char *err, size_t errlen);
void coil_hair_mesh_free(coil_hair_mesh *mesh);

typedef struct coil_gc_params {
    int sides;               /* 2..COIL_GC_MAX_SIDES; default 8 (thesis) */
    int segments;            /* per span of the curve, 1..COIL_GC_MAX_SEGMENTS; default 4 (fig 6.18) */
    float radius;            /* > 0, object units; default 0.01 */
    float taper;             /* 0..1; default 0 */
    float taper_start;       /* 0..1 (below 1); default 0 */
} coil_gc_params;

void coil_gc_params_defaults(coil_gc_params *params);

/* Checks the parameters (message in err; COIL_ERROR_INPUT). */
coil_status coil_gc_params_check(const coil_gc_params *params, char *err, size_t errlen);

/* Vertices and triangles of one cylinder around a curve of npoints >= 2. */
void coil_gc_counts(const coil_gc_params *params, int npoints, size_t *verts, size_t *tris);

/* Appends one cylinder around p[0..n-1] (n >= 2) to mesh, which must have
 * room for coil_gc_counts. Its radius is params->radius * scale and every
 * vertex gets colour. With head not NULL each ring's centre is kept at
 * least its radius plus clearance outside the head, so no vertex is inside
 * (the signed distance is 1-Lipschitz). scratch holds
 * coil_gc_scratch_bytes(params, n) bytes. */
size_t coil_gc_scratch_bytes(const coil_gc_params *params, int npoints);
void coil_gc_append(coil_hair_mesh *mesh, const coil_vec3 *p, int n, const coil_gc_params *params, float scale,
                    coil_color colour, const coil_head_sdf *head, float clearance, void *scratch);

#endif
