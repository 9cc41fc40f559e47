#include "hair/head_sdf.h"
#include "hair/head_embree.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/mem.h"
#include "util/vecmath.h"

#define MAX_GRID_DIM 256
#define TRIS_PER_CELL 2.0

/* Ericson, Real-Time Collision Detection (2005), 5.1.5: the closest point
 * by Voronoi regions of the vertices, edges and face. */
coil_vec3 coil_closest_point_triangle(coil_vec3 p, coil_vec3 a, coil_vec3 b, coil_vec3 c, coil_vec3 *bary)
{
    coil_vec3 ab = v3_sub(b, a), ac = v3_sub(c, a), ap = v3_sub(p, a);
    float d1 = v3_dot(ab, ap), d2 = v3_dot(ac, ap);
    if (d1 <= 0.0f && d2 <= 0.0f) {
        *bary = v3(1, 0, 0);
        return a;
    }
    coil_vec3 bp = v3_sub(p, b);
    float d3 = v3_dot(ab, bp), d4 = v3_dot(ac, bp);
    if (d3 >= 0.0f && d4 <= d3) {
        *bary = v3(0, 1, 0);
        return b;
    }
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
        float v = d1 / (d1 - d3);
        *bary = v3(1 - v, v, 0);
        return v3_add(a, v3_scale(ab, v));
    }
    coil_vec3 cp = v3_sub(p, c);
    float d5 = v3_dot(ab, cp), d6 = v3_dot(ac, cp);
    if (d6 >= 0.0f && d5 <= d6) {
        *bary = v3(0, 0, 1);
        return c;
    }
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
        float w = d2 / (d2 - d6);
        *bary = v3(1 - w, 0, w);
        return v3_add(a, v3_scale(ac, w));
    }
    float va = d3 * d6 - d5 * d4;
    if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
        float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        *bary = v3(0, 1 - w, w);
        return v3_add(b, v3_scale(v3_sub(c, b), w));
    }
    float denom = 1.0f / (va + vb + vc);
    float v = vb * denom, w = vc * denom;
    *bary = v3(1 - v - w, v, w);
    return v3_add(a, v3_add(v3_scale(ab, v), v3_scale(ac, w)));
}

void coil_head_sdf_free(coil_head_sdf *sdf)
{
    coil_head_embree_free(sdf->embree);
    free(sdf->P);
    free(sdf->face_N);
    free(sdf->cell_start);
    free(sdf->cell_tris);
    free(sdf->cell_state);
    memset(sdf, 0, sizeof *sdf);
}

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

static int cell_coord(float x, float lo, float cell, int n)
{
    float f = (x - lo) / cell;
    if (!(f > 0.0f)) return 0; /* also NaN */
    if (f >= (float)n) return n - 1;
    return (int)f;
}

/* The cell range a triangle's bounding box covers. */
static void tri_cells(const coil_head_sdf *s, int t, int lo[3], int hi[3])
{
    const coil_vec3 *p = s->P + 3 * t;
    coil_vec3 mn = v3_min(p[0], v3_min(p[1], p[2])), mx = v3_max(p[0], v3_max(p[1], p[2]));
    lo[0] = cell_coord(mn.x, s->lo.x, s->cell.x, s->nx);
    lo[1] = cell_coord(mn.y, s->lo.y, s->cell.y, s->ny);
    lo[2] = cell_coord(mn.z, s->lo.z, s->cell.z, s->nz);
    hi[0] = cell_coord(mx.x, s->lo.x, s->cell.x, s->nx);
    hi[1] = cell_coord(mx.y, s->lo.y, s->cell.y, s->ny);
    hi[2] = cell_coord(mx.z, s->lo.z, s->cell.z, s->nz);
}

/* Marks cells with triangles SURFACE, then floods OUTSIDE from the grid's
 * border through the empty cells (6-connected); empty cells the flood
 * cannot reach are enclosed by the mesh: INSIDE. Returns 0 if out of memory. */
