/* Small meshes for the hair tests, built in memory (no geometry library
 * needed). */
#ifndef COIL_TEST_HAIR_MESHES_H
#define COIL_TEST_HAIR_MESHES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "geometry/mesh_data.h"
#include "hair/scalp.h"
#include "util/vecmath.h"

static char hair_test_default_name[] = "default";
static char hair_test_scalp_name[] = "scalp";
static char hair_test_skin_name[] = "skin";
static char *hair_test_group_names[] = {hair_test_default_name, hair_test_scalp_name, hair_test_skin_name};
static char hair_test_hairmat_name[] = "hairmat";
static char *hair_test_material_names[] = {hair_test_default_name, hair_test_hairmat_name};

/* A UV sphere of the given radius at the origin: `rings` bands of latitude,
 * `sectors` of longitude, counter-clockwise from outside, radial vertex
 * normals, st = (longitude / 2 pi, colatitude / pi). Triangles with centroid
 * y > 0.3 r are in group 1 "scalp" and material 1 "hairmat", the rest in
 * group 2 "skin" and material 0. Returns 0 if out of memory. */
static inline int hair_test_sphere(float radius, int rings, int sectors, coil_mesh_data *m)
{
    memset(m, 0, sizeof *m);
    m->nverts = (rings + 1) * (sectors + 1);
    m->ntris = 2 * rings * sectors;
    m->P = calloc((size_t)m->nverts, sizeof(coil_vec3));
    m->N = calloc((size_t)m->nverts, sizeof(coil_vec3));
    m->st = calloc((size_t)m->nverts * 2, sizeof(float));
    m->tris = calloc((size_t)m->ntris * 3, sizeof(int));
    m->tri_group = calloc((size_t)m->ntris, sizeof(int));
    m->tri_material = calloc((size_t)m->ntris, sizeof(int));
    if (!m->P || !m->N || !m->st || !m->tris || !m->tri_group || !m->tri_material) return 0;
    m->ngroups = 3;
    m->group_names = hair_test_group_names;
    m->nmaterials = 2;
    m->material_names = hair_test_material_names;
    for (int i = 0; i <= rings; i++)
        for (int j = 0; j <= sectors; j++) {
            float theta = COIL_PI * (float)i / (float)rings, phi = 2.0f * COIL_PI * (float)j / (float)sectors;
            coil_vec3 n = v3(sinf(theta) * cosf(phi), cosf(theta), -sinf(theta) * sinf(phi));
            int v = i * (sectors + 1) + j;
            m->P[v] = v3_scale(n, radius);
            m->N[v] = n;
            m->st[2 * v] = (float)j / (float)sectors;
            m->st[2 * v + 1] = (float)i / (float)rings;
        }
    int t = 0;
    for (int i = 0; i < rings; i++)
        for (int j = 0; j < sectors; j++) {
            int a = i * (sectors + 1) + j, b = a + 1, c = a + sectors + 1, d = c + 1;
            int quad[2][3] = {{a, c, b}, {b, c, d}};
            for (int k = 0; k < 2; k++, t++) {
                for (int q = 0; q < 3; q++) m->tris[3 * t + q] = quad[k][q];
                float cy = (m->P[quad[k][0]].y + m->P[quad[k][1]].y + m->P[quad[k][2]].y) / 3.0f;
                m->tri_group[t] = cy > 0.3f * radius ? 1 : 2;
                m->tri_material[t] = cy > 0.3f * radius ? 1 : 0;
            }
        }
    return 1;
}

/* Frees what hair_test_sphere allocated (the names are static). */
static inline void hair_test_mesh_free(coil_mesh_data *m)
{
    free(m->P);
    free(m->N);
    free(m->st);
    free(m->tris);
    free(m->tri_group);
    free(m->tri_material);
    memset(m, 0, sizeof *m);
}

/* The test sphere and its "scalp" group selected: 1 on success. */
static inline int hair_test_sphere_scalp(float radius, int rings, int sectors, size_t limit, coil_mesh_data *m,
                                         coil_scalp *scalp)
{
    if (!hair_test_sphere(radius, rings, sectors, m)) return 0;
    coil_scalp_selection sel;
    coil_scalp_selection_defaults(&sel);
    const char *groups[] = {"scalp"};
    sel.groups = groups;
    sel.ngroups = 1;
    char err[256];
    return coil_scalp_select(m, &sel, limit, scalp, err, sizeof err) == COIL_OK;
}

#endif
