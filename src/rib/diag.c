/* Errors and warnings of the scene format (rib/diag.h), on the library's
 * error helpers (core/error.h). */
#include "rib/diag.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "util/array.h"
#include "util/mem.h"

static coil_status error_v(coil_parser *p, int line, int col, coil_status status, const char *request,
                           const char *fmt, va_list ap)
{
    if (!request) return coil_fail_atv(p->ctx, status, p->path, line, col, fmt, ap);
    char msg[COIL_ERROR_MAX];
    vsnprintf(msg, sizeof msg, fmt, ap);
    return coil_fail_at(p->ctx, status, p->path, line, col, "%s: %s", request, msg);
}

coil_status coil_rib_error(coil_parser *p, int line, int col, coil_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    coil_status st = error_v(p, line, col, status, NULL, fmt, ap);
    va_end(ap);
    return st;
}

coil_status coil_req_error(coil_parser *p, const coil_request *req, coil_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    coil_status st = error_v(p, req->line, req->col, status, req->name, fmt, ap);
    va_end(ap);
    return st;
}

coil_status coil_req_arg_error(coil_parser *p, const coil_request *req, int i, coil_status status,
                               const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    coil_status st = error_v(p, req->args[i].line, req->args[i].col, status, req->name, fmt, ap);
    va_end(ap);
    return st;
}

coil_status coil_req_param_error(coil_parser *p, const coil_request *req, const char *name, coil_status status,
                                 const char *fmt, ...)
{
    coil_source_pos at = {req->line, req->col};
    if (name) at = coil_param_pos(req, name);
    va_list ap;
    va_start(ap, fmt);
    coil_status st = error_v(p, at.line, at.col, status, req->name, fmt, ap);
    va_end(ap);
    return st;
}

coil_status coil_rib_context_error(coil_parser *p, int line, int col, coil_status status, const char *request)
{
    return coil_fail_locate(p->ctx, status, p->path, line, col, request);
}

coil_status coil_req_check(coil_parser *p, const coil_request *req, coil_status status)
{
    if (status == COIL_OK) return COIL_OK;
    return coil_rib_context_error(p, req->line, req->col, status, req->name);
}

static void warn_v(coil_parser *p, int line, int col, const char *fmt, va_list ap)
{
    char msg[COIL_ERROR_MAX];
    vsnprintf(msg, sizeof msg, fmt, ap);
    p->state.scene->warnings++;
    coil_warn_at(p->ctx, p->path, line, col, "%s", msg);
}

void coil_rib_warn(coil_parser *p, int line, int col, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    warn_v(p, line, col, fmt, ap);
    va_end(ap);
}

void coil_req_warn_once(coil_parser *p, const coil_request *req, const char *key, const char *fmt, ...)
{
    if (!coil_rib_first_time(p, key)) return;
    va_list ap;
    va_start(ap, fmt);
    warn_v(p, req->line, req->col, fmt, ap);
    va_end(ap);
}

int coil_rib_first_time(coil_parser *p, const char *key)
{
    if (coil_name_map_find(&p->warned, key) >= 0) return 0;
    /* Out of memory: warn again rather than fail. */
    const char *copy = coil_arena_strdup(&p->work, key);
    if (copy) (void)coil_name_map_put(&p->warned, copy, 1);
    return 1;
}
