/* The Embree scene: building it from coil's primitives, intersection and
 * occlusion filters for semi-transparent surfaces, single rays, hit
 * evaluation and shadow transmittance. See raytrace.h. */
#include "raytrace/raytrace_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reyes/dice.h"
#include "reyes/patch.h"
#include "util/random.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* ---- the device and its errors ------------------------------------------ */

static const char *error_name(enum RTCError code)
{
    switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    }
    return "error";
}

/* Embree calls this from whichever thread met the error: the first one is
 * kept for coil_rt_scene_check. */
static void on_embree_error(void *user, enum RTCError code, const char *str)
{
    coil_rt_scene *rt = user;
    pthread_mutex_lock(&rt->error_lock);
    if (rt->error_code == RTC_ERROR_NONE) {
        rt->error_code = code;
        snprintf(rt->error, sizeof rt->error, "Embree: %s%s%s", error_name(code), str ? ": " : "", str ? str : "");
    }
    pthread_mutex_unlock(&rt->error_lock);
}

coil_status coil_rt_scene_check(coil_context *ctx, coil_rt_scene *rt)
{
    pthread_mutex_lock(&rt->error_lock);
    enum RTCError code = rt->error_code;
    char msg[sizeof rt->error];
    memcpy(msg, rt->error, sizeof msg);
    pthread_mutex_unlock(&rt->error_lock);
    if (code == RTC_ERROR_NONE) return COIL_OK;
    return coil_fail(ctx, code == RTC_ERROR_OUT_OF_MEMORY ? COIL_ERROR_NOMEM : COIL_ERROR_RENDER, "%s", msg);
}

void coil_rt_scene_free(coil_rt_scene *rt)
{
    if (!rt) return;
    if (rt->scene) rt->rtc.rtcReleaseScene(rt->scene);
    if (rt->device) rt->rtc.rtcReleaseDevice(rt->device);
    coil_embree_close(&rt->rtc);
    for (int i = 0; i < rt->ngeoms; i++) free(rt->geoms[i].segments);
    free(rt->geoms);
    pthread_mutex_destroy(&rt->error_lock);
    free(rt);
}

/* ---- opacity and orientation at a hit --------------------------------- */

static int is_opaque(coil_color o) { return o.r >= 1.0f && o.g >= 1.0f && o.b >= 1.0f; }

/* The varying index of a curve's segment ends (RI spec: one value per
 * segment end; periodic curves wrap). */
static void curve_varying(const coil_curves *c, int curve, int k, int *i0, int *i1)
{
    int segs = coil_curve_segment_count(c, curve);
    int nvar = c->periodic ? segs : segs + 1;
    *i0 = c->first_varying[curve] + k;
    *i1 = c->first_varying[curve] + (k + 1) % nvar;
}

/* Kinds traced as their patches tessellated, element by element, into
 * nu x nv quads of two triangles each (quad (i, j) of element e is
 * triangles 2 (e nu nv + j nu + i) and the next). */
static int tessellated(const coil_primitive *p)
{
    return p->kind == COIL_PRIM_SPHERE || p->kind == COIL_PRIM_QUADRIC || p->kind == COIL_PRIM_PATCHES ||
           p->kind == COIL_PRIM_POINTS;
}

/* The patch (element, parameters) an Embree hit on a tessellated kind is
 * at. Points face the camera, as their tessellation does. */
static void tessellated_patch(const coil_rt_scene *rt, const coil_rt_geom *g, unsigned primID, float bu, float bv,
                              coil_patch *p)
{
    memset(p, 0, sizeof *p);
    p->prim = g->prim;
    unsigned per = 2u * (unsigned)g->nu * (unsigned)g->nv;
    p->element = (int)(primID / per);
    unsigned local = primID % per, q = local / 2, row = (unsigned)g->nu;
    float i = (float)(q % row), j = (float)(q / row), bw = 1.0f - bu - bv;
    float ui, vj;
    if (local % 2 == 0) { /* a=(i,j) b=(i+1,j) c=(i,j+1) */
        ui = i + bu;
        vj = j + bv;
    } else { /* b=(i+1,j) d=(i+1,j+1) c=(i,j+1) */
        ui = i + bw + bu;
        vj = j + bu + bv;
    }
    p->u0 = p->u1 = ui / (float)g->nu;
    p->v0 = p->v1 = vj / (float)g->nv;
    int ortho = rt && rt->has_camera && !rt->camera.perspective;
    p->eye = ortho ? v3(0.0f, 0.0f, 1.0f) : v3(0.0f, 0.0f, 0.0f);
    p->eye_is_direction = ortho;
}

/* One point of a tessellated kind's true surface, diced 1 x 1 into a grid
 * of the stack (for the filters, which cannot allocate). */
typedef struct point_eval {
    coil_vec3 P[4], N[4], Ng[4], dPdu[4], dPdv[4];
    float u[4], v[4], s[4], t[4], du[4], dv[4];
    coil_color Cs[4], Os[4];
} point_eval;

static void eval_point(const coil_patch *p, point_eval *e)
{
    coil_grid g = {.P = e->P, .N = e->N, .Ng = e->Ng, .dPdu = e->dPdu, .dPdv = e->dPdv, .u = e->u, .v = e->v,
                   .s = e->s, .t = e->t, .du = e->du, .dv = e->dv, .Cs = e->Cs, .Os = e->Os, .capacity = 4};
    coil_patch_dice(p, 1, 1, &g);
}

/* Whether a primitive carries its own Os (a primitive variable), so that
 * its opacity differs from the attribute's from point to point. */
static int varying_os(const coil_primitive *p)
{
    if (p->kind == COIL_PRIM_MESH) return p->u.mesh->Os != NULL;
    if (p->kind == COIL_PRIM_CURVES) return p->u.curves->Os != NULL;
    if (p->kind == COIL_PRIM_QUADRIC) return p->u.quadric->has_os;
    if (p->kind == COIL_PRIM_PATCHES) return p->u.patches->Os != NULL || p->u.patches->os_at >= 0;
    if (p->kind == COIL_PRIM_POINTS) return p->u.points->Os != NULL;
    return 0;
}

