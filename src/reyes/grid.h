/* A grid of micropolygons: (nu+1) x (nv+1) vertices, structure of arrays.
 * Vertex (i, j) is at index j*(nu+1) + i; micropolygon (i, j) has corners
 * (i,j), (i+1,j), (i,j+1), (i+1,j+1). One grid is shaded in one call. */
#ifndef COIL_REYES_GRID_H
#define COIL_REYES_GRID_H

#include "coil/shader.h"

typedef struct coil_grid {
    int nu, nv;                  /* micropolygons along u and v */
    int count;                   /* vertices: (nu+1)*(nv+1) */
    int capacity;                /* vertices the arrays hold */
    coil_vec3 *P, *N, *Ng, *I, *dPdu, *dPdv;
    float *u, *v, *s, *t, *du, *dv;
    coil_color *Cs, *Os, *Ci, *Oi;
    float *rx, *ry, *rz;         /* raster position and depth, filled after dicing */
} coil_grid;

int coil_grid_init(coil_grid *g, int capacity);

/* Vertex k's parameters: u, v, the steps du, dv, and s, t = u, v. */
static inline void coil_grid_set_uv(coil_grid *g, int k, float u, float v, float du, float dv)
{
    g->u[k] = u;
    g->v[k] = v;
    g->s[k] = u;
    g->t[k] = v;
    g->du[k] = du;
    g->dv[k] = dv;
}
void coil_grid_free(coil_grid *g);

/* The grid as a shader sees it: its first `count` vertices, nu x nv of them. */
static inline coil_shading_grid coil_grid_for_shading(const coil_grid *g, int count, int nu, int nv)
{
    coil_shading_grid sg = {
        .count = count, .nu = nu, .nv = nv,
        .P = g->P, .N = g->N, .Ng = g->Ng, .I = g->I, .dPdu = g->dPdu, .dPdv = g->dPdv,
        .u = g->u, .v = g->v, .s = g->s, .t = g->t, .du = g->du, .dv = g->dv,
        .Cs = g->Cs, .Os = g->Os, .Ci = g->Ci, .Oi = g->Oi,
    };
    return sg;
}

#endif
