/* RenderMan Curves as camera-facing ribbons (RI spec 3.2, section 5.6).
 * A patch is a whole curve: v in [0, 1] runs over its segments (curve
 * parameter t = v * segments; segment k covers t in [k, k+1]), so a hair
 * strand becomes one grid rather than one grid per segment. Each segment is
 * a cubic (or linear) polynomial; the ribbon spans u in [0, 1] across the
 * curve's width, perpendicular to the tangent and to the view direction (or
 * to N when normals are given). dPdv is the tangent, for hair shaders. */
#include <math.h>

#include "reyes/patch.h"

/* Basis matrices for P(t) = [t^3 t^2 t 1] M G (RI spec 3.2, RiBasis). */
static const float basis_matrix[5][4][4] = {
    [COIL_BASIS_BEZIER] = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}},
    [COIL_BASIS_BSPLINE] = {{-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6},
                            {3.f / 6, -6.f / 6, 3.f / 6, 0},
                            {-3.f / 6, 0, 3.f / 6, 0},
                            {1.f / 6, 4.f / 6, 1.f / 6, 0}},
    [COIL_BASIS_CATMULL_ROM] = {{-0.5f, 1.5f, -1.5f, 0.5f}, {1, -2.5f, 2, -0.5f}, {-0.5f, 0, 0.5f, 0}, {0, 1, 0, 0}},
    [COIL_BASIS_HERMITE] = {{2, 1, -2, 1}, {-3, -2, 3, -1}, {0, 1, 0, 0}, {1, 0, 0, 0}},
    [COIL_BASIS_POWER] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}},
};

int coil_curve_segment_count(const coil_curves *c, int curve)
{
    int n = c->nverts[curve];
    if (!c->cubic) return c->periodic ? n : n - 1;
    return c->periodic ? n / c->vstep : (n - 4) / c->vstep + 1;
}

static int varying_count(const coil_curves *c, int curve)
{
    int segs = coil_curve_segment_count(c, curve);
    return c->periodic ? segs : segs + 1;
}

/* The index after i in [0, n), wrapping: (i + 1) % n without a division. */
static inline int next_index(int i, int n) { return i + 1 < n ? i + 1 : 0; }

/* A segment ready to evaluate: power-basis coefficients (t^3..1) of P, and
 * the varying values at its two ends. */
typedef struct segment {
    coil_vec3 coef[4];
    float width0, width1;
    coil_color cs0, cs1, os0, os1;
    coil_vec3 n0, n1;
    int has_n;
    /* Linear curves: tangents at the two ends, averaged with the
     * neighbouring segments, so shading and ribbons turn smoothly at the
     * joints instead of in steps (the geometry stays a polyline). */
    coil_vec3 t0, t1;
} segment;

/* The segment's shape and widths: all that bounds need. */
static void load_geometry(const coil_patch *p, int k, segment *sg)
{
    const coil_curves *c = p->prim->u.curves;
    int curve = p->element;
    int n = c->nverts[curve];
    const coil_vec3 *P = c->P + c->first_vertex[curve];
    if (!c->cubic) {
        coil_vec3 p0 = P[k], p1 = P[next_index(k, n)];
        sg->coef[0] = v3(0, 0, 0);
        sg->coef[1] = v3(0, 0, 0);
        sg->coef[2] = v3_sub(p1, p0);
        sg->coef[3] = p0;
    } else {
        const float (*M)[4] = basis_matrix[c->basis];
        coil_vec3 G[4];
        for (int i = 0; i < 4; i++) G[i] = P[(k * c->vstep + i) % n];
        for (int r = 0; r < 4; r++) {
            coil_vec3 s = v3(0, 0, 0);
            for (int i = 0; i < 4; i++) s = v3_add(s, v3_scale(G[i], M[r][i]));
            sg->coef[r] = s;
        }
    }
    int nvar = varying_count(c, curve);
    int i0 = c->first_varying[curve] + k, i1 = c->first_varying[curve] + next_index(k, nvar);
    sg->width0 = c->width ? c->width[i0] : c->constant_width;
    sg->width1 = c->width ? c->width[i1] : c->constant_width;
}

/* Unit direction of segment k of a linear curve (wrapping if periodic). */
static coil_vec3 segment_direction(const coil_curves *c, int curve, int k)
{
    int n = c->nverts[curve];
    const coil_vec3 *P = c->P + c->first_vertex[curve];
    return v3_normalize(v3_sub(P[next_index(k, n)], P[k]));
}

