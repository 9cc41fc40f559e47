/* Errors and warnings of the scene format, one family for every file of
 * src/rib/. Each error function fails the load: it writes
 * "path:line:col: error: what" into the context (core/error.h, coil_fail_at)
 * and returns `status`
 * (COIL_ERROR_INPUT for bad input, COIL_ERROR_LIMIT for sizes over coil's
 * limits, COIL_ERROR_NOMEM). Library code below (state/, shade/, hair/)
 * returns a coil_status with a message but no position; coil_req_check adds
 * the request's position to it. Warnings go to the context's warning
 * handler as "path:line:col: warning: what" and count in scene->warnings. */
#ifndef COIL_RIB_DIAG_H
#define COIL_RIB_DIAG_H

#include "core/error.h"
#include "rib/parser.h"

/* At a position of the current file. */
coil_status coil_rib_error(coil_parser *p, int line, int col, coil_status status, const char *fmt, ...)
    COIL_PRINTF(5, 6);
/* At the request, after its name: "...: error: Request: what". */
coil_status coil_req_error(coil_parser *p, const coil_request *req, coil_status status, const char *fmt, ...)
    COIL_PRINTF(4, 5);
/* At positional argument i, after the request's name. */
coil_status coil_req_arg_error(coil_parser *p, const coil_request *req, int i, coil_status status,
                               const char *fmt, ...) COIL_PRINTF(5, 6);
/* At parameter `name` (at the request when name is NULL or absent), after the request's name. */
coil_status coil_req_param_error(coil_parser *p, const coil_request *req, const char *name, coil_status status,
                                 const char *fmt, ...) COIL_PRINTF(5, 6);
/* `status` came from a function that left its message in the context:
 * COIL_OK passes through; anything else becomes that message at the
 * request, after its name. */
coil_status coil_req_check(coil_parser *p, const coil_request *req, coil_status status);
/* The same at a position, after `request` (or nothing when NULL). */
coil_status coil_rib_context_error(coil_parser *p, int line, int col, coil_status status, const char *request);

void coil_rib_warn(coil_parser *p, int line, int col, const char *fmt, ...) COIL_PRINTF(4, 5);
/* Warns at the request the first time `key` is seen in this load. */
void coil_req_warn_once(coil_parser *p, const coil_request *req, const char *key, const char *fmt, ...)
    COIL_PRINTF(4, 5);
/* Returns 1 (and remembers key) the first time key is seen in this load. */
int coil_rib_first_time(coil_parser *p, const char *key);

#endif