coil_color coil_rt_hit_opacity(const coil_rt_geom *g, unsigned primID, float u, float v)
{
    const coil_primitive *p = g->prim;
    coil_color o = p->attr->opacity;
    /* without its own Os a tessellated kind dices to the attribute's: no dice in the filter */
    if (p->kind != COIL_PRIM_SPHERE && tessellated(p) && varying_os(p)) {
        coil_patch patch;
        point_eval e;
        tessellated_patch(g->rt, g, primID, u, v, &patch);
        eval_point(&patch, &e);
        return e.Os[0];
    }
    if (p->kind == COIL_PRIM_MESH && p->u.mesh->Os) {
        const coil_mesh *m = p->u.mesh;
        const int *idx = &m->tris[3 * primID];
        float w0 = 1.0f - u - v;
        o = rgb_add(rgb_add(rgb_scale(m->Os[idx[0]], w0), rgb_scale(m->Os[idx[1]], u)), rgb_scale(m->Os[idx[2]], v));
    } else if (p->kind == COIL_PRIM_CURVES && p->u.curves->Os) {
        const coil_curves *c = p->u.curves;
        int i0, i1;
        curve_varying(c, g->segments[primID].curve, g->segments[primID].k, &i0, &i1);
        o = rgb_add(rgb_scale(c->Os[i0], 1.0f - u), rgb_scale(c->Os[i1], u));
    }
    return o;
}

/* Whether a one-sided surface faces away from the ray (REYES culls such
 * micropolygons, render.c): its geometric normal as dicing makes it. */
static int faces_away(const coil_rt_geom *g, unsigned primID, float bu, float bv, coil_vec3 org, coil_vec3 dir,
                      float t)
{
    const coil_primitive *p = g->prim;
    coil_vec3 ng;
    if (p->kind == COIL_PRIM_MESH) {
        const coil_mesh *m = p->u.mesh;
        const int *idx = &m->tris[3 * primID];
        coil_vec3 A = m->P[idx[0]], B = m->P[idx[1]], C = m->P[idx[2]];
        ng = v3_cross(v3_sub(B, A), v3_sub(C, A));
        if (m->N) {
            coil_vec3 nsum = v3_add(v3_add(m->N[idx[0]], m->N[idx[1]]), m->N[idx[2]]);
            if (v3_dot(ng, nsum) < 0.0f) ng = v3_neg(ng);
        }
    } else if (p->kind == COIL_PRIM_SPHERE) {
        const coil_sphere *s = p->u.sphere;
        coil_vec3 op = mat4_point(&s->from_camera, v3_add(org, v3_scale(dir, t)));
        if (s->radius < 0.0f) op = v3_neg(op);
        ng = mat4_normal(&s->from_camera, op);
    } else if (tessellated(p)) {
        coil_patch patch;
        point_eval e;
        tessellated_patch(g->rt, g, primID, bu, bv, &patch);
        eval_point(&patch, &e);
        ng = e.Ng[0];
    } else {
        return 0;
    }
    return v3_dot(ng, dir) > 0.0f;
}

/* ---- filters ---------------------------------------------------------- */

/* Embree's ray and hit as flat arrays (RTCRayN / RTCHitN layouts; the
 * header's accessors are C++ only). */
#define RAYN_ORG(r, N, i, c) (((float *)(r))[(c) * (N) + (i)])
#define RAYN_DIR(r, N, i, c) (((float *)(r))[(4 + (c)) * (N) + (i)])
#define RAYN_TFAR(r, N, i) (((float *)(r))[8 * (N) + (i)])
#define HITN_U(h, N, i) (((float *)(h))[3 * (N) + (i)])
#define HITN_V(h, N, i) (((float *)(h))[4 * (N) + (i)])
#define HITN_PRIM(h, N, i) (((unsigned *)(h))[5 * (N) + (i)])
#define HITN_GEOM(h, N, i) (((unsigned *)(h))[6 * (N) + (i)])

/* Two hits are one surface crossing when they are the same primitive, or
 * (curves) the same strand at nearly the same depth: round tubes are hit
 * going in and out, and neighbouring segments overlap at their joints. */
static int same_crossing(const coil_rt_scene *rt, const coil_rt_layer *a, unsigned geom, unsigned prim, float t)
{
    if (a->geom != geom) return 0;
    if (a->primID == prim) return 1;
    const coil_rt_geom *g = &rt->geoms[geom];
    if (!g->segments) return 0;
    return g->segments[a->primID].curve == g->segments[prim].curve && fabsf(a->t - t) <= g->joint_depth;
}

/* Primary rays: semi-transparent hits are recorded (nearest
 * COIL_RT_MAX_LAYERS kept) and rejected, so the ray goes on; opaque hits
 * are accepted and end the ray at the nearest. One-sided surfaces facing
 * away are rejected. */
static void intersect_filter(const struct RTCFilterFunctionNArguments *args)
{
    coil_rt_ray_context *rc = (coil_rt_ray_context *)args->context;
    const coil_rt_geom *g = args->geometryUserPtr;
    unsigned N = args->N;
    for (unsigned i = 0; i < N; i++) {
        if (args->valid[i] == 0) continue;
        unsigned prim = HITN_PRIM(args->hit, N, i), geom = HITN_GEOM(args->hit, N, i);
        float t = RAYN_TFAR(args->ray, N, i), u = HITN_U(args->hit, N, i), v = HITN_V(args->hit, N, i);
        if (g->one_sided) {
            coil_vec3 org = v3(RAYN_ORG(args->ray, N, i, 0), RAYN_ORG(args->ray, N, i, 1), RAYN_ORG(args->ray, N, i, 2));
            coil_vec3 dir = v3(RAYN_DIR(args->ray, N, i, 0), RAYN_DIR(args->ray, N, i, 1), RAYN_DIR(args->ray, N, i, 2));
            if (faces_away(g, prim, u, v, org, dir, t)) {
                args->valid[i] = 0;
                continue;
            }
        }
        if (!g->transparent || (!g->shader_opacity && is_opaque(coil_rt_hit_opacity(g, prim, u, v)))) continue;
        args->valid[i] = 0;
        /* one crossing once, at its nearer hit */
        int k;
        for (k = 0; k < rc->n; k++)
            if (same_crossing(rc->rt, &rc->layers[k], geom, prim, t)) break;
        if (k < rc->n) {
            if (t < rc->layers[k].t) rc->layers[k] = (coil_rt_layer){t, u, v, geom, prim};
            continue;
        }
        if (rc->n < COIL_RT_MAX_LAYERS) {
            rc->layers[rc->n++] = (coil_rt_layer){t, u, v, geom, prim};
            continue;
        }
        int far = 0;
        for (k = 1; k < rc->n; k++)
            if (rc->layers[k].t > rc->layers[far].t) far = k;
        if (t < rc->layers[far].t) rc->layers[far] = (coil_rt_layer){t, u, v, geom, prim};
    }
}