/* The unit directions of segment k and of its neighbours (its own where a
 * non-periodic curve ends), and the unit tangents at its two joints. */
typedef struct joint_directions {
    coil_vec3 prev, d, next;
    coil_vec3 in, out;  /* normalize(prev + d), normalize(d + next) */
} joint_directions;

static joint_directions directions_at(const coil_curves *c, int curve, int k)
{
    int segs = coil_curve_segment_count(c, curve);
    joint_directions j;
    j.d = segment_direction(c, curve, k);
    int has_prev = k > 0 || c->periodic, has_next = k + 1 < segs || c->periodic;
    j.prev = has_prev ? segment_direction(c, curve, k > 0 ? k - 1 : segs - 1) : j.d;
    j.next = has_next ? segment_direction(c, curve, next_index(k, segs)) : j.d;
    j.in = v3_normalize(v3_add(j.prev, j.d));
    j.out = v3_normalize(v3_add(j.d, j.next));
    return j;
}

/* Moving j on from segment k to k + 1: two of the three directions are
 * known, and its first joint is segment k's last (the same sum, so the
 * same floats). */
static void directions_advance(const coil_curves *c, int curve, int k, joint_directions *j)
{
    int segs = coil_curve_segment_count(c, curve);
    int has_next = k + 2 < segs || c->periodic;
    j->prev = j->d;
    j->d = j->next;
    if (has_next) j->next = segment_direction(c, curve, next_index(k + 1, segs));
    j->in = j->out;
    j->out = v3_normalize(v3_add(j->d, j->next));
}

static void joint_tangents(const joint_directions *j, segment *sg)
{
    float len = v3_length(sg->coef[2]);
    /* scaled to the segment's length, as dP/dt of the polyline is */
    sg->t0 = v3_scale(j->in, len);
    sg->t1 = v3_scale(j->out, len);
}

/* Shape, widths and the varying colours and normals, for dicing; dirs:
 * linear curves' joint directions at k. */
static void load_segment(const coil_patch *p, int k, const joint_directions *dirs, segment *sg)
{
    const coil_curves *c = p->prim->u.curves;
    const coil_attributes *a = p->prim->attr;
    int curve = p->element;
    load_geometry(p, k, sg);
    int nvar = varying_count(c, curve);
    int i0 = c->first_varying[curve] + k, i1 = c->first_varying[curve] + next_index(k, nvar);
    if (!c->cubic) joint_tangents(dirs, sg);
    sg->cs0 = c->Cs ? c->Cs[i0] : a->color;
    sg->cs1 = c->Cs ? c->Cs[i1] : a->color;
    sg->os0 = c->Os ? c->Os[i0] : a->opacity;
    sg->os1 = c->Os ? c->Os[i1] : a->opacity;
    sg->has_n = c->N != NULL;
    if (c->N) {
        sg->n0 = c->N[i0];
        sg->n1 = c->N[i1];
    }
}

static coil_vec3 seg_point(const segment *sg, float t)
{
    return v3_add(v3_scale(v3_add(v3_scale(v3_add(v3_scale(sg->coef[0], t), sg->coef[1]), t), sg->coef[2]), t),
                  sg->coef[3]);
}

static coil_vec3 seg_tangent(const segment *sg, float t)
{
    return v3_add(v3_scale(v3_add(v3_scale(sg->coef[0], 3.0f * t), v3_scale(sg->coef[1], 2.0f)), t), sg->coef[2]);
}

/* A linear segment's point: seg_point without its two zero terms (the
 * same floats: 0 * t + 0 adds nothing for t in [0, 1]). */
static inline coil_vec3 line_point(const segment *sg, float t)
{
    return v3_add(v3_scale(sg->coef[2], t), sg->coef[3]);
}

/* The direction from the eye to c. */
static inline coil_vec3 view_vector(const coil_patch *p, coil_vec3 c)
{
    return p->eye_is_direction ? p->eye : v3_sub(c, p->eye);
}

/* A tangent along the view has no side facing the eye: any direction
 * across it will do. Rare, so kept out of the row loops. */
static coil_vec3 __attribute__((noinline)) side_across(coil_vec3 T)
{
    coil_vec3 w = fabsf(T.x) < fabsf(T.y) ? v3_cross(T, v3(1, 0, 0)) : v3_cross(T, v3(0, 1, 0));
    float len = v3_length(w);
    if (len < 1e-20f) return v3(1, 0, 0);
    return v3_scale(w, 1.0f / len);
}

