#include "hair/layers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/mem.h"
#include "util/vecmath.h"

void coil_hair_layers_free(coil_hair_layers *l)
{
    free(l->base);
    free(l->N);
    free(l->st);
    free(l->tris);
    free(l->mesh_vertex);
    free(l->P);
    free(l->rim);
    memset(l, 0, sizeof *l);
}

/* A mesh vertex with its position, for welding by value. */
typedef struct weld_entry {
    coil_vec3 p;
    int vertex;
} weld_entry;

static int compare_weld(const void *a, const void *b)
{
    const weld_entry *x = a, *y = b;
    if (x->p.x != y->p.x) return x->p.x < y->p.x ? -1 : 1;
    if (x->p.y != y->p.y) return x->p.y < y->p.y ? -1 : 1;
    if (x->p.z != y->p.z) return x->p.z < y->p.z ? -1 : 1;
    return x->vertex - y->vertex;
}

/* Per mesh vertex, the sum of the unit normals of the faces around every
 * vertex at the same position (thesis 4.2.1: "the average of the normals of
 * the polygons that share the vertex"; the sum has the same direction). */
static coil_status averaged_normals(const coil_mesh_data *mesh, coil_vec3 *sum, int *weld, char *err, size_t errlen)
{
    coil_vec3 *own = coil_calloc((size_t)mesh->nverts, sizeof *own);
    weld_entry *order = coil_alloc((size_t)mesh->nverts, sizeof *order);
    if (!own || !order) {
        free(own);
        free(order);
        snprintf(err, errlen, "out of memory for the layers' normals");
        return COIL_ERROR_NOMEM;
    }
    for (int t = 0; t < mesh->ntris; t++) {
        const int *v = mesh->tris + 3 * t;
        coil_vec3 cr = v3_cross(v3_sub(mesh->P[v[1]], mesh->P[v[0]]), v3_sub(mesh->P[v[2]], mesh->P[v[0]]));
        float len = v3_length(cr);
        if (!(len > 0.0f)) continue;
        coil_vec3 n = v3_scale(cr, 1.0f / len);
        for (int j = 0; j < 3; j++) own[v[j]] = v3_add(own[v[j]], n);
    }
    for (int i = 0; i < mesh->nverts; i++) order[i] = (weld_entry){mesh->P[i], i};
    qsort(order, (size_t)mesh->nverts, sizeof *order, compare_weld);
    for (int i = 0; i < mesh->nverts;) {
        int j = i;
        coil_vec3 s = v3(0, 0, 0);
        while (j < mesh->nverts && order[j].p.x == order[i].p.x && order[j].p.y == order[i].p.y &&
               order[j].p.z == order[i].p.z)
            s = v3_add(s, own[order[j++].vertex]);
        for (int k = i; k < j; k++) {
            sum[order[k].vertex] = s;
            weld[order[k].vertex] = order[i].vertex;
        }
        i = j;
    }
    free(own);
    free(order);
    return COIL_OK;
}

/* An edge of the scalp between welded positions (lo < hi). */
typedef struct rim_edge {
    int lo, hi;
} rim_edge;

static int compare_edge(const void *a, const void *b)
{
    const rim_edge *x = a, *y = b;
    if (x->lo != y->lo) return x->lo < y->lo ? -1 : 1;
    return (x->hi > y->hi) - (x->hi < y->hi);
}

/* rim[i] = 1 for the layer vertices on the scalp's border: on an edge that
 * only one selected triangle has, positions welded (a texture seam is not
 * a border). */
static coil_status mark_rim(const coil_mesh_data *mesh, const coil_scalp *scalp, const int *weld, const int *remap,
                            unsigned char *rim)
{
    size_t n = (size_t)scalp->ntris * 3;
    rim_edge *e = coil_alloc(n, sizeof *e);
    if (!e) return COIL_ERROR_NOMEM;
    for (int t = 0; t < scalp->ntris; t++) {
        const int *v = mesh->tris + 3 * scalp->mesh_tri[t];
        for (int j = 0; j < 3; j++) {
            int a = weld[v[j]], b = weld[v[(j + 1) % 3]];
            e[3 * t + j] = (rim_edge){a < b ? a : b, a < b ? b : a};
        }
    }
    qsort(e, n, sizeof *e, compare_edge);
    unsigned char *border = coil_calloc((size_t)mesh->nverts, 1);
    if (!border) {
        free(e);
        return COIL_ERROR_NOMEM;
    }
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && e[j].lo == e[i].lo && e[j].hi == e[i].hi) j++;
        if (j - i == 1) border[e[i].lo] = border[e[i].hi] = 1;
        i = j;
    }
    for (int v = 0; v < mesh->nverts; v++)
        if (remap[v] >= 0 && border[weld[v]]) rim[remap[v]] = 1;
    free(border);
    free(e);
    return COIL_OK;
}

