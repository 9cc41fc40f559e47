/* Reading shader parameters by name (once per shader instance, at bind time). */
#include <string.h>

#include "coil/shader.h"

const coil_param *coil_param_find(const coil_param_list *list, const char *name)
{
    if (!list) return NULL;
    for (int i = list->count - 1; i >= 0; i--) /* the last one given wins */
        if (strcmp(list->items[i].name, name) == 0) return &list->items[i];
    return NULL;
}

static int is_numeric(const coil_param *p)
{
    return p->type != COIL_PARAM_STRING && p->floats != NULL;
}

float coil_param_float(const coil_param_list *list, const char *name, float fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 1) return fallback;
    return p->floats[0];
}

coil_color coil_param_color(const coil_param_list *list, const char *name, coil_color fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 1) return fallback;
    if (p->count < 3) {
        coil_color grey = {p->floats[0], p->floats[0], p->floats[0]};
        return grey;
    }
    coil_color c = {p->floats[0], p->floats[1], p->floats[2]};
    return c;
}

coil_vec3 coil_param_vec3(const coil_param_list *list, const char *name, coil_vec3 fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || !is_numeric(p) || p->count < 3) return fallback;
    coil_vec3 v = {p->floats[0], p->floats[1], p->floats[2]};
    return v;
}

const char *coil_param_string(const coil_param_list *list, const char *name, const char *fallback)
{
    const coil_param *p = coil_param_find(list, name);
    if (!p || p->type != COIL_PARAM_STRING || p->count < 1 || !p->strings) return fallback;
    return p->strings[0];
}