/* The ribbon's unit half-width direction at local t with tangent T,
 * across the view vector (or the curve's normal when it has one). The
 * dicer's blocks do the same as loops over arrays (block_sides): a change
 * here goes there too (tests/test_curve_dice.c compares the two). */
static inline coil_vec3 ribbon_side(const segment *sg, float t, coil_vec3 T, coil_vec3 view)
{
    coil_vec3 w = sg->has_n ? v3_cross(v3_lerp(sg->n0, sg->n1, t), T) : v3_cross(T, view);
    float len = v3_length(w);
    if (len < 1e-20f) return side_across(T);
    return v3_scale(w, 1.0f / len);
}

/* One row of the ribbon: what every ribbon vertex of the row is made of. */
typedef struct ribbon_row {
    coil_vec3 c;     /* centre */
    coil_vec3 T;     /* dP/dt */
    coil_vec3 view;  /* from the eye to c */
    coil_vec3 side;  /* unit, across the ribbon */
    float width;
} ribbon_row;

static inline ribbon_row row_at(const coil_patch *p, int cubic, const segment *sg, float t)
{
    ribbon_row r;
    r.c = cubic ? seg_point(sg, t) : line_point(sg, t);
    r.T = cubic ? seg_tangent(sg, t) : v3_lerp(sg->t0, sg->t1, t);
    r.view = view_vector(p, r.c);
    r.side = ribbon_side(sg, t, r.T, r.view);
    r.width = sg->width0 + (sg->width1 - sg->width0) * t;
    return r;
}

/* Evaluation along the whole curve, keeping the segment last loaded. */
typedef struct curve_cursor {
    const coil_patch *patch;
    int segments;
    int loaded;                  /* segment in sg, or -1 */
    segment sg;
    joint_directions dirs;       /* linear curves: at the loaded segment */
} curve_cursor;

static void cursor_init(curve_cursor *cu, const coil_patch *p)
{
    cu->patch = p;
    cu->segments = coil_curve_segment_count(p->prim->u.curves, p->element);
    cu->loaded = -1;
}

/* The segment holding curve parameter t = v * segments: floor(t) clamped to
 * the segments, without floorf (truncation is floor for t >= 0; negatives
 * and NaN are segment 0, as the clamp made them). */
static inline int segment_of(float t, int segments)
{
    if (!(t >= 0.0f)) return 0;
    if (t >= (float)(segments - 1)) return segments - 1;
    return (int)t;
}

static void __attribute__((noinline)) cursor_load(curve_cursor *cu, int k)
{
    const coil_curves *c = cu->patch->prim->u.curves;
    if (!c->cubic) {
        /* rows walk the curve in order: the next segment reuses two directions */
        if (k == cu->loaded + 1 && cu->loaded >= 0) directions_advance(c, cu->patch->element, cu->loaded, &cu->dirs);
        else cu->dirs = directions_at(c, cu->patch->element, k);
    }
    load_segment(cu->patch, k, &cu->dirs, &cu->sg);
    cu->loaded = k;
}

/* The segment holding curve parameter v, and v's place in it. */
static inline const segment *cursor_at(curve_cursor *cu, float v, float *local)
{
    float t = v * (float)cu->segments;
    int k = segment_of(t, cu->segments);
    if (k != cu->loaded) cursor_load(cu, k);
    *local = t - (float)k;
    return &cu->sg;
}

void coil_curve_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P)
{
    curve_cursor cu;
    cursor_init(&cu, p);
    int cubic = p->prim->u.curves->cubic;
    for (int j = 0; j <= nv; j++) {
        float v = p->v0 + (p->v1 - p->v0) * (float)j / (float)nv, t;
        const segment *sg = cursor_at(&cu, v, &t);
        ribbon_row r = row_at(p, cubic, sg, t);
        for (int i = 0; i <= nu; i++) {
            float u = (float)i / (float)nu;
            P[j * (nu + 1) + i] = v3_add(r.c, v3_scale(r.side, (u - 0.5f) * r.width));
        }
    }
}

