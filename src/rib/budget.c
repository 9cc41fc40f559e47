/* The scene's memory against --max-memory: every request's own checks see
 * only what it allocates, so the total the load holds (every frame's scene,
 * the work arena, an open hair block's curves) is checked after each request,
 * and the request that passes the limit is refused at its position. */
#include "rib/parser.h"

#include "rib/diag.h"
#include "rib/req_hair.h"

static size_t scene_bytes(const coil_scene *s)
{
    return s->arena.used_total + s->prims_cap * sizeof *s->prims + s->lights_cap * sizeof *s->lights;
}

size_t coil_rib_memory_used(coil_parser *p)
{
    /* Finished frames no longer change: count each once. */
    if (!p->counted) p->counted = p->state.scene;
    while (p->counted != p->state.scene && p->counted->next_frame) {
        p->counted_bytes += scene_bytes(p->counted);
        p->counted = p->counted->next_frame;
    }
    size_t used = p->counted_bytes + scene_bytes(p->state.scene) + p->work.used_total;
    if (p->hair && p->hair->has_curves)
        used += coil_hair_curves_bytes((size_t)p->hair->curves.ncurves, (size_t)p->hair->curves.total_points);
    return used;
}

coil_status coil_rib_check_scene_memory(coil_parser *p, const coil_request *req)
{
    double used = (double)coil_rib_memory_used(p);
    coil_status st = coil_check_memory(p->ctx, used, "the scene so far");
    return st == COIL_OK ? COIL_OK : coil_req_check(p, req, st);
}