static int classify_cells(coil_head_sdf *s)
{
    size_t ncells = (size_t)s->nx * (size_t)s->ny * (size_t)s->nz;
    s->cell_state = coil_alloc(ncells, 1);
    int *queue = coil_alloc(ncells, sizeof(int));
    if (!s->cell_state || !queue) {
        free(queue);
        return 0;
    }
    size_t head = 0, tail = 0;
    for (size_t c = 0; c < ncells; c++) {
        int x = (int)(c % (size_t)s->nx), y = (int)(c / (size_t)s->nx % (size_t)s->ny), z = (int)(c / ((size_t)s->nx * (size_t)s->ny));
        int border = x == 0 || y == 0 || z == 0 || x == s->nx - 1 || y == s->ny - 1 || z == s->nz - 1;
        int surface = s->cell_start[c + 1] > s->cell_start[c];
        s->cell_state[c] = surface ? COIL_HEAD_CELL_SURFACE : COIL_HEAD_CELL_INSIDE;
        if (!surface && border) {
            s->cell_state[c] = COIL_HEAD_CELL_OUTSIDE;
            queue[tail++] = (int)c;
        }
    }
    const int step[3] = {1, s->nx, s->nx * s->ny};
    const int dim[3] = {s->nx, s->ny, s->nz};
    while (head < tail) {
        int c = queue[head++];
        int coord[3] = {c % s->nx, c / s->nx % s->ny, c / (s->nx * s->ny)};
        for (int a = 0; a < 3; a++)
            for (int d = -1; d <= 1; d += 2) {
                if (coord[a] + d < 0 || coord[a] + d >= dim[a]) continue;
                int n = c + d * step[a];
                if (s->cell_state[n] != COIL_HEAD_CELL_INSIDE) continue;
                s->cell_state[n] = COIL_HEAD_CELL_OUTSIDE;
                queue[tail++] = n;
            }
    }
    free(queue);
    return 1;
}

coil_status coil_head_sdf_build(const coil_mesh_data *mesh, size_t memory_limit, coil_head_sdf *out,
                                char *err, size_t errlen)
{
    coil_status st = coil_head_sdf_build_grid(mesh, memory_limit, out, err, errlen);
    if (st == COIL_OK) st = coil_head_embree_build(mesh, memory_limit, &out->embree, err, errlen);
    if (st != COIL_OK) coil_head_sdf_free(out);
    return st;
}

