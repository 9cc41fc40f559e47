#include "reyes/patch.h"

void coil_patch_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi)
{
    switch (p->prim->kind) {
    case COIL_PRIM_SPHERE: coil_sphere_bound(p, lo, hi); return;
    case COIL_PRIM_MESH: coil_triangle_bound(p, lo, hi); return;
    case COIL_PRIM_CURVES: coil_curve_bound(p, lo, hi); return;
    }
}

void coil_patch_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P)
{
    switch (p->prim->kind) {
    case COIL_PRIM_SPHERE: coil_sphere_positions(p, nu, nv, P); return;
    case COIL_PRIM_MESH: coil_triangle_positions(p, nu, nv, P); return;
    case COIL_PRIM_CURVES: coil_curve_positions(p, nu, nv, P); return;
    }
}

void coil_patch_dice(const coil_patch *p, int nu, int nv, coil_grid *g)
{
    g->nu = nu;
    g->nv = nv;
    g->count = (nu + 1) * (nv + 1);
    switch (p->prim->kind) {
    case COIL_PRIM_SPHERE: coil_sphere_dice(p, nu, nv, g); return;
    case COIL_PRIM_MESH: coil_triangle_dice(p, nu, nv, g); return;
    case COIL_PRIM_CURVES: coil_curve_dice(p, nu, nv, g); return;
    }
}

void coil_patch_adjust_rates(const coil_patch *p, int *nu, int *nv)
{
    if (p->prim->kind == COIL_PRIM_CURVES) coil_curve_adjust_rates(p, nu, nv);
    if (p->prim->kind == COIL_PRIM_SPHERE) coil_sphere_adjust_rates(p, nu, nv);
}

float coil_patch_split_point(const coil_patch *p, int along_u)
{
    if (!along_u && p->prim->kind == COIL_PRIM_CURVES) return coil_curve_split_point(p);
    return along_u ? 0.5f * (p->u0 + p->u1) : 0.5f * (p->v0 + p->v1);
}
