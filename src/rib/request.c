/* Looking up a request's parameters by name (rib/request.h). */
#include "rib/request.h"

#include <string.h>

const coil_param *coil_request_param(const coil_request *req, const char *name, int *index)
{
    for (int i = req->params.count - 1; i >= 0; i--)
        if (strcmp(req->params.items[i].name, name) == 0) {
            if (index) *index = i;
            return &req->params.items[i];
        }
    return NULL;
}

coil_source_pos coil_param_pos(const coil_request *req, const char *name)
{
    int index;
    if (coil_request_param(req, name, &index)) return req->param_pos[index];
    coil_source_pos here = {req->line, req->col};
    return here;
}