coil_status coil_head_sdf_build_grid(const coil_mesh_data *mesh, size_t memory_limit, coil_head_sdf *out,
                                     char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!mesh || mesh->ntris <= 0 || mesh->nverts <= 0 || !mesh->P || !mesh->tris) {
        snprintf(err, errlen, "the head mesh has no triangles");
        return COIL_ERROR_INPUT;
    }
    for (int i = 0; i < 3 * mesh->ntris; i++)
        if (mesh->tris[i] < 0 || mesh->tris[i] >= mesh->nverts) {
            snprintf(err, errlen, "head triangle %d uses vertex %d of %d", i / 3, mesh->tris[i], mesh->nverts);
            return COIL_ERROR_INPUT;
        }
    size_t per_tri = 4 * sizeof(coil_vec3) + 2 * sizeof(int);
    size_t bytes;
    if (!coil_mul_size((size_t)mesh->ntris, per_tri, &bytes) || bytes > memory_limit) {
        snprintf(err, errlen, "the collision grid for %d triangles is over the memory limit of %zu bytes",
                 mesh->ntris, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    out->P = coil_alloc((size_t)mesh->ntris * 3, sizeof(coil_vec3));
    out->face_N = coil_alloc((size_t)mesh->ntris, sizeof(coil_vec3));
    if (!out->P || !out->face_N) goto nomem;

    coil_vec3 lo = v3(FLT_MAX, FLT_MAX, FLT_MAX), hi = v3(-FLT_MAX, -FLT_MAX, -FLT_MAX);
    int n = 0;
    for (int t = 0; t < mesh->ntris; t++) {
        coil_vec3 a = mesh->P[mesh->tris[3 * t]], b = mesh->P[mesh->tris[3 * t + 1]],
                  c = mesh->P[mesh->tris[3 * t + 2]];
        coil_vec3 cr = v3_cross(v3_sub(b, a), v3_sub(c, a));
        float len = v3_length(cr);
        if (!(len > 0.0f) || !isfinite(len)) continue;
        out->P[3 * n] = a;
        out->P[3 * n + 1] = b;
        out->P[3 * n + 2] = c;
        out->face_N[n] = v3_scale(cr, 1.0f / len);
        lo = v3_min(lo, v3_min(a, v3_min(b, c)));
        hi = v3_max(hi, v3_max(a, v3_max(b, c)));
        n++;
    }
    if (n == 0) {
        coil_head_sdf_free(out);
        snprintf(err, errlen, "the head mesh has only degenerate triangles");
        return COIL_ERROR_INPUT;
    }
    out->ntris = n;

    /* Cubic cells, about TRIS_PER_CELL triangles each; flat extents get a
     * minimum thickness so the volume never vanishes. */
    coil_vec3 ext = v3_sub(hi, lo);
    float emax = fmaxf(ext.x, fmaxf(ext.y, ext.z));
    float pad = 1e-4f * emax + 1e-6f;
    lo = v3_sub(lo, v3(pad, pad, pad));
    ext = v3_add(ext, v3(2 * pad, 2 * pad, 2 * pad));
    double cells_wanted = fmax(1.0, (double)n / TRIS_PER_CELL);
    double h = cbrt((double)ext.x * ext.y * ext.z / cells_wanted);
    out->nx = clampi((int)ceil(ext.x / h), 1, MAX_GRID_DIM);
    out->ny = clampi((int)ceil(ext.y / h), 1, MAX_GRID_DIM);
    out->nz = clampi((int)ceil(ext.z / h), 1, MAX_GRID_DIM);
    out->lo = lo;
    out->cell = v3(ext.x / (float)out->nx, ext.y / (float)out->ny, ext.z / (float)out->nz);
    size_t ncells = (size_t)out->nx * (size_t)out->ny * (size_t)out->nz;

    if ((ncells + 1) * sizeof(int) > memory_limit - bytes) {
        coil_head_sdf_free(out);
        snprintf(err, errlen, "the collision grid is over the memory limit of %zu bytes", memory_limit);
        return COIL_ERROR_LIMIT;
    }
    out->cell_start = coil_calloc(ncells + 1, sizeof(int));
    if (!out->cell_start) goto nomem;
    size_t entries = 0;
    for (int t = 0; t < n; t++) {
        int a[3], b[3];
        tri_cells(out, t, a, b);
        for (int z = a[2]; z <= b[2]; z++)
            for (int y = a[1]; y <= b[1]; y++)
                for (int x = a[0]; x <= b[0]; x++) out->cell_start[((size_t)z * out->ny + y) * out->nx + x + 1]++;
        entries += (size_t)(b[0] - a[0] + 1) * (size_t)(b[1] - a[1] + 1) * (size_t)(b[2] - a[2] + 1);
    }
    size_t grid_bytes = (ncells + 1 + entries) * sizeof(int) + ncells * (1 + sizeof(int));
    if (entries > (size_t)INT_MAX || grid_bytes > memory_limit - bytes) {
        coil_head_sdf_free(out);
        snprintf(err, errlen, "the collision grid needs %zu cell entries, over the memory limit", entries);
        return COIL_ERROR_LIMIT;
    }
    for (size_t i = 0; i < ncells; i++) out->cell_start[i + 1] += out->cell_start[i];
    out->cell_tris = coil_alloc(entries ? entries : 1, sizeof(int));
    int *fill = coil_alloc(ncells, sizeof(int));
    if (!out->cell_tris || !fill) {
        free(fill);
        goto nomem;
    }
    memcpy(fill, out->cell_start, ncells * sizeof(int));
    for (int t = 0; t < n; t++) {
        int a[3], b[3];
        tri_cells(out, t, a, b);
        for (int z = a[2]; z <= b[2]; z++)
            for (int y = a[1]; y <= b[1]; y++)
                for (int x = a[0]; x <= b[0]; x++) out->cell_tris[fill[((size_t)z * out->ny + y) * out->nx + x]++] = t;
    }
    free(fill);
    if (!classify_cells(out)) goto nomem;
    return COIL_OK;

nomem:
    coil_head_sdf_free(out);
    snprintf(err, errlen, "out of memory for the collision grid");
    return COIL_ERROR_NOMEM;
}

typedef struct nearest {
    float d2;
    float align;   /* |cos| between p - closest and the face normal, for ties */
    coil_vec3 closest;
    int tri;
} nearest;

static void visit_cell(const coil_head_sdf *s, coil_vec3 p, int x, int y, int z, nearest *best)
{
    size_t cell = ((size_t)z * s->ny + y) * s->nx + x;
    for (int k = s->cell_start[cell]; k < s->cell_start[cell + 1]; k++) {
        int t = s->cell_tris[k];
        coil_vec3 bary;
        coil_vec3 q = coil_closest_point_triangle(p, s->P[3 * t], s->P[3 * t + 1], s->P[3 * t + 2], &bary);
        coil_vec3 d = v3_sub(p, q);
        float d2 = v3_dot(d, d);
        float tie = 1e-6f * best->d2 + 1e-12f;
        if (d2 > best->d2 + tie) continue;
        float len = sqrtf(d2);
        float align = len > 0.0f ? fabsf(v3_dot(d, s->face_N[t])) / len : 1.0f;
        if (d2 < best->d2 - tie || align > best->align) {
            best->d2 = d2;
            best->align = align;
            best->closest = q;
            best->tri = t;
        }
    }
}

coil_head_hit coil_head_sdf_query(const coil_head_sdf *s, coil_vec3 p)
{
    if (s->embree) return coil_head_embree_query(s->embree, p);
    nearest best = {FLT_MAX, 0.0f, p, -1};
    int finite = isfinite(p.x) && isfinite(p.y) && isfinite(p.z);
    int c[3] = {cell_coord(p.x, s->lo.x, s->cell.x, s->nx), cell_coord(p.y, s->lo.y, s->cell.y, s->ny),
                cell_coord(p.z, s->lo.z, s->cell.z, s->nz)};
    int dims[3] = {s->nx, s->ny, s->nz};
    int max_ring = s->nx > s->ny ? s->nx : s->ny;
    if (s->nz > max_ring) max_ring = s->nz;
    float hmin = fminf(s->cell.x, fminf(s->cell.y, s->cell.z));
    /* Rings of cells at Chebyshev distance r from p's (clamped) cell. The
     * clamp to the grid box is non-expansive, so every cell of ring r+1 is
     * at least r * hmin from p: stop once that exceeds the best distance. */
    for (int r = 0; finite && r <= max_ring; r++) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; a++) {
            lo[a] = c[a] - r < 0 ? 0 : c[a] - r;
            hi[a] = c[a] + r >= dims[a] ? dims[a] - 1 : c[a] + r;
        }
        for (int z = lo[2]; z <= hi[2]; z++)
            for (int y = lo[1]; y <= hi[1]; y++) {
                int on_shell = abs(z - c[2]) == r || abs(y - c[1]) == r;
                if (on_shell) {
                    for (int x = lo[0]; x <= hi[0]; x++) visit_cell(s, p, x, y, z, &best);
                } else {
                    if (c[0] - r >= 0) visit_cell(s, p, c[0] - r, y, z, &best);
                    if (r > 0 && c[0] + r < dims[0]) visit_cell(s, p, c[0] + r, y, z, &best);
                }
            }
        if (best.tri >= 0 && (float)r * hmin >= sqrtf(best.d2)) break;
    }
    coil_head_hit hit;
    if (best.tri < 0) { /* only for a non-finite p: report it as far outside */
        hit.tri = -1;
        hit.closest = p;
        hit.normal = v3(0, 0, 0);
        hit.distance = FLT_MAX;
        return hit;
    }
    hit.tri = best.tri;
    hit.closest = best.closest;
    hit.normal = s->face_N[best.tri];
    float d = sqrtf(best.d2);
    hit.distance = v3_dot(v3_sub(p, best.closest), hit.normal) < 0.0f ? -d : d;
    return hit;
}

