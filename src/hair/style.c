#include "hair/style.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/parallel.h"
#include "util/random.h"
#include "hair/polyline.h"
#include "util/mem.h"
#include "util/vecmath.h"

#define COLLISION_ROUNDS 3
#define PUSH_TRIES 8

static const char *const kind_names[] = {"gravity", "comb", "curl", "wave", "length", "cut", "jitter"};

const char *coil_style_kind_name(coil_style_kind kind)
{
    return (unsigned)kind < sizeof kind_names / sizeof kind_names[0] ? kind_names[kind] : "unknown";
}

int coil_style_kind_from_name(const char *name, coil_style_kind *out)
{
    for (unsigned i = 0; i < sizeof kind_names / sizeof kind_names[0]; i++)
        if (strcmp(name, kind_names[i]) == 0) {
            *out = (coil_style_kind)i;
            return 1;
        }
    return 0;
}

coil_style_op coil_style_op_defaults(coil_style_kind kind)
{
    coil_style_op op;
    memset(&op, 0, sizeof op);
    op.kind = kind;
    op.plane_normal = v3(0, 1, 0);
    op.samples = 8;
    op.random_phase = 1;
    op.min_factor = 0.8f;
    op.max_factor = 1.0f;
    op.amount = 0.005f;
    op.strength = 0.5f;
    switch (kind) {
    case COIL_STYLE_GRAVITY:
        op.direction = v3(0, -1, 0);
        op.stiffness = 1.0f;
        break;
    case COIL_STYLE_COMB:
        op.direction = v3(0, 0, -1);
        op.falloff = 0.3f;
        break;
    case COIL_STYLE_CURL:
        op.amplitude = 0.02f;
        op.wavelength = 0.05f;
        break;
    case COIL_STYLE_WAVE:
        op.direction = v3(1, 0, 0);
        op.amplitude = 0.02f;
        op.wavelength = 0.1f;
        break;
    default:
        break;
    }
    return op;
}

static int finite3(coil_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }
static int direction_ok(coil_vec3 v) { return finite3(v) && v3_dot(v, v) > 0.0f; }

