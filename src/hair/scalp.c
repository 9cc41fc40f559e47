#include "hair/scalp.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hair/head_sdf.h"
#include "util/mem.h"
#include "util/vecmath.h"

void coil_scalp_selection_defaults(coil_scalp_selection *sel)
{
    memset(sel, 0, sizeof *sel);
    sel->plane_normal = v3(0, 1, 0);
    sel->cone_direction = v3(0, 1, 0);
    sel->cone_angle = 90.0f;
    sel->part_source = COIL_SCALP_PART_NONE;
}

void coil_scalp_free(coil_scalp *s)
{
    free(s->P);
    free(s->N);
    free(s->area);
    free(s->face_N);
    free(s->centroid);
    free(s->part);
    free(s->mesh_tri);
    memset(s, 0, sizeof *s);
}

/* Marks in `wanted` (one flag per name in the table) the table entries named
 * in `names`; an unknown name is an error. */
static coil_status match_names(const char *what, char *const *table, int ntable, const char *const *names,
                               int nnames, unsigned char *wanted, char *err, size_t errlen)
{
    for (int i = 0; i < nnames; i++) {
        if (!names[i]) {
            snprintf(err, errlen, "scalp %s name %d is missing", what, i);
            return COIL_ERROR_INPUT;
        }
        int found = 0;
        for (int j = 0; j < ntable; j++)
            if (table && table[j] && strcmp(table[j], names[i]) == 0) {
                wanted[j] = 1;
                found = 1;
            }
        if (!found) {
            snprintf(err, errlen, "the head mesh has no %s named \"%s\"", what, names[i]);
            return COIL_ERROR_INPUT;
        }
    }
    return COIL_OK;
}