void coil_curve_centre_positions(const coil_patch *p, int nv, coil_vec3 *P)
{
    const coil_curves *c = p->prim->u.curves;
    int segs = coil_curve_segment_count(c, p->element), loaded = -1;
    int n = c->nverts[p->element];
    const coil_vec3 *V = c->P + c->first_vertex[p->element];
    segment sg;
    /* v0 + (v1 - v0) j / nv; for nv a power of two (the size estimate's)
     * the division is a multiplication by 1 / nv, as exactly */
    const int pow2 = nv > 0 && (nv & (nv - 1)) == 0;
    const float inv = 1.0f / (float)nv;
    for (int j = 0; j <= nv; j++) {
        float dj = (p->v1 - p->v0) * (float)j;
        float v = p->v0 + (pow2 ? dj * inv : dj / (float)nv);
        float t = v * (float)segs;
        int k = segment_of(t, segs);
        if (!c->cubic) {
            /* a polyline's point is its two vertices' lerp (line_point's floats) */
            P[j] = v3_lerp(V[k], V[next_index(k, n)], t - (float)k);
            continue;
        }
        if (k != loaded) {
            load_geometry(p, k, &sg);
            loaded = k;
        }
        P[j] = seg_point(&sg, t - (float)k);
    }
}

/* A hundredth of the distance from the eye to the box [lo, hi]: a
 * half-width above it is large for the ribbon's distance. Then a cube of
 * side 2r around the centre line reaches far nearer the eye than the
 * camera-facing ribbon does (past the eye plane once r exceeds the depth:
 * a curve 10.1 wide at z = 5 vanished). Infinite (never wide) when
 * ribbons face a direction. */
static float wide_limit(const coil_patch *p, coil_vec3 lo, coil_vec3 hi)
{
    if (p->eye_is_direction) return INFINITY;
    coil_vec3 e = p->eye;
    float dx = coil_maxf(coil_maxf(lo.x - e.x, e.x - hi.x), 0.0f);
    float dy = coil_maxf(coil_maxf(lo.y - e.y, e.y - hi.y), 0.0f);
    float dz = coil_maxf(coil_maxf(lo.z - e.z, e.z - hi.z), 0.0f);
    return 0.01f * sqrtf(dx * dx + dy * dy + dz * dz);
}

static int wide_for_its_distance(const coil_patch *p, coil_vec3 lo, coil_vec3 hi, float r)
{
    return r > wide_limit(p, lo, hi);
}

/* The box of the ribbon itself over t in [a0, a1] of segment k: its edges
 * sampled at RIBBON_BOUND_STEPS + 1 rows, grown by what the edges can bow
 * between samples (the turn of the side vector from one to the next, and
 * the centre line's distance from its chord). */
#define RIBBON_BOUND_STEPS 8
static void ribbon_bound(const coil_patch *p, int k, float a0, float a1, coil_vec3 *lo, coil_vec3 *hi)
{
    const coil_curves *c = p->prim->u.curves;
    segment sg;
    joint_directions dirs = {v3(0, 0, 0), v3(0, 0, 0), v3(0, 0, 0), v3(0, 0, 0), v3(0, 0, 0)};
    if (!c->cubic) dirs = directions_at(c, p->element, k);
    load_segment(p, k, &dirs, &sg);
    *lo = v3(INFINITY, INFINITY, INFINITY);
    *hi = v3(-INFINITY, -INFINITY, -INFINITY);
    coil_vec3 prev_side = v3(0, 0, 0);
    float h = (a1 - a0) / RIBBON_BOUND_STEPS;
    /* between samples h apart a curve strays from its chord by at most
     * max|P''| h^2 / 8; P'' = 6 coef0 t + 2 coef1 (zero for linear curves) */
    float bow = (6.0f * v3_length(sg.coef[0]) + 2.0f * v3_length(sg.coef[1])) * h * h / 8.0f;
    float grow = bow;
    for (int i = 0; i <= RIBBON_BOUND_STEPS; i++) {
        float t = a0 + h * (float)i;
        ribbon_row row = row_at(p, c->cubic, &sg, t);
        coil_vec3 side = row.side;
        float half = 0.5f * fabsf(row.width);
        coil_vec3 e0 = v3_add(row.c, v3_scale(side, half)), e1 = v3_sub(row.c, v3_scale(side, half));
        *lo = v3_min(*lo, v3_min(e0, e1));
        *hi = v3_max(*hi, v3_max(e0, e1));
        if (i > 0) grow = coil_maxf(grow, bow + half * v3_length(v3_sub(side, prev_side)));
        prev_side = side;
    }
    coil_vec3 g = v3(grow, grow, grow);
    *lo = v3_sub(*lo, g);
    *hi = v3_add(*hi, g);
}

