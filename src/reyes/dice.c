#include "reyes/dice.h"

#include <math.h>
#include <stdlib.h>

#include "util/mem.h"

/* Splitting stops here: a piece this deep is diced (if projectable) or dropped. */
#define MAX_SPLIT_DEPTH 40
/* Pieces crossing the eye plane are split until they no longer cross it or
 * leave the region's frustum (outside_region_planes): inside one bucket's
 * frustum only pieces near the eye survive, so this costs a few splits per
 * level. A fixed "eyesplits" limit (PRMan's 10) dropped visible ground:
 * a 2,000-unit floor needs about 17 levels before its pieces near the
 * camera stop crossing the eye plane. The split budget below bounds the
 * worst case (geometry through the eye point itself). */
/* Splits allowed for one top-level patch in one region, beyond what the
 * region can show: a region of A pixels at ShadingRate r holds about
 * A / (r * gridsize) grids. Past the budget, what is left is diced as it
 * is (coarser, never dropped): degenerate cameras (fov 1e-7, where float
 * positions no longer separate pixels) and tiny shading rates otherwise
 * split to MAX_SPLIT_DEPTH everywhere. */
#define SPLIT_BUDGET_BASE 4096
#define SPLIT_BUDGET_PER_GRID 16
/* Sample lattice used to estimate a piece's size on screen. */
#define ESTIMATE_N 4

int coil_dicer_init(coil_dicer *d, const coil_camera *camera, int grid_size)
{
    d->camera = camera;
    d->grid_size = grid_size < 4 ? 4 : grid_size;
    d->rate_scale = 1.0f;
    d->split_region = NULL;
    d->min_shading_rate = 0.0f;
    d->stack_cap = 2 * MAX_SPLIT_DEPTH + 8;
    d->stack = coil_alloc((size_t)d->stack_cap, sizeof *d->stack);
    d->splits = d->culled = 0;
    d->hidden = NULL;
    d->hidden_user = NULL;
    d->hidden_pieces = 0;
    return d->stack != NULL;
}

void coil_dicer_free(coil_dicer *d)
{
    free(d->stack);
    d->stack = NULL;
}

/* The box of a camera-space box's corners in a shadow camera's space. */
static void box_to_view(const coil_mat4 *view, coil_vec3 *lo, coil_vec3 *hi)
{
    coil_vec3 a = *lo, b = *hi;
    *lo = v3(INFINITY, INFINITY, INFINITY);
    *hi = v3(-INFINITY, -INFINITY, -INFINITY);
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = mat4_point(view, v3((c & 1) ? b.x : a.x, (c & 2) ? b.y : a.y, (c & 4) ? b.z : a.z));
        *lo = v3_min(*lo, q);
        *hi = v3_max(*hi, q);
    }
}

int coil_raster_bound(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, float r[4], int *straddles)
{
    *straddles = 0;
    coil_camera local;
    if (cam->has_view) {
        /* Work in the view's own space, then project without the view. */
        box_to_view(&cam->view, &lo, &hi);
        local = *cam;
        local.has_view = 0;
        cam = &local;
    }
    if (hi.z < cam->near_clip || lo.z > cam->far_clip) return 0;
    if (cam->perspective && lo.z < COIL_EYE_EPSILON) {
        if (hi.z < COIL_EYE_EPSILON) return 0;
        *straddles = 1;
        r[0] = -INFINITY; r[1] = -INFINITY; r[2] = INFINITY; r[3] = INFINITY;
        return 1;
    }
    r[0] = r[1] = INFINITY;
    r[2] = r[3] = -INFINITY;
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        coil_vec3 s = coil_camera_project(cam, q);
        r[0] = coil_minf(r[0], s.x);
        r[1] = coil_minf(r[1], s.y);
        r[2] = coil_maxf(r[2], s.x);
        r[3] = coil_maxf(r[3], s.y);
    }
    return 1;
}

float coil_box_near_depth(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi)
{
    if (!cam->has_view) return lo.z;
    float z = INFINITY;
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        z = coil_minf(mat4_point(&cam->view, q).z, z);
    }
    return z;
}

