/* Errors and warnings of the scene format (rib/diag.h). */
#include "rib/diag.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "util/mem.h"

static coil_status error_v(coil_parser *p, int line, int col, coil_status status, const char *request,
                           const char *fmt, va_list ap)
{
    char msg[COIL_ERROR_MAX];
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (request) return coil_fail(p->ctx, status, "%s:%d:%d: error: %s: %s", p->path, line, col, request, msg);
    return coil_fail(p->ctx, status, "%s:%d:%d: error: %s", p->path, line, col, msg);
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
    char msg[COIL_ERROR_MAX];
    snprintf(msg, sizeof msg, "%s", coil_context_error(p->ctx));
    return coil_rib_error(p, line, col, status, request ? "%s: %s" : "%s%s", request ? request : "", msg);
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
    coil_warn(p->ctx, "%s:%d:%d: warning: %s", p->path, line, col, msg);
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
    for (int i = 0; i < p->nwarned; i++)
        if (strcmp(p->warned[i], key) == 0) return 0;
    if (p->nwarned == p->warned_cap) {
        int cap = p->warned_cap ? p->warned_cap * 2 : 16;
        const char **w = coil_realloc(p->warned, (size_t)cap, sizeof *w);
        if (!w) return 1; /* out of memory: warn again rather than fail */
        p->warned = w;
        p->warned_cap = cap;
    }
    const char *copy = coil_arena_strdup(&p->work, key);
    if (!copy) return 1;
    p->warned[p->nwarned++] = copy;
    return 1;
}