/* Distance from p to the grid box (0 inside it). */
static float box_distance(const coil_head_sdf *s, coil_vec3 p)
{
    coil_vec3 hi = v3_add(s->lo, v3(s->cell.x * (float)s->nx, s->cell.y * (float)s->ny, s->cell.z * (float)s->nz));
    coil_vec3 q = v3_min(v3_max(p, s->lo), hi);
    return v3_length(v3_sub(p, q));
}

int coil_head_sdf_within(const coil_head_sdf *s, coil_vec3 p, float radius, coil_head_hit *hit)
{
    if (s->embree) return coil_head_embree_within(s->embree, p, radius, hit);
    if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.z)) return 0;
    float outside_box = box_distance(s, p);
    if (outside_box >= radius) return 0; /* the box holds the whole mesh */
    int c[3] = {cell_coord(p.x, s->lo.x, s->cell.x, s->nx), cell_coord(p.y, s->lo.y, s->cell.y, s->ny),
                cell_coord(p.z, s->lo.z, s->cell.z, s->nz)};
    unsigned char state = outside_box > 0.0f ? COIL_HEAD_CELL_OUTSIDE
                                             : s->cell_state[((size_t)c[2] * s->ny + c[1]) * s->nx + c[0]];
    if (state == COIL_HEAD_CELL_SURFACE) {
        /* The nearest triangle is a cell or two away: the full query is cheap. */
        *hit = coil_head_sdf_query(s, p);
        return hit->distance < radius;
    }
    /* Every triangle beyond ring R is at least R * hmin >= radius away. */
    float hmin = fminf(s->cell.x, fminf(s->cell.y, s->cell.z));
    int dims[3] = {s->nx, s->ny, s->nz};
    double rings = ceil((double)radius / hmin);
    int max_ring = s->nx > s->ny ? s->nx : s->ny;
    if (s->nz > max_ring) max_ring = s->nz;
    int last = rings < (double)max_ring ? (int)rings : max_ring;
    nearest best = {FLT_MAX, 0.0f, p, -1};
    for (int r = 0; r <= last; r++) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; a++) {
            lo[a] = c[a] - r < 0 ? 0 : c[a] - r;
            hi[a] = c[a] + r >= dims[a] ? dims[a] - 1 : c[a] + r;
        }
        for (int z = lo[2]; z <= hi[2]; z++)
            for (int y = lo[1]; y <= hi[1]; y++) {
                if (abs(z - c[2]) == r || abs(y - c[1]) == r) {
                    for (int x = lo[0]; x <= hi[0]; x++) visit_cell(s, p, x, y, z, &best);
                } else {
                    if (c[0] - r >= 0) visit_cell(s, p, c[0] - r, y, z, &best);
                    if (r > 0 && c[0] + r < dims[0]) visit_cell(s, p, c[0] + r, y, z, &best);
                }
            }
    }
    if (best.tri >= 0 && best.d2 < radius * radius) {
        hit->tri = best.tri;
        hit->closest = best.closest;
        hit->normal = s->face_N[best.tri];
        float d = sqrtf(best.d2);
        hit->distance = v3_dot(v3_sub(p, best.closest), hit->normal) < 0.0f ? -d : d;
        return 1;
    }
    if (state == COIL_HEAD_CELL_OUTSIDE) return 0;
    *hit = coil_head_sdf_query(s, p); /* deep inside: find the way out */
    return 1;
}
