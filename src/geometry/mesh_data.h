/* Polygon meshes as read from files or generated (object space), before the
 * scene places them in camera space. */
#ifndef COIL_GEOMETRY_MESH_DATA_H
#define COIL_GEOMETRY_MESH_DATA_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"

typedef struct coil_mesh_data {
    int nverts, ntris;
    coil_vec3 *P;
    coil_vec3 *N;          /* per vertex, or NULL */
    float *st;             /* 2 per vertex, or NULL */
    int *tris;             /* 3 per triangle, counter-clockwise seen from outside */
    int ngroups;           /* OBJ `g` names (group 0 is "default") */
    char **group_names;
    int *tri_group;        /* per triangle */
    int nmaterials;        /* OBJ `usemtl` names (material 0 is "default") */
    char **material_names;
    int *tri_material;     /* per triangle */
} coil_mesh_data;

void coil_mesh_data_free(coil_mesh_data *mesh);
/* A deep copy of src into dst (which it overwrites). Returns 0 if out of
 * memory, with dst empty. */
int coil_mesh_data_copy(const coil_mesh_data *src, coil_mesh_data *dst);

/* Area-weighted vertex normals (replaces N). Returns 0 if out of memory. */
int coil_mesh_compute_normals(coil_mesh_data *mesh);

/* Reads a Wavefront OBJ file: v, vt, vn, f (with v, v/vt, v//vn, v/vt/vn and
 * negative indices; polygons triangulated as fans), g, o, usemtl; other
 * statements are ignored. Vertices are split where one position is used with
 * different vt/vn. Errors read "path:line:col: error: ..." in the context.
 * Refuses files and meshes over the context's memory limit. */
coil_status coil_obj_read(coil_context *ctx, const char *path, coil_mesh_data *out);
/* The same from memory, refusing meshes over memory_limit bytes; `name` is
 * used in messages. */
coil_status coil_obj_parse(coil_context *ctx, const char *text, size_t length, const char *name,
                           size_t memory_limit, coil_mesh_data *out);

/* The built-in head: a smooth closed head with neck, about unit size
 * (crown at y ~ 1, chin at y ~ 0.04, neck down to y = -0.6, facing +z), with vertex normals, st,
 * and the triangles of the scalp in group "scalp" (the rest in "skin").
 * `detail` (1..8) scales the tessellation; 4 gives about 10,000 triangles. */
coil_status coil_head_build(coil_context *ctx, int detail, coil_mesh_data *out);

#endif