void coil_dice_rates(float lu, float lv, float shading_rate, int *nu, int *nv)
{
    float side = sqrtf(shading_rate > 1e-6f ? shading_rate : 1e-6f);
    float fu = ceilf(lu / side), fv = ceilf(lv / side);
    /* NaN (from absurd coordinates) counts as 1: converting it to int is undefined */
    *nu = !(fu >= 1.0f) ? 1 : fu > 1e6f ? 1000000 : (int)fu;
    *nv = !(fv >= 1.0f) ? 1 : fv > 1e6f ? 1000000 : (int)fv;
}

/* Longest raster polyline along u (over the lattice rows) and along v. */
static void estimate_extent(const coil_camera *cam, const coil_patch *p, float *lu, float *lv)
{
    enum { N = ESTIMATE_N, W = N + 1 };
    coil_vec3 P[W * W];
    if (p->prim->kind == COIL_PRIM_CURVES) {
        /* A ribbon is diced one micropolygon across: only its length counts. */
        coil_curve_centre_positions(p, N, P);
        float len = 0.0f;
        coil_vec3 a = coil_camera_project(cam, P[0]);
        for (int j = 1; j <= N; j++) {
            coil_vec3 b = coil_camera_project(cam, P[j]);
            len += sqrtf((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y));
            a = b;
        }
        *lu = 0.0f;
        *lv = len;
        return;
    }
    int nu = coil_patch_splits_u(p) ? N : 1;
    coil_patch_positions(p, nu, N, P);
    coil_vec3 R[W * W];
    for (int k = 0; k < (nu + 1) * W; k++) R[k] = coil_camera_project(cam, P[k]);
    float best_u = 0.0f, best_v = 0.0f;
    for (int j = 0; j <= N; j++) {
        float len = 0.0f;
        for (int i = 0; i < nu; i++) {
            coil_vec3 a = R[j * (nu + 1) + i], b = R[j * (nu + 1) + i + 1];
            len += sqrtf((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y));
        }
        best_u = coil_maxf(best_u, len);
    }
    for (int i = 0; i <= nu; i++) {
        float len = 0.0f;
        for (int j = 0; j < N; j++) {
            coil_vec3 a = R[j * (nu + 1) + i], b = R[(j + 1) * (nu + 1) + i];
            len += sqrtf((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y));
        }
        best_v = coil_maxf(best_v, len);
    }
    *lu = best_u;
    *lv = best_v;
}

/* For a perspective camera: is the camera-space box wholly outside one of
 * the four planes through the eye and the edges of raster region r? */
static int outside_region_planes(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, const float r[4])
{
    if (!cam->perspective) return 0;
    /* raster x = focal * x / z * scale_x + offset_x: the region's edges at z = 1 */
    float ex0 = (r[0] - cam->offset_x) / (cam->scale_x * cam->focal);
    float ex1 = (r[2] - cam->offset_x) / (cam->scale_x * cam->focal);
    float ey0 = (r[1] - cam->offset_y) / (cam->scale_y * cam->focal);
    float ey1 = (r[3] - cam->offset_y) / (cam->scale_y * cam->focal);
    float xmin = coil_minf(ex0, ex1), xmax = coil_maxf(ex0, ex1);
    float ymin = coil_minf(ey0, ey1), ymax = coil_maxf(ey0, ey1);
    int left = 1, right = 1, below = 1, above = 1;
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = v3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        if (cam->has_view) q = mat4_point(&cam->view, q);
        left &= q.x < xmin * q.z;
        right &= q.x > xmax * q.z;
        below &= q.y < ymin * q.z;
        above &= q.y > ymax * q.z;
    }
    return left | right | below | above;
}

/* The ShadingRate a primitive is diced at: its own, scaled for shadow
 * passes, and never finer than the sample spacing (micropolygons smaller
 * than a sample add no visible detail; ShadingRate 1e-30 took minutes). */
static float effective_rate(const coil_dicer *d, float shading_rate)
{
    float rate = shading_rate * d->rate_scale;
    return rate >= d->min_shading_rate ? rate : d->min_shading_rate;
}

static int overlaps(const float a[4], const float b[4])
{
    return a[0] < b[2] && a[2] >= b[0] && a[1] < b[3] && a[3] >= b[1];
}