/* Shadow rays: every semi-transparent crossing multiplies the
 * transmittance by 1 - Os and lets the ray go on; an opaque surface, or
 * transmittance that has run out, ends it. */
static void occlusion_filter(const struct RTCFilterFunctionNArguments *args)
{
    coil_rt_shadow_context *sc = (coil_rt_shadow_context *)args->context;
    const coil_rt_geom *g = args->geometryUserPtr;
    unsigned N = args->N;
    for (unsigned i = 0; i < N; i++) {
        if (args->valid[i] == 0) continue;
        unsigned prim = HITN_PRIM(args->hit, N, i), geom = HITN_GEOM(args->hit, N, i);
        float t = RAYN_TFAR(args->ray, N, i), u = HITN_U(args->hit, N, i), v = HITN_V(args->hit, N, i);
        int shaded = g->shader_opacity && sc->op;
        coil_color o = shaded ? rgb(0, 0, 0) : coil_rt_hit_opacity(g, prim, u, v);
        if (!shaded && is_opaque(o)) continue;
        int k;
        for (k = 0; k < sc->nseen; k++)
            if (same_crossing(sc->rt, &sc->seen[k], geom, prim, t)) break;
        if (k < sc->nseen) {
            args->valid[i] = 0;
            continue;
        }
        if (sc->nseen < COIL_RT_SHADOW_SEEN) sc->seen[sc->nseen++] = (coil_rt_layer){t, 0.0f, 0.0f, geom, prim};
        if (shaded) {
            /* the shader's opacity, a batch at a time (rt_opacity.c) */
            coil_vec3 org = v3(RAYN_ORG(args->ray, N, i, 0), RAYN_ORG(args->ray, N, i, 1), RAYN_ORG(args->ray, N, i, 2));
            coil_vec3 dir = v3(RAYN_DIR(args->ray, N, i, 0), RAYN_DIR(args->ray, N, i, 1), RAYN_DIR(args->ray, N, i, 2));
            coil_rt_opacity_push(sc->op, sc->rt, geom, prim, t, u, v, org, dir, sc->target);
        } else {
            sc->trans = rgb_mul(sc->trans, rgb(1.0f - coil_minf(1.0f, coil_maxf(0.0f, o.r)),
                                               1.0f - coil_minf(1.0f, coil_maxf(0.0f, o.g)),
                                               1.0f - coil_minf(1.0f, coil_maxf(0.0f, o.b))));
        }
        if (coil_maxf(sc->trans.r, coil_maxf(sc->trans.g, sc->trans.b)) > 1e-4f) args->valid[i] = 0;
        else sc->trans = rgb(0, 0, 0);
    }
}

/* ---- building --------------------------------------------------------- */

/* Geometry buffers add up over the scene, and Embree's BVH takes about
 * twice as much again: all of it is checked against the memory limit
 * before each primitive is built. */
static coil_status budget(coil_context *ctx, coil_rt_scene *rt, double bytes)
{
    rt->bytes += 3.0 * bytes;
    return coil_check_memory(ctx, rt->bytes, "the ray-tracing scene");
}

/* Tessellation of a sphere: quads of 4 sqrt(ShadingRate) pixels a side at
 * its size on screen, within [48, 1024] x [24, 512] (shadows and off-screen
 * spheres need a fair silhouette too). Shading uses the true sphere, so the
 * facets only move the silhouette, by r (1 - cos(pi / n)): a fiftieth of a
 * pixel for a sphere 200 pixels across. */
static void sphere_rates(const coil_primitive *p, const coil_camera *cam, int *nu, int *nv)
{
    coil_patch patch = {0};
    patch.prim = p;
    patch.u1 = patch.v1 = 1.0f;
    coil_vec3 lo, hi;
    coil_patch_bound(&patch, &lo, &hi);
    float r[4];
    int straddles = 0;
    float d = 256.0f;
    if (cam && coil_raster_bound(cam, lo, hi, r, &straddles) && !straddles && r[0] <= r[2] && r[1] <= r[3])
        d = coil_maxf(r[2] - r[0], r[3] - r[1]);
    float step = 4.0f * sqrtf(coil_maxf(p->attr->shading_rate, 0.01f));
    float lu = COIL_PI * d * fabsf(p->u.sphere->thetamax) / 360.0f, lv = 0.5f * COIL_PI * d;
    float fu = coil_minf(1024.0f, coil_maxf(48.0f, ceilf(lu / step)));
    float fv = coil_minf(512.0f, coil_maxf(24.0f, ceilf(lv / step)));
    *nu = (int)fu;
    *nv = (int)fv;
}

/* The tessellation of the other kinds, per element: its share of the
 * primitive's size on screen in quads of 4 sqrt(ShadingRate) pixels,
 * within [4, 64] a side (discs: 24 x 1, quadrics at least 48 round). */
static void element_rates(const coil_primitive *p, const coil_camera *cam, int *nu, int *nv)
{
    if (p->kind == COIL_PRIM_POINTS) {
        *nu = 24; /* 15-degree chords: 1.1% of a disc's area */
        *nv = 1;
        return;
    }
    coil_vec3 lo = v3(INFINITY, INFINITY, INFINITY), hi = v3(-INFINITY, -INFINITY, -INFINITY);
    float d = 256.0f, r[4];
    int straddles = 0;
    if (cam && coil_primitive_bound(p, &lo, &hi) && coil_raster_bound(cam, lo, hi, r, &straddles) && !straddles &&
        r[0] <= r[2] && r[1] <= r[3])
        d = coil_maxf(r[2] - r[0], r[3] - r[1]) / sqrtf((float)coil_primitive_elements(p));
    float step = 4.0f * sqrtf(coil_maxf(p->attr->shading_rate, 0.01f));
    float f = coil_minf(64.0f, coil_maxf(4.0f, ceilf(COIL_PI * d / step)));
    *nu = *nv = (int)f;
    if (p->kind == COIL_PRIM_QUADRIC && *nu < 48) *nu = 48;
}