/* The box of polyline segment k's part in the piece's curve parameters
 * [t0, t1] (its two ends), and its half-width there. */
static inline float polyline_piece(const coil_vec3 *P, const float *width, float constant_width, int n, int nvar,
                                   int k, float t0, float t1, coil_vec3 *lo, coil_vec3 *hi)
{
    float a0 = coil_maxf(0.0f, t0 - (float)k), a1 = coil_minf(1.0f, t1 - (float)k);
    coil_vec3 p0 = P[k], p1 = P[next_index(k, n)];
    coil_vec3 a = v3_lerp(p0, p1, a0), d = v3_lerp(p0, p1, a1);
    float w0 = width ? width[k] : constant_width, w1 = width ? width[next_index(k, nvar)] : constant_width;
    *lo = v3_min(a, d);
    *hi = v3_max(a, d);
    return 0.5f * coil_maxf(fabsf(w0 + (w1 - w0) * a0), fabsf(w0 + (w1 - w0) * a1));
}

/* Each overlapped segment's piece is bounded by its Bezier control points
 * (convex hull), grown by half the widest width. */
void coil_curve_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi)
{
    int segs = coil_curve_segment_count(p->prim->u.curves, p->element);
    float t0 = p->v0 * (float)segs, t1 = p->v1 * (float)segs;
    int k0 = (int)floorf(t0), k1 = (int)ceilf(t1) - 1;
    if (k0 < 0) k0 = 0;
    if (k1 > segs - 1) k1 = segs - 1;
    if (k1 < k0) k1 = k0;
    *lo = v3(INFINITY, INFINITY, INFINITY);
    *hi = v3(-INFINITY, -INFINITY, -INFINITY);
    const coil_curves *cv = p->prim->u.curves;
    if (!cv->cubic) {
        /* A polyline's piece lies within its vertices (the ends cut where the
         * piece starts and stops), grown by half the widest width, or for a
         * ribbon wide for its distance, by its own edges. */
        int n = cv->nverts[p->element], nvar = varying_count(cv, p->element);
        const coil_vec3 *P = cv->P + cv->first_vertex[p->element];
        const float *width = cv->width ? cv->width + cv->first_varying[p->element] : NULL;
        /* Whether a segment is wide asks its own box's distance (a square
         * root). The piece's box is no farther from the eye than any of its
         * segments' boxes and its widest half-width no narrower (rounding
         * is monotonic), so when the piece is not wide as a whole (and its
         * boxes are finite), no segment is: one square root a piece. */
        coil_vec3 plo = v3(INFINITY, INFINITY, INFINITY), phi = v3(-INFINITY, -INFINITY, -INFINITY);
        float rmax = 0.0f, r0 = 0.0f, probe = 0.0f;
        for (int k = k0; k <= k1; k++) {
            coil_vec3 hlo, hhi;
            float r = polyline_piece(P, width, cv->constant_width, n, nvar, k, t0, t1, &hlo, &hhi);
            plo = v3_min(plo, hlo);
            phi = v3_max(phi, hhi);
            if (r > rmax) rmax = r;
            if (k == k0) r0 = r;
            probe += (hlo.x + hlo.y + hlo.z) + (hhi.x + hhi.y + hhi.z);
        }
        int none_wide = isfinite(probe) && rmax <= wide_limit(p, plo, phi);
        if (none_wide && !width) {
            /* one half-width throughout: the union of the padded boxes is
             * the padded union */
            *lo = v3_sub(plo, v3(r0, r0, r0));
            *hi = v3_add(phi, v3(r0, r0, r0));
            return;
        }
        for (int k = k0; k <= k1; k++) {
            coil_vec3 hlo, hhi;
            float r = polyline_piece(P, width, cv->constant_width, n, nvar, k, t0, t1, &hlo, &hhi);
            if (!none_wide && wide_for_its_distance(p, hlo, hhi, r)) {
                float a0 = coil_maxf(0.0f, t0 - (float)k), a1 = coil_minf(1.0f, t1 - (float)k);
                ribbon_bound(p, k, a0, a1, &hlo, &hhi);
            } else {
                coil_vec3 pad = v3(r, r, r);
                hlo = v3_sub(hlo, pad);
                hhi = v3_add(hhi, pad);
            }
            *lo = v3_min(*lo, hlo);
            *hi = v3_max(*hi, hhi);
        }
        return;
    }
    for (int k = k0; k <= k1; k++) {
        segment sg;
        load_geometry(p, k, &sg);
        float a0 = coil_maxf(0.0f, t0 - (float)k), a1 = coil_minf(1.0f, t1 - (float)k);
        float h = (a1 - a0) / 3.0f;
        coil_vec3 a = seg_point(&sg, a0), d = seg_point(&sg, a1);
        coil_vec3 b = v3_add(a, v3_scale(seg_tangent(&sg, a0), h));
        coil_vec3 c = v3_sub(d, v3_scale(seg_tangent(&sg, a1), h));
        float wa = sg.width0 + (sg.width1 - sg.width0) * a0;
        float wd = sg.width0 + (sg.width1 - sg.width0) * a1;
        float r = 0.5f * coil_maxf(fabsf(wa), fabsf(wd));
        coil_vec3 hlo = v3_min(v3_min(a, b), v3_min(c, d)), hhi = v3_max(v3_max(a, b), v3_max(c, d));
        if (wide_for_its_distance(p, hlo, hhi, r)) {
            ribbon_bound(p, k, a0, a1, &hlo, &hhi);
        } else {
            coil_vec3 pad = v3(r, r, r);
            hlo = v3_sub(hlo, pad);
            hhi = v3_add(hhi, pad);
        }
        *lo = v3_min(*lo, hlo);
        *hi = v3_max(*hi, hhi);
    }
}

