/* Faces for dicing: neighbouring triangles that make a convex planar quad
 * become one bilinear face (see coil_mesh_faces in scene.h). */
#include <math.h>

#include "scene/scene.h"

/* How far the fourth corner may lie off the first triangle's plane, as a
 * share of the quad's longer diagonal: the bilinear patch then strays from
 * the two triangles by a quarter of that at most. */
#define QUAD_PLANARITY 0.05f

static coil_vec3 corner_normal(coil_vec3 prev, coil_vec3 at, coil_vec3 next)
{
    return v3_cross(v3_sub(next, at), v3_sub(prev, at));
}

/* The quad of triangles x and y when they share an edge (in opposite
 * directions, so they agree on which side is out) and make a convex planar
 * quad: q in the first triangle's winding, starting at its vertex off the
 * shared edge. */
static int pair_quad(const coil_vec3 *P, const int *x, const int *y, int q[4])
{
    for (int k = 0; k < 3; k++) {
        int e0 = x[k], e1 = x[(k + 1) % 3], o = x[(k + 2) % 3];
        for (int m = 0; m < 3; m++) {
            if (y[m] != e1 || y[(m + 1) % 3] != e0) continue;
            int s = y[(m + 2) % 3];
            if (s == o || s == e0 || s == e1 || o == e0 || o == e1 || e0 == e1) return 0;
            q[0] = o;
            q[1] = e0;
            q[2] = s;
            q[3] = e1;
            coil_vec3 c[4] = {P[o], P[e0], P[s], P[e1]};
            coil_vec3 n = corner_normal(c[3], c[0], c[1]);
            float len = v3_length(n);
            float diagonal = fmaxf(v3_length(v3_sub(c[2], c[0])), v3_length(v3_sub(c[3], c[1])));
            if (!(len > 0.0f) || !(diagonal > 0.0f)) return 0;
            if (!(fabsf(v3_dot(v3_sub(c[2], c[0]), n)) / len <= QUAD_PLANARITY * diagonal)) return 0;
            for (int i = 0; i < 4; i++)
                if (!(v3_dot(corner_normal(c[(i + 3) % 4], c[i], c[(i + 1) % 4]), n) > 0.0f)) return 0; /* not convex */
            return 1;
        }
    }
    return 0;
}

int coil_mesh_faces(coil_arena *a, coil_mesh *mesh)
{
    int *faces = coil_arena_alloc(a, (size_t)(mesh->ntris > 0 ? mesh->ntris : 1), 4 * sizeof *faces);
    if (!faces) return 0;
    int n = 0;
    for (int t = 0; t < mesh->ntris; n++) {
        int *f = faces + 4 * n;
        if (t + 1 < mesh->ntris && pair_quad(mesh->P, mesh->tris + 3 * t, mesh->tris + 3 * (t + 1), f)) {
            t += 2;
            continue;
        }
        f[0] = mesh->tris[3 * t];
        f[1] = mesh->tris[3 * t + 1];
        f[2] = mesh->tris[3 * t + 2];
        f[3] = -1;
        t++;
    }
    mesh->faces = faces;
    mesh->nfaces = n;
    return 1;
}
