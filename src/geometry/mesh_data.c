/* Polygon mesh storage shared by the OBJ reader and the built-in head. */
#include "geometry/mesh_data.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "util/mem.h"
#include "util/vecmath.h"

void coil_mesh_data_free(coil_mesh_data *mesh)
{
    if (!mesh) return;
    free(mesh->P);
    free(mesh->N);
    free(mesh->st);
    free(mesh->tris);
    if (mesh->group_names)
        for (int i = 0; i < mesh->ngroups; i++) free(mesh->group_names[i]);
    free(mesh->group_names);
    free(mesh->tri_group);
    if (mesh->material_names)
        for (int i = 0; i < mesh->nmaterials; i++) free(mesh->material_names[i]);
    free(mesh->material_names);
    free(mesh->tri_material);
    memset(mesh, 0, sizeof *mesh);
}

static void *copy_of(const void *src, size_t n, size_t size, int *ok)
{
    if (!src || !*ok) return NULL;
    void *dst = coil_alloc(n ? n : 1, size);
    if (!dst) {
        *ok = 0;
        return NULL;
    }
    memcpy(dst, src, n * size);
    return dst;
}

static char **copy_names(char *const *src, int n, int *ok)
{
    if (!src || !*ok) return NULL;
    char **dst = coil_calloc((size_t)(n > 0 ? n : 1), sizeof *dst);
    if (!dst) {
        *ok = 0;
        return NULL;
    }
    for (int i = 0; i < n; i++)
        if (src[i] && !(dst[i] = coil_strdup(src[i]))) *ok = 0;
    return dst;
}

int coil_mesh_data_copy(const coil_mesh_data *src, coil_mesh_data *dst)
{
    int ok = 1;
    size_t nv = (size_t)(src->nverts > 0 ? src->nverts : 0), nt = (size_t)(src->ntris > 0 ? src->ntris : 0);
    memset(dst, 0, sizeof *dst);
    dst->nverts = src->nverts;
    dst->ntris = src->ntris;
    dst->ngroups = src->ngroups;
    dst->nmaterials = src->nmaterials;
    dst->P = copy_of(src->P, nv, sizeof *src->P, &ok);
    dst->N = copy_of(src->N, nv, sizeof *src->N, &ok);
    dst->st = copy_of(src->st, 2 * nv, sizeof *src->st, &ok);
    dst->tris = copy_of(src->tris, 3 * nt, sizeof *src->tris, &ok);
    dst->tri_group = copy_of(src->tri_group, nt, sizeof *src->tri_group, &ok);
    dst->tri_material = copy_of(src->tri_material, nt, sizeof *src->tri_material, &ok);
    dst->group_names = copy_names(src->group_names, src->ngroups, &ok);
    dst->material_names = copy_names(src->material_names, src->nmaterials, &ok);
    if (!ok) coil_mesh_data_free(dst);
    return ok;
}

/* The first vertex with the same position as each vertex: meshes split
 * where texture coordinates differ (an OBJ's v/vt), and those copies must
 * share one normal or every seam shows. Open addressing on the position's
 * bits; returns NULL if out of memory. */
static int *position_representatives(const coil_mesh_data *mesh)
{
    size_t n = (size_t)(mesh->nverts > 0 ? mesh->nverts : 1), cap = 1;
    while (cap < 2 * n) cap <<= 1;
    int *table = coil_alloc(cap, sizeof *table), *rep = coil_alloc(n, sizeof *rep);
    if (!table || !rep) {
        free(table);
        free(rep);
        return NULL;
    }
    for (size_t i = 0; i < cap; i++) table[i] = -1;
    for (int v = 0; v < mesh->nverts; v++) {
        uint32_t bits[3];
        memcpy(bits, &mesh->P[v], sizeof bits);
        uint64_t h = ((uint64_t)bits[0] * 0x9E3779B97F4A7C15ull) ^ ((uint64_t)bits[1] * 0xC2B2AE3D27D4EB4Full) ^
                     ((uint64_t)bits[2] * 0x165667B19E3779F9ull);
        size_t slot = (size_t)(h ^ (h >> 29)) & (cap - 1);
        for (;;) {
            int other = table[slot];
            if (other < 0) {
                table[slot] = v;
                rep[v] = v;
                break;
            }
            if (memcmp(&mesh->P[other], &mesh->P[v], sizeof(coil_vec3)) == 0) {
                rep[v] = other;
                break;
            }
            slot = (slot + 1) & (cap - 1);
        }
    }
    free(table);
    return rep;
}

int coil_mesh_compute_normals(coil_mesh_data *mesh)
{
    coil_vec3 *N = coil_calloc((size_t)(mesh->nverts > 0 ? mesh->nverts : 1), sizeof *N);
    if (!N) return 0;
    /* The unnormalised cross product is twice the triangle's area times its
     * unit normal, so summing it weights each face by its area. Sums are kept
     * in double so that large, finely tessellated meshes stay accurate. */
    double *sum = coil_calloc((size_t)(mesh->nverts > 0 ? mesh->nverts : 1), 3 * sizeof *sum);
    int *rep = position_representatives(mesh);
    if (!sum || !rep) {
        free(N);
        free(sum);
        free(rep);
        return 0;
    }
    for (int t = 0; t < mesh->ntris; t++) {
        const int *tri = mesh->tris + 3 * (size_t)t;
        coil_vec3 a = mesh->P[tri[0]], b = mesh->P[tri[1]], c = mesh->P[tri[2]];
        coil_vec3 n = v3_cross(v3_sub(b, a), v3_sub(c, a));
        for (int k = 0; k < 3; k++) {
            double *s = sum + 3 * (size_t)rep[tri[k]];
            s[0] += n.x;
            s[1] += n.y;
            s[2] += n.z;
        }
    }
    for (int v = 0; v < mesh->nverts; v++) {
        const double *s = sum + 3 * (size_t)rep[v];
        double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        /* A vertex touched only by degenerate triangles (or by none) has no
         * defined normal; any unit vector keeps shading finite. */
        N[v] = len > 0.0 ? v3((float)(s[0] / len), (float)(s[1] / len), (float)(s[2] / len))
                         : v3(0.0f, 0.0f, 1.0f);
    }
    free(rep);
    free(sum);
    free(mesh->N);
    mesh->N = N;
    return 1;
}
