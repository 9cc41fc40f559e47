#include "util/embree.h"

#include <string.h>

#include "util/dynlib.h"

int coil_embree_open(coil_embree *e, char *err, size_t errlen)
{
    static const char *const names[] = {"libembree3.so.3", "libembree3.so"};
#define SYMBOL(name) {#name, &e->name}
    const coil_dynlib_symbol symbols[] = {
        SYMBOL(rtcNewDevice), SYMBOL(rtcGetDeviceError), SYMBOL(rtcSetDeviceErrorFunction),
        SYMBOL(rtcReleaseDevice), SYMBOL(rtcNewScene), SYMBOL(rtcSetSceneFlags),
        SYMBOL(rtcCommitScene), SYMBOL(rtcReleaseScene), SYMBOL(rtcNewGeometry),
        SYMBOL(rtcSetNewGeometryBuffer), SYMBOL(rtcSetGeometryUserData),
        SYMBOL(rtcSetGeometryIntersectFilterFunction), SYMBOL(rtcSetGeometryOccludedFilterFunction),
        SYMBOL(rtcSetGeometryTessellationRate), SYMBOL(rtcCommitGeometry), SYMBOL(rtcAttachGeometry),
        SYMBOL(rtcAttachGeometryByID), SYMBOL(rtcReleaseGeometry), SYMBOL(rtcIntersect1),
        SYMBOL(rtcOccluded1), SYMBOL(rtcPointQuery),
    };
#undef SYMBOL
    memset(e, 0, sizeof *e);
    e->library = coil_dynlib_open(names, (int)(sizeof names / sizeof names[0]), symbols, (int)(sizeof symbols / sizeof symbols[0]), err, errlen);
    return e->library != NULL;
}

void coil_embree_close(coil_embree *e)
{
    coil_dynlib_close(e->library);
    e->library = NULL;
}