coil_status coil_hair_layers_build(const coil_mesh_data *mesh, const coil_scalp *scalp, int nlayers,
                                   float height, size_t memory_limit, coil_hair_layers *out, char *err,
                                   size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (nlayers < 1 || nlayers > COIL_HAIR_LAYERS_MAX) {
        snprintf(err, errlen, "%d layers: the count must be from 1 to %d", nlayers, COIL_HAIR_LAYERS_MAX);
        return nlayers > COIL_HAIR_LAYERS_MAX ? COIL_ERROR_LIMIT : COIL_ERROR_INPUT;
    }
    if (!(height > 0.0f) || !isfinite(height)) {
        snprintf(err, errlen, "layer height %g must be a positive number", (double)height);
        return COIL_ERROR_INPUT;
    }
    if (!mesh || !mesh->P || !mesh->tris || mesh->nverts <= 0 || !scalp || scalp->ntris <= 0 || !scalp->mesh_tri) {
        snprintf(err, errlen, "the layers need a head mesh and a selected scalp");
        return COIL_ERROR_INPUT;
    }
    for (int t = 0; t < scalp->ntris; t++)
        if (scalp->mesh_tri[t] < 0 || scalp->mesh_tri[t] >= mesh->ntris) {
            snprintf(err, errlen, "scalp triangle %d is not a triangle of the head mesh", t);
            return COIL_ERROR_INPUT;
        }
    /* Refused before any allocation: the mesh's vertices bound the layer's. */
    size_t per_vertex = (size_t)nlayers * sizeof(coil_vec3) + 3 * sizeof(coil_vec3) + 2 * sizeof(float) + 3 * sizeof(int);
    size_t bytes;
    if (!coil_mul_size((size_t)mesh->nverts, per_vertex, &bytes) || bytes > memory_limit ||
        (size_t)scalp->ntris * 3 * sizeof(int) > memory_limit - bytes) {
        snprintf(err, errlen, "%d layers of a %d-vertex head are over the memory limit of %zu bytes", nlayers,
                 mesh->nverts, memory_limit);
        return COIL_ERROR_LIMIT;
    }

    coil_vec3 *sum = coil_calloc((size_t)mesh->nverts, sizeof *sum);
    int *remap = coil_alloc((size_t)mesh->nverts, sizeof *remap);
    int *weld = coil_alloc((size_t)mesh->nverts, sizeof *weld);
    coil_status st = sum && remap && weld ? averaged_normals(mesh, sum, weld, err, errlen) : COIL_ERROR_NOMEM;
    if (st != COIL_OK) {
        if (st == COIL_ERROR_NOMEM) snprintf(err, errlen, "out of memory for the layers");
        free(sum);
        free(remap);
        free(weld);
        return st;
    }
    int nv = 0;
    for (int v = 0; v < mesh->nverts; v++) remap[v] = -1;
    for (int t = 0; t < scalp->ntris; t++)
        for (int j = 0; j < 3; j++) {
            int v = mesh->tris[3 * scalp->mesh_tri[t] + j];
            if (remap[v] < 0) remap[v] = nv++;
        }
    out->nlayers = nlayers;
    out->height = height;
    out->nverts = nv;
    out->ntris = scalp->ntris;
    out->base = coil_alloc((size_t)nv, sizeof *out->base);
    out->N = coil_alloc((size_t)nv, sizeof *out->N);
    out->st = mesh->st ? coil_alloc((size_t)nv, 2 * sizeof *out->st) : NULL;
    out->tris = coil_alloc((size_t)scalp->ntris, 3 * sizeof *out->tris);
    out->mesh_vertex = coil_alloc((size_t)nv, sizeof *out->mesh_vertex);
    out->P = coil_alloc((size_t)nv * (size_t)nlayers, sizeof *out->P);
    out->rim = coil_calloc((size_t)nv, sizeof *out->rim);
    if (!out->base || !out->N || (mesh->st && !out->st) || !out->tris || !out->mesh_vertex || !out->P || !out->rim ||
        mark_rim(mesh, scalp, weld, remap, out->rim) != COIL_OK) {
        free(sum);
        free(remap);
        free(weld);
        coil_hair_layers_free(out);
        snprintf(err, errlen, "out of memory for %d layers", nlayers);
        return COIL_ERROR_NOMEM;
    }
    for (int t = 0; t < scalp->ntris; t++)
        for (int j = 0; j < 3; j++) out->tris[3 * t + j] = remap[mesh->tris[3 * scalp->mesh_tri[t] + j]];
    for (int v = 0; v < mesh->nverts; v++) {
        int i = remap[v];
        if (i < 0) continue;
        out->mesh_vertex[i] = v;
        out->base[i] = mesh->P[v];
        float len = v3_length(sum[v]);
        /* A vertex whose faces cancel out (a fold) keeps the mesh's normal. */
        coil_vec3 n = len > 0.0f ? v3_scale(sum[v], 1.0f / len) : mesh->N ? mesh->N[v] : v3(0, 0, 0);
        out->N[i] = n;
        if (out->st) {
            out->st[2 * i] = mesh->st[2 * v];
            out->st[2 * i + 1] = mesh->st[2 * v + 1];
        }
    }
    for (int k = 1; k <= nlayers; k++) {
        float d = coil_hair_layer_offset(k, nlayers, height);
        coil_vec3 *P = out->P + (size_t)(k - 1) * (size_t)nv;
        for (int i = 0; i < nv; i++) P[i] = v3_add(out->base[i], v3_scale(out->N[i], d));
    }
    free(sum);
    free(remap);
    free(weld);
    return COIL_OK;
}
