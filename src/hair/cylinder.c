/* Generalized cylinders as triangle meshes (cylinder.h). */
#include "hair/cylinder.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hair/cornrow.h"
#include "hair/frames.h"
#include "hair/polyline.h"
#include "util/mem.h"
#include "util/vecmath.h"

size_t coil_hair_mesh_bytes(size_t verts, size_t tris)
{
    const size_t per_vert = 2 * sizeof(coil_vec3) + 2 * sizeof(float) + sizeof(coil_color);
    const size_t per_tri = 3 * sizeof(int);
    if (verts > SIZE_MAX / per_vert || tris > SIZE_MAX / per_tri) return SIZE_MAX;
    if (verts * per_vert > SIZE_MAX - tris * per_tri) return SIZE_MAX;
    return verts * per_vert + tris * per_tri;
}

/* An array of the mesh grown from `had` to `count` elements: in huge
 * pages once it is big enough (util/mem.h), since hair-building threads
 * write the arrays and a thread's memory from malloc faulted in 4 KiB at
 * a time (the twists' load: about 1,950 faults). */
static int grow(void **ptr, size_t *pages, size_t had, size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return 0;
    void *q = coil_block_grow(*ptr, pages, had * size, bytes);
    if (!q) return 0;
    *ptr = q;
    return 1;
}

coil_status coil_hair_mesh_reserve(coil_hair_mesh *m, size_t verts, size_t tris, size_t memory_limit, char *err,
                                   size_t errlen)
{
    size_t nv = (size_t)m->nverts + verts, nt = (size_t)m->ntris + tris;
    if (nv > INT_MAX || nt > INT_MAX || nt > (size_t)INT_MAX / 3) {
        snprintf(err, errlen, "%zu vertices and %zu triangles are over coil's limit of %d", nv, nt, INT_MAX / 3);
        return COIL_ERROR_LIMIT;
    }
    size_t bytes = coil_hair_mesh_bytes(nv, nt);
    if (bytes > memory_limit) {
        snprintf(err, errlen, "a mesh of %zu vertices and %zu triangles needs %zu bytes, over the memory limit of %zu",
                 nv, nt, bytes, memory_limit);
        return COIL_ERROR_LIMIT;
    }
    if (nv <= (size_t)m->cap_verts && nt <= (size_t)m->cap_tris) return COIL_OK;
    size_t cv = nv > (size_t)m->cap_verts ? nv : (size_t)m->cap_verts;
    size_t ct = nt > (size_t)m->cap_tris ? nt : (size_t)m->cap_tris;
    if (cv == 0) cv = 1;
    if (ct == 0) ct = 1;
    /* Each array grows on its own; the mesh stays valid (with the old
     * capacity) if a later one fails. */
    size_t hv = (size_t)m->cap_verts, ht = (size_t)m->cap_tris;
    if (!grow((void **)&m->P, &m->pages[0], hv, cv, sizeof *m->P) ||
        !grow((void **)&m->N, &m->pages[1], hv, cv, sizeof *m->N) ||
        !grow((void **)&m->st, &m->pages[2], hv, cv, 2 * sizeof *m->st) ||
        !grow((void **)&m->Cs, &m->pages[3], hv, cv, sizeof *m->Cs) ||
        !grow((void **)&m->tris, &m->pages[4], ht, ct, 3 * sizeof *m->tris)) {
        snprintf(err, errlen, "out of memory for a mesh of %zu vertices", nv);
        return COIL_ERROR_NOMEM;
    }
    m->cap_verts = (int)cv;
    m->cap_tris = (int)ct;
    return COIL_OK;
}

void coil_hair_mesh_free(coil_hair_mesh *m)
{
    coil_block_free(m->P, m->pages[0]);
    coil_block_free(m->N, m->pages[1]);
    coil_block_free(m->st, m->pages[2]);
    coil_block_free(m->Cs, m->pages[3]);
    coil_block_free(m->tris, m->pages[4]);
    memset(m, 0, sizeof *m);
}

void coil_gc_params_defaults(coil_gc_params *p)
{
    p->sides = 8;
    p->segments = 4;
    p->radius = 0.01f;
    p->taper = 0.0f;
    p->taper_start = 0.0f;
}

