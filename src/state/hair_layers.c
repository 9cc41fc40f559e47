#include "state/hair_layers.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include "shaders.h"
#include "state/curly_maps.h"
#include "hair/layers.h"
#include "util/mem.h"

void coil_hair_layers_request_defaults(coil_hair_layers_request *r)
{
    memset(r, 0, sizeof *r);
    r->nlayers = 20;
    r->height = 0.05f;
    r->tile = 16.0f;
    coil_curly_params_defaults(&r->maps);
    r->ramp[0] = 0.3f;
    r->ramp[1] = 1.0f;
    r->name = "curly";
    r->soft_edge = 1;
}

/* The colour factor of layer k (1..n): lower layers darker, the thesis's
 * self-shadowing (5.3.2), linear from ramp[0] at the scalp to ramp[1] at
 * the top. */
static float ramp_at(const coil_hair_layers_request *r, int k)
{
    float f = r->nlayers > 1 ? (float)(k - 1) / (float)(r->nlayers - 1) : 1.0f;
    return r->ramp[0] + (r->ramp[1] - r->ramp[0]) * f;
}

/* Names of layer k's two maps, in the scene's arena. */
static coil_status map_names(coil_state *s, const coil_hair_layers_request *r, int k, const char **opacity,
                             const char **tangent, char *err, size_t errlen)
{
    char name[1024];
    const char *prefix = r->files ? r->files : r->name;
    for (int kind = 0; kind < 2; kind++) {
        if (!coil_curly_map_name(name, sizeof name, prefix, (coil_curly_map_kind)kind, k, r->files != NULL)) {
            snprintf(err, errlen, "the map name \"%s\" is too long", prefix);
            return COIL_ERROR_INPUT;
        }
        const char *copy = coil_arena_strdup(&s->scene->arena, name);
        if (!copy) {
            snprintf(err, errlen, "out of memory");
            return COIL_ERROR_NOMEM;
        }
        if (r->files) {
            /* Read now, so that a missing or corrupt file is a load error. */
            const coil_texture *tex;
            coil_status st = coil_texture_open(s->ctx, copy, &tex);
            if (st != COIL_OK) {
                snprintf(err, errlen, "%s", coil_context_error(s->ctx));
                return st;
            }
        }
        *(kind == COIL_CURLY_OPACITY ? opacity : tangent) = copy;
    }
    return COIL_OK;
}

/* A copy of the bound "hairlayer" instance `base` with layer k's maps. */
static coil_status derive_surface(coil_state *s, const coil_surface_instance *base, const char *opacity,
                                  const char *tangent, const char *shape, float tile,
                                  const coil_surface_instance **out)
{
    coil_surface_instance *inst = coil_arena_alloc(&s->scene->arena, 1, sizeof *inst);
    void *data = coil_arena_alloc(&s->scene->arena, 1, base->desc->instance_size);
    if (!inst || !data) return COIL_ERROR_NOMEM;
    memcpy(data, base->data, base->desc->instance_size);
    coil_hairlayer_set_maps(data, opacity, tangent, shape, tile);
    inst->desc = base->desc;
    inst->data = data;
    *out = inst;
    return COIL_OK;
}

static coil_status check_request(const coil_state *s, const coil_mesh_data *mesh, const coil_hair_layers_request *r,
                                 char *err, size_t errlen)
{
    if (r->nlayers < 1 || r->nlayers > COIL_HAIR_LAYERS_MAX) {
        snprintf(err, errlen, "%d layers: the count must be from 1 to %d", r->nlayers, COIL_HAIR_LAYERS_MAX);
        return r->nlayers > COIL_HAIR_LAYERS_MAX ? COIL_ERROR_LIMIT : COIL_ERROR_INPUT;
    }
    if (!(r->height > 0.0f) || !isfinite(r->height)) {
        snprintf(err, errlen, "the layers' height %g must be a positive number", (double)r->height);
        return COIL_ERROR_INPUT;
    }
    if (!(r->tile > 0.0f && r->tile <= 1e6f)) {
        snprintf(err, errlen, "\"tile\" %g must be in (0, 1e6]", (double)r->tile);
        return COIL_ERROR_INPUT;
    }
    for (int i = 0; i < 2; i++)
        if (!(r->ramp[i] >= 0.0f && r->ramp[i] <= 1e6f)) {
            snprintf(err, errlen, "\"ramp\" values must be >= 0");
            return COIL_ERROR_INPUT;
        }
    if (!mesh->st) {
        snprintf(err, errlen, "the head has no texture coordinates for the layers' maps");
        return COIL_ERROR_INPUT;
    }
    const coil_surface_instance *surface = s->cur.attr.surface;
    if (!surface || surface->desc != &coil_hairlayer_shader) {
        snprintf(err, errlen, "the layers shade with Surface \"hairlayer\" (the current surface is \"%s\")",
                 surface ? surface->desc->name : "defaultsurface");
        return COIL_ERROR_INPUT;
    }
    if (!r->files) return coil_curly_params_check(&r->maps, err, errlen);
    return COIL_OK;
}

