/* Signed distance to the head mesh, for keeping hair out of the head.
 *
 * The distance is to the nearest triangle (found through a uniform grid of
 * triangle lists built from the mesh); the sign is that of the nearest
 * triangle's face normal: negative inside. Where several triangles are
 * equally near (at an edge or vertex) the one whose normal is most nearly
 * parallel to p - closest decides, which settles the sign at convex and
 * concave edges alike. Meant for closed or nearly closed heads; far from an
 * open boundary the sign is still that of the nearest face. */
#ifndef COIL_HAIR_HEAD_SDF_H
#define COIL_HAIR_HEAD_SDF_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "geometry/mesh_data.h"

typedef struct coil_head_sdf {
    int ntris;
    coil_vec3 *P;            /* 3 per triangle (copied from the mesh) */
    coil_vec3 *face_N;       /* per triangle, unit */
    coil_vec3 lo, cell;      /* grid origin and cell size */
    int nx, ny, nz;
    int *cell_start;         /* nx*ny*nz + 1 offsets into cell_tris */
    int *cell_tris;
    unsigned char *cell_state; /* per cell: COIL_HEAD_CELL_* */
    /* The head as an Embree scene (hair/head_embree.h), which answers the
     * queries when present: the same exact results, several times faster
     * (coil-bench --only raytrace). NULL: the grid answers. */
    struct coil_head_embree *embree;
} coil_head_sdf;

/* Cells that hold triangles, and empty cells outside or enclosed by the
 * mesh (found by a flood fill from the grid's border). An open mesh (a scan
 * with an open neck) lets the flood in, so its inside reads as outside away
 * from the surface. */
enum { COIL_HEAD_CELL_SURFACE = 0, COIL_HEAD_CELL_OUTSIDE = 1, COIL_HEAD_CELL_INSIDE = 2 };

/* The result of a query. */
typedef struct coil_head_hit {
    float distance;          /* signed: < 0 inside */
    coil_vec3 closest;       /* nearest point on the mesh */
    coil_vec3 normal;        /* unit face normal of the nearest triangle */
    int tri;                 /* its index in coil_head_sdf.P / face_N */
} coil_head_hit;

/* Builds the grid (about 2 triangles per cell) and the Embree scene that
 * answers the queries. Zero-area triangles are skipped. Errors: no
 * triangles, indices out of range (COIL_ERROR_INPUT); over memory_limit
 * (COIL_ERROR_LIMIT); Embree's own (COIL_ERROR_RENDER). */
coil_status coil_head_sdf_build(const coil_mesh_data *mesh, size_t memory_limit, coil_head_sdf *out,
                                char *err, size_t errlen);
/* The grid alone (the hand-written search), for comparisons. */
coil_status coil_head_sdf_build_grid(const coil_mesh_data *mesh, size_t memory_limit, coil_head_sdf *out,
                                     char *err, size_t errlen);
void coil_head_sdf_free(coil_head_sdf *sdf);

/* The signed distance from p to the head, and where it was measured. A
 * non-finite p gets distance FLT_MAX and tri -1. */
coil_head_hit coil_head_sdf_query(const coil_head_sdf *sdf, coil_vec3 p);

/* The collision test: 1 and *hit (as coil_head_sdf_query) if p is inside
 * the head or nearer to it than radius; 0 if p is outside and at least
 * radius away, decided from the cells near p without a full search (a
 * far-away point costs no more than a near one). */
int coil_head_sdf_within(const coil_head_sdf *sdf, coil_vec3 p, float radius, coil_head_hit *hit);

/* The point of triangle abc closest to p, with its barycentric weights. */
coil_vec3 coil_closest_point_triangle(coil_vec3 p, coil_vec3 a, coil_vec3 b, coil_vec3 c, coil_vec3 *bary);

#endif
