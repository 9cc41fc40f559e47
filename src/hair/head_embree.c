/* The head as an Embree scene for geometry queries: closest points by
 * rtcPointQuery and inside/outside by a ray, answering the questions of the
 * hand-written collision grid (hair/head_sdf.h) with the same results. */
#include "hair/head_embree.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/embree.h"
#include "util/mem.h"
#include "util/vecmath.h"

struct coil_head_embree {
    coil_embree rtc;            /* Embree's functions, opened for this head */
    RTCDevice device;
    RTCScene scene;
    int ntris;
    coil_vec3 *P;               /* 3 per triangle */
    coil_vec3 *face_N;          /* unit, per triangle */
    int error;                  /* an Embree error was reported */
    char message[256];
};

static void on_error(void *user, enum RTCError code, const char *str)
{
    coil_head_embree *h = user;
    if (h->error) return; /* building is single-threaded: no lock needed */
    h->error = 1;
    snprintf(h->message, sizeof h->message, "Embree error %d: %s", (int)code, str ? str : "");
}

void coil_head_embree_free(coil_head_embree *h)
{
    if (!h) return;
    if (h->scene) h->rtc.rtcReleaseScene(h->scene);
    if (h->device) h->rtc.rtcReleaseDevice(h->device);
    coil_embree_close(&h->rtc);
    free(h->P);
    free(h->face_N);
    free(h);
}

coil_status coil_head_embree_build(const coil_mesh_data *mesh, size_t memory_limit, coil_head_embree **out, char *err,
                               size_t errlen)
{
    *out = NULL;
    if (mesh->ntris <= 0) {
        snprintf(err, errlen, "the head has no triangles");
        return COIL_ERROR_INPUT;
    }
    if ((double)mesh->ntris * 96.0 > (double)memory_limit) {
        snprintf(err, errlen, "the head's query scene is over the memory limit");
        return COIL_ERROR_LIMIT;
    }
    coil_head_embree *h = coil_calloc(1, sizeof *h);
    if (!h) goto nomem;
    h->P = coil_alloc((size_t)mesh->ntris * 3, sizeof *h->P);
    h->face_N = coil_alloc((size_t)mesh->ntris, sizeof *h->face_N);
    if (!h->P || !h->face_N) goto nomem;
    for (int t = 0; t < mesh->ntris; t++) {
        const int *idx = &mesh->tris[3 * t];
        for (int k = 0; k < 3; k++) {
            if (idx[k] < 0 || idx[k] >= mesh->nverts) {
                coil_head_embree_free(h);
                snprintf(err, errlen, "head triangle %d: vertex index out of range", t);
                return COIL_ERROR_INPUT;
            }
            h->P[3 * t + k] = mesh->P[idx[k]];
        }
        coil_vec3 n = v3_cross(v3_sub(h->P[3 * t + 1], h->P[3 * t]), v3_sub(h->P[3 * t + 2], h->P[3 * t]));
        float len = v3_length(n);
        h->face_N[t] = len > 0.0f ? v3_scale(n, 1.0f / len) : v3(0, 0, 0);
    }
    h->ntris = mesh->ntris;
    if (!coil_embree_open(&h->rtc, err, errlen)) {
        coil_head_embree_free(h);
        return COIL_ERROR_RENDER;
    }
    h->device = h->rtc.rtcNewDevice("threads=1,set_affinity=0,verbose=0");
    if (!h->device) {
        coil_head_embree_free(h);
        snprintf(err, errlen, "Embree: could not create a device");
        return COIL_ERROR_RENDER;
    }
    h->rtc.rtcSetDeviceErrorFunction(h->device, on_error, h);
    h->scene = h->rtc.rtcNewScene(h->device);
    RTCGeometry g = h->rtc.rtcNewGeometry(h->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *V = g ? h->rtc.rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                           (size_t)h->ntris * 3)
                 : NULL;
    unsigned *I = g ? h->rtc.rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                              (size_t)h->ntris)
                    : NULL;
    if (V && I) {
        for (int k = 0; k < 3 * h->ntris; k++) {
            V[3 * k] = h->P[k].x;
            V[3 * k + 1] = h->P[k].y;
            V[3 * k + 2] = h->P[k].z;
            I[k] = (unsigned)k;
        }
        h->rtc.rtcCommitGeometry(g);
        h->rtc.rtcAttachGeometry(h->scene, g);
    }
    if (g) h->rtc.rtcReleaseGeometry(g);
    h->rtc.rtcCommitScene(h->scene);
    if (h->error || !V || !I) {
        snprintf(err, errlen, "%s", h->error ? h->message : "Embree: out of memory for the head");
        coil_head_embree_free(h);
        return COIL_ERROR_RENDER;
    }
    *out = h;
    return COIL_OK;

