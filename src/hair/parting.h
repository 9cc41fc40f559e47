/* Parted scalps (thesis 5.4.3, figs 5.16-5.18, 6.38; notes 1.3): a
 * toroidal tessellation of the head map's (u, v) square (cornrow.h) into
 * cells separated by partings, drawn as a texture on a layer over the
 * scalp, with braids or twists placed at the cells' centres so partings and
 * braids agree.
 *
 * Patterns, in cell units U = u * cells_u, V = v * cells_v, are the Voronoi
 * cells of a lattice, so every pattern tiles the torus when the counts do:
 *   squares:  centres (i + 1/2, j + 1/2);
 *   diamonds: those and (i, j) (squares turned 45 degrees);
 *   hexagons: (i + 1/2, 2k + 1/2) and (i, 2k + 3/2) (cells_v even);
 *   strips:   bands of constant v, V in [j, j + 1) (centres at
 *             (i + 1/2, j + 1/2) for placing braids along them).
 * A point's parting distance is its distance (in cell units) to the
 * nearest cell boundary. */
#ifndef COIL_HAIR_PARTING_H
#define COIL_HAIR_PARTING_H

#include <stddef.h>
#include "coil/coil.h"
#include "coil/shader.h"
#include "hair/cornrow.h"
#include "hair/cylinder.h"
#include "hair/scalp.h"

#define COIL_PARTING_MAX_CELLS 4096      /* per direction */
#define COIL_TEXTURE_MAX_SIZE 8192       /* pixels per side of a generated texture */

typedef enum coil_parting_kind {
    COIL_PARTING_SQUARES, COIL_PARTING_DIAMONDS, COIL_PARTING_HEXAGONS, COIL_PARTING_STRIPS
} coil_parting_kind;

typedef struct coil_parting {
    coil_parting_kind kind;  /* default squares */
    int cells_u, cells_v;    /* 1..COIL_PARTING_MAX_CELLS; default 16 x 8 */
    float width;             /* parting width in cell units, 0..1; default 0.08 */
} coil_parting;

void coil_parting_defaults(coil_parting *parting);
/* "squares", "diamonds", "hexagons", "strips"; 0 if unknown. */
int coil_parting_kind_from_name(const char *name, coil_parting_kind *out);
coil_status coil_parting_check(const coil_parting *parting, char *err, size_t errlen);

/* The parting distance at (u, v) (any reals: the pattern repeats with
 * period 1), and the (u, v) of the cell's centre (cu in [0, 1)). */
float coil_parting_distance(const coil_parting *parting, float u, float v, float *cu, float *cv);

/* Number of cell centres; and them, 2 floats (u, v) each. */
int coil_parting_cell_count(const coil_parting *parting);
void coil_parting_cell_centres(const coil_parting *parting, float *uv);

/* The parting texture: width x height pixels of RGBA, one period of the
 * torus. Inside cells the colour is `hair` with fine streaks running to the
 * cell's centre (hair pulled into its braid); alpha falls from 1 to 0
 * across the partings (softness in cell units), so the skin under the
 * layer shows there. out holds width * height * 4 floats. */
void coil_parting_texture(const coil_parting *parting, coil_color hair, float softness, int width, int height,
                          float *out);

/* The scalp layer: a copy of the scalp's triangles lifted by `lift` along
 * their vertex normals, with st the head map's (u, v) (a triangle across
 * u = 0 gets u + 1 on its far side, so the periodic texture is continuous).
 * Appended to mesh; vertex colour white. */
coil_status coil_parting_layer(const coil_scalp *scalp, const coil_head_map *map, float lift, size_t memory_limit,
                               coil_hair_mesh *mesh, char *err, size_t errlen);

/* Procedural strand texture (thesis 6.3.3, figs 6.35-6.36): many thin
 * strands running along t, each with its own width, brightness and a gentle
 * sideways wave, on a transparent background. Tiles in s and t. Channels:
 * RGB colour, A opacity (the strands' coverage), H height for bump mapping
 * (the strands' round cross-sections). */
typedef struct coil_strand_texture_params {
    int width, height;       /* pixels, 4..COIL_TEXTURE_MAX_SIZE; default 256 x 256 */
    int strands;             /* 1..100000; default 160 */
    float min_width, max_width; /* strand half-width in pixels, 0.25..64, min <= max; default 0.8, 2.2 */
    float brightness;        /* brightness variation, 0..1; default 0.5 */
    coil_color colour;       /* default (1, 1, 1): the shader's Cs tints it */
    float colour_variation;  /* hue-free variation of colour per strand, 0..1; default 0.15 */
    float wave;              /* sideways wave amplitude in pixels, 0..64; default 1.5 */
    unsigned long long seed;
} coil_strand_texture_params;

#define COIL_STRAND_TEXTURE_CHANNELS 5
/* Most texel writes one strand texture may take (about a second). */
#define COIL_STRAND_TEXTURE_MAX_WORK 3e8

void coil_strand_texture_defaults(coil_strand_texture_params *params);
coil_status coil_strand_texture_check(const coil_strand_texture_params *params, char *err, size_t errlen);
/* out holds width * height * COIL_STRAND_TEXTURE_CHANNELS floats. */
void coil_strand_texture(const coil_strand_texture_params *params, float *out);

#endif
