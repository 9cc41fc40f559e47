#include "shadow/make.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "util/array.h"
#include "util/clock.h"
#include "util/mem.h"
#include "util/random.h"

/* Maps have no filter margin and one sample a texel: bigger buckets than
 * the image's split large surfaces fewer times. */
#define MAP_BUCKET_SIZE 128

/* The light's camera: a perspective frustum around a spotlight's cone, or
 * an orthographic box around the scene for a distant light. */
static void light_camera(const coil_scene *scene, const coil_light *l, int res, coil_map_pass *pass)
{
    if (l->is_spot) {
        coil_mat4 view = coil_light_view(l->from, l->to);
        float fov = 2.0f * l->coneangle * 180.0f / COIL_PI * 1.05f;
        if (fov > 170.0f) fov = 170.0f;
        coil_camera_init_view(&pass->camera, &view, 1, fov, 1.0f, res, res, 1e-4f, 1e30f);
        pass->eye = l->from;
        pass->eye_is_direction = 0;
        return;
    }
    coil_vec3 lo, hi;
    coil_scene_bound(scene, 0, &lo, &hi);
    coil_vec3 centre = v3_scale(v3_add(lo, hi), 0.5f);
    float radius = 0.5f * v3_length(v3_sub(hi, lo)) * 1.02f + 1e-6f;
    coil_vec3 dir = v3_normalize(v3_sub(l->to, l->from));
    coil_vec3 from = v3_sub(centre, v3_scale(dir, 2.0f * radius));
    coil_mat4 view = coil_light_view(from, v3_add(from, dir));
    coil_camera_init_view(&pass->camera, &view, 0, 0.0f, radius, res, res, 1e-6f, 1e30f);
    pass->eye = dir;
    pass->eye_is_direction = 1;
}

/* ---- depth maps ---------------------------------------------------------- */

/* Depth texels: the nearest opaque depth over the texel's samples, or Woo's
 * midpoint between the two nearest surfaces. */
/* A depth pass's map, and the cells of its bounds (shadow.h), which each
 * bucket makes from the texels it has just stored, on its worker's
 * thread: made after the pass, on one thread, the bounds of each 1024^2
 * map took about 4 ms, 16 of the twists' 2-thread render of 420. NULL:
 * made after the pass. */
typedef struct depth_pass {
    coil_depth_map *map;
    float *cells;
} depth_pass;

/* Buckets start at multiples of their size from the map's corner, so each
 * cell lies in one bucket. */
_Static_assert(MAP_BUCKET_SIZE % COIL_BOUND_STEP == 0, "a bound cell must lie in one bucket");

static int store_depth(void *user, const coil_sample_buffer *sb, int x0, int y0, int w, int h)
{
    depth_pass *d = user;
    coil_depth_map *m = d->map;
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++)
            m->depth[(size_t)y * (size_t)m->width + (size_t)x] = coil_samples_pixel_depth(sb, x, y);
    if (d->cells) coil_depth_cells_make(m, d->cells, x0, y0, w, h);
    return 1;
}

/* ---- deep maps ------------------------------------------------------------ */

/* A deep-map bucket's result: per texel a run of (z, visibility) steps. */
typedef struct deep_bucket {
    int x0, y0, w, h;
    uint32_t *counts;           /* w*h */
    float *z, *vis;
    size_t n, zcap, viscap;
} deep_bucket;

/* The buckets of one deep pass, indexed by their place in the map. */
typedef struct deep_pass {
    deep_bucket *buckets;
    int bx, nbuckets;
} deep_pass;

static int deep_push(deep_bucket *d, float z, float v)
{
    if (COIL_ARRAY_RESERVE(d->z, &d->zcap, d->n + 1, 0) != COIL_OK) return 0;
    if (COIL_ARRAY_RESERVE(d->vis, &d->viscap, d->n + 1, 0) != COIL_OK) return 0;
    d->z[d->n] = z;
    d->vis[d->n] = v;
    d->n++;
    return 1;
}

typedef struct deep_event {
    float z, o;
    int sample;
} deep_event;

static int cmp_event(const void *a, const void *b)
{
    const deep_event *x = a, *y = b;
    if (x->z != y->z) return x->z < y->z ? -1 : 1;
    return x->sample - y->sample;
}

/* The visibility of a texel is the mean over its samples of the product of
 * (1 - opacity) of everything in front (Lokovic & Veach 2000). Steps
 * smaller than DEEP_TOLERANCE are merged into the next. */
#define DEEP_TOLERANCE 0.002f
#define DEEP_MAX_EVENTS 4096