static coil_status build_tessellated(coil_context *ctx, coil_rt_scene *rt, coil_rt_geom *g, RTCGeometry geom,
                                     const coil_camera *cam)
{
    if (g->prim->kind == COIL_PRIM_SPHERE) sphere_rates(g->prim, cam, &g->nu, &g->nv);
    else element_rates(g->prim, cam, &g->nu, &g->nv);
    size_t nelem = (size_t)coil_primitive_elements(g->prim);
    size_t per_v = (size_t)(g->nu + 1) * (size_t)(g->nv + 1), per_t = 2 * (size_t)g->nu * (size_t)g->nv;
    double total_t = (double)nelem * (double)per_t;
    if (total_t > 1e9) return coil_fail(ctx, COIL_ERROR_LIMIT, "more than 10^9 ray-traced triangles in one primitive");
    coil_status st = budget(ctx, rt, (double)nelem * ((double)per_v * 16.0 + (double)per_t * 12.0));
    if (st != COIL_OK) return st;
    float *V = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                       nelem * per_v);
    unsigned *I = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                          nelem * per_t);
    if (!V || !I) return coil_fail(ctx, COIL_ERROR_NOMEM, "Embree: out of memory for geometry buffers");
    coil_vec3 *P = coil_alloc(per_v, sizeof *P);
    if (!P) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory tessellating a primitive");
    unsigned row = (unsigned)g->nu + 1;
    for (size_t e = 0; e < nelem; e++) {
        coil_patch patch;
        tessellated_patch(rt, g, (unsigned)(e * per_t), 0.0f, 0.0f, &patch);
        patch.u0 = patch.v0 = 0.0f;
        patch.u1 = patch.v1 = 1.0f;
        coil_patch_positions(&patch, g->nu, g->nv, P);
        float *Ve = V + 3 * e * per_v;
        for (size_t k = 0; k < per_v; k++) {
            Ve[3 * k] = P[k].x;
            Ve[3 * k + 1] = P[k].y;
            Ve[3 * k + 2] = P[k].z;
        }
        /* quad (i, j) is triangles 2q (a, b, c) and 2q+1 (b, d, c) */
        unsigned base = (unsigned)(e * per_v), q = 0;
        unsigned *Ie = I + 3 * e * per_t;
        for (unsigned j = 0; j < (unsigned)g->nv; j++)
            for (unsigned i = 0; i < (unsigned)g->nu; i++, q++) {
                unsigned a = base + j * row + i, b = a + 1, c = a + row, d = c + 1;
                unsigned *t = &Ie[6 * q];
                t[0] = a; t[1] = b; t[2] = c;
                t[3] = b; t[4] = d; t[5] = c;
            }
    }
    free(P);
    return COIL_OK;
}

static coil_status build_mesh(coil_context *ctx, coil_rt_scene *rt, coil_rt_geom *g, RTCGeometry geom)
{
    const coil_mesh *m = g->prim->u.mesh;
    coil_status st = budget(ctx, rt, (double)m->nverts * 12.0 + (double)m->ntris * 12.0);
    if (st != COIL_OK) return st;
    float *V = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                       (size_t)m->nverts);
    unsigned *I = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                          (size_t)m->ntris);
    if (!V || !I) return coil_fail(ctx, COIL_ERROR_NOMEM, "Embree: out of memory for geometry buffers");
    for (int k = 0; k < m->nverts; k++) {
        V[3 * k] = m->P[k].x;
        V[3 * k + 1] = m->P[k].y;
        V[3 * k + 2] = m->P[k].z;
    }
    for (int k = 0; k < 3 * m->ntris; k++) I[k] = (unsigned)m->tris[k];
    return COIL_OK;
}

static float curve_width(const coil_curves *c, int varying)
{
    return fabsf(c->width ? c->width[varying] : c->constant_width);
}

/* Linear curves keep their control points (a periodic curve repeats its
 * first); cubic segments become Bezier segments through four points of
 * the curve, so every RenderMan basis is traced as Embree's Bezier. */
/* Embree draws a flat cubic segment as this many ray-facing quads: enough
 * that the longest segment's pieces are about 3 pixels on screen. */
static float cubic_tessellation(const coil_camera *cam, const coil_vec3 *pts, size_t n)
{
    float longest = 0.0f;
    for (size_t k = 0; k + 1 < n; k += 4) {
        float len = 0.0f;
        for (int m = 0; m < 3; m++) {
            coil_vec3 a = pts[k + (size_t)m], b = pts[k + (size_t)m + 1];
            if (cam && (!cam->perspective || (a.z > COIL_EYE_EPSILON && b.z > COIL_EYE_EPSILON))) {
                coil_vec3 ra = coil_camera_project(cam, a), rb = coil_camera_project(cam, b);
                len += hypotf(rb.x - ra.x, rb.y - ra.y);
            } else {
                len = 192.0f; /* no camera, or at the eye: fine enough anywhere */
            }
        }
        longest = coil_maxf(longest, len);
    }
    return coil_minf(64.0f, coil_maxf(4.0f, ceilf(longest / 3.0f)));
}

