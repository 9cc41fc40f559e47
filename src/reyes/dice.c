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

/* The box of a camera-space box's corners in a shadow camera's space: the
 * same floats as taking each corner through mat4_point. */
static void box_to_view(const coil_mat4 *view, coil_vec3 *lo, coil_vec3 *hi)
{
    const float (*m)[4] = view->m;
    const float in_lo[3] = {lo->x, lo->y, lo->z}, in_hi[3] = {hi->x, hi->y, hi->z};
    if (coil_view_is_affine(view) &&
        isfinite(in_lo[0] + in_lo[1] + in_lo[2] + in_hi[0] + in_hi[1] + in_hi[2])) {
        /* Affine, finite: every corner's w is 1 and a coordinate is
         * ((x m0 + y m1) + z m2) + m3 rounded step by step. Rounding is
         * monotonic, so the least corner takes the least of each product
         * and the greatest the greatest (Arvo's box transform, exact here
         * in floats): 2 sums an axis instead of 8 corners. */
        float out_lo[3], out_hi[3];
        for (int c = 0; c < 3; c++) {
            float a = in_lo[0] * m[0][c], A = in_hi[0] * m[0][c];
            float b = in_lo[1] * m[1][c], B = in_hi[1] * m[1][c];
            float e = in_lo[2] * m[2][c], E = in_hi[2] * m[2][c];
            out_lo[c] = coil_minf(a, A) + coil_minf(b, B) + coil_minf(e, E) + m[3][c];
            out_hi[c] = coil_maxf(a, A) + coil_maxf(b, B) + coil_maxf(e, E) + m[3][c];
        }
        *lo = v3(out_lo[0], out_lo[1], out_lo[2]);
        *hi = v3(out_hi[0], out_hi[1], out_hi[2]);
        return;
    }
    coil_vec3 a = *lo, b = *hi;
    *lo = v3(INFINITY, INFINITY, INFINITY);
    *hi = v3(-INFINITY, -INFINITY, -INFINITY);
    for (int c = 0; c < 8; c++) {
        coil_vec3 q = mat4_point(view, v3((c & 1) ? b.x : a.x, (c & 2) ? b.y : a.y, (c & 4) ? b.z : a.z));
        *lo = v3_min(*lo, q);
        *hi = v3_max(*hi, q);
    }
}

/* The raster bound of a box already in the camera's own space (its view
 * applied). A perspective corner's raster x is x * (focal / z) * scale +
 * offset: the box's two depths give the two reciprocals all eight corners
 * use, so this is two divisions, not eight, for the same floats. */
static int raster_bound_local(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, float r[4], int *straddles)
{
    *straddles = 0;
    if (hi.z < cam->near_clip || lo.z > cam->far_clip) return 0;
    if (cam->perspective && lo.z < COIL_EYE_EPSILON) {
        if (hi.z < COIL_EYE_EPSILON) return 0;
        *straddles = 1;
        r[0] = -INFINITY; r[1] = -INFINITY; r[2] = INFINITY; r[3] = INFINITY;
        return 1;
    }
    r[0] = r[1] = INFINITY;
    r[2] = r[3] = -INFINITY;
    const float xs[2] = {lo.x, hi.x}, ys[2] = {lo.y, hi.y}, zs[2] = {lo.z, hi.z};
    for (int e = 0; e < 2; e++) {
        float iz = cam->perspective ? cam->focal / zs[e] : 1.0f;
        for (int a = 0; a < 2; a++) {
            float sx = cam->perspective ? xs[a] * iz : xs[a];
            float sy = cam->perspective ? ys[a] * iz : ys[a];
            float rx = sx * cam->scale_x + cam->offset_x, ry = sy * cam->scale_y + cam->offset_y;
            r[0] = coil_minf(r[0], rx);
            r[1] = coil_minf(r[1], ry);
            r[2] = coil_maxf(r[2], rx);
            r[3] = coil_maxf(r[3], ry);
        }
    }
    return 1;
}

int coil_raster_bound(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi, float r[4], int *straddles)
{
    if (cam->has_view) box_to_view(&cam->view, &lo, &hi);
    return raster_bound_local(cam, lo, hi, r, straddles);
}