static int store_deep(void *user, const coil_sample_buffer *sb, int x0, int y0, int w, int h)
{
    deep_pass *pass = user;
    deep_bucket *d = &pass->buckets[(y0 / MAP_BUCKET_SIZE) * pass->bx + x0 / MAP_BUCKET_SIZE];
    d->x0 = x0;
    d->y0 = y0;
    d->w = w;
    d->h = h;
    d->n = 0;
    d->counts = coil_calloc((size_t)w * (size_t)h, sizeof *d->counts);
    deep_event *ev = coil_alloc(DEEP_MAX_EVENTS, sizeof *ev);
    float *trans = coil_alloc((size_t)sb->spp, sizeof *trans);
    if (!d->counts || !ev || !trans) {
        free(ev);
        free(trans);
        return 0;
    }
    for (int y = y0; y < y0 + h; y++)
        for (int x = x0; x < x0 + w; x++) {
            int s0 = ((y - sb->py0) * sb->pw + (x - sb->px0)) * sb->spp;
            int n = 0;
            for (int k = 0; k < sb->spp; k++) {
                int s = s0 + k;
                trans[k] = 1.0f;
                if (sb->zopaque[s] < INFINITY && n < DEEP_MAX_EVENTS) ev[n++] = (deep_event){sb->zopaque[s], 1.0f, k};
                for (int f = sb->head[s]; f >= 0 && n < DEEP_MAX_EVENTS; f = sb->frags[f].next) {
                    const coil_fragment *fr = &sb->frags[f];
                    if (!(fr->z < sb->zopaque[s])) continue;
                    ev[n++] = (deep_event){fr->z, (fr->o.r + fr->o.g + fr->o.b) * (1.0f / 3.0f), k};
                }
            }
            qsort(ev, (size_t)n, sizeof *ev, cmp_event);
            float mean = 1.0f, last = 1.0f, inv = 1.0f / (float)sb->spp;
            uint32_t count = 0;
            for (int e = 0; e < n; e++) {
                float before = trans[ev[e].sample];
                trans[ev[e].sample] = before * (1.0f - fminf(1.0f, fmaxf(0.0f, ev[e].o)));
                mean += (trans[ev[e].sample] - before) * inv;
                int final = e == n - 1;
                if (last - mean >= DEEP_TOLERANCE || (final && mean != last)) {
                    if (!deep_push(d, ev[e].z, fmaxf(0.0f, mean))) {
                        free(ev);
                        free(trans);
                        return 0;
                    }
                    last = mean;
                    count++;
                }
            }
            d->counts[(y - y0) * w + (x - x0)] = count;
        }
    free(ev);
    free(trans);
    return 1;
}

/* Gathers the buckets' step runs into one map, texel by texel. */
static coil_status gather_deep(coil_context *ctx, const deep_pass *pass, int res, coil_deep_map *d)
{
    size_t total = 0;
    for (int b = 0; b < pass->nbuckets; b++) total += pass->buckets[b].n;
    d->width = d->height = res;
    d->start = coil_calloc((size_t)res * (size_t)res + 1, sizeof *d->start);
    d->z = coil_alloc(total ? total : 1, sizeof *d->z);
    d->vis = coil_alloc(total ? total : 1, sizeof *d->vis);
    if (!d->start || !d->z || !d->vis || total > UINT32_MAX) return coil_fail_nomem(ctx, "for a deep shadow map");
    for (int b = 0; b < pass->nbuckets; b++) {
        const deep_bucket *db = &pass->buckets[b];
        for (int y = 0; y < db->h; y++)
            for (int x = 0; x < db->w; x++)
                d->start[(size_t)(db->y0 + y) * (size_t)res + (size_t)(db->x0 + x) + 1] = db->counts[y * db->w + x];
    }
    for (size_t t = 0; t < (size_t)res * (size_t)res; t++) d->start[t + 1] += d->start[t];
    for (int b = 0; b < pass->nbuckets; b++) {
        const deep_bucket *db = &pass->buckets[b];
        size_t k = 0;
        for (int y = 0; y < db->h; y++)
            for (int x = 0; x < db->w; x++) {
                size_t t = (size_t)(db->y0 + y) * (size_t)res + (size_t)(db->x0 + x);
                uint32_t c = db->counts[y * db->w + x];
                if (c == 0) continue; /* a bucket with no steps has no z/vis arrays at all */
                memcpy(d->z + d->start[t], db->z + k, c * sizeof(float));
                memcpy(d->vis + d->start[t], db->vis + k, c * sizeof(float));
                k += c;
            }
    }
    return COIL_OK;
}

static void deep_pass_free(deep_pass *pass)
{
    for (int b = 0; pass->buckets && b < pass->nbuckets; b++) {
        free(pass->buckets[b].counts);
        free(pass->buckets[b].z);
        free(pass->buckets[b].vis);
    }
    free(pass->buckets);
}

/* ---- passes ----------------------------------------------------------------- */

/* Draws one map of a light's shadows: depth (nearest or midpoint) into
 * `map`, or deep into out->deep. */