static coil_status build_curves(coil_context *ctx, coil_rt_scene *rt, coil_rt_geom *g, RTCGeometry geom, int nsegs)
{
    const coil_curves *c = g->prim->u.curves;
    size_t nverts = 0;
    for (int k = 0; k < c->ncurves; k++) {
        int segs = coil_curve_segment_count(c, k);
        if (segs <= 0) continue;
        nverts += c->cubic ? 4 * (size_t)segs : (size_t)segs + 1;
    }
    coil_status st = budget(ctx, rt, (double)nverts * 16.0 + (double)nsegs * 24.0);
    if (st != COIL_OK) return st;
    g->segments = coil_alloc((size_t)nsegs, sizeof *g->segments);
    if (!g->segments) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for ray-traced curves");
    float *V = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), nverts);
    unsigned *I = rt->rtc.rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned),
                                          (size_t)nsegs);
    if (!V || !I) return coil_fail(ctx, COIL_ERROR_NOMEM, "Embree: out of memory for geometry buffers");
    size_t v = 0;
    int s = 0;
    float widest = 0.0f;
    coil_patch patch = {0};
    patch.prim = g->prim;
    patch.u1 = 1.0f;
    for (int k = 0; k < c->ncurves; k++) {
        int segs = coil_curve_segment_count(c, k);
        if (segs <= 0) continue;
        const coil_vec3 *P = c->P + c->first_vertex[k];
        for (int e = 0; e < segs; e++) {
            int i0, i1;
            curve_varying(c, k, e, &i0, &i1);
            float r0 = 0.5f * curve_width(c, i0), r1 = 0.5f * curve_width(c, i1);
            widest = coil_maxf(widest, coil_maxf(r0, r1));
            g->segments[s].curve = k;
            g->segments[s].k = e;
            g->segments[s].nsegs = segs;
            if (!c->cubic) {
                I[s] = (unsigned)v;
                float *q = &V[4 * v];
                q[0] = P[e].x; q[1] = P[e].y; q[2] = P[e].z; q[3] = r0;
                v++;
                if (e == segs - 1) { /* the end point */
                    coil_vec3 p1 = P[(e + 1) % c->nverts[k]];
                    q = &V[4 * v];
                    q[0] = p1.x; q[1] = p1.y; q[2] = p1.z; q[3] = r1;
                    v++;
                }
            } else {
                I[s] = (unsigned)v;
                /* centre-line points at t = 0, 1/3, 2/3, 1 (u = 1/2 of a
                 * 2-wide ribbon), then the Bezier points that interpolate them */
                coil_vec3 ribbon[3 * 4];
                patch.element = k;
                patch.v0 = (float)e / (float)segs;
                patch.v1 = ((float)e + 0.999999f) / (float)segs;
                coil_curve_positions(&patch, 2, 3, ribbon);
                coil_vec3 p0 = ribbon[1], p1 = ribbon[4], p2 = ribbon[7], p3 = ribbon[10];
                coil_vec3 b1 = v3_scale(v3_add(v3_add(v3_scale(p0, -5.0f), v3_scale(p1, 18.0f)),
                                               v3_add(v3_scale(p2, -9.0f), v3_scale(p3, 2.0f))), 1.0f / 6.0f);
                coil_vec3 b2 = v3_scale(v3_add(v3_add(v3_scale(p0, 2.0f), v3_scale(p1, -9.0f)),
                                               v3_add(v3_scale(p2, 18.0f), v3_scale(p3, -5.0f))), 1.0f / 6.0f);
                coil_vec3 b[4] = {p0, b1, b2, p3};
                float r[4] = {r0, (2.0f * r0 + r1) / 3.0f, (r0 + 2.0f * r1) / 3.0f, r1};
                for (int m = 0; m < 4; m++) {
                    float *q = &V[4 * (v + (size_t)m)];
                    q[0] = b[m].x; q[1] = b[m].y; q[2] = b[m].z; q[3] = r[m];
                }
                v += 4;
            }
            s++;
        }
    }
    g->joint_depth = 4.0f * widest;
    if (c->cubic) {
        /* the Bezier control points, for their length on screen */
        coil_vec3 *pts = coil_alloc(v ? v : 1, sizeof *pts);
        if (!pts) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for ray-traced curves");
        for (size_t k = 0; k < v; k++) pts[k] = v3(V[4 * k], V[4 * k + 1], V[4 * k + 2]);
        rt->rtc.rtcSetGeometryTessellationRate(geom, cubic_tessellation(rt->has_camera ? &rt->camera : NULL, pts, v));
        free(pts);
    }
    return COIL_OK;
}

static int curve_type(const coil_curves *c, coil_rt_curves kind)
{
    if (kind == COIL_RT_CURVES_ROUND) return c->cubic ? RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE : RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE;
    return c->cubic ? RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE : RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE;
}

static int curve_segments(const coil_curves *c)
{
    long n = 0;
    for (int k = 0; k < c->ncurves; k++) {
        int segs = coil_curve_segment_count(c, k);
        if (segs > 0) n += segs;
    }
    return n > (1L << 30) ? -1 : (int)n;
}

static int any_transparency(const coil_primitive *p)
{
    return !is_opaque(p->attr->opacity) || varying_os(p);
}

/* The scene's extent, for the shadow rays' offset. */
static float scene_scale(const coil_scene *scene)
{
    float s = 0.0f;
    for (int i = 0; i < scene->nprims; i++) {
        const coil_primitive *p = &scene->prims[i];
        if (p->kind == COIL_PRIM_MESH)
            for (int k = 0; k < p->u.mesh->nverts; k++) {
                coil_vec3 q = p->u.mesh->P[k];
                s = coil_maxf(s, coil_maxf(fabsf(q.x), coil_maxf(fabsf(q.y), fabsf(q.z))));
            }
    }
    return s;
}

