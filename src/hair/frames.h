/* Frames along a polyline for sweeping a cross-section (thesis 4.2.7.1,
 * fig 3.20; notes 1.3): the rotation-minimising frames of Sloan's rule
 * (Bloomenthal 1990, "Calculation of reference frames along a space
 * curve"), and Frenet frames for comparison.
 *
 * Tangents: T_i = normalize(p[i+1] - p[i-1]) inside, the one-sided
 * difference at the ends; a zero difference (repeated points) keeps the
 * previous tangent.
 *
 * First frame: the fixed frame OT = (0,1,0), ON = (1,0,0), OB = (0,0,1)
 * rotated so that OT meets T_0 (about the axis OT x T_0 by acos(OT . T_0);
 * about ON by 180 degrees when T_0 = -OT). That fixed frame is left-handed
 * (B = N x T), and Sloan's rule N = B_prev x T makes every later frame
 * right-handed, so we apply the rule to the first frame too: B_0 is the
 * rotated OB and N_0 = B_0 x T_0 (the rotated ON, mirrored). Later frames:
 * N_i = normalize(B_(i-1) x T_i), B_i = T_i x N_i. Each step turns the
 * frame only as much as the tangent turns, so a planar curve gets no twist
 * about T (its B stays the plane's normal), where Frenet frames flip at
 * inflections and per-point rotations of the fixed frame spin the tube. */
#ifndef COIL_HAIR_FRAMES_H
#define COIL_HAIR_FRAMES_H

#include "coil/coil.h"
#include "coil/shader.h"

typedef struct coil_frame {
    coil_vec3 T, N, B;       /* unit, orthogonal, B = T x N */
} coil_frame;

/* Sloan's rotation-minimising frames at the n >= 2 points p. */
void coil_rmf_frames(const coil_vec3 *p, int n, coil_frame *frames);

/* Frenet frames: T as above, B along T_(i-1) x T_(i+1) (the curvature's
 * binormal), N = B x T; where the curve is straight the previous frame's B
 * is kept. For tests and the documentation's comparison (fig 3.20). */
void coil_frenet_frames(const coil_vec3 *p, int n, coil_frame *frames);

#endif
