/* One piece of a bucket (the dicer's callback): the grid a neighbouring
 * bucket kept, sampled; or the piece diced, projected, culled if it lies
 * outside the bucket, behind what the bucket holds or facing away, shaded
 * (a hair ribbon once a row), sampled (or blended), and kept for the
 * buckets still to come that it reaches (render/grid_cache.h). */
#include <math.h>

#include "hide/occlusion.h"
#include "render/job.h"
#include "util/clock.h"
#include "util/vecmath.h"

/* I, from the eye to each of the first n points of P. */
static void eye_vectors(coil_grid *g, int n, int perspective)
{
    for (int k = 0; k < n; k++) g->I[k] = perspective ? g->P[k] : v3(0.0f, 0.0f, g->P[k].z);
}

/* Packs a ribbon grid's P (coil_curve_dice_ribbon: the other shading
 * inputs are packed already) into one column of row midpoints, in place
 * (row j reads entries 2j, 2j+1 >= j), and sets I there: the midpoint of
 * the edges' I is the midpoint's (the same floats). The raster positions
 * are already computed and stay as they are. */
static void centre_line(coil_grid *g, int perspective)
{
    for (int j = 0; j <= g->nv; j++) {
        int a = 2 * j, b = 2 * j + 1;
        g->P[j] = v3_scale(v3_add(g->P[a], g->P[b]), 0.5f);
    }
    eye_vectors(g, g->nv + 1, perspective);
}

/* Gives each row's shaded colour to both of its vertices (backwards, so
 * nothing is overwritten before it is read). */
static void spread_rows(coil_grid *g, int nv)
{
    for (int j = nv; j >= 0; j--) {
        g->Ci[2 * j] = g->Ci[2 * j + 1] = g->Ci[j];
        g->Oi[2 * j] = g->Oi[2 * j + 1] = g->Oi[j];
    }
}

/* 1 when every micropolygon's first corner faces away from the eye, the
 * test coil_samples_add_grid culls one-sided micropolygons by. */
static int grid_faces_away(const coil_grid *g)
{
    const int row = g->nu + 1;
    for (int j = 0; j < g->nv; j++)
        for (int i = 0; i < g->nu; i++) {
            int a = j * row + i;
            if (!(v3_dot(g->Ng[a], g->I[a]) > 0.0f)) return 0;
        }
    return 1;
}

/* The dicer's question before it dices a piece: is all of its bound
 * already covered, nearer, in this bucket's samples? (Blended curves keep
 * their own buffer.) */
int coil_render_piece_hidden(void *user, const coil_patch *piece, const float r[4], float znear)
{
    worker *w = user;
    if (w->job->hider == COIL_HIDER_BLEND && piece->prim->kind == COIL_PRIM_CURVES) return 0;
    return coil_samples_occluded(&w->samples, r[0], r[1], r[2], r[3], znear);
}

/* Whether a raster bound misses the bucket's region (the bucket and the
 * filter's margin). */
static int outside_region(const worker *w, float minx, float miny, float maxx, float maxy)
{
    const float *reg = w->dicer.region;
    return maxx < reg[0] || minx >= reg[2] || maxy < reg[1] || miny >= reg[3];
}

/* Whether the hider culls a grid's back-facing micropolygons: image
 * passes, one-sided surfaces; shadows see both sides, and ribbons always
 * face the eye (their Ng is gone). */
static int culls_back(const job *j, const coil_patch *patch, int nu)
{
    int ribbon = patch->prim->kind == COIL_PRIM_CURVES && nu == 1;
    return j->mode == JOB_IMAGE && !patch->prim->attr->two_sided && !ribbon;
}

/* The first (last = 0) or last place in the handing-out order (job.h)
 * among the columns c0 .. c1 of a row. */
static int place_among(const job *j, int c0, int c1, int last)
{
    int best = j->column_rank[c0];
    for (int c = c0 + 1; c <= c1; c++) {
        int r = j->column_rank[c];
        best = (last ? r > best : r < best) ? r : best;
    }
    return best;
}

