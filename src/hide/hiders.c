/* The hiders by name: the Hider request and the CLI's --hider share them. */
#include <string.h>

#include "coil/coil.h"

static const struct {
    const char *name;
    coil_hider hider;
} hider_names[] = {
    {"hidden", COIL_HIDER_HIDDEN},
    {"blend", COIL_HIDER_BLEND},
    {"raytrace", COIL_HIDER_RAYTRACE},
};

int coil_hider_from_name(const char *name, coil_hider *out)
{
    for (size_t i = 0; i < sizeof hider_names / sizeof hider_names[0]; i++)
        if (strcmp(name, hider_names[i].name) == 0) {
            *out = hider_names[i].hider;
            return 1;
        }
    return 0;
}

const char *coil_hider_name(coil_hider hider)
{
    for (size_t i = 0; i < sizeof hider_names / sizeof hider_names[0]; i++)
        if (hider_names[i].hider == hider) return hider_names[i].name;
    return "hidden";
}