nomem:
    coil_head_embree_free(h);
    snprintf(err, errlen, "out of memory for the head's query scene");
    return COIL_ERROR_NOMEM;
}

/* The nearest triangle so far, with the grid's tie rule (head_sdf.c):
 * among equally near triangles, the one whose normal is most nearly
 * parallel to p - closest decides the sign. */
typedef struct nearest {
    const coil_head_embree *head;
    coil_vec3 p;
    float d2, align;
    coil_vec3 closest;
    int tri;
} nearest;

static bool visit(struct RTCPointQueryFunctionArguments *args)
{
    nearest *best = args->userPtr;
    const coil_head_embree *h = best->head;
    int t = (int)args->primID;
    coil_vec3 bary;
    coil_vec3 q = coil_closest_point_triangle(best->p, h->P[3 * t], h->P[3 * t + 1], h->P[3 * t + 2], &bary);
    coil_vec3 d = v3_sub(best->p, q);
    float d2 = v3_dot(d, d);
    float tie = 1e-6f * best->d2 + 1e-12f;
    if (d2 > best->d2 + tie) return false;
    float len = sqrtf(d2);
    float align = len > 0.0f ? fabsf(v3_dot(d, h->face_N[t])) / len : 1.0f;
    if (d2 < best->d2 - tie || align > best->align) {
        best->d2 = d2;
        best->align = align;
        best->closest = q;
        best->tri = t;
        /* shrink the search to what is left to beat (with the tie's slack) */
        float r = sqrtf(d2 + 1e-6f * d2 + 1e-12f);
        if (r < args->query->radius) {
            args->query->radius = r;
            return true;
        }
    }
    return false;
}

static int nearest_within(const coil_head_embree *h, coil_vec3 p, float radius, nearest *best)
{
    best->head = h;
    best->p = p;
    best->d2 = radius < FLT_MAX ? radius * radius : FLT_MAX;
    best->align = 0.0f;
    best->closest = p;
    best->tri = -1;
    struct RTCPointQuery q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.time = 0.0f;
    q.radius = radius;
    struct RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    h->rtc.rtcPointQuery(h->scene, &q, &ctx, visit, best);
    return best->tri >= 0;
}

static coil_head_hit hit_of(const coil_head_embree *h, const nearest *best)
{
    coil_head_hit hit;
    hit.tri = best->tri;
    hit.closest = best->closest;
    hit.normal = h->face_N[best->tri];
    float d = sqrtf(best->d2);
    hit.distance = v3_dot(v3_sub(best->p, best->closest), hit.normal) < 0.0f ? -d : d;
    return hit;
}

coil_head_hit coil_head_embree_query(const coil_head_embree *h, coil_vec3 p)
{
    nearest best;
    if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.z) || !nearest_within(h, p, INFINITY, &best)) {
        coil_head_hit far = {FLT_MAX, p, v3(0, 0, 0), -1};
        return far;
    }
    return hit_of(h, &best);
}

int coil_head_embree_ray(const coil_head_embree *h, coil_vec3 org, coil_vec3 dir, float tfar, float *t, int *tri)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = org.x;
    rh.ray.org_y = org.y;
    rh.ray.org_z = org.z;
    rh.ray.dir_x = dir.x;
    rh.ray.dir_y = dir.y;
    rh.ray.dir_z = dir.z;
    rh.ray.tfar = tfar;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    h->rtc.rtcIntersect1(h->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0;
    *t = rh.ray.tfar;
    *tri = (int)rh.hit.primID;
    return 1;
}

/* Inside a closed head: the first surface a ray meets faces away from it. */
static int inside(const coil_head_embree *h, coil_vec3 p)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = p.x;
    rh.ray.org_y = p.y;
    rh.ray.org_z = p.z;
    /* an irrational-ish direction, clear of the mesh's symmetry planes */
    rh.ray.dir_x = 0.267f;
    rh.ray.dir_y = 0.873f;
    rh.ray.dir_z = 0.408f;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    h->rtc.rtcIntersect1(h->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0;
    coil_vec3 n = h->face_N[rh.hit.primID];
    return n.x * rh.ray.dir_x + n.y * rh.ray.dir_y + n.z * rh.ray.dir_z > 0.0f;
}

int coil_head_embree_within(const coil_head_embree *h, coil_vec3 p, float radius, coil_head_hit *hit)
{
    if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.z)) return 0;
    nearest best;
    if (nearest_within(h, p, radius, &best) && best.d2 < radius * radius) {
        *hit = hit_of(h, &best);
        return 1;
    }
    if (!inside(h, p)) return 0;
    *hit = coil_head_embree_query(h, p); /* deep inside: find the way out */
    return 1;
}
