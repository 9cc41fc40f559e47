/* Reading scene files for the parser (rib/source.c). */
#ifndef COIL_RIB_SOURCE_H
#define COIL_RIB_SOURCE_H

#include "rib/parser.h"

/* One scene file read whole. */
typedef struct coil_source {
    char *text;                /* NUL-terminated, `length` bytes before the NUL */
    size_t length;
    const char *dir;           /* its directory, for relative paths (work arena) */
    coil_open_file id;         /* for include cycles */
} coil_source;

/* Reads `path` (`shown` as written, for messages). (line, col) is the
 * including request, where errors are reported, or 0 for the top file.
 * Refuses a file already being read (p->files) and files over the memory limit. */
coil_status coil_source_read(coil_parser *p, const char *path, const char *shown, int line, int col,
                             coil_source *out);
void coil_source_free(coil_source *source);

/* Resolves a path relative to the current file's directory (work arena);
 * NULL when out of memory. */
const char *coil_rib_resolve_path(coil_parser *p, const char *name);

#endif
