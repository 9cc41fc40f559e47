/* The shader side of ray-traced shadows through opacity-mapped surfaces:
 * raytrace/ evaluates the hits of a shadow ray into a grid and calls back
 * here to run the primitive's surface shader without lights (as the depth
 * passes of shadow maps do), which gives Oi. See shading.h. */
#include <string.h>

#include "raytrace/raytrace.h"
#include "shade/shading.h"

static void shade_opacity(void *user, const coil_primitive *prim, coil_grid *g, int nu, int nv)
{
    coil_ray_opacity *ro = user;
    ro->env.attr = prim->attr;
    coil_shading_grid sg = coil_grid_for_shading(g, g->count, nu, nv);
    const coil_surface_instance *surf = prim->attr->surface;
    surf->desc->shade(surf->data, &sg, &ro->env);
}

int coil_ray_opacity_init(coil_ray_opacity *ro, const coil_scene *scene, struct coil_texture_cache *textures)
{
    memset(ro, 0, sizeof *ro);
    if (!coil_shading_env_init(&ro->env, scene, COIL_RT_OPACITY_POINTS)) return 0;
    ro->env.textures = textures;
    ro->env.unlit = 1;
    ro->rt = coil_rt_opacity_new(shade_opacity, ro);
    if (!ro->rt) {
        coil_ray_opacity_free(ro);
        return 0;
    }
    return 1;
}

void coil_ray_opacity_free(coil_ray_opacity *ro)
{
    coil_rt_opacity_free(ro->rt);
    coil_shading_env_free(&ro->env);
    memset(ro, 0, sizeof *ro);
}