coil_status coil_rt_scene_build(coil_context *ctx, const coil_scene *scene, const coil_camera *camera,
                                coil_rt_curves curves, int threads, const char *device_config,
                                coil_rt_scene **out)
{
    *out = NULL;
    coil_rt_scene *rt = coil_calloc(1, sizeof *rt);
    if (!rt) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for the ray-tracing scene");
    pthread_mutex_init(&rt->error_lock, NULL);
    rt->source = scene;
    rt->curves = curves;
    if (camera) rt->camera = *camera;
    rt->has_camera = camera != NULL;
    char config[128];
    if (!device_config) {
        /* Embree's build threads: as many as the render's, no pinning */
        if (threads > 0) snprintf(config, sizeof config, "threads=%d,set_affinity=0,verbose=0", threads);
        else snprintf(config, sizeof config, "set_affinity=0,verbose=0");
        device_config = config;
    }
    char why[COIL_ERROR_MAX];
    if (!coil_embree_open(&rt->rtc, why, sizeof why)) {
        coil_rt_scene_free(rt);
        return coil_fail(ctx, COIL_ERROR_RENDER, "ray tracing needs Embree 3: %s", why);
    }
    rt->device = rt->rtc.rtcNewDevice(device_config);
    if (!rt->device) {
        enum RTCError code = rt->rtc.rtcGetDeviceError(NULL);
        coil_rt_scene_free(rt);
        return coil_fail(ctx, COIL_ERROR_RENDER, "Embree: could not create a device (%s) with \"%s\"",
                         error_name(code), device_config);
    }
    rt->rtc.rtcSetDeviceErrorFunction(rt->device, on_embree_error, rt);
    rt->scene = rt->rtc.rtcNewScene(rt->device);
    coil_status st = coil_rt_scene_check(ctx, rt);
    if (st == COIL_OK) {
        rt->rtc.rtcSetSceneFlags(rt->scene, RTC_SCENE_FLAG_ROBUST);
        rt->geoms = coil_calloc((size_t)(scene->nprims ? scene->nprims : 1), sizeof *rt->geoms);
        if (!rt->geoms) st = coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory for the ray-tracing scene");
    }
    for (int i = 0; st == COIL_OK && i < scene->nprims; i++) {
        const coil_primitive *p = &scene->prims[i];
        coil_rt_geom *g = &rt->geoms[i];
        rt->ngeoms = i + 1;
        g->prim = p;
        g->rt = rt;
        const coil_surface_instance *surf = p->attr->surface;
        g->shader_opacity = surf && surf->desc->opacity_varies && surf->desc->opacity_varies(surf->data);
        g->transparent = any_transparency(p) || g->shader_opacity;
        g->one_sided = !p->attr->two_sided && p->kind != COIL_PRIM_CURVES;
        RTCGeometry geom;
        int nsegs = 0;
        if (p->kind == COIL_PRIM_CURVES) {
            nsegs = curve_segments(p->u.curves);
            if (nsegs < 0) {
                st = coil_fail(ctx, COIL_ERROR_LIMIT, "more than 2^30 curve segments in one primitive");
                break;
            }
            if (nsegs == 0) continue;
            geom = rt->rtc.rtcNewGeometry(rt->device, (enum RTCGeometryType)curve_type(p->u.curves, curves));
        } else {
            if (coil_primitive_elements(p) == 0) continue;
            geom = rt->rtc.rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        }
        if (!geom) {
            st = coil_rt_scene_check(ctx, rt);
            if (st == COIL_OK) st = coil_fail(ctx, COIL_ERROR_RENDER, "Embree: could not create a geometry");
            break;
        }
        if (tessellated(p)) st = build_tessellated(ctx, rt, g, geom, camera);
        else if (p->kind == COIL_PRIM_MESH) st = build_mesh(ctx, rt, g, geom);
        else st = build_curves(ctx, rt, g, geom, nsegs);
        if (st == COIL_OK) {
            rt->rtc.rtcSetGeometryUserData(geom, g);
            if (g->transparent || g->one_sided) rt->rtc.rtcSetGeometryIntersectFilterFunction(geom, intersect_filter);
            if (g->transparent) rt->rtc.rtcSetGeometryOccludedFilterFunction(geom, occlusion_filter);
            rt->rtc.rtcCommitGeometry(geom);
            rt->rtc.rtcAttachGeometryByID(rt->scene, geom, (unsigned)i);
        }
        rt->rtc.rtcReleaseGeometry(geom);
        coil_status e = coil_rt_scene_check(ctx, rt); /* Embree's own message first */
        if (e != COIL_OK) st = e;
    }
    if (st == COIL_OK) {
        rt->rtc.rtcCommitScene(rt->scene);
        st = coil_rt_scene_check(ctx, rt);
    }
    if (st != COIL_OK) {
        coil_rt_scene_free(rt);
        return st;
    }
    rt->epsilon = 2e-5f * (1.0f + scene_scale(scene));
    *out = rt;
    return COIL_OK;
}

const coil_camera *coil_rt_scene_camera(const coil_rt_scene *rt) { return &rt->camera; }

const coil_primitive *coil_rt_scene_primitive(const coil_rt_scene *rt, int geom) { return rt->geoms[geom].prim; }

int coil_rt_scene_geometry_count(const coil_rt_scene *rt) { return rt->ngeoms; }

/* ---- single rays ------------------------------------------------------ */

void coil_rt_camera_ray(const coil_camera *cam, float rx, float ry, coil_vec3 *org, coil_vec3 *dir)
{
    float sx = (rx - cam->offset_x) / cam->scale_x, sy = (ry - cam->offset_y) / cam->scale_y;
    if (cam->perspective) {
        *org = v3(0.0f, 0.0f, 0.0f);
        *dir = v3(sx / cam->focal, sy / cam->focal, 1.0f);
    } else {
        *org = v3(sx, sy, 0.0f);
        *dir = v3(0.0f, 0.0f, 1.0f);
    }
}

static int cmp_layer(const void *a, const void *b)
{
    const coil_rt_layer *x = a, *y = b;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    if (x->geom != y->geom) return x->geom < y->geom ? -1 : 1;
    return (x->primID > y->primID) - (x->primID < y->primID);
}

int coil_rt_trace_layers(const coil_rt_scene *rt, coil_vec3 org, coil_vec3 dir, float tnear, float tfar,
                         coil_rt_layer *layers, int *ends_opaque)
{
    *ends_opaque = 0;
    coil_rt_ray_context rc;
    rtcInitIntersectContext(&rc.base);
    rc.rt = rt;
    rc.layers = layers;
    rc.n = 0;
    struct RTCRayHit rh;
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = org.x; rh.ray.org_y = org.y; rh.ray.org_z = org.z;
    rh.ray.dir_x = dir.x; rh.ray.dir_y = dir.y; rh.ray.dir_z = dir.z;
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rt->rtc.rtcIntersect1(rt->scene, &rc.base, &rh);
    int n = 0;
    float tend = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : INFINITY;
    for (int k = 0; k < rc.n; k++)
        if (layers[k].t < tend) layers[n++] = layers[k];
    qsort(layers, (size_t)n, sizeof *layers, cmp_layer);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        if (n == COIL_RT_MAX_LAYERS) n--; /* the opaque surface closes the list */
        layers[n++] = (coil_rt_layer){rh.ray.tfar, rh.hit.u, rh.hit.v, rh.hit.geomID, rh.hit.primID};
        *ends_opaque = 1;
    }
    return n;
}

