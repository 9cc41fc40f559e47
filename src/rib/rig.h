/* LightRig "threepoint" (rib/rig.c): three spotlights reserved when the
 * request is read (so they are on for what follows) and placed at WorldEnd,
 * when the subject's bounds are known. */
#ifndef COIL_RIB_RIG_H
#define COIL_RIB_RIG_H

#include "coil/coil.h"

struct coil_parser;

typedef struct coil_light_rig {
    int active;
    int lights[3];                     /* key, fill, back: indices into scene->lights */
    int first_prim;                    /* the subject: primitives from here to WorldEnd */
    const char *path;
    int line, col;
    float intensity, distance;         /* distance 0: four subject radii */
    int shadows, resolution, samples;
    float blur;
} coil_light_rig;

/* At WorldEnd: places a pending LightRig around the subject. */
coil_status coil_rig_resolve(struct coil_parser *p);

#endif
