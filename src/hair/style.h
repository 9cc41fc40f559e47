/* Styling operations on hair curves: the text-scene replacement for the
 * thesis's hand-moving of control points (4.2.2.3, 6.2.2.1: "It takes
 * approximately one hour to design the hairstyle by modifying the control
 * curves"). Operations apply in the order given, to every curve.
 *
 * Invariants: roots (point 0) never move (6.2.2.1: "The control point
 * closest to the scalp is not moved as it represents the root"); with a
 * head given, no point ends inside the head or nearer to it than the
 * offset. Arc length s is measured from the root along the curve as it is
 * when the operation starts; u = s / L is its fraction of the length L.
 * Random choices hash (seed, curve index, point index), so a result depends
 * only on its inputs. */
#ifndef COIL_HAIR_STYLE_H
#define COIL_HAIR_STYLE_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "hair/curves.h"
#include "hair/head_sdf.h"

typedef enum coil_style_kind {
    /* Bends each segment toward `direction` by the fraction
     * min(1, strength * u^(1 + stiffness)) of the angle between them (u at
     * the segment's middle): the tip droops most, a stiff hair droops only
     * near its tip. Segment lengths are kept. */
    COIL_STYLE_GRAVITY,
    /* The same bend with weight strength * min(1, u / falloff): the comb
     * reaches full strength at the fraction `falloff` of the length. */
    COIL_STYLE_COMB,
    /* Helix around the curve: each point moves by amplitude * ramp(s) *
     * (cos a N1 + sin a N2), a = 2 pi s / wavelength + phase, (N1, N2) a
     * parallel-transported frame about the local direction. ramp rises
     * smoothly from 0 at the root to 1 at half a wavelength, so hair leaves
     * the scalp straight. The phase is random per curve (seeded) when
     * random_phase is set. Curves with fewer than `samples` points per
     * wavelength are first resampled by arc length on their Hermite curve. */
    COIL_STYLE_CURL,
    /* A planar sine: amplitude * ramp(s) * sin(a) * W, W the component of
     * `direction` across the local direction (transported along the curve). */
    COIL_STYLE_WAVE,
    /* Scales each curve about its root by a factor uniform in [min_factor, max_factor]. */
    COIL_STYLE_LENGTH,
    /* Cuts each curve at arc length max_length (if > 0) and where it first
     * crosses to the positive side of the plane (if use_plane); the last
     * point lands exactly on the cut. A curve keeps at least its root and
     * one point; it keeps at least min_length when the cut is shorter. */
    COIL_STYLE_CUT,
    /* Moves each point by amount * u * (a random vector in the unit ball). */
    COIL_STYLE_JITTER
} coil_style_kind;

typedef struct coil_style_op {
    coil_style_kind kind;
    coil_vec3 direction;     /* gravity, comb, wave */
    float strength;          /* gravity, comb: >= 0 */
    float stiffness;         /* gravity: >= 0 */
    float falloff;           /* comb: in (0, 1] */
    float amplitude;         /* curl, wave: object units, >= 0 */
    float wavelength;        /* curl, wave: object units, > 0 (frequency = 1 / wavelength) */
    float phase;             /* curl, wave: radians, added to the random phase */
    int random_phase;        /* curl, wave: 1 adds a seeded phase in [0, 2 pi) per curve */
    int samples;             /* curl, wave: points per wavelength at least, 4..64 */
    float min_factor, max_factor; /* length: 0 < min <= max */
    float max_length;        /* cut: > 0 cuts, 0 none */
    int use_plane;           /* cut */
    coil_vec3 plane_point, plane_normal; /* cut: the positive side of the normal is cut away */
    float min_length;        /* cut: >= 0 */
    float amount;            /* jitter: object units, >= 0 */
    uint64_t seed;           /* curl, wave, length, jitter */
} coil_style_op;

/* The defaults of an operation (object units for a head about 1 tall):
 * gravity: direction (0,-1,0), strength 0.5, stiffness 1;
 * comb: direction (0,0,-1) (back, the head faces +z), strength 0.5, falloff 0.3;
 * curl: amplitude 0.02, wavelength 0.05, random_phase 1, samples 8;
 * wave: direction (1,0,0), amplitude 0.02, wavelength 0.1, random_phase 1, samples 8;
 * length: factors 0.8 .. 1; cut: max_length 0, no plane, min_length 0;
 * jitter: amount 0.005; seed 0, phase 0 everywhere. */
coil_style_op coil_style_op_defaults(coil_style_kind kind);

/* "gravity", "comb", "curl", "wave", "length", "cut", "jitter"; 0 if unknown. */
int coil_style_kind_from_name(const char *name, coil_style_kind *out);
const char *coil_style_kind_name(coil_style_kind kind);

/* Applies ops[0..nops-1] in order, then, when head is not NULL, keeps every
 * point at least `offset` (>= 0) outside the head (coil_style_push_outside).
 * Curl, wave and cut change point counts, so the curve arrays may be
 * reallocated. On failure the curves are unchanged. Errors: bad parameters,
 * invalid curves (COIL_ERROR_INPUT); resampled curves over memory_limit
 * (COIL_ERROR_LIMIT). */
coil_status coil_style_apply(coil_hair_curves *curves, const coil_style_op *ops, int nops,
                             const coil_head_sdf *head, float offset, size_t memory_limit,
                             char *err, size_t errlen);

/* Collision, root to tip: each point but the root is first put back at its
 * old distance from its (already settled) predecessor; if it is then inside
 * the head or nearer than offset, it moves to (nearest point on the head) +
 * offset * (that face's normal), is put back at its old distance along the
 * new direction, and so on for a few rounds, with a final push so that
 * every point ends at least offset from the head (lengths are restored
 * where the geometry allows). Curves that never come near the head are
 * left bit for bit unchanged. */
void coil_style_push_outside(coil_hair_curves *curves, const coil_head_sdf *head, float offset);

#endif