/* Whether the raster bound reaches the region (the bucket and the
 * filter's margin) of a bucket after `bucket` in the buckets' order, and
 * the last bucket in that order it reaches. Buckets before it are done or
 * being done: a grid only they could use is not worth keeping. */
static int reaches_later_bucket(const job *j, int bucket, float minx, float miny, float maxx, float maxy,
                                int *last_bucket)
{
    const coil_buckets *bk = &j->buckets;
    float size = (float)bk->size, rx = (float)j->filter.radius_x, ry = (float)j->filter.radius_y;
    float x0 = (float)j->camera.x0, y0 = (float)j->camera.y0;
    /* bucket i's region: [x0 + i size - rx, x0 + (i + 1) size + rx) */
    float c0 = floorf((minx - x0 - rx) / size), c1 = floorf((maxx - x0 + rx) / size);
    float r0 = floorf((miny - y0 - ry) / size), r1 = floorf((maxy - y0 + ry) / size);
    if (!(c0 == c0 && c1 == c1 && r0 == r0 && r1 == r1)) return 0; /* NaN */
    c0 = coil_maxf(c0, 0.0f);
    r0 = coil_maxf(r0, 0.0f);
    c1 = coil_minf(c1, (float)(bk->bx - 1));
    r1 = coil_minf(r1, (float)(bk->by - 1));
    if (c1 < c0 || r1 < r0) return 0;
    *last_bucket = (int)r1 * bk->bx + place_among(j, (int)c0, (int)c1, 1);
    return *last_bucket > bucket;
}

/* Samples a grid another bucket shaded (render/grid_cache.h). */
static void sample_kept(worker *w, const coil_patch *patch, const coil_cached_grid *kept)
{
    if (outside_region(w, kept->minx, kept->miny, kept->maxx, kept->maxy)) return;
    if (coil_samples_occluded(&w->samples, kept->minx, kept->miny, kept->maxx, kept->maxy, kept->zmin)) return;
    double t0 = coil_now_seconds();
    w->stats.micropolygons += coil_samples_add_grid(&w->samples, &kept->grid, patch->prim->attr->smooth,
                                                    culls_back(w->job, patch, kept->grid.nu));
    w->stats.seconds_sample += coil_now_seconds() - t0;
}

/* Whether a raster bound reaches the region of a bucket before `bucket`
 * in the buckets' order (row by row): only such a bucket can have kept the
 * piece's grid. The first bucket it reaches is in its top row. */
static int reaches_earlier_bucket(const job *j, int bucket, const float raster[4])
{
    const coil_buckets *bk = &j->buckets;
    float size = (float)bk->size;
    float c0 = floorf((raster[0] - (float)j->camera.x0 - (float)j->filter.radius_x) / size);
    float c1 = floorf((raster[2] - (float)j->camera.x0 + (float)j->filter.radius_x) / size);
    float r0 = floorf((raster[1] - (float)j->camera.y0 - (float)j->filter.radius_y) / size);
    if (!(c0 == c0 && c1 == c1 && r0 == r0)) return 1; /* NaN: ask the cache */
    c0 = coil_minf(coil_maxf(c0, 0.0f), (float)(bk->bx - 1));
    c1 = coil_minf(coil_maxf(c1, c0), (float)(bk->bx - 1));
    r0 = coil_minf(coil_maxf(r0, 0.0f), (float)(bk->by - 1));
    return (int)r0 * bk->bx + place_among(j, (int)c0, (int)c1, 0) < bucket;
}