static coil_status make_map(coil_context *ctx, const coil_scene *scene, const coil_light *l, coil_prim_filter prims,
                            int deep, coil_map_pass_fn draw, void *renderer, coil_light_shadows *out,
                            coil_depth_map *map, coil_depth_bounds *map_bounds, coil_render_stats *stats)
{
    int res = l->shadow.resolution;
    coil_map_pass pass;
    memset(&pass, 0, sizeof pass);
    light_camera(scene, l, res, &pass);
    out->camera = pass.camera;
    pass.prims = prims;
    pass.samples = deep ? 2 : 1; /* one jittered sample a texel (LeBlanc) */
    pass.seed = coil_mix64(scene->options.seed ^ 0x5ad0ull);
    pass.opaque_threshold = deep ? 1.0f : l->shadow.threshold;
    pass.keep_transparent = deep;
    pass.midpoint = l->shadow.midpoint < 0 ? scene->options.depth_midpoint : l->shadow.midpoint;
    pass.bucket_size = MAP_BUCKET_SIZE;
    /* a depth map: its texels, then its bounds and the cells they are built from */
    double bounds = 16.0 / (COIL_BOUND_STEP * COIL_BOUND_STEP);
    coil_status st = coil_check_memory(ctx, (double)res * res * (deep ? 64.0 : 4.0 + bounds), "a shadow map");
    if (st != COIL_OK) return st;
    if (!deep) {
        map->width = map->height = res;
        map->depth = coil_alloc((size_t)res * (size_t)res, sizeof(float));
        if (!map->depth) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for a %dx%d shadow map", res, res);
        depth_pass dp = {map, NULL};
        if (pass.camera.x0 % COIL_BOUND_STEP == 0 && pass.camera.y0 % COIL_BOUND_STEP == 0) {
            dp.cells = coil_depth_cells_alloc(map);
            if (!dp.cells) return coil_fail_nomem(ctx, "for a shadow map");
        }
        pass.store = store_depth;
        pass.user = &dp;
        pass.store_failure = "out of memory for a shadow map";
        st = draw(renderer, &pass, stats);
        int bounded = st != COIL_OK || (dp.cells ? coil_depth_bounds_from_cells(map, dp.cells, map_bounds)
                                                 : coil_depth_bounds_make(map, map_bounds));
        coil_depth_cells_free(map, dp.cells);
        if (!bounded) return coil_fail_nomem(ctx, "for a shadow map");
        return st;
    }
    deep_pass dp;
    dp.bx = (res + MAP_BUCKET_SIZE - 1) / MAP_BUCKET_SIZE;
    dp.nbuckets = dp.bx * dp.bx;
    dp.buckets = coil_calloc((size_t)dp.nbuckets, sizeof *dp.buckets);
    if (!dp.buckets) return coil_fail_nomem(ctx, "for a deep shadow map");
    pass.store = store_deep;
    pass.user = &dp;
    pass.store_failure = "out of memory for a deep shadow map";
    st = draw(renderer, &pass, stats);
    if (st == COIL_OK) st = gather_deep(ctx, &dp, res, &out->deep);
    deep_pass_free(&dp);
    return st;
}

coil_status coil_shadow_make_maps(coil_context *ctx, const coil_scene *scene, coil_map_pass_fn draw,
                                  void *renderer, coil_light_shadows *shadows, coil_render_stats *stats)
{
    int any_hair = 0;
    for (int i = 0; i < scene->nprims; i++) any_hair |= scene->prims[i].attr->hair != 0;
    for (int i = 0; i < scene->nlights; i++) {
        const coil_light *l = &scene->lights[i];
        if (l->shadow.source != COIL_SHADOW_AUTO) continue;
        double t0 = coil_now_seconds();
        coil_light_shadows *s = &shadows[i];
        s->samples = l->shadow.samples;
        s->regular = l->shadow.regular;
        s->blur = l->shadow.blur;
        s->bias = isnan(l->shadow.bias) ? scene->options.shadow_bias : l->shadow.bias;
        s->slope_bias = isnan(l->shadow.slope_bias) ? scene->options.shadow_slope_bias : l->shadow.slope_bias;
        coil_status st;
        coil_render_stats pass;
        memset(&pass, 0, sizeof pass);
        if (l->shadow.deep) {
            s->is_deep = 1;
            st = make_map(ctx, scene, l, COIL_PRIMS_ALL, 1, draw, renderer, s, NULL, NULL, &pass);
        } else if (l->shadow.composite && any_hair) {
            st = make_map(ctx, scene, l, COIL_PRIMS_SCENE, 0, draw, renderer, s, &s->scene_map, &s->scene_bounds,
                          &pass);
            if (st == COIL_OK)
                st = make_map(ctx, scene, l, COIL_PRIMS_HAIR, 0, draw, renderer, s, &s->hair_map, &s->hair_bounds,
                              &pass);
        } else {
            st = make_map(ctx, scene, l, COIL_PRIMS_ALL, 0, draw, renderer, s, &s->scene_map, &s->scene_bounds, &pass);
        }
        if (st != COIL_OK) return st;
        s->active = 1;
        s->seconds_create = coil_now_seconds() - t0;
        stats->seconds_shadow += s->seconds_create;
    }
    return COIL_OK;
}
