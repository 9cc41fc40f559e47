/* Natural curly hair as concentric layers (HPLayer; thesis 3.1, 4.2.1,
 * fig 4.1/4.2): n copies of the selected scalp, layer k (1..n) with every
 * vertex moved along its vertex normal,
 *
 *     V_k = V_0 + (k * h / n) * N_0,
 *
 * where N_0 is the average of the unit normals of the faces around the
 * vertex (4.2.1). The layers share their vertices and triangles (one index
 * list for all of them), so each layer is gap-free and shades smoothly, and
 * keep the base mesh's texture coordinates. Positions are welded by value
 * before normals are averaged, so vertices the mesh split at a texture seam
 * move together and the seam does not open. Object space. */
#ifndef COIL_HAIR_LAYERS_H
#define COIL_HAIR_LAYERS_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "geometry/mesh_data.h"
#include "hair/scalp.h"

/* More layers than this is never a hairstyle (the thesis used 1..20). */
#define COIL_HAIR_LAYERS_MAX 256

typedef struct coil_hair_layers {
    int nlayers;               /* n */
    float height;              /* h, object units */
    int nverts, ntris;         /* per layer */
    coil_vec3 *base;           /* nverts: the selected scalp's vertices V_0 */
    coil_vec3 *N;              /* nverts: unit averaged vertex normals N_0 */
    float *st;                 /* 2 per vertex (the base's), or NULL if the mesh has none */
    int *tris;                 /* 3 per triangle, indices into one layer's vertices */
    int *mesh_vertex;          /* nverts: each vertex's index in the source mesh */
    coil_vec3 *P;              /* nlayers * nverts: layer k (1..n) from P[(k - 1) * nverts] */
    unsigned char *rim;        /* nverts: 1 on the scalp's border (an edge of one selected triangle) */
} coil_hair_layers;

/* The offset of layer k (0..n) along the normal: k * h / n, the one
 * expression every caller (and test) uses. */
static inline float coil_hair_layer_offset(int k, int nlayers, float height)
{
    return (float)k * height / (float)nlayers;
}

/* Builds the layers over the scalp's triangles (scalp->mesh_tri index the
 * mesh). Errors: nlayers outside 1..COIL_HAIR_LAYERS_MAX, a height that is
 * not a positive finite number, a scalp that does not belong to the mesh
 * (COIL_ERROR_INPUT); layers over memory_limit (COIL_ERROR_LIMIT), refused
 * before allocating. */
coil_status coil_hair_layers_build(const coil_mesh_data *mesh, const coil_scalp *scalp, int nlayers,
                                   float height, size_t memory_limit, coil_hair_layers *out, char *err,
                                   size_t errlen);

void coil_hair_layers_free(coil_hair_layers *layers);

#endif
