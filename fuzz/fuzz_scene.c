/* libFuzzer target: the scene loader (lexer, parser, graphics state,
 * builders) on arbitrary text, and the renderer on what loads.
 *
 * The input is loaded with coil_scene_load_string under a 64 MiB memory
 * limit with warnings silenced. A scene that loads and is small (few
 * primitives) is rendered at 16 x 12 pixels with one sample per pixel and
 * no files written, so the camera, split/dice, shading, hiding and filter
 * code see fuzzed scenes too without making each run slow. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "scene/scene.h"

#define FUZZ_MEMORY_LIMIT ((size_t)64 << 20)
#define MAX_FRAMES 4
#define MAX_PRIMITIVES 64
#define MAX_ELEMENTS 4096 /* triangles plus curves over a frame */

static void silent(void *user, const char *message)
{
    (void)user;
    (void)message;
}

/* Small enough to render in a few milliseconds? */
static int cheap(const coil_scene *scene)
{
    int frames = 0;
    for (const coil_scene *f = scene; f; f = f->next_frame) {
        if (++frames > MAX_FRAMES || f->nprims > MAX_PRIMITIVES) return 0;
        long elements = 0;
        for (int i = 0; i < f->nprims; i++) {
            const coil_primitive *p = &f->prims[i];
            if (p->kind == COIL_PRIM_MESH) elements += p->u.mesh->ntris;
            else if (p->kind == COIL_PRIM_CURVES) elements += p->u.curves->total_verts;
            else elements++;
        }
        if (elements > MAX_ELEMENTS) return 0;
    }
    return 1;
}

/* Shrinks every frame to a thumbnail render that touches no files. */
static void make_tiny(coil_scene *scene)
{
    for (coil_scene *f = scene; f; f = f->next_frame) {
        coil_options *o = &f->options;
        o->xres = 16;
        o->yres = 12;
        o->crop[0] = o->crop[2] = 0.0f;
        o->crop[1] = o->crop[3] = 1.0f;
        o->xsamples = o->ysamples = 1;
        o->bucket_size = 8;
        if (o->grid_size > 64) o->grid_size = 64;
        if (o->filter_xwidth > 4.0f) o->filter_xwidth = 4.0f;
        if (o->filter_ywidth > 4.0f) o->filter_ywidth = 4.0f;
        o->ndisplays = 0;
        f->nbefore = f->nafter = 0; /* MakeShadow reads and writes files */
        for (int i = 0; i < f->nlights; i++) {
            coil_light_shadow *sh = &f->lights[i].shadow;
            if (sh->source == COIL_SHADOW_FILE) sh->source = COIL_SHADOW_NONE;
            sh->resolution = 16;
            if (sh->samples > 4) sh->samples = 4;
        }
        /* A tiny ShadingRate is a legitimately slow render, not a bug:
         * keep micropolygons near a pixel so each input stays fast. */
        for (int i = 0; i < f->nprims; i++) {
            coil_attributes *a = (coil_attributes *)f->prims[i].attr;
            if (!(a->shading_rate >= 0.5f)) a->shading_rate = 0.5f;
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';

    coil_context *ctx = coil_context_new();
    if (!ctx) {
        free(text);
        return 0;
    }
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_context_set_memory_limit(ctx, FUZZ_MEMORY_LIMIT);
    coil_scene *scene = NULL;
    /* dir "/nonexistent": relative ReadArchive and OBJ paths find nothing. */
    coil_status st = coil_scene_load_string(ctx, text, "fuzz.rib", "/nonexistent", &scene);
    if (st == COIL_OK && cheap(scene)) {
        make_tiny(scene);
        coil_render_settings settings;
        coil_render_settings_init(&settings);
        settings.threads = 1;
        settings.write_files = 0;
        coil_render(ctx, scene, &settings, NULL);
    }
    /* Failed loads must leave no scene behind. */
    if (st != COIL_OK && scene) abort();
    coil_scene_free(scene);
    coil_context_free(ctx);
    free(text);
    return 0;
}