/* Segments the patch's v range overlaps. */
static int segments_in_range(const coil_patch *p, int segs)
{
    int k0 = (int)floorf(p->v0 * (float)segs + 1e-4f), k1 = (int)ceilf(p->v1 * (float)segs - 1e-4f);
    return k1 - k0 < 1 ? 1 : k1 - k0;
}

void coil_curve_adjust_rates(const coil_patch *p, int *nu, int *nv)
{
    *nu = 1;
    int segs = coil_curve_segment_count(p->prim->u.curves, p->element);
    int m = segments_in_range(p, segs);
    if (*nv < m) *nv = m;
    /* Linear curves: a multiple of the segments puts grid rows on every
     * control point, so corners are not cut. */
    if (!p->prim->u.curves->cubic) *nv = (*nv + m - 1) / m * m;
}

float coil_curve_split_point(const coil_patch *p)
{
    int segs = coil_curve_segment_count(p->prim->u.curves, p->element);
    float mid = 0.5f * (p->v0 + p->v1);
    if (segments_in_range(p, segs) < 2) return mid;
    /* split at a segment boundary, so halves stay whole segments */
    float t = roundf(mid * (float)segs);
    float m = t / (float)segs;
    return (m > p->v0 && m < p->v1) ? m : mid;
}

/* Rows are diced in blocks of ROW_BLOCK, each quantity of a block's rows
 * in an array of its own: what needs the rows' segments (centre, tangent,
 * width, colours) is looked up row by row, and the rest (side vectors,
 * normals: the square roots and divisions) runs as loops over the arrays,
 * which the compiler vectorises. The same operations in the same order as
 * one row at a time, so the same floats. */
#define ROW_BLOCK 64

typedef struct row_block {
    float cx[ROW_BLOCK], cy[ROW_BLOCK], cz[ROW_BLOCK];  /* centre */
    float Tx[ROW_BLOCK], Ty[ROW_BLOCK], Tz[ROW_BLOCK];  /* dP/dt */
    float wx[ROW_BLOCK], wy[ROW_BLOCK], wz[ROW_BLOCK];  /* across the ribbon, then the unit side */
    float ex[ROW_BLOCK], ey[ROW_BLOCK], ez[ROW_BLOCK];  /* view vector */
    float nx[ROW_BLOCK], ny[ROW_BLOCK], nz[ROW_BLOCK];  /* normal, facing the eye */
    float width[ROW_BLOCK], len[ROW_BLOCK], v[ROW_BLOCK];
    coil_color cs[ROW_BLOCK], os[ROW_BLOCK];
} row_block;

/* Rows j0 .. j0 + m - 1 of the ribbon's block: what depends on the
 * segments, one row at a time. */