coil_status coil_hair_layers_add(coil_state *s, const coil_mat4 *object_to_world, const coil_mesh_data *mesh,
                                 const coil_scalp *scalp, const coil_hair_layers_request *r, char *err,
                                 size_t errlen)
{
    coil_status st = check_request(s, mesh, r, err, errlen);
    if (st != COIL_OK) return st;
    if (r->shapemap) {
        /* Read now, so that a missing or corrupt mask is a load error. */
        const coil_texture *tex;
        st = coil_texture_open(s->ctx, r->shapemap, &tex);
        if (st != COIL_OK) {
            snprintf(err, errlen, "%s", coil_context_error(s->ctx));
            return st;
        }
    }
    coil_hair_layers layers;
    st = coil_hair_layers_build(mesh, scalp, r->nlayers, r->height, coil_context_memory_limit(s->ctx), &layers, err,
                                errlen);
    if (st != COIL_OK) return st;
    if (!r->files) st = coil_curly_maps_register(s->ctx, r->name, &r->maps, r->nlayers, err, errlen);

    /* Each layer: its own surface (maps) and colour, the block's
     * transform, marked as hair; the graphics state is restored after. */
    /* The soft edge: opacity 0 at the scalp's border, so the outline
     * fades over the last ring of triangles instead of ending at their
     * edges (with the maps' gaps it reads as a hairline). */
    coil_color *Os = NULL;
    if (st == COIL_OK && r->soft_edge) {
        Os = coil_alloc((size_t)layers.nverts, sizeof *Os);
        if (!Os) {
            snprintf(err, errlen, "out of memory for the layers");
            st = COIL_ERROR_NOMEM;
        }
        for (int i = 0; Os && i < layers.nverts; i++) {
            float o = layers.rim[i] ? 0.0f : 1.0f;
            Os[i] = (coil_color){o, o, o};
        }
    }
    coil_gstate saved = s->cur;
    const coil_surface_instance *base = s->cur.attr.surface;
    s->cur.ctm = *object_to_world;
    s->cur.attr.hair = 1;
    /* One-sided: the far side of the shells is behind the head, and its
     * grids are then culled before shading. */
    s->cur.attr.two_sided = 0;
    for (int k = 1; k <= r->nlayers && st == COIL_OK; k++) {
        const char *opacity = NULL, *tangent = NULL;
        const char *shape = r->shapemap ? coil_arena_strdup(&s->scene->arena, r->shapemap) : NULL;
        const coil_surface_instance *surface = NULL;
        st = map_names(s, r, k, &opacity, &tangent, err, errlen);
        if (st == COIL_OK && r->shapemap && !shape) st = COIL_ERROR_NOMEM;
        if (st == COIL_OK) st = derive_surface(s, base, opacity, tangent, shape, r->tile, &surface);
        if (st != COIL_OK) {
            if (st == COIL_ERROR_NOMEM) snprintf(err, errlen, "out of memory for layer %d", k);
            break;
        }
        float f = ramp_at(r, k);
        s->cur.attr.surface = surface;
        s->cur.attr.color = r->colors ? r->colors[k - 1]
                                      : rgb(saved.attr.color.r * f, saved.attr.color.g * f, saved.attr.color.b * f);
        coil_state_touch(s);
        coil_mesh_input in;
        memset(&in, 0, sizeof in);
        in.npoints = layers.nverts;
        in.P = (const float *)(layers.P + (size_t)(k - 1) * (size_t)layers.nverts);
        in.nfaces = layers.ntris;
        in.verts = layers.tris;
        in.ncorners = 3 * layers.ntris;
        in.N.data = (const float *)layers.N;
        in.N.storage = COIL_CLASS_VERTEX;
        in.st.data = layers.st;
        in.st.storage = COIL_CLASS_VERTEX;
        if (Os) {
            in.Os.data = (const float *)Os;
            in.Os.storage = COIL_CLASS_VERTEX;
        }
        st = coil_state_add_mesh(s, &in, "HairLayers");
        if (st != COIL_OK) snprintf(err, errlen, "%s", coil_context_error(s->ctx));
    }
    s->cur = saved;
    free(Os);
    coil_hair_layers_free(&layers);
    return st;
}