float coil_box_near_depth(const coil_camera *cam, coil_vec3 lo, coil_vec3 hi)
{
    if (cam->has_view) box_to_view(&cam->view, &lo, &hi);
    return lo.z;
}

/* ceilf without a libm call (baseline x86-64 has no rounding instruction
 * and dicing asks twice a piece): below 2^23 in magnitude through int,
 * above it (every such float is whole), NaN and infinities by ceilf. */
static inline float ceil_rate(float x)
{
    if (!(x > -8388608.0f && x < 8388608.0f)) return ceilf(x);
    float f = (float)(int)x;
    return f < x ? f + 1.0f : f;
}

void coil_dice_rates(float lu, float lv, float shading_rate, int *nu, int *nv)
{
    float side = sqrtf(shading_rate > 1e-6f ? shading_rate : 1e-6f);
    float fu = ceil_rate(lu / side), fv = ceil_rate(lv / side);
    /* NaN (from absurd coordinates) counts as 1: converting it to int is undefined */
    *nu = !(fu >= 1.0f) ? 1 : fu > 1e6f ? 1000000 : (int)fu;
    *nv = !(fv >= 1.0f) ? 1 : fv > 1e6f ? 1000000 : (int)fv;
}

/* A point already in the camera's own space (its view applied) in raster x, y. */
static inline void project_local(const coil_camera *cam, coil_vec3 q, float *x, float *y)
{
    float sx = q.x, sy = q.y;
    if (cam->perspective) {
        float iz = cam->focal / q.z;
        sx *= iz;
        sy *= iz;
    }
    *x = sx * cam->scale_x + cam->offset_x;
    *y = sy * cam->scale_y + cam->offset_y;
}

static inline coil_vec3 lerp_point(coil_vec3 a, coil_vec3 b, float t)
{
    float s = 1.0f - t;
    return v3(s * a.x + t * b.x, s * a.y + t * b.y, s * a.z + t * b.z);
}

/* estimate_extent's lattice for a mesh piece from its four corners alone.
 * A bilinear piece's u- and v-lines are straight, and so are their images
 * (perspective maps lines to lines, in order while they stay in front of
 * the eye, which a piece that does not straddle the eye plane does): a
 * lattice row's polyline is as long as the line between its two ends. So
 * the rows need only the lattice's left and right edges, the columns its
 * top and bottom: 16 points, not 25, made by lerping the corners in the
 * camera's own space (a view that is affine maps lerps to lerps), four
 * transforms instead of 25. The lengths equal the lattice's up to float
 * rounding. Returns 0 (use the lattice) for a projective view. */
static int mesh_extent(const coil_camera *cam, const coil_vec3 corners[4], float *lu, float *lv)
{
    enum { N = ESTIMATE_N };
    coil_vec3 c[4] = {corners[0], corners[1], corners[2], corners[3]};
    if (cam->has_view) {
        if (!coil_view_is_affine(&cam->view)) return 0;
        for (int k = 0; k < 4; k++) c[k] = coil_camera_view_point(cam, c[k]);
    }
    /* edges: left (c0-c2) and right (c1-c3) at v steps, top (c0-c1) and
     * bottom (c2-c3) at u steps; their shared corners projected once */
    float lx[N + 1], ly[N + 1], rx[N + 1], ry[N + 1], tx[N + 1], ty[N + 1], bx[N + 1], by[N + 1];
    for (int k = 0; k <= N; k++) {
        float t = (float)k / (float)N;
        project_local(cam, k == 0 ? c[0] : k == N ? c[2] : lerp_point(c[0], c[2], t), &lx[k], &ly[k]);
        project_local(cam, k == 0 ? c[1] : k == N ? c[3] : lerp_point(c[1], c[3], t), &rx[k], &ry[k]);
    }
    tx[0] = lx[0]; ty[0] = ly[0]; tx[N] = rx[0]; ty[N] = ry[0];
    bx[0] = lx[N]; by[0] = ly[N]; bx[N] = rx[N]; by[N] = ry[N];
    for (int k = 1; k < N; k++) {
        float t = (float)k / (float)N;
        project_local(cam, lerp_point(c[0], c[1], t), &tx[k], &ty[k]);
        project_local(cam, lerp_point(c[2], c[3], t), &bx[k], &by[k]);
    }
    float best_u = 0.0f, best_v = 0.0f;
    for (int k = 0; k <= N; k++) {
        float ux = rx[k] - lx[k], uy = ry[k] - ly[k];
        float vx = bx[k] - tx[k], vy = by[k] - ty[k];
        best_u = coil_maxf(best_u, sqrtf(ux * ux + uy * uy));
        best_v = coil_maxf(best_v, sqrtf(vx * vx + vy * vy));
    }
    *lu = best_u;
    *lv = best_v;
    return 1;
}