static coil_status check_op(const coil_style_op *op, int index, char *err, size_t errlen)
{
    const char *name = coil_style_kind_name(op->kind);
    const char *bad = NULL;
    switch (op->kind) {
    case COIL_STYLE_GRAVITY:
    case COIL_STYLE_COMB:
        if (!direction_ok(op->direction)) bad = "direction must be non-zero";
        else if (!(op->strength >= 0.0f) || !isfinite(op->strength)) bad = "strength must be >= 0";
        else if (op->kind == COIL_STYLE_GRAVITY && (!(op->stiffness >= 0.0f) || !isfinite(op->stiffness)))
            bad = "stiffness must be >= 0";
        else if (op->kind == COIL_STYLE_COMB && !(op->falloff > 0.0f && op->falloff <= 1.0f))
            bad = "falloff must be in (0, 1]";
        break;
    case COIL_STYLE_CURL:
    case COIL_STYLE_WAVE:
        if (!(op->amplitude >= 0.0f) || !isfinite(op->amplitude)) bad = "amplitude must be >= 0";
        else if (!(op->wavelength > 0.0f) || !isfinite(op->wavelength)) bad = "wavelength must be > 0";
        else if (!isfinite(op->phase)) bad = "phase must be finite";
        else if (op->samples < 4 || op->samples > 64) bad = "samples must be in 4..64";
        else if (op->kind == COIL_STYLE_WAVE && !direction_ok(op->direction)) bad = "direction must be non-zero";
        break;
    case COIL_STYLE_LENGTH:
        if (!(op->min_factor > 0.0f && op->min_factor <= op->max_factor) || !isfinite(op->max_factor))
            bad = "factors must satisfy 0 < min <= max";
        break;
    case COIL_STYLE_CUT:
        if (!(op->max_length >= 0.0f) || !isfinite(op->max_length)) bad = "maximum length must be >= 0";
        else if (!(op->min_length >= 0.0f) || !isfinite(op->min_length)) bad = "minimum length must be >= 0";
        else if (op->use_plane && (!direction_ok(op->plane_normal) || !finite3(op->plane_point)))
            bad = "the plane needs a finite point and a non-zero normal";
        break;
    case COIL_STYLE_JITTER:
        if (!(op->amount >= 0.0f) || !isfinite(op->amount)) bad = "amount must be >= 0";
        break;
    default:
        snprintf(err, errlen, "style operation %d has unknown kind %d", index, (int)op->kind);
        return COIL_ERROR_INPUT;
    }
    if (bad) {
        snprintf(err, errlen, "style operation %d (%s): %s", index, name, bad);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

/* Arc length at each point of a curve into s[0..n-1]; returns the total. */
static float arc_lengths(const coil_vec3 *p, int n, float *s)
{
    s[0] = 0.0f;
    for (int j = 1; j < n; j++) s[j] = s[j - 1] + v3_length(v3_sub(p[j], p[j - 1]));
    return s[n - 1];
}

static coil_vec3 any_perpendicular(coil_vec3 t)
{
    coil_vec3 axis = fabsf(t.x) <= fabsf(t.y) && fabsf(t.x) <= fabsf(t.z) ? v3(1, 0, 0)
                     : fabsf(t.y) <= fabsf(t.z)                           ? v3(0, 1, 0)
                                                                          : v3(0, 0, 1);
    return v3_normalize(v3_cross(t, axis));
}

/* Unit d turned toward unit g by the fraction a of the angle between them. */
static coil_vec3 turn_toward(coil_vec3 d, coil_vec3 g, float a)
{
    float c = v3_dot(d, g);
    c = c > 1.0f ? 1.0f : c < -1.0f ? -1.0f : c;
    float angle = acosf(c);
    if (angle < 1e-6f || a <= 0.0f) return d;
    coil_vec3 toward = v3_sub(g, v3_scale(d, c)); /* g's part across d */
    float len = v3_length(toward);
    toward = len > 1e-6f ? v3_scale(toward, 1.0f / len) : any_perpendicular(d);
    float phi = (a > 1.0f ? 1.0f : a) * angle;
    return v3_add(v3_scale(d, cosf(phi)), v3_scale(toward, sinf(phi)));
}

/* One pass over a range of curves on one thread (parallel.h): the op, and
 * arc-length scratch for the longest curve. */
typedef struct style_range {
    coil_hair_curves *curves;
    const coil_style_op *op;
    const coil_head_sdf *head;
    float offset;
    int maxn;
} style_range;

/* Gravity and comb: rebuild the curve root to tip with each segment turned. */
static void bend(coil_hair_curves *c, const coil_style_op *op, float *s, int begin, int end)
{
    coil_vec3 g = v3_normalize(op->direction);
    for (int i = begin; i < end; i++) {
        coil_vec3 *p = c->P + c->first_point[i];
        int n = c->npoints[i];
        float length = arc_lengths(p, n, s);
        if (!(length > 0.0f)) continue;
        coil_vec3 prev_old = p[0];
        for (int j = 0; j + 1 < n; j++) {
            coil_vec3 seg = v3_sub(p[j + 1], prev_old);
            float seg_len = v3_length(seg);
            prev_old = p[j + 1];
            if (!(seg_len > 0.0f)) {
                p[j + 1] = p[j];
                continue;
            }
            float u = (s[j] + 0.5f * seg_len) / length;
            float a = op->kind == COIL_STYLE_GRAVITY ? op->strength * powf(u, 1.0f + op->stiffness)
                                                     : op->strength * fminf(1.0f, u / op->falloff);
            coil_vec3 d = turn_toward(v3_scale(seg, 1.0f / seg_len), g, a);
            p[j + 1] = v3_add(p[j], v3_scale(d, seg_len));
        }
    }
}

static float smoothstep01(float x)
{
    x = x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x;
    return x * x * (3.0f - 2.0f * x);
}

/* Points a curl or wave needs on a curve of n points and length L. */
static size_t wave_points(const coil_style_op *op, int n, float length)
{
    double want = ceil((double)length / op->wavelength * op->samples) + 1.0;
    if (want > (double)INT_MAX) return (size_t)INT_MAX + 1;
    return want > n ? (size_t)want : (size_t)n;
}

/* Curl and wave: resample where needed, then displace in a parallel-
 * transported frame of the resampled curve. */
static coil_status wave(coil_hair_curves *c, const coil_style_op *op, size_t memory_limit, char *err, size_t errlen)
{
    size_t total = 0, maxn = 2, maxin = 2;
    for (int i = 0; i < c->ncurves; i++) {
        size_t m = wave_points(op, c->npoints[i], coil_hair_curve_length(c, i));
        total += m;
        if (m > maxn) maxn = m;
        if ((size_t)c->npoints[i] > maxin) maxin = (size_t)c->npoints[i];
        if (total > (size_t)INT_MAX) {
            snprintf(err, errlen, "%s needs more than %d hair points (wavelength %g)", coil_style_kind_name(op->kind),
                     INT_MAX, (double)op->wavelength);
            return COIL_ERROR_LIMIT;
        }
    }
    coil_hair_curves out;
    coil_status st = coil_hair_curves_alloc(c->ncurves, total, memory_limit, &out, err, errlen);
    if (st != COIL_OK) return st;
    size_t scratch_n = coil_polyline_resample_scratch((int)maxin);
    coil_vec3 *scratch = coil_alloc(scratch_n, sizeof(coil_vec3));
    coil_vec3 *offset = coil_alloc(maxn, sizeof(coil_vec3));
    float *s = coil_alloc(maxn, sizeof(float));
    if (!scratch || !offset || !s) {
        free(scratch);
        free(offset);
        free(s);
        coil_hair_curves_free(&out);
        snprintf(err, errlen, "out of memory styling hair");
        return COIL_ERROR_NOMEM;
    }
    int first = 0;
    for (int i = 0; i < c->ncurves; i++) {
        const coil_vec3 *p = c->P + c->first_point[i];
        int n = c->npoints[i];
        int m = (int)wave_points(op, n, coil_hair_curve_length(c, i));
        coil_vec3 *q = out.P + first;
        if (m > n) coil_polyline_resample(p, n, m, q, scratch);
        else memcpy(q, p, (size_t)n * sizeof(coil_vec3));
        out.npoints[i] = m;
        out.first_point[i] = first;
        out.root_tri[i] = c->root_tri[i];
        out.root_bary[i] = c->root_bary[i];
        out.root_N[i] = c->root_N[i];
        out.part[i] = c->part[i];
        first += m;

        arc_lengths(q, m, s);
        float phase = op->phase;
        if (op->random_phase) phase += 2.0f * COIL_PI * coil_random4(op->seed, COIL_HAIR_STREAM_PHASE, (uint64_t)i, 0, 0);
        coil_vec3 tangent = c->root_N[i], frame = v3(0, 0, 0);
        for (int j = 0; j < m; j++) {
            coil_vec3 d = v3_sub(q[j + 1 < m ? j + 1 : j], q[j > 0 ? j - 1 : j]);
            if (v3_length(d) > 1e-12f) tangent = v3_normalize(d);
            if (j == 0) {
                coil_vec3 w = op->kind == COIL_STYLE_WAVE ? v3_normalize(op->direction) : any_perpendicular(tangent);
                frame = v3_sub(w, v3_scale(tangent, v3_dot(w, tangent)));
                frame = v3_length(frame) > 1e-4f ? v3_normalize(frame) : any_perpendicular(tangent);
            } else {
                coil_vec3 f = v3_sub(frame, v3_scale(tangent, v3_dot(frame, tangent)));
                if (v3_length(f) > 1e-6f) frame = v3_normalize(f);
            }
            float a = 2.0f * COIL_PI * s[j] / op->wavelength + phase;
            float size = op->amplitude * smoothstep01(s[j] / (0.5f * op->wavelength));
            if (op->kind == COIL_STYLE_CURL) {
                coil_vec3 across = v3_cross(tangent, frame);
                offset[j] = v3_scale(v3_add(v3_scale(frame, cosf(a)), v3_scale(across, sinf(a))), size);
            } else {
                offset[j] = v3_scale(frame, size * sinf(a));
            }
        }
        for (int j = 1; j < m; j++) q[j] = v3_add(q[j], offset[j]);
    }
    free(scratch);
    free(offset);
    free(s);
    coil_hair_curves_free(c);
    *c = out;
    return COIL_OK;
}

static void scale_lengths(coil_hair_curves *c, const coil_style_op *op)
{
    for (int i = 0; i < c->ncurves; i++) {
        coil_vec3 *p = c->P + c->first_point[i];
        float f = op->min_factor +
                  (op->max_factor - op->min_factor) * coil_random4(op->seed, COIL_HAIR_STREAM_LENGTH, (uint64_t)i, 0, 0);
        for (int j = 1; j < c->npoints[i]; j++) p[j] = v3_add(p[0], v3_scale(v3_sub(p[j], p[0]), f));
    }
}

/* The arc length at which op cuts curve p (n points, arc lengths s). */
static float cut_length(const coil_style_op *op, const coil_vec3 *p, int n, const float *s)
{
    float length = s[n - 1], cut = length;
    if (op->max_length > 0.0f && op->max_length < cut) cut = op->max_length;
    if (op->use_plane) {
        float d0 = v3_dot(v3_sub(p[0], op->plane_point), op->plane_normal);
        if (d0 > 0.0f) cut = 0.0f;
        for (int j = 0; j + 1 < n && d0 <= 0.0f; j++) {
            float d1 = v3_dot(v3_sub(p[j + 1], op->plane_point), op->plane_normal);
            if (d1 > 0.0f) {
                float t = d0 < d1 ? -d0 / (d1 - d0) : 0.0f;
                float at = s[j] + t * (s[j + 1] - s[j]);
                if (at < cut) cut = at;
                break;
            }
            d0 = d1;
        }
    }
    float keep = op->min_length < length ? op->min_length : length;
    return cut > keep ? cut : keep;
}

/* Points kept by a cut at arc length `cut`: those strictly before it, then the cut point. */
static int cut_count(const float *s, int n, float cut)
{
    if (cut >= s[n - 1]) return n;
    int k = 1;
    while (k < n && s[k] < cut) k++;
    return k + 1;
}

static coil_status cut(coil_hair_curves *c, const coil_style_op *op, float *s, size_t memory_limit, char *err,
                       size_t errlen)
{
    size_t total = 0;
    for (int i = 0; i < c->ncurves; i++) {
        const coil_vec3 *p = c->P + c->first_point[i];
        arc_lengths(p, c->npoints[i], s);
        total += (size_t)cut_count(s, c->npoints[i], cut_length(op, p, c->npoints[i], s));
    }
    coil_hair_curves out;
    coil_status st = coil_hair_curves_alloc(c->ncurves, total, memory_limit, &out, err, errlen);
    if (st != COIL_OK) return st;
    int first = 0;
    for (int i = 0; i < c->ncurves; i++) {
        const coil_vec3 *p = c->P + c->first_point[i];
        int n = c->npoints[i];
        arc_lengths(p, n, s);
        float at = cut_length(op, p, n, s);
        int k = cut_count(s, n, at);
        coil_vec3 *q = out.P + first;
        if (k == n && at >= s[n - 1]) {
            memcpy(q, p, (size_t)n * sizeof(coil_vec3));
        } else {
            memcpy(q, p, (size_t)(k - 1) * sizeof(coil_vec3));
            int j = k - 2; /* the segment j..j+1 holds the cut */
            float span = s[j + 1] - s[j];
            float t = span > 0.0f ? (at - s[j]) / span : 0.0f;
            q[k - 1] = v3_lerp(p[j], p[j + 1], t < 0.0f ? 0.0f : t > 1.0f ? 1.0f : t);
        }
        out.npoints[i] = k;
        out.first_point[i] = first;
        out.root_tri[i] = c->root_tri[i];
        out.root_bary[i] = c->root_bary[i];
        out.root_N[i] = c->root_N[i];
        out.part[i] = c->part[i];
        first += k;
    }
    coil_hair_curves_free(c);
    *c = out;
    return COIL_OK;
}

static void jitter(coil_hair_curves *c, const coil_style_op *op, float *s, int begin, int end)
{
    for (int i = begin; i < end; i++) {
        coil_vec3 *p = c->P + c->first_point[i];
        int n = c->npoints[i];
        float length = arc_lengths(p, n, s);
        if (!(length > 0.0f)) continue;
        for (int j = 1; j < n; j++) {
            /* Uniform in the unit ball: uniform direction, radius cbrt(u). */
            float z = 1.0f - 2.0f * coil_random4(op->seed, COIL_HAIR_STREAM_JITTER, (uint64_t)i, (uint64_t)j, 0);
            float phi = 2.0f * COIL_PI * coil_random4(op->seed, COIL_HAIR_STREAM_JITTER, (uint64_t)i, (uint64_t)j, 1);
            float r = cbrtf(coil_random4(op->seed, COIL_HAIR_STREAM_JITTER, (uint64_t)i, (uint64_t)j, 2));
            float xy = sqrtf(fmaxf(0.0f, 1.0f - z * z));
            coil_vec3 v = v3(xy * cosf(phi), xy * sinf(phi), z);
            p[j] = v3_add(p[j], v3_scale(v, op->amount * r * s[j] / length));
        }
    }
}

/* Moves p to at least offset outside the head; a few tries settle points
 * pushed from one face into the reach of another (concave places). */
static coil_vec3 push_point(const coil_head_sdf *head, coil_vec3 p, float offset)
{
    for (int k = 0; k < PUSH_TRIES; k++) {
        coil_head_hit hit;
        if (!coil_head_sdf_within(head, p, offset, &hit)) break;
        p = v3_add(hit.closest, v3_scale(hit.normal, offset * (1.0f + 1e-3f)));
    }
    return p;
}

static int same_point(coil_vec3 a, coil_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* q put back at distance `length` from `from`, along from -> q. */
static coil_vec3 at_length(coil_vec3 from, coil_vec3 q, float length)
{
    coil_vec3 d = v3_sub(q, from);
    float l = v3_length(d);
    return l > 1e-12f ? v3_add(from, v3_scale(d, length / l)) : q;
}

static void push_range(coil_hair_curves *c, const coil_head_sdf *head, float offset, int begin, int end)
{
    for (int i = begin; i < end; i++) {
        coil_vec3 *p = c->P + c->first_point[i];
        coil_vec3 prev_old = p[0];
        int moved = 0; /* whether p[j-1] has moved */
        /* Root to tip, each point settled against its settled predecessor:
         * first at its old distance from it (follow the leader), then
         * pushed out and put back at that distance a few rounds, the push
         * last so the bound holds whatever the lengths. */
        for (int j = 1; j < c->npoints[i]; j++) {
            float length = v3_length(v3_sub(p[j], prev_old));
            prev_old = p[j];
            coil_vec3 q = moved ? at_length(p[j - 1], p[j], length) : p[j];
            for (int round = 0; round < COLLISION_ROUNDS; round++) {
                coil_vec3 out = push_point(head, q, offset);
                if (same_point(out, q)) break;
                q = at_length(p[j - 1], out, length);
            }
            q = push_point(head, q, offset);
            moved = !same_point(q, p[j]);
            p[j] = q;
        }
    }
}

static int push_some(void *user, int begin, int end)
{
    const style_range *r = user;
    push_range(r->curves, r->head, r->offset, begin, end);
    return 1;
}

/* Collision queries dominate hair building: curves are split over threads. */
void coil_style_push_outside(coil_hair_curves *c, const coil_head_sdf *head, float offset)
{
    if (!head || head->ntris <= 0) return;
    if (!(offset >= 0.0f)) offset = 0.0f;
    style_range r = {c, NULL, head, offset, 0};
    coil_parallel(c->ncurves, head->threads, 16, push_some, &r);
}

static int bend_or_jitter_some(void *user, int begin, int end)
{
    const style_range *r = user;
    float *s = coil_alloc((size_t)r->maxn, sizeof(float));
    if (!s) return 0;
    if (r->op->kind == COIL_STYLE_JITTER) jitter(r->curves, r->op, s, begin, end);
    else bend(r->curves, r->op, s, begin, end);
    free(s);
    return 1;
}

coil_status coil_style_apply(coil_hair_curves *curves, const coil_style_op *ops, int nops,
                             const coil_head_sdf *head, float offset, size_t memory_limit,
                             char *err, size_t errlen)
{
    if (nops < 0 || (nops > 0 && !ops)) {
        snprintf(err, errlen, "bad style operation list");
        return COIL_ERROR_INPUT;
    }
    coil_status st = coil_hair_curves_check(curves, err, errlen);
    if (st != COIL_OK) return st;
    for (int k = 0; k < nops; k++)
        if ((st = check_op(&ops[k], k, err, errlen)) != COIL_OK) return st;
    if (!(offset >= 0.0f) || !isfinite(offset)) {
        snprintf(err, errlen, "head offset %g must be >= 0", (double)offset);
        return COIL_ERROR_INPUT;
    }
    coil_hair_curves work;
    st = coil_hair_curves_copy(curves, memory_limit, &work, err, errlen);
    if (st != COIL_OK) return st;
    for (int k = 0; k < nops && st == COIL_OK; k++) {
        int maxn = 2;
        for (int i = 0; i < work.ncurves; i++) maxn = work.npoints[i] > maxn ? work.npoints[i] : maxn;
        float *s = coil_alloc((size_t)maxn, sizeof(float));
        if (!s) {
            snprintf(err, errlen, "out of memory styling hair");
            st = COIL_ERROR_NOMEM;
            break;
        }
        switch (ops[k].kind) {
        case COIL_STYLE_GRAVITY:
        case COIL_STYLE_COMB:
        case COIL_STYLE_JITTER: {
            style_range r = {&work, &ops[k], head, offset, maxn};
            if (!coil_parallel(work.ncurves, head ? head->threads : 0, 64, bend_or_jitter_some, &r)) {
                snprintf(err, errlen, "out of memory styling hair");
                st = COIL_ERROR_NOMEM;
            }
            break;
        }
        case COIL_STYLE_CURL:
        case COIL_STYLE_WAVE: st = wave(&work, &ops[k], memory_limit, err, errlen); break;
        case COIL_STYLE_LENGTH: scale_lengths(&work, &ops[k]); break;
        case COIL_STYLE_CUT: st = cut(&work, &ops[k], s, memory_limit, err, errlen); break;
        }
        free(s);
    }
    if (st != COIL_OK) {
        coil_hair_curves_free(&work);
        return st;
    }
    if (head) coil_style_push_outside(&work, head, offset);
    coil_hair_curves_free(curves);
    *curves = work;
    return COIL_OK;
}
