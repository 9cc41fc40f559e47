/* The Embree 3 functions coil calls, opened when first needed
 * (util/dynlib.h) rather than linked: Embree and TBB cost every coil
 * process about 5 ms of start-up, and only ray tracing and the styling of
 * hair on a head use them. Each user (a ray-traced scene, the head's query
 * scene) opens its own table. Sanitizer builds link it as well (Makefile). */
#ifndef COIL_UTIL_EMBREE_H
#define COIL_UTIL_EMBREE_H

#include <embree3/rtcore.h>
#include <stddef.h>

typedef struct coil_embree {
    void *library;
    __typeof__(&rtcNewDevice) rtcNewDevice;
    __typeof__(&rtcGetDeviceError) rtcGetDeviceError;
    __typeof__(&rtcSetDeviceErrorFunction) rtcSetDeviceErrorFunction;
    __typeof__(&rtcReleaseDevice) rtcReleaseDevice;
    __typeof__(&rtcNewScene) rtcNewScene;
    __typeof__(&rtcSetSceneFlags) rtcSetSceneFlags;
    __typeof__(&rtcCommitScene) rtcCommitScene;
    __typeof__(&rtcReleaseScene) rtcReleaseScene;
    __typeof__(&rtcNewGeometry) rtcNewGeometry;
    __typeof__(&rtcSetNewGeometryBuffer) rtcSetNewGeometryBuffer;
    __typeof__(&rtcSetGeometryUserData) rtcSetGeometryUserData;
    __typeof__(&rtcSetGeometryIntersectFilterFunction) rtcSetGeometryIntersectFilterFunction;
    __typeof__(&rtcSetGeometryOccludedFilterFunction) rtcSetGeometryOccludedFilterFunction;
    __typeof__(&rtcSetGeometryTessellationRate) rtcSetGeometryTessellationRate;
    __typeof__(&rtcCommitGeometry) rtcCommitGeometry;
    __typeof__(&rtcAttachGeometry) rtcAttachGeometry;
    __typeof__(&rtcAttachGeometryByID) rtcAttachGeometryByID;
    __typeof__(&rtcReleaseGeometry) rtcReleaseGeometry;
    __typeof__(&rtcIntersect1) rtcIntersect1;
    __typeof__(&rtcOccluded1) rtcOccluded1;
    __typeof__(&rtcPointQuery) rtcPointQuery;
} coil_embree;

/* Opens Embree into *e: 1, or 0 with a message in err. */
int coil_embree_open(coil_embree *e, char *err, size_t errlen);
/* Closes what coil_embree_open opened (nothing if it failed or never ran:
 * a zeroed table). */
void coil_embree_close(coil_embree *e);

#endif