/* Longest raster polyline along u (over the lattice rows) and along v. */
static void estimate_extent(const coil_camera *cam, const coil_patch *p, const coil_vec3 *corners, float *lu,
                            float *lv)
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
    if (corners && mesh_extent(cam, corners, lu, lv)) return;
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

static uint64_t split_budget(const coil_dicer *d, float rate)
{
    double region_area = (double)(d->region[2] - d->region[0]) * (double)(d->region[3] - d->region[1]);
    double grids = region_area / ((double)rate * (double)d->grid_size);
    return SPLIT_BUDGET_BASE + (uint64_t)(SPLIT_BUDGET_PER_GRID * (grids < 1e9 ? grids : 1e9));
}

int coil_dice_patch(coil_dicer *d, const coil_patch *patch, coil_dice_fn emit, void *user)
{
    const coil_camera *cam = d->camera;
    float rate = effective_rate(d, patch->prim->attr->shading_rate);
    /* every budget allows SPLIT_BUDGET_BASE splits: the rest of it is
     * worked out only for a patch that gets that far */
    uint64_t budget = 0;
    uint64_t splits = 0;
    int top = 0;
    d->stack[top++] = *patch;
    while (top > 0) {
        coil_patch p = d->stack[--top];
        coil_vec3 lo = p.bound_lo, hi = p.bound_hi;
        /* A mesh piece's corners make both its bound and its size estimate
         * (a top-level piece's bound is known: its corners wait until the
         * piece is not culled). */
        coil_vec3 corners[4];
        const int mesh = p.prim->kind == COIL_PRIM_MESH;
        int have_corners = 0;
        if (!p.has_bound) {
            if (mesh) {
                coil_triangle_corners(&p, corners);
                coil_triangle_corners_bound(corners, &lo, &hi);
                have_corners = 1;
            } else {
                coil_patch_bound(&p, &lo, &hi);
            }
        }
        /* the box in the camera's own space, once: for the raster bound
         * and the near depth the occlusion test asks with */
        coil_vec3 vlo = lo, vhi = hi;
        if (cam->has_view) box_to_view(&cam->view, &vlo, &vhi);
        float r[4];
        int straddles;
        if (!raster_bound_local(cam, vlo, vhi, r, &straddles) || !overlaps(r, d->region)) {
            d->culled++;
            continue;
        }
        if (splits >= SPLIT_BUDGET_BASE && budget == 0) budget = split_budget(d, rate);
        int can_split = p.depth < MAX_SPLIT_DEPTH && top + 2 <= d->stack_cap &&
                        (splits < SPLIT_BUDGET_BASE || splits < budget);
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
        if (mesh && !have_corners) coil_triangle_corners(&p, corners);
        estimate_extent(cam, &p, mesh ? corners : NULL, &lu, &lv);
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
            if (d->hidden && d->hidden(d->hidden_user, &p, r, vlo.z)) {
                d->hidden_pieces++;
                continue;
            }
            /* Too deep to split further: dice at the largest grid that fits. */
            while ((double)(nu + 1) * (double)(nv + 1) > (double)d->grid_size) {
                if (nu >= nv && nu > 1) nu = (nu + 1) / 2;
                else nv = (nv + 1) / 2;
            }
            emit(user, &p, nu, nv, r);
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
