/* Patches: the unit REYES splits and dices. A patch is a parametric piece
 * [u0,u1] x [v0,v1] of one element of a primitive: a whole sphere, one mesh
 * triangle, or one whole curve. Each primitive kind provides the same
 * small interface (bound, positions, dice), so a new primitive adds one file
 * and one case in patch.c. */
#ifndef COIL_REYES_PATCH_H
#define COIL_REYES_PATCH_H

#include <stdint.h>

#include "reyes/grid.h"
#include "scene/scene.h"

typedef struct coil_patch {
    const coil_primitive *prim;
    int element;                 /* triangle index, or curve index */
    int mesh_face;               /* meshes: element is a face (coil_mesh.faces), not a triangle */
    float u0, u1, v0, v1;
    int depth;                   /* times split */
    /* Raster size (width + height) of the parent and grandparent when they
     * were split: a piece no smaller than its grandparent is not helped by
     * splitting (dice.c). 0 = unknown. */
    float parent_size, grandparent_size;
    /* Where curves face: ribbons turn towards the eye point `eye` (camera
     * space), or across the direction `eye` when eye_is_direction
     * (orthographic views). Shadow cameras set their own. */
    coil_vec3 eye;
    int eye_is_direction;
    /* The bound that render set-up computed to sort the patch into buckets,
     * kept so that dicing it in each bucket does not compute it again
     * (has_bound 0: not known; splitting clears it). */
    int has_bound;
    coil_vec3 bound_lo, bound_hi;
} coil_patch;

/* Splittable directions: curves are diced one micropolygon across (u). */
static inline int coil_patch_splits_u(const coil_patch *p) { return p->prim->kind != COIL_PRIM_CURVES; }

/* Camera-space bounding box of the patch (conservative). */
void coil_patch_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
/* Camera-space bounding box of a whole primitive, the one bound every stage
 * uses (shadow cameras, the light rig, culling): spheres as their patch
 * bound, meshes their vertices, curves their vertices grown on every axis by
 * the widest width (conservative: a width is a diameter, and a cubic curve
 * lies inside its control hull). Returns 1 when the box is non-empty and
 * finite; otherwise lo/hi are still grown by what was seen. */
int coil_primitive_bound(const coil_primitive *prim, coil_vec3 *lo, coil_vec3 *hi);
/* The union of coil_primitive_bound over scene->prims[first .. nprims),
 * starting from an empty box; 1 when some primitive gave a finite box. */
int coil_scene_bound(const coil_scene *scene, int first, coil_vec3 *lo, coil_vec3 *hi);
/* Positions at (nu+1) x (nv+1) parameter points (for size estimates). */
void coil_patch_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
/* Fills g (P, N, Ng, dPdu, dPdv, u, v, s, t, du, dv, Cs, Os; not I) with
 * nu x nv micropolygons. */
void coil_patch_dice(const coil_patch *p, int nu, int nv, coil_grid *g);

/* Per-kind implementations (reyes/sphere.c, reyes/triangle.c, reyes/curve.c). */
void coil_sphere_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_sphere_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
void coil_sphere_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
void coil_triangle_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_triangle_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
void coil_triangle_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
/* A mesh piece's corners at (u0,v0), (u1,v0), (u0,v1), (u1,v1): the piece is
 * their bilinear blend, so its u- and v-lines are straight. */
void coil_triangle_corners(const coil_patch *p, coil_vec3 c[4]);
/* The piece's bound from its corners: bilinear, so they bound it exactly
 * (coil_triangle_bound is this of coil_triangle_corners). */
void coil_triangle_corners_bound(const coil_vec3 c[4], coil_vec3 *lo, coil_vec3 *hi);
void coil_curve_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_curve_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
/* The centre line alone at nv+1 points: the size estimate of a ribbon one
 * micropolygon across needs no more (its shape without tangents or sides). */
void coil_curve_centre_positions(const coil_patch *p, int nv, coil_vec3 *P);
void coil_curve_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
/* A hair ribbon (one micropolygon across) diced for shading its centre
 * line once a row (render/piece.c): P (the projection needs the edges) at
 * both vertices of row j, 2j and 2j + 1, as coil_patch_dice has them; N,
 * Ng, dPdu, dPdv, v, t, du, dv, Cs and Os once, at index j (0..nv), the
 * same floats as the row's vertices have; u = s = 0.5 there; not I. The
 * caller packs P and I after projecting. */
void coil_curve_dice_ribbon(const coil_patch *p, int nv, coil_grid *g);

void coil_quadric_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_quadric_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
void coil_quadric_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
void coil_quadric_adjust_rates(const coil_patch *p, int *nu, int *nv);
void coil_bezier_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_bezier_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
void coil_bezier_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
void coil_bezier_adjust_rates(const coil_patch *p, int *nu, int *nv);
void coil_points_bound(const coil_patch *p, coil_vec3 *lo, coil_vec3 *hi);
void coil_points_positions(const coil_patch *p, int nu, int nv, coil_vec3 *P);
void coil_points_dice(const coil_patch *p, int nu, int nv, coil_grid *g);
void coil_points_adjust_rates(const coil_patch *p, int *nu, int *nv);
/* Elements (top-level patches) of a primitive: 1 for a sphere or quadric,
 * triangles, curves with segments, Bezier patches, points. */
int64_t coil_primitive_elements(const coil_primitive *prim);

/* The camera-space box of the object-space box olo..ohi grown by pad on
 * every side (its eight corners through m). */
void coil_box_to_camera(const coil_mat4 *m, coil_vec3 olo, coil_vec3 ohi, float pad, coil_vec3 *lo, coil_vec3 *hi);

/* Bilinear blend of four corner colours with weights w (00 10 01 11). */
static inline coil_color coil_corner_color(const coil_color c[4], const float w[4])
{
    return rgb(w[0] * c[0].r + w[1] * c[1].r + w[2] * c[2].r + w[3] * c[3].r,
               w[0] * c[0].g + w[1] * c[1].g + w[2] * c[2].g + w[3] * c[3].g,
               w[0] * c[0].b + w[1] * c[1].b + w[2] * c[2].b + w[3] * c[3].b);
}

/* Grid resolution and split place, where a kind needs its own: curves are
 * one micropolygon across and at least one row per segment. */
void coil_patch_adjust_rates(const coil_patch *p, int *nu, int *nv);
float coil_patch_split_point(const coil_patch *p, int along_u);
void coil_curve_adjust_rates(const coil_patch *p, int *nu, int *nv);
void coil_sphere_adjust_rates(const coil_patch *p, int *nu, int *nv);
float coil_curve_split_point(const coil_patch *p);

/* Number of segments of one curve (RI spec: linear n-1, cubic (n-4)/vstep+1;
 * periodic n and n/vstep). */
int coil_curve_segment_count(const coil_curves *c, int curve);

#endif
