#include "reyes/grid.h"

#include <stdlib.h>
#include <string.h>

#include "util/mem.h"

int coil_grid_init(coil_grid *g, int capacity)
{
    memset(g, 0, sizeof *g);
    g->capacity = capacity;
    size_t n = (size_t)capacity;
    coil_vec3 **vecs[] = {&g->P, &g->N, &g->Ng, &g->I, &g->dPdu, &g->dPdv};
    float **floats[] = {&g->u, &g->v, &g->s, &g->t, &g->du, &g->dv, &g->rx, &g->ry, &g->rz};
    coil_color **colors[] = {&g->Cs, &g->Os, &g->Ci, &g->Oi};
    int ok = 1;
    for (size_t i = 0; i < sizeof vecs / sizeof vecs[0]; i++) ok &= (*vecs[i] = coil_alloc(n, sizeof(coil_vec3))) != NULL;
    for (size_t i = 0; i < sizeof floats / sizeof floats[0]; i++) ok &= (*floats[i] = coil_alloc(n, sizeof(float))) != NULL;
    for (size_t i = 0; i < sizeof colors / sizeof colors[0]; i++) ok &= (*colors[i] = coil_alloc(n, sizeof(coil_color))) != NULL;
    if (!ok) coil_grid_free(g);
    return ok;
}

void coil_grid_free(coil_grid *g)
{
    free(g->P); free(g->N); free(g->Ng); free(g->I); free(g->dPdu); free(g->dPdv);
    free(g->u); free(g->v); free(g->s); free(g->t); free(g->du); free(g->dv);
    free(g->rx); free(g->ry); free(g->rz);
    free(g->Cs); free(g->Os); free(g->Ci); free(g->Oi);
    memset(g, 0, sizeof *g);
}