static int finite3(coil_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* Finite and non-zero: usable as a direction. */
static int vec_ok(coil_vec3 v) { return finite3(v) && v3_dot(v, v) > 0.0f; }

static coil_status check_selection(const coil_mesh_data *mesh, const coil_scalp_selection *sel, char *err,
                                   size_t errlen)
{
    if (!mesh || mesh->ntris <= 0 || mesh->nverts <= 0 || !mesh->P || !mesh->tris) {
        snprintf(err, errlen, "the head mesh has no triangles");
        return COIL_ERROR_INPUT;
    }
    for (int i = 0; i < 3 * mesh->ntris; i++)
        if (mesh->tris[i] < 0 || mesh->tris[i] >= mesh->nverts) {
            snprintf(err, errlen, "head triangle %d uses vertex %d of %d", i / 3, mesh->tris[i], mesh->nverts);
            return COIL_ERROR_INPUT;
        }
    if (sel->ngroups < 0 || sel->nmaterials < 0 || (sel->ngroups > 0 && !sel->groups) ||
        (sel->nmaterials > 0 && !sel->materials)) {
        snprintf(err, errlen, "bad scalp name list");
        return COIL_ERROR_INPUT;
    }
    if ((sel->ngroups > 0 || sel->part_source == COIL_SCALP_PART_GROUP) && !mesh->tri_group) {
        snprintf(err, errlen, "the head mesh has no groups");
        return COIL_ERROR_INPUT;
    }
    if ((sel->nmaterials > 0 || sel->part_source == COIL_SCALP_PART_MATERIAL) && !mesh->tri_material) {
        snprintf(err, errlen, "the head mesh has no materials");
        return COIL_ERROR_INPUT;
    }
    if (sel->use_plane && (!vec_ok(sel->plane_normal) || !finite3(sel->plane_point))) {
        snprintf(err, errlen, "the scalp plane needs a finite point and a non-zero normal");
        return COIL_ERROR_INPUT;
    }
    if (sel->use_cone) {
        if (!vec_ok(sel->cone_direction) || !finite3(sel->cone_centre)) {
            snprintf(err, errlen, "the scalp cone needs a non-zero direction and a finite centre");
            return COIL_ERROR_INPUT;
        }
        if (!(sel->cone_angle >= 0.0f && sel->cone_angle <= 180.0f)) {
            snprintf(err, errlen, "scalp cone angle %g is outside 0..180 degrees", (double)sel->cone_angle);
            return COIL_ERROR_INPUT;
        }
    }
    if (sel->mask) {
        if (!mesh->st) {
            snprintf(err, errlen, "a scalp mask needs a head mesh with texture coordinates");
            return COIL_ERROR_INPUT;
        }
        if (sel->mask_width <= 0 || sel->mask_height <= 0) {
            snprintf(err, errlen, "scalp mask size %dx%d is empty", sel->mask_width, sel->mask_height);
            return COIL_ERROR_INPUT;
        }
    }
    return COIL_OK;
}

static float mask_lookup(const coil_scalp_selection *sel, float s, float t)
{
    int x = (int)floorf(s * (float)sel->mask_width), y = (int)floorf(t * (float)sel->mask_height);
    if (!(s == s)) x = 0; /* NaN st reads the corner rather than out of bounds */
    if (!(t == t)) y = 0;
    x = x < 0 ? 0 : x >= sel->mask_width ? sel->mask_width - 1 : x;
    y = y < 0 ? 0 : y >= sel->mask_height ? sel->mask_height - 1 : y;
    return sel->mask[(size_t)y * (size_t)sel->mask_width + (size_t)x];
}

/* 1 if mesh triangle t passes every predicate. */
static int keeps(const coil_mesh_data *mesh, const coil_scalp_selection *sel, const unsigned char *groups,
                 const unsigned char *materials, int t, float cos_cone)
{
    const int *v = mesh->tris + 3 * t;
    coil_vec3 a = mesh->P[v[0]], b = mesh->P[v[1]], c = mesh->P[v[2]];
    coil_vec3 cr = v3_cross(v3_sub(b, a), v3_sub(c, a));
    if (!(v3_length(cr) > 0.0f)) return 0;
    if (sel->ngroups > 0) {
        int g = mesh->tri_group[t];
        if (g < 0 || g >= mesh->ngroups || !groups[g]) return 0;
    }
    if (sel->nmaterials > 0) {
        int m = mesh->tri_material[t];
        if (m < 0 || m >= mesh->nmaterials || !materials[m]) return 0;
    }
    coil_vec3 centroid = v3_scale(v3_add(a, v3_add(b, c)), 1.0f / 3.0f);
    if (sel->use_plane && !(v3_dot(v3_sub(centroid, sel->plane_point), sel->plane_normal) > 0.0f)) return 0;
    if (sel->use_cone) {
        coil_vec3 dir = sel->cone_mode == COIL_SCALP_CONE_FROM_CENTRE ? v3_sub(centroid, sel->cone_centre) : cr;
        if (!(v3_length(dir) > 0.0f)) return 0;
        if (!(v3_dot(v3_normalize(dir), v3_normalize(sel->cone_direction)) >= cos_cone)) return 0;
    }
    if (sel->mask) {
        float s = (mesh->st[2 * v[0]] + mesh->st[2 * v[1]] + mesh->st[2 * v[2]]) / 3.0f;
        float tt = (mesh->st[2 * v[0] + 1] + mesh->st[2 * v[1] + 1] + mesh->st[2 * v[2] + 1]) / 3.0f;
        if (!(mask_lookup(sel, s, tt) > 0.5f)) return 0;
    }
    return 1;
}

coil_status coil_scalp_select(const coil_mesh_data *mesh, const coil_scalp_selection *sel, size_t memory_limit,
                              coil_scalp *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    coil_status st = check_selection(mesh, sel, err, errlen);
    if (st != COIL_OK) return st;

    unsigned char *groups = coil_calloc(mesh->ngroups > 0 ? (size_t)mesh->ngroups : 1, 1);
    unsigned char *materials = coil_calloc(mesh->nmaterials > 0 ? (size_t)mesh->nmaterials : 1, 1);
    if (!groups || !materials) {
        free(groups);
        free(materials);
        snprintf(err, errlen, "out of memory selecting the scalp");
        return COIL_ERROR_NOMEM;
    }
    st = match_names("group", mesh->group_names, mesh->ngroups, sel->groups, sel->ngroups, groups, err, errlen);
    if (st == COIL_OK)
        st = match_names("material", mesh->material_names, mesh->nmaterials, sel->materials, sel->nmaterials,
                         materials, err, errlen);
    if (st != COIL_OK) {
        free(groups);
        free(materials);
        return st;
    }

    float cos_cone = sel->cone_angle >= 180.0f ? -2.0f : cosf(sel->cone_angle * COIL_PI / 180.0f);
    int n = 0;
    for (int t = 0; t < mesh->ntris; t++) n += keeps(mesh, sel, groups, materials, t, cos_cone);
    if (n == 0) {
        free(groups);
        free(materials);
        snprintf(err, errlen, "the scalp selection keeps none of the head's %d triangles", mesh->ntris);
        return COIL_ERROR_INPUT;
    }
    size_t per_tri = 8 * sizeof(coil_vec3) + sizeof(float) + 2 * sizeof(int), bytes;
    if (!coil_mul_size((size_t)n, per_tri, &bytes) || bytes > memory_limit) {
        free(groups);
        free(materials);
        snprintf(err, errlen, "a scalp of %d triangles is over the memory limit of %zu bytes", n, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    out->P = coil_alloc((size_t)n * 3, sizeof(coil_vec3));
    out->N = coil_alloc((size_t)n * 3, sizeof(coil_vec3));
    out->area = coil_alloc((size_t)n, sizeof(float));
    out->face_N = coil_alloc((size_t)n, sizeof(coil_vec3));
    out->centroid = coil_alloc((size_t)n, sizeof(coil_vec3));
    out->part = coil_alloc((size_t)n, sizeof(int));
    out->mesh_tri = coil_alloc((size_t)n, sizeof(int));
    if (!out->P || !out->N || !out->area || !out->face_N || !out->centroid || !out->part || !out->mesh_tri) {
        free(groups);
        free(materials);
        coil_scalp_free(out);
        snprintf(err, errlen, "out of memory for a scalp of %d triangles", n);
        return COIL_ERROR_NOMEM;
    }
    int k = 0;
    for (int t = 0; t < mesh->ntris; t++) {
        if (!keeps(mesh, sel, groups, materials, t, cos_cone)) continue;
        const int *v = mesh->tris + 3 * t;
        coil_vec3 a = mesh->P[v[0]], b = mesh->P[v[1]], c = mesh->P[v[2]];
        coil_vec3 cr = v3_cross(v3_sub(b, a), v3_sub(c, a));
        float len = v3_length(cr);
        coil_vec3 fn = v3_scale(cr, 1.0f / len);
        for (int j = 0; j < 3; j++) {
            out->P[3 * k + j] = mesh->P[v[j]];
            coil_vec3 vn = mesh->N ? mesh->N[v[j]] : fn;
            out->N[3 * k + j] = vec_ok(vn) ? v3_normalize(vn) : fn;
        }
        out->area[k] = 0.5f * len;
        out->face_N[k] = fn;
        out->centroid[k] = v3_scale(v3_add(a, v3_add(b, c)), 1.0f / 3.0f);
        out->part[k] = sel->part_source == COIL_SCALP_PART_GROUP      ? mesh->tri_group[t]
                       : sel->part_source == COIL_SCALP_PART_MATERIAL ? mesh->tri_material[t]
                                                                      : 0;
        out->mesh_tri[k] = t;
        out->total_area += out->area[k];
        k++;
    }
    out->ntris = n;
    free(groups);
    free(materials);
    return COIL_OK;
}

coil_status coil_scalp_split_parts(coil_scalp *scalp, coil_vec3 plane_point, coil_vec3 plane_normal, char *err,
                                   size_t errlen)
{
    if (!vec_ok(plane_normal)) {
        snprintf(err, errlen, "a parting plane needs a non-zero normal");
        return COIL_ERROR_INPUT;
    }
    for (int t = 0; t < scalp->ntris; t++) {
        if (scalp->part[t] > (1 << 29) || scalp->part[t] < -(1 << 29)) {
            snprintf(err, errlen, "too many partings (part id %d)", scalp->part[t]);
            return COIL_ERROR_INPUT;
        }
    }
    for (int t = 0; t < scalp->ntris; t++) {
        int side = v3_dot(v3_sub(scalp->centroid[t], plane_point), plane_normal) > 0.0f;
        scalp->part[t] = 2 * scalp->part[t] + side;
    }
    return COIL_OK;
}

coil_vec3 coil_scalp_point(const coil_scalp *scalp, int tri, coil_vec3 bary)
{
    const coil_vec3 *p = scalp->P + 3 * tri;
    return v3_add(v3_scale(p[0], bary.x), v3_add(v3_scale(p[1], bary.y), v3_scale(p[2], bary.z)));
}

coil_vec3 coil_scalp_normal(const coil_scalp *scalp, int tri, coil_vec3 bary)
{
    const coil_vec3 *n = scalp->N + 3 * tri;
    coil_vec3 s = v3_add(v3_scale(n[0], bary.x), v3_add(v3_scale(n[1], bary.y), v3_scale(n[2], bary.z)));
    float len = v3_length(s);
    return len > 1e-6f ? v3_scale(s, 1.0f / len) : scalp->face_N[tri];
}

int coil_scalp_closest(const coil_scalp *scalp, coil_vec3 p, coil_vec3 *bary)
{
    int best = -1;
    float best_d2 = FLT_MAX;
    for (int t = 0; t < scalp->ntris; t++) {
        coil_vec3 b;
        coil_vec3 q = coil_closest_point_triangle(p, scalp->P[3 * t], scalp->P[3 * t + 1], scalp->P[3 * t + 2], &b);
        coil_vec3 d = v3_sub(p, q);
        float d2 = v3_dot(d, d);
        if (d2 < best_d2) {
            best_d2 = d2;
            best = t;
            *bary = b;
        }
    }
    return best;
}
