/* The scalp: the triangles of a head mesh that grow hair (thesis 3.2.2: "we
 * ask the user to select the polygons on the head model where they would
 * like hair to be placed"; 4.2.2.1: control hairs require triangles).
 *
 * A scene file cannot click on polygons, so the selection is described: by
 * OBJ group or material name, by a plane, by a cone of directions, and by a
 * UV mask image. All given predicates must hold (AND). The mesh is already
 * triangulated (coil_obj_read fans polygons), object space. */
#ifndef COIL_HAIR_SCALP_H
#define COIL_HAIR_SCALP_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "geometry/mesh_data.h"

/* Where each scalp triangle's part id comes from. Interpolation
 * (interpolate.h) blends only control hairs of the same part, so parts are
 * how a parting or a fringe is kept apart (thesis appendix C.2). */
typedef enum coil_scalp_part_source {
    COIL_SCALP_PART_NONE = 0,   /* every triangle is part 0 (default) */
    COIL_SCALP_PART_GROUP,      /* the mesh's OBJ group index (coil_mesh_data.tri_group) */
    COIL_SCALP_PART_MATERIAL    /* the mesh's material index (coil_mesh_data.tri_material) */
} coil_scalp_part_source;

/* Which way a cone test measures a triangle's direction. */
typedef enum coil_scalp_cone_mode {
    COIL_SCALP_CONE_NORMAL = 0, /* the face normal */
    COIL_SCALP_CONE_FROM_CENTRE /* the direction from cone_centre to the centroid */
} coil_scalp_cone_mode;

typedef struct coil_scalp_selection {
    /* Keep triangles in any of these OBJ groups (names as in `g`). ngroups 0: no group test. */
    const char *const *groups;
    int ngroups;
    /* Keep triangles with any of these materials (names as in `usemtl`). nmaterials 0: no test. */
    const char *const *materials;
    int nmaterials;
    /* use_plane: keep triangles whose centroid c has dot(c - plane_point, plane_normal) > 0. */
    int use_plane;
    coil_vec3 plane_point, plane_normal;
    /* use_cone: keep triangles whose direction (see cone_mode) is within
     * cone_angle degrees (0..180) of cone_direction. */
    int use_cone;
    coil_scalp_cone_mode cone_mode;
    coil_vec3 cone_direction, cone_centre;
    float cone_angle;
    /* mask != NULL: keep triangles whose centroid (s, t) (the mean of the
     * vertices' st) samples a value > 0.5 in this grey image: mask_width x
     * mask_height floats, row by row, row 0 at t = 0, nearest pixel,
     * clamped at the borders. Needs a mesh with st. */
    const float *mask;
    int mask_width, mask_height;
    coil_scalp_part_source part_source;
} coil_scalp_selection;

/* The selected triangles, copied out of the mesh (object space). Triangle i
 * has vertices P[3i..3i+2] (counter-clockwise seen from outside) and unit
 * vertex normals N[3i..3i+2] (the face normal where the mesh has none). */
typedef struct coil_scalp {
    int ntris;
    coil_vec3 *P;          /* 3 per triangle */
    coil_vec3 *N;          /* 3 per triangle, unit */
    float *area;           /* per triangle */
    coil_vec3 *face_N;     /* per triangle, unit, from the winding */
    coil_vec3 *centroid;   /* per triangle: (A + B + C) / 3 */
    int *part;             /* per triangle part id */
    int *mesh_tri;         /* per triangle: its index in the source mesh */
    double total_area;
} coil_scalp;

/* No predicates (every triangle), part source NONE. */
void coil_scalp_selection_defaults(coil_scalp_selection *sel);

/* Selects the scalp. Zero-area triangles are never selected. Errors: an
 * invalid mesh, a group or material name the mesh does not have, a zero
 * plane normal or cone direction, a cone angle outside 0..180, a mask
 * without st, or a selection that keeps no triangle (COIL_ERROR_INPUT);
 * a scalp larger than memory_limit (COIL_ERROR_LIMIT). */
coil_status coil_scalp_select(const coil_mesh_data *mesh, const coil_scalp_selection *sel, size_t memory_limit,
                              coil_scalp *out, char *err, size_t errlen);

void coil_scalp_free(coil_scalp *scalp);

/* A parting: splits every part in two by a plane, part' = 2 * part + side,
 * side 1 where the centroid is on the plane normal's side. Call it after
 * coil_scalp_select and before making control curves. */
coil_status coil_scalp_split_parts(coil_scalp *scalp, coil_vec3 plane_point, coil_vec3 plane_normal,
                                   char *err, size_t errlen);

/* The point with barycentric weights bary = (a, b, c) on triangle tri, and
 * the unit interpolated vertex normal there (the face normal if the
 * interpolation vanishes). */
coil_vec3 coil_scalp_point(const coil_scalp *scalp, int tri, coil_vec3 bary);
coil_vec3 coil_scalp_normal(const coil_scalp *scalp, int tri, coil_vec3 bary);

/* The scalp triangle closest to p, with the barycentric weights of the
 * closest point on it (brute force: scalps are small). -1 if ntris is 0. */
int coil_scalp_closest(const coil_scalp *scalp, coil_vec3 p, coil_vec3 *bary);

#endif
