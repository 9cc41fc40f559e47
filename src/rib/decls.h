/* Parameter declarations (RenderMan Interface 3.2, section 4 "Declare" and
 * appendix C): the standard names (RI table 5.1, the standard shaders' and
 * coil's own parameters) and those a file declares, newest first. */
#ifndef COIL_RIB_DECLS_H
#define COIL_RIB_DECLS_H

#include <stddef.h>

#include "coil/shader.h"
#include "util/mem.h"

/* A parameter type as declared: "[class] type[n]". */
typedef struct coil_decl {
    const char *name;
    coil_param_class storage;
    coil_param_type type;
    int size;                  /* floats (or strings) per element: float 1, color 3, hpoint 4, matrix 16, times n */
} coil_decl;

/* The declarations made by Declare in one load. */
typedef struct coil_decl_table {
    coil_decl *items;
    int count;
    size_t cap;
} coil_decl_table;

void coil_decl_table_free(coil_decl_table *table);
/* Adds a declaration (name already owned by the caller); 0 when out of memory. */
int coil_decl_table_add(coil_decl_table *table, const coil_decl *decl);

/* A declaration by name: Declare'd (newest first), then standard; NULL if
 * unknown. *tmp holds a standard one. */
const coil_decl *coil_decl_find(const coil_decl_table *table, const char *name, coil_decl *tmp);

/* Parses "[class] type[n]" (want_name 0) or "[class] type[n] name"
 * (want_name 1: *name and *name_len point into text). Returns 0 and writes
 * a reason into err when it is not a declaration. */
int coil_decl_parse(const char *text, int want_name, coil_decl *out, const char **name, size_t *name_len,
                    char *err, size_t errlen);

#endif