static void block_rows(const coil_patch *p, curve_cursor *cu, int nv, int j0, int m, row_block *b)
{
    const int cubic = p->prim->u.curves->cubic;
    const float dv = (p->v1 - p->v0) / (float)nv, segs = (float)cu->segments;
    for (int r = 0; r < m; r++) {
        int j = j0 + r;
        float v = p->v0 + dv * (float)j, t;
        /* the last row of a segment belongs to it, not to the next one */
        const segment *sg = cursor_at(cu, j == nv ? v - 0.5f * dv : v, &t);
        if (j == nv) t = v * segs - (float)cu->loaded;
        coil_vec3 c = cubic ? seg_point(sg, t) : line_point(sg, t);
        coil_vec3 T = cubic ? seg_tangent(sg, t) : v3_lerp(sg->t0, sg->t1, t);
        b->cx[r] = c.x, b->cy[r] = c.y, b->cz[r] = c.z;
        b->Tx[r] = T.x, b->Ty[r] = T.y, b->Tz[r] = T.z;
        b->width[r] = sg->width0 + (sg->width1 - sg->width0) * t;
        if (sg->has_n) {
            coil_vec3 w = v3_cross(v3_lerp(sg->n0, sg->n1, t), T);
            b->wx[r] = w.x, b->wy[r] = w.y, b->wz[r] = w.z;
        }
        b->cs[r] = rgb_add(rgb_scale(sg->cs0, 1.0f - t), rgb_scale(sg->cs1, t));
        b->os[r] = rgb_add(rgb_scale(sg->os0, 1.0f - t), rgb_scale(sg->os1, t));
        b->v[r] = v;
    }
}

/* The block's side vectors and normals: ribbon_side and the normal of
 * coil_curve_dice's rows, as loops over the block's arrays. */
static void block_sides(const coil_patch *p, int has_n, float segs, int m, row_block *restrict b)
{
    const coil_vec3 e = p->eye;
    if (p->eye_is_direction) {
        for (int r = 0; r < m; r++) b->ex[r] = e.x, b->ey[r] = e.y, b->ez[r] = e.z;
    } else {
        for (int r = 0; r < m; r++) b->ex[r] = b->cx[r] - e.x, b->ey[r] = b->cy[r] - e.y, b->ez[r] = b->cz[r] - e.z;
    }
    if (!has_n) {
        /* cross(T, view) */
        for (int r = 0; r < m; r++) {
            b->wx[r] = b->Ty[r] * b->ez[r] - b->Tz[r] * b->ey[r];
            b->wy[r] = b->Tz[r] * b->ex[r] - b->Tx[r] * b->ez[r];
            b->wz[r] = b->Tx[r] * b->ey[r] - b->Ty[r] * b->ex[r];
        }
    }
    for (int r = 0; r < m; r++) {
        float len = sqrtf(b->wx[r] * b->wx[r] + b->wy[r] * b->wy[r] + b->wz[r] * b->wz[r]);
        float inv = 1.0f / len;
        b->len[r] = len;
        b->wx[r] *= inv, b->wy[r] *= inv, b->wz[r] *= inv;
    }
    /* a tangent along the view: the rare rows ribbon_side turns across it */
    for (int r = 0; r < m; r++) {
        if (!(b->len[r] < 1e-20f)) continue;
        coil_vec3 side = side_across(v3(b->Tx[r], b->Ty[r], b->Tz[r]));
        b->wx[r] = side.x, b->wy[r] = side.y, b->wz[r] = side.z;
    }
    for (int r = 0; r < m; r++) {
        /* n = cross(dPdu, dPdv), dPdu = side * width, dPdv = T * segments */
        float ux = b->wx[r] * b->width[r], uy = b->wy[r] * b->width[r], uz = b->wz[r] * b->width[r];
        float vx = b->Tx[r] * segs, vy = b->Ty[r] * segs, vz = b->Tz[r] * segs;
        float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        /* face the eye */
        int away = nx * b->ex[r] + ny * b->ey[r] + nz * b->ez[r] > 0.0f;
        b->nx[r] = away ? -nx : nx;
        b->ny[r] = away ? -ny : ny;
        b->nz[r] = away ? -nz : nz;
    }
}

/* The block's rows into the grid, one array at a time (a loop storing
 * into all of them at once was vectorised behind run-time overlap tests
 * that cost more than the stores). row: vertices a row; P: the block's
 * first vertex's position. Each row's vertices: its centre moved along
 * the side. */
static inline void store_positions(const row_block *b, int m, int row, float du, coil_vec3 *P)
{
    for (int r = 0, k = 0; r < m; r++)
        for (int i = 0; i < row; i++, k++) {
            float h = (du * (float)i - 0.5f) * b->width[r];
            P[k] = v3(b->cx[r] + b->wx[r] * h, b->cy[r] + b->wy[r] * h, b->cz[r] + b->wz[r] * h);
        }
}

