/* Rotation-minimising and Frenet frames along a polyline (frames.h). */
#include "hair/frames.h"

#include <math.h>

#include "util/vecmath.h"

/* Below this squared length a cross product or difference has no direction. */
#define FRAME_EPSILON 1e-20f

static int unit_or_keep(coil_vec3 v, coil_vec3 *out)
{
    float l2 = v3_dot(v, v);
    if (!(l2 > FRAME_EPSILON)) return 0;
    *out = v3_scale(v, 1.0f / sqrtf(l2));
    return 1;
}

/* Rodrigues: v rotated about the unit axis k by the angle whose cosine and
 * sine are c and s. */
static coil_vec3 rotate(coil_vec3 v, coil_vec3 k, float c, float s)
{
    return v3_add(v3_add(v3_scale(v, c), v3_scale(v3_cross(k, v), s)), v3_scale(k, v3_dot(k, v) * (1.0f - c)));
}

/* The fixed frame turned so that OT = (0,1,0) meets T (frames.h). */
static coil_frame first_frame(coil_vec3 T)
{
    const coil_vec3 OT = v3(0.0f, 1.0f, 0.0f), ON = v3(1.0f, 0.0f, 0.0f), OB = v3(0.0f, 0.0f, 1.0f);
    coil_vec3 axis = v3_cross(OT, T);
    float s = v3_length(axis), c = v3_dot(OT, T);
    coil_vec3 B;
    if (s > 1e-6f) B = rotate(OB, v3_scale(axis, 1.0f / s), c, s);
    else if (c > 0.0f) B = OB;
    else B = rotate(OB, ON, -1.0f, 0.0f); /* T = -OT: half a turn about ON */
    coil_frame f;
    f.T = T;
    /* Re-orthogonalise against rounding. */
    if (!unit_or_keep(v3_sub(B, v3_scale(T, v3_dot(B, T))), &f.B)) f.B = OB;
    f.N = v3_cross(f.B, f.T);
    return f;
}

void coil_rmf_frames(const coil_vec3 *p, int n, coil_frame *frames)
{
    if (n < 1) return;
    for (int i = 0; i < n; i++) {
        int a = i > 0 ? i - 1 : 0, b = i < n - 1 ? i + 1 : n - 1;
        frames[i].T = v3_sub(p[b], p[a]);
    }
    /* Unit tangents, keeping the previous direction across repeated points. */
    coil_vec3 prev = v3(0.0f, 1.0f, 0.0f);
    int first = -1;
    for (int i = 0; i < n; i++) {
        coil_vec3 t;
        if (unit_or_keep(frames[i].T, &t)) {
            if (first < 0) first = i;
            prev = t;
        }
        frames[i].T = prev;
    }
    for (int i = 0; i < first; i++) frames[i].T = frames[first].T;
    frames[0] = first_frame(frames[0].T);
    for (int i = 1; i < n; i++) {
        coil_vec3 Ti = frames[i].T, N;
        /* Sloan's rule. B_prev parallel to T (a right-angle kink) leaves
         * N undefined: the previous N, made orthogonal to T, takes over. */
        if (!unit_or_keep(v3_cross(frames[i - 1].B, Ti), &N) &&
            !unit_or_keep(v3_sub(frames[i - 1].N, v3_scale(Ti, v3_dot(frames[i - 1].N, Ti))), &N))
            N = frames[i - 1].N;
        frames[i].N = N;
        frames[i].B = v3_cross(Ti, N);
    }
}

void coil_frenet_frames(const coil_vec3 *p, int n, coil_frame *frames)
{
    if (n < 1) return;
    coil_rmf_frames(p, n, frames); /* tangents and a start for straight pieces */
    for (int i = 0; i < n; i++) {
        coil_vec3 ta = frames[i > 0 ? i - 1 : 0].T, tb = frames[i < n - 1 ? i + 1 : n - 1].T, B;
        if (!unit_or_keep(v3_cross(ta, tb), &B)) {
            if (i == 0) continue; /* keeps the rotated first frame */
            B = frames[i - 1].B;
            B = v3_sub(B, v3_scale(frames[i].T, v3_dot(B, frames[i].T)));
            if (!unit_or_keep(B, &B)) B = frames[i - 1].B;
        }
        frames[i].B = B;
        frames[i].N = v3_cross(B, frames[i].T);
    }
}