coil_status coil_gc_params_check(const coil_gc_params *p, char *err, size_t errlen)
{
    if (p->sides < 2 || p->sides > COIL_GC_MAX_SIDES) {
        snprintf(err, errlen, "sides must be from 2 to %d, got %d", COIL_GC_MAX_SIDES, p->sides);
        return COIL_ERROR_INPUT;
    }
    if (p->segments < 1 || p->segments > COIL_GC_MAX_SEGMENTS) {
        snprintf(err, errlen, "segments must be from 1 to %d, got %d", COIL_GC_MAX_SEGMENTS, p->segments);
        return COIL_ERROR_INPUT;
    }
    if (!(p->radius > 0.0f) || !isfinite(p->radius)) {
        snprintf(err, errlen, "the radius must be > 0, got %g", (double)p->radius);
        return COIL_ERROR_INPUT;
    }
    if (!(p->taper >= 0.0f && p->taper <= 1.0f) || !(p->taper_start >= 0.0f && p->taper_start < 1.0f)) {
        snprintf(err, errlen, "taper must be in 0..1 and taperstart in 0..1 (below 1), got %g and %g",
                 (double)p->taper, (double)p->taper_start);
        return COIL_ERROR_INPUT;
    }
    return COIL_OK;
}

void coil_gc_counts(const coil_gc_params *p, int npoints, size_t *verts, size_t *tris)
{
    size_t segs = (size_t)(npoints - 1) * (size_t)p->segments;
    *verts = (segs + 1) * (size_t)(p->sides + 1);
    *tris = segs * (size_t)p->sides * 2;
}

size_t coil_gc_scratch_bytes(const coil_gc_params *p, int npoints)
{
    size_t rings = (size_t)(npoints - 1) * (size_t)p->segments + 1;
    return (size_t)npoints * sizeof(coil_vec3) + rings * (sizeof(coil_vec3) + sizeof(coil_frame) + 2 * sizeof(float));
}

static float taper_ramp(const coil_gc_params *p, float a)
{
    if (a <= p->taper_start) return 0.0f;
    float x = (a - p->taper_start) / (1.0f - p->taper_start);
    return x < 1.0f ? x : 1.0f;
}

void coil_gc_append(coil_hair_mesh *m, const coil_vec3 *p, int n, const coil_gc_params *gp, float scale,
                    coil_color colour, const coil_head_sdf *head, float clearance, void *scratch)
{
    const int sides = gp->sides, segs = (n - 1) * gp->segments, rings = segs + 1;
    coil_vec3 *r = scratch;
    coil_vec3 *c = r + n;
    coil_frame *f = (coil_frame *)(c + rings);
    float *len = (float *)(f + rings), *rad = len + rings;

    /* Centre line on the Hermite curve through p (HPPolyline's spans). */
    coil_polyline_tangents(p, n, r);
    for (int s = 0, k = 0; s < n - 1; s++)
        for (int j = 0; j < gp->segments; j++, k++)
            c[k] = coil_hermite_point(p[s], p[s + 1], r[s], r[s + 1], (float)j / (float)gp->segments);
    c[segs] = p[n - 1];
    len[0] = 0.0f;
    for (int i = 1; i < rings; i++) len[i] = len[i - 1] + v3_length(v3_sub(c[i], c[i - 1]));
    float total = len[segs] > 0.0f ? len[segs] : 1.0f;
    for (int i = 0; i < rings; i++) {
        len[i] /= total;
        rad[i] = gp->radius * scale * (1.0f - gp->taper * taper_ramp(gp, len[i]));
    }
    if (head)
        for (int i = 0; i < rings; i++) c[i] = coil_head_keep_clear(head, c[i], rad[i] + clearance);
    coil_rmf_frames(c, rings, f);

    int base = m->nverts;
    for (int i = 0; i < rings; i++) {
        /* The slope dr/ds tilts the normal towards the tip where the tube narrows. */
        int a = i > 0 ? i - 1 : 0, b = i < segs ? i + 1 : segs;
        float ds = (len[b] - len[a]) * total;
        float slope = ds > 0.0f ? (rad[b] - rad[a]) / ds : 0.0f;
        for (int j = 0; j <= sides; j++) {
            float phi = 2.0f * COIL_PI * (float)(j % sides) / (float)sides;
            coil_vec3 radial = v3_add(v3_scale(f[i].N, cosf(phi)), v3_scale(f[i].B, sinf(phi)));
            int v = base + i * (sides + 1) + j;
            m->P[v] = v3_add(c[i], v3_scale(radial, rad[i]));
            m->N[v] = v3_normalize(v3_sub(radial, v3_scale(f[i].T, slope)));
            m->st[2 * v] = (float)j / (float)sides;
            m->st[2 * v + 1] = len[i];
            m->Cs[v] = colour;
        }
    }
    int t = m->ntris;
    for (int i = 0; i < segs; i++)
        for (int j = 0; j < sides; j++) {
            int v00 = base + i * (sides + 1) + j, v01 = v00 + 1, v10 = v00 + sides + 1, v11 = v10 + 1;
            int *q = m->tris + 3 * t;
            q[0] = v00, q[1] = v01, q[2] = v10;
            q[3] = v01, q[4] = v11, q[5] = v10;
            t += 2;
        }
    m->nverts = base + rings * (sides + 1);
    m->ntris = t;
}
