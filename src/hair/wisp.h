/* Twists and braids: the wisp curves of a cluster hairstyle made from a
 * guide curve (thesis 3.3.1, 4.2.4 HPTwist, 4.2.5 HPBraid; notes 1.3), and
 * the clusters built round them as concentric generalized cylinders
 * (cylinder.h; thesis 6.3.3, figs 6.33-6.34).
 *
 * The guide is first made a polyline of `samples` pieces per span on its
 * Hermite curve (polyline.h), with rotation-minimising frames (frames.h)
 * at its points. At guide point i, wisp k of `curves` sits at the angle
 * theta = phase + i * twist + k * angle in the frame's (N, B) plane:
 *     twist: (x, y) = (r cos theta, r sin theta)
 *     braid: (x, y) = (r cos theta, r sin(2 theta) / flatness)
 * and p_i + x N_i + y B_i is its point (the notes' z = k theta is the
 * guide's own advance). invert swaps x and y (the braid turned 90
 * degrees). Doubling twist equals doubling samples in shape only at the
 * points both share: the wisp is the guide sampled more finely. The radius
 * tapers with the cylinders (taper, taper_start as cylinder.h) so a braid
 * closes at its tip. */
#ifndef COIL_HAIR_WISP_H
#define COIL_HAIR_WISP_H

#include <stddef.h>
#include <stdint.h>
#include "coil/coil.h"
#include "hair/curves.h"
#include "hair/cylinder.h"
#include "hair/head_sdf.h"

#define COIL_WISP_MAX_CURVES 16
#define COIL_WISP_MAX_SAMPLES 1024
#define COIL_CLUSTER_MAX_LAYERS 4

typedef enum coil_wisp_kind { COIL_WISP_TWIST, COIL_WISP_BRAID } coil_wisp_kind;

typedef struct coil_wisp_params {
    coil_wisp_kind kind;
    int curves;              /* wisps per guide, 1..COIL_WISP_MAX_CURVES; default 3 */
    float radius;            /* r, object units, >= 0; default 0.012 */
    float twist;             /* degrees of theta per guide sample; default 30 */
    float angle;             /* degrees between wisps; default 120 */
    int samples;             /* guide samples per span, 1..COIL_WISP_MAX_SAMPLES; default 4 */
    float flatness;          /* braid: f in [1, 3]; default 2 */
    int invert;              /* braid: swap x and y; default 0 */
    float phase;             /* degrees added to theta; default 0 */
    int random_phase;        /* 1: a seeded phase in [0, 360) per guide; default 0 */
    uint64_t seed;
    float taper, taper_start;/* as coil_gc_params; default 0, 0 */
} coil_wisp_params;

/* Defaults for the kind (the values above). */
void coil_wisp_params_defaults(coil_wisp_params *params, coil_wisp_kind kind);
coil_status coil_wisp_params_check(const coil_wisp_params *params, char *err, size_t errlen);

/* Points of each wisp of a guide of npoints control points. */
size_t coil_wisp_points(const coil_wisp_params *params, int npoints);

/* The wisp curves of every guide: guide g's wisps are curves
 * g * curves .. g * curves + curves - 1 of out, each with
 * coil_wisp_points points, root fields copied from the guide. Errors: bad
 * parameters, a guide of fewer than 2 points (COIL_ERROR_INPUT); over
 * memory_limit (COIL_ERROR_LIMIT), checked before allocating. */
coil_status coil_wisp_curves(const coil_hair_curves *guides, const coil_wisp_params *params, size_t memory_limit,
                             coil_hair_curves *out, char *err, size_t errlen);

/* Each wisp drawn as `count` concentric cylinders (fig 6.33): cylinder k
 * has radius radii[k] times the cylinder radius and colour
 * colour * (1 - darkening * k / (count - 1)), darker inside, so gaps in the
 * outer opacity map show hair of the same cluster, not the clusters
 * behind (fig 6.34). */
typedef struct coil_cluster_layers {
    int count;               /* 1..COIL_CLUSTER_MAX_LAYERS; default 3 */
    float radii[COIL_CLUSTER_MAX_LAYERS]; /* each in (0, 1]; default 1, 0.8, 0.6 */
    float darkening;         /* 0..1; default 0.5 */
} coil_cluster_layers;

void coil_cluster_layers_defaults(coil_cluster_layers *layers);
coil_status coil_cluster_layers_check(const coil_cluster_layers *layers, char *err, size_t errlen);

/* Triangles the clusters of `wisps` will have: per wisp curve of n points,
 * layers * sides * (n - 1) * segments * 2. */
size_t coil_cluster_triangles(const coil_hair_curves *wisps, const coil_gc_params *gc,
                              const coil_cluster_layers *layers);

/* Appends the clusters of every wisp curve to mesh. With head not NULL no
 * vertex is inside the head (each ring centre stays its radius plus
 * clearance outside; cylinder.h). Sizes are checked against memory_limit
 * before allocating. */
coil_status coil_cluster_build(const coil_hair_curves *wisps, const coil_gc_params *gc,
                               const coil_cluster_layers *layers, coil_color colour, const coil_head_sdf *head,
                               float clearance, size_t memory_limit, coil_hair_mesh *mesh, char *err,
                               size_t errlen);

#endif