int coil_rt_trace_ray(const coil_rt_scene *rt, coil_vec3 org, coil_vec3 dir, float tnear, float tfar,
                      coil_rt_hit *hits, int max)
{
    coil_rt_layer layers[COIL_RT_MAX_LAYERS];
    int opaque;
    int n = coil_rt_trace_layers(rt, org, dir, tnear, tfar, layers, &opaque);
    if (n > max) n = max;
    for (int k = 0; k < n; k++) {
        memset(&hits[k], 0, sizeof hits[k]);
        hits[k].geom = (int)layers[k].geom;
        hits[k].primID = layers[k].primID;
        hits[k].t = layers[k].t;
        hits[k].u = layers[k].u;
        hits[k].v = layers[k].v;
    }
    return n;
}

/* ---- hits as patch parameters ----------------------------------------- */

/* The patch of the primitive a hit is on, and the hit's patch parameters
 * (*pu, *pv). Returns 1 for curves. */
int coil_rt_hit_patch(const coil_rt_scene *rt, const coil_rt_hit *hit, coil_vec3 org, coil_vec3 dir, coil_patch *p,
                      float *pu, float *pv)
{
    const coil_rt_geom *geo = &rt->geoms[hit->geom];
    memset(p, 0, sizeof *p);
    p->prim = geo->prim;
    *pu = *pv = 0.0f;
    if (geo->prim->kind == COIL_PRIM_MESH) {
        /* Embree: P = (1-u-v) A + u B + v C; the patch: (1-v)((1-u')A + u'B) + v C */
        p->element = (int)hit->primID;
        *pv = hit->v;
        *pu = *pv < 1.0f ? hit->u / (1.0f - *pv) : 0.0f;
        return 0;
    }
    if (tessellated(geo->prim)) {
        tessellated_patch(rt, geo, hit->primID, hit->u, hit->v, p);
        *pu = p->u0;
        *pv = p->v0;
        return 0;
    }
    const coil_rt_segment *s = &geo->segments[hit->primID];
    p->element = s->curve;
    *pv = ((float)s->k + coil_minf(1.0f, coil_maxf(0.0f, hit->u))) / (float)s->nsegs;
    /* ribbons face the ray's origin, as REYES's face the eye (or, for an
     * orthographic camera, across the view direction) */
    int ortho = rt->has_camera && !rt->camera.perspective;
    p->eye = ortho ? dir : org;
    p->eye_is_direction = ortho;
    return 1;
}

void coil_rt_patch_point(coil_patch *p, float pu, float pv, int curve, float width, coil_grid *eval, coil_grid *g,
                         int k)
{
    p->u0 = p->u1 = pu;
    p->v0 = p->v1 = pv;
    coil_patch_dice(p, 1, 1, eval);
    const int a = 0; /* the 1 x 1 dice puts every point at (pu, pv); curves: across the ribbon */
    coil_vec3 P = eval->P[0];
    if (curve) P = v3_scale(v3_add(eval->P[0], eval->P[1]), 0.5f); /* the centre line, as REYES shades */
    g->P[k] = P;
    g->N[k] = eval->N[a];
    g->Ng[k] = eval->Ng[a];
    g->dPdu[k] = eval->dPdu[a];
    g->dPdv[k] = eval->dPdv[a];
    g->u[k] = curve ? 0.5f : eval->u[a];
    g->v[k] = eval->v[a];
    g->s[k] = curve ? 0.5f : eval->s[a];
    g->t[k] = eval->t[a];
    g->Cs[k] = eval->Cs[a];
    g->Os[k] = eval->Os[a];
    /* the footprint as parameter steps: a ray differential's width over
     * the surface derivatives */
    float lu = v3_length(g->dPdu[k]), lv = v3_length(g->dPdv[k]);
    g->du[k] = curve ? 1.0f : (lu > 0.0f ? coil_minf(1.0f, width / lu) : 1.0f);
    g->dv[k] = lv > 0.0f ? coil_minf(1.0f, width / lv) : 1.0f;
}

void coil_rt_hit_geometry(const coil_rt_scene *rt, const coil_rt_hit *hit, coil_vec3 org, coil_vec3 dir,
                          float width, coil_grid *eval, coil_grid *g, int k)
{
    coil_patch p;
    float pu, pv;
    int curve = coil_rt_hit_patch(rt, hit, org, dir, &p, &pu, &pv);
    coil_rt_patch_point(&p, pu, pv, curve, width, eval, g, k);
}

/* One dice of the footprint's quad, after one at the hit for the steps. A
 * step that would leave the parameter range goes the other way. */
/* Point `from` of g into point `to`, every field coil_rt_patch_point sets. */
static void copy_point(coil_grid *g, int to, int from)
{
    g->P[to] = g->P[from];
    g->N[to] = g->N[from];
    g->Ng[to] = g->Ng[from];
    g->dPdu[to] = g->dPdu[from];
    g->dPdv[to] = g->dPdv[from];
    g->u[to] = g->u[from];
    g->v[to] = g->v[from];
    g->s[to] = g->s[from];
    g->t[to] = g->t[from];
    g->du[to] = g->du[from];
    g->dv[to] = g->dv[from];
    g->Cs[to] = g->Cs[from];
    g->Os[to] = g->Os[from];
}

