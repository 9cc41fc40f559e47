/* Shared libraries opened when first needed rather than when coil is
 * loaded. Embree (with TBB) and libtiff (with the codecs it links) cost a
 * coil process about 9 ms of start-up in all, more than a small render
 * takes, and a render without rays, TIFF or hair on a head uses neither;
 * each user opens its library for itself (dlopen counts references), so
 * there is no global state. */
#ifndef COIL_UTIL_DYNLIB_H
#define COIL_UTIL_DYNLIB_H

#include <stddef.h>

/* One function to resolve: its name and where its pointer goes (the
 * address of a function pointer of the right type). */
typedef struct coil_dynlib_symbol {
    const char *name;
    void *slot;
} coil_dynlib_symbol;

/* Opens the first of the `nnames` library names that loads and resolves
 * every symbol; the handle, or NULL with a message naming the library (and
 * the missing function) in err. */
void *coil_dynlib_open(const char *const *names, int nnames, const coil_dynlib_symbol *symbols, int nsymbols,
                       char *err, size_t errlen);
void coil_dynlib_close(void *handle);

#endif