/* Dice, shade and sample one piece. */
void coil_render_piece(void *user, const coil_patch *patch, int nu, int nv, const float raster[4])
{
    worker *w = user;
    job *j = w->job;
    if (coil_context_cancelled(j->ctx, j->cancel)) return; /* render_bucket reports it */
    /* A piece no earlier bucket reached is in no cache: the lookup (a lock
     * and two cache misses) is for pieces that straddle into this bucket. */
    if (j->grid_cache && reaches_earlier_bucket(j, w->bucket, raster)) {
        const coil_cached_grid *kept = coil_grid_cache_find(j->grid_cache, patch, nu, nv, w->bucket);
        if (kept) {
            sample_kept(w, patch, kept);
            return;
        }
    }
    coil_grid *g = &w->grid;
    const coil_camera *cam = &j->camera;
    /* A hair ribbon is far thinner than a micropolygon is long: its two
     * edges would shade alike, so its centre line is shaded once a row and
     * the result given to both edges, and what the edges share is diced
     * once a row. Dicing is timed with splitting, around coil_dice_patch in
     * render_bucket. */
    int ribbon = patch->prim->kind == COIL_PRIM_CURVES && nu == 1;
    if (ribbon) coil_curve_dice_ribbon(patch, nv, g);
    else coil_patch_dice(patch, nu, nv, g);
    float minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY, zmin = INFINITY;
    for (int k = 0; k < g->count; k++) {
        coil_vec3 r = coil_camera_project(cam, g->P[k]);
        g->rx[k] = r.x;
        g->ry[k] = r.y;
        g->rz[k] = r.z;
        /* not libm's fminf (a call per vertex); r first, so a NaN is skipped as fminf does */
        minx = coil_minf(r.x, minx);
        maxx = coil_maxf(r.x, maxx);
        miny = coil_minf(r.y, miny);
        maxy = coil_maxf(r.y, maxy);
        zmin = coil_minf(r.z, zmin);
    }
    if (outside_region(w, minx, miny, maxx, maxy)) return;
    const int blended = ribbon && j->hider == COIL_HIDER_BLEND, cull_back = culls_back(j, patch, nu);
    /* Hidden everywhere behind what the bucket already holds: shading it
     * would change no sample (blended curves keep their own buffer). */
    if (!blended &&
        coil_samples_occluded(&w->samples, minx, miny, maxx, maxy, zmin)) {
        w->stats.grids_occluded++;
        return;
    }

    double t1 = coil_now_seconds();
    const coil_attributes *attr = patch->prim->attr;
    /* I only now: culled grids need none */
    if (ribbon) centre_line(g, cam->perspective);
    else eye_vectors(g, g->count, cam->perspective);
    /* One-sided and facing away at every micropolygon: the hider would
     * cull them all, so the grid is not shaded (RenderMan's backface
     * culling; it halves the work of closed shells such as hair layers). */
    if (cull_back && grid_faces_away(g)) return;
    int shaded = ribbon ? nv + 1 : g->count;
    coil_shading_grid sg = coil_grid_for_shading(g, shaded, ribbon ? 1 : nu + 1, nv + 1);
    w->env.attr = attr;
    if (w->env.aov) coil_aov_begin(&w->env, shaded);
    attr->surface->desc->shade(attr->surface->data, &sg, &w->env);
    if (w->env.aov) coil_aov_resolve(&w->env, &sg);
    if (ribbon) spread_rows(g, nv);
    double t2 = coil_now_seconds();
    w->stats.seconds_shade += t2 - t1;
    w->stats.grids++;
    w->stats.shaded_points += (uint64_t)shaded;
    if (blended) {
        /* LeBlanc: curves are drawn over the background once it is done */
        uint64_t q0 = w->blend.quads;
        if (!coil_blend_add_grid(&w->blend, g, coil_curve_segment_count(patch->prim->u.curves, patch->element),
                                 attr->smooth, cam->near_clip, cam->far_clip))
            coil_render_job_fail(j, "the hair in one bucket needs more blend fragments than the memory limit allows "
                        "(use a smaller Option \"limits\" \"bucketsize\" or a larger --max-memory)");
        w->stats.micropolygons += w->blend.quads - q0;
        w->stats.seconds_sample += coil_now_seconds() - t2;
        return;
    }
    int last_bucket;
    if (j->grid_cache && reaches_later_bucket(j, w->bucket, minx, miny, maxx, maxy, &last_bucket))
        coil_grid_cache_keep(j->grid_cache, patch, nu, nv, g, cull_back, minx, miny, maxx, maxy, zmin, last_bucket);
    w->stats.micropolygons += coil_samples_add_grid(&w->samples, g, attr->smooth, cull_back);
    w->stats.seconds_sample += coil_now_seconds() - t2;
}