void coil_rt_hit_quad(const coil_rt_scene *rt, const coil_rt_hit *hit, coil_vec3 org, coil_vec3 dir, float width,
                      coil_grid *eval, coil_grid *g, int k)
{
    coil_patch p;
    float pu, pv;
    int curve = coil_rt_hit_patch(rt, hit, org, dir, &p, &pu, &pv);
    coil_rt_patch_point(&p, pu, pv, curve, width, eval, g, k);
    if (curve) { /* shaded on the centre line at u = s = 1/2: the point itself, and a step along v */
        float dv = g->dv[k], v1 = pv + dv <= 1.0f ? pv + dv : pv - dv;
        coil_rt_patch_point(&p, pu, v1, curve, width, eval, g, k + 2);
        copy_point(g, k + 1, k); /* the same (pu, pv): no second dice */
        copy_point(g, k + 3, k + 2);
    } else {
        float du = g->du[k], dv = g->dv[k];
        p.u0 = pu;
        p.u1 = pu + du <= 1.0f ? pu + du : pu - du;
        p.v0 = pv;
        p.v1 = pv + dv <= 1.0f ? pv + dv : pv - dv;
        coil_patch_dice(&p, 1, 1, eval);
        const coil_grid *e = eval;
        for (int q = 0; q < 4; q++) {
            g->P[k + q] = e->P[q];
            g->N[k + q] = e->N[q];
            g->Ng[k + q] = e->Ng[q];
            g->dPdu[k + q] = e->dPdu[q];
            g->dPdv[k + q] = e->dPdv[q];
            g->u[k + q] = e->u[q];
            g->v[k + q] = e->v[q];
            g->s[k + q] = e->s[q];
            g->t[k + q] = e->t[q];
            g->du[k + q] = du;
            g->dv[k + q] = dv;
            g->Cs[k + q] = e->Cs[q];
            g->Os[k + q] = e->Os[q];
        }
    }
    for (int q = k; q < k + 4; q++) {
        g->I[q] = rt->camera.perspective || !rt->has_camera ? g->P[q] : v3(0.0f, 0.0f, g->P[q].z);
        g->Ci[q] = rgb(0, 0, 0);
        g->Oi[q] = g->Os[q];
    }
}

float coil_rt_footprint(const coil_rt_scene *rt, float z)
{
    const coil_camera *cam = &rt->camera;
    float s = fabsf(cam->scale_x);
    if (!rt->has_camera || !(s > 0.0f)) return 0.0f;
    return cam->perspective ? fabsf(z) / (cam->focal * s) : 1.0f / s;
}

/* ---- shadow rays ------------------------------------------------------ */

/* One shadow ray. Hits on surfaces whose shader makes their opacity
 * multiply *target when shaded (the caller flushes); without a target,
 * before this returns. */
static coil_color shadow_ray(const coil_rt_scene *rt, coil_rt_opacity *op, coil_vec3 P, coil_vec3 dir, float tfar,
                             coil_color *target)
{
    coil_color own = rgb(1, 1, 1);
    coil_rt_shadow_context sc;
    rtcInitIntersectContext(&sc.base);
    sc.rt = rt;
    sc.op = op;
    sc.target = target ? target : &own;
    sc.trans = rgb(1, 1, 1);
    sc.nseen = 0;
    struct RTCRay ray;
    memset(&ray, 0, sizeof ray);
    ray.org_x = P.x; ray.org_y = P.y; ray.org_z = P.z;
    ray.dir_x = dir.x; ray.dir_y = dir.y; ray.dir_z = dir.z;
    ray.tnear = rt->epsilon * (1.0f + v3_length(P));
    ray.tfar = tfar;
    ray.mask = 0xFFFFFFFFu;
    if (!(ray.tfar > ray.tnear)) return sc.trans;
    rt->rtc.rtcOccluded1(rt->scene, &sc.base, &ray);
    if (ray.tfar < 0.0f) { /* -inf: something opaque, or nothing left */
        coil_rt_opacity_discard(op, sc.target);
        return rgb(0, 0, 0);
    }
    if (op && !target) {
        coil_rt_opacity_flush(op, rt);
        sc.trans = rgb_mul(sc.trans, own);
    }
    return sc.trans;
}

/* Two unit vectors perpendicular to unit d. */
static void basis_of(coil_vec3 d, coil_vec3 *a, coil_vec3 *b)
{
    coil_vec3 h = fabsf(d.x) < 0.6f ? v3(1, 0, 0) : v3(0, 1, 0);
    *a = v3_normalize(v3_cross(d, h));
    *b = v3_cross(d, *a);
}

coil_color coil_rt_transmittance(const coil_rt_scene *rt, coil_rt_opacity *op, coil_vec3 P, coil_vec3 target,
                                 int is_direction, float radius, int samples, uint64_t key)
{
    return coil_rt_transmittance_into(rt, op, P, target, is_direction, radius, samples, key, NULL);
}

coil_color coil_rt_transmittance_into(const coil_rt_scene *rt, coil_rt_opacity *op, coil_vec3 P, coil_vec3 target,
                                      int is_direction, float radius, int samples, uint64_t key, coil_color *into)
{
    coil_vec3 d = is_direction ? target : v3_sub(target, P);
    float dist = is_direction ? INFINITY : v3_length(d);
    if (!(v3_length(d) > 0.0f)) return rgb(1, 1, 1);
    coil_vec3 axis = v3_normalize(d);
    if (!(radius > 0.0f) || samples <= 1) {
        /* the last stretch to a point light stays clear of the light itself */
        return shadow_ray(rt, op, P, axis, is_direction ? INFINITY : dist * (1.0f - 1e-5f), into);
    }
    coil_vec3 a, b;
    basis_of(axis, &a, &b);
    /* stratified points on the light's disk (or cone) */
    int side = (int)ceilf(sqrtf((float)samples));
    coil_color sum = rgb(0, 0, 0);
    int n = 0;
    for (int k = 0; k < side * side && n < samples; k++, n++) {
        uint64_t h = coil_mix64(key + (uint64_t)k * 0x9E3779B97F4A7C15ull);
        float x = ((float)(k % side) + coil_unit_float(h)) / (float)side;
        float y = ((float)(k / side) + coil_unit_float(coil_mix64(h))) / (float)side;
        float r = sqrtf(x) * radius, phi = 2.0f * COIL_PI * y;
        coil_vec3 off = v3_add(v3_scale(a, r * cosf(phi)), v3_scale(b, r * sinf(phi)));
        coil_vec3 dir;
        float tfar;
        if (is_direction) {
            dir = v3_normalize(v3_add(axis, off)); /* r is tan of the angle */
            tfar = INFINITY;
        } else {
            coil_vec3 to = v3_sub(v3_add(target, off), P);
            tfar = v3_length(to);
            dir = v3_scale(to, 1.0f / tfar);
            tfar *= 1.0f - 1e-5f;
        }
        sum = rgb_add(sum, shadow_ray(rt, op, P, dir, tfar, NULL)); /* each ray its own product */
    }
    return rgb_scale(sum, 1.0f / (float)n);
}