static void split(const coil_patch *p, int along_u, float size, coil_patch *a, coil_patch *b)
{
    *a = *p;
    *b = *p;
    a->depth = b->depth = p->depth + 1;
    a->has_bound = b->has_bound = 0;
    a->grandparent_size = b->grandparent_size = p->parent_size;
    a->parent_size = b->parent_size = size;
    float m = coil_patch_split_point(p, along_u);
    if (along_u) {
        a->u1 = m;
        b->u0 = m;
    } else {
        a->v1 = m;
        b->v0 = m;
    }
}

int coil_dice_patch(coil_dicer *d, const coil_patch *patch, coil_dice_fn emit, void *user)
{
    const coil_camera *cam = d->camera;
    float rate = effective_rate(d, patch->prim->attr->shading_rate);
    double region_area = (double)(d->region[2] - d->region[0]) * (double)(d->region[3] - d->region[1]);
    double grids = region_area / ((double)rate * (double)d->grid_size);
    uint64_t budget = SPLIT_BUDGET_BASE + (uint64_t)(SPLIT_BUDGET_PER_GRID * (grids < 1e9 ? grids : 1e9));
    uint64_t splits = 0;
    int top = 0;
    d->stack[top++] = *patch;
    while (top > 0) {
        coil_patch p = d->stack[--top];
        coil_vec3 lo = p.bound_lo, hi = p.bound_hi;
        if (!p.has_bound) coil_patch_bound(&p, &lo, &hi);
        float r[4];
        int straddles;
        if (!coil_raster_bound(cam, lo, hi, r, &straddles) || !overlaps(r, d->region)) {
            d->culled++;
            continue;
        }
        int can_split = p.depth < MAX_SPLIT_DEPTH && top + 2 <= d->stack_cap && splits < budget;
        if (straddles) {
            /* A piece reaching behind the eye has no raster bound; it can
             * still be culled by the planes through the eye and the
             * region's edges, which is what keeps eye splits few. */
            if (!can_split || outside_region_planes(cam, lo, hi, d->region)) {
                d->culled++;
                continue;
            }
            int along_u = coil_patch_splits_u(&p) && (p.u1 - p.u0) >= (p.v1 - p.v0);
            split(&p, along_u, 0.0f, &d->stack[top], &d->stack[top + 1]);
            top += 2;
            d->splits++;
            splits++;
            continue;
        }
        float lu, lv;
        estimate_extent(cam, &p, &lu, &lv);
        int nu, nv;
        coil_dice_rates(lu, lv, rate, &nu, &nv);
        coil_patch_adjust_rates(&p, &nu, &nv);
        /* Buckets do not share grids, so a piece reaching far outside this
         * bucket is split first and its outside part culled, rather than
         * diced and shaded whole in every bucket it touches. */
        const float margin = 4.0f;
        const float *sr = d->split_region ? d->split_region : d->region;
        int reaches_out = r[0] < sr[0] - margin || r[1] < sr[1] - margin || r[2] > sr[2] + margin || r[3] > sr[3] + margin;
        int worth_it = r[2] - r[0] > 4.0f * margin || r[3] - r[1] > 4.0f * margin;
        int fits = (double)(nu + 1) * (double)(nv + 1) <= (double)d->grid_size;
        if (fits && reaches_out && worth_it && can_split && (nu > 1 || nv > 1)) fits = 0;
        /* Two splits that did not shrink the piece on screen: its positions
         * no longer separate at this zoom (float precision), or its width
         * is what makes it big (a curve far wider than long). Dice it. */
        float size = (r[2] - r[0]) + (r[3] - r[1]);
        if (p.grandparent_size > 0.0f && size >= 0.9f * p.grandparent_size) can_split = 0;
        if (fits || !can_split) {
            if (d->hidden && d->hidden(d->hidden_user, &p, r, coil_box_near_depth(cam, lo, hi))) {
                d->hidden_pieces++;
                continue;
            }
            /* Too deep to split further: dice at the largest grid that fits. */
            while ((double)(nu + 1) * (double)(nv + 1) > (double)d->grid_size) {
                if (nu >= nv && nu > 1) nu = (nu + 1) / 2;
                else nv = (nv + 1) / 2;
            }
            emit(user, &p, nu, nv);
            continue;
        }
        int along_u = coil_patch_splits_u(&p) && nu >= nv;
        split(&p, along_u, size, &d->stack[top], &d->stack[top + 1]);
        top += 2;
        d->splits++;
        splits++;
    }
    return 1;
}
