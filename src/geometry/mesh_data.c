/* Polygon mesh storage shared by the OBJ reader and the built-in head. */
#include "geometry/mesh_data.h"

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

int coil_mesh_compute_normals(coil_mesh_data *mesh)
{
    coil_vec3 *N = coil_calloc((size_t)(mesh->nverts > 0 ? mesh->nverts : 1), sizeof *N);
    if (!N) return 0;
    /* The unnormalised cross product is twice the triangle's area times its
     * unit normal, so summing it weights each face by its area. Sums are kept
     * in double so that large, finely tessellated meshes stay accurate. */
    double *sum = coil_calloc((size_t)(mesh->nverts > 0 ? mesh->nverts : 1), 3 * sizeof *sum);
    if (!sum) {
        free(N);
        return 0;
    }
    for (int t = 0; t < mesh->ntris; t++) {
        const int *tri = mesh->tris + 3 * (size_t)t;
        coil_vec3 a = mesh->P[tri[0]], b = mesh->P[tri[1]], c = mesh->P[tri[2]];
        coil_vec3 n = v3_cross(v3_sub(b, a), v3_sub(c, a));
        for (int k = 0; k < 3; k++) {
            double *s = sum + 3 * (size_t)tri[k];
            s[0] += n.x;
            s[1] += n.y;
            s[2] += n.z;
        }
    }
    for (int v = 0; v < mesh->nverts; v++) {
        const double *s = sum + 3 * (size_t)v;
        double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        /* A vertex touched only by degenerate triangles (or by none) has no
         * defined normal; any unit vector keeps shading finite. */
        N[v] = len > 0.0 ? v3((float)(s[0] / len), (float)(s[1] / len), (float)(s[2] / len))
                         : v3(0.0f, 0.0f, 1.0f);
    }
    free(sum);
    free(mesh->N);
    mesh->N = N;
    return 1;
}