/* dPdu, dPdv, N, Ng, Cs and Os: the same for every vertex of a row. */
static inline void store_row_values(const row_block *b, int m, int row, int k0, float segs, coil_grid *g)
{
    coil_vec3 *dPdu = g->dPdu + k0, *dPdv = g->dPdv + k0, *N = g->N + k0, *Ng = g->Ng + k0;
    coil_color *Cs = g->Cs + k0, *Os = g->Os + k0;
    for (int r = 0, k = 0; r < m; r++)
        for (int i = 0; i < row; i++, k++) {
            dPdu[k] = v3(b->wx[r] * b->width[r], b->wy[r] * b->width[r], b->wz[r] * b->width[r]);
            /* dP/dv over the whole curve: the segment tangent times segments */
            dPdv[k] = v3(b->Tx[r] * segs, b->Ty[r] * segs, b->Tz[r] * segs);
        }
    for (int r = 0, k = 0; r < m; r++)
        for (int i = 0; i < row; i++, k++) N[k] = Ng[k] = v3(b->nx[r], b->ny[r], b->nz[r]);
    for (int r = 0, k = 0; r < m; r++)
        for (int i = 0; i < row; i++, k++) {
            Cs[k] = b->cs[r];
            Os[k] = b->os[r];
        }
}

static inline void block_store(const row_block *b, int m, int row, int k0, float du, float dv, float segs,
                               coil_grid *g)
{
    float *u = g->u + k0, *v = g->v + k0, *s = g->s + k0, *t = g->t + k0, *gdu = g->du + k0, *gdv = g->dv + k0;
    store_positions(b, m, row, du, g->P + k0);
    store_row_values(b, m, row, k0, segs, g);
    for (int r = 0, k = 0; r < m; r++)
        for (int i = 0; i < row; i++, k++) {
            u[k] = s[k] = du * (float)i;
            v[k] = t[k] = b->v[r];
            gdu[k] = du;
            gdv[k] = dv;
        }
}

/* coil_curve_dice_ribbon's rows j0 .. j0 + m - 1: P at both of a row's
 * vertices, the rest once, at the row's own index. */
static inline void ribbon_store(const row_block *b, int m, int j0, float dv, float segs, coil_grid *g)
{
    float *u = g->u + j0, *s = g->s + j0, *v = g->v + j0, *t = g->t + j0, *gdu = g->du + j0, *gdv = g->dv + j0;
    store_positions(b, m, 2, 1.0f, g->P + 2 * j0);
    store_row_values(b, m, 1, j0, segs, g);
    for (int r = 0; r < m; r++) {
        /* the centre line's u; du = 1 / nu */
        u[r] = s[r] = 0.5f;
        v[r] = t[r] = b->v[r];
        gdu[r] = 1.0f;
        gdv[r] = dv;
    }
}

/* Rows in blocks; ribbon: coil_curve_dice_ribbon's layout (nu = 1). */
static void dice_rows(const coil_patch *p, int nu, int nv, int ribbon, coil_grid *g)
{
    curve_cursor cu;
    cursor_init(&cu, p);
    const int row = nu + 1, has_n = p->prim->u.curves->N != NULL;
    const float dv = (p->v1 - p->v0) / (float)nv, du = 1.0f / (float)nu, segs = (float)cu.segments;
    row_block b;
    for (int j0 = 0; j0 <= nv; j0 += ROW_BLOCK) {
        int m = nv + 1 - j0 < ROW_BLOCK ? nv + 1 - j0 : ROW_BLOCK;
        block_rows(p, &cu, nv, j0, m, &b);
        block_sides(p, has_n, segs, m, &b);
        /* a ribbon one micropolygon across (every curve the dicer emits):
         * two vertices a row, known to the compiler */
        if (ribbon) ribbon_store(&b, m, j0, dv, segs, g);
        else if (row == 2) block_store(&b, m, 2, j0 * 2, du, dv, segs, g);
        else block_store(&b, m, row, j0 * row, du, dv, segs, g);
    }
}

void coil_curve_dice(const coil_patch *p, int nu, int nv, coil_grid *g) { dice_rows(p, nu, nv, 0, g); }

void coil_curve_dice_ribbon(const coil_patch *p, int nv, coil_grid *g)
{
    g->nu = 1;
    g->nv = nv;
    g->count = 2 * (nv + 1);
    dice_rows(p, 1, nv, 1, g);
}
