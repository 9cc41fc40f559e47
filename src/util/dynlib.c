#include "util/dynlib.h"

#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#ifdef RTLD_NODELETE
#define KEEP_LOADED RTLD_NODELETE
#else
#define KEEP_LOADED 0
#endif

void *coil_dynlib_open(const char *const *names, int nnames, const coil_dynlib_symbol *symbols, int nsymbols,
                       char *err, size_t errlen)
{
    void *handle = NULL;
    char first_error[256] = "";
    for (int i = 0; i < nnames && !handle; i++) {
        /* RTLD_LOCAL: the library's symbols stay out of the process's
         * namespace, so one opened for a render cannot capture later
         * lookups. RTLD_NODELETE: once loaded it stays, for Embree's TBB
         * keeps worker threads in its code after every device is released,
         * and unmapping it under them would crash. */
        handle = dlopen(names[i], RTLD_NOW | RTLD_LOCAL | KEEP_LOADED);
        if (!handle && i == 0) {
            const char *why = dlerror();
            snprintf(first_error, sizeof first_error, "%s", why ? why : "not found");
        }
    }
    if (!handle) {
        snprintf(err, errlen, "cannot load %s: %s", nnames > 0 ? names[0] : "a library", first_error);
        return NULL;
    }
    for (int s = 0; s < nsymbols; s++) {
        void *fn = dlsym(handle, symbols[s].name);
        if (!fn) {
            snprintf(err, errlen, "%s has no function %s (a version older than coil was built against)",
                     nnames > 0 ? names[0] : "the library", symbols[s].name);
            dlclose(handle);
            return NULL;
        }
        /* POSIX: a function's address from dlsym converts to a function
         * pointer; ISO C has no cast for it, so the bytes are copied. */
        memcpy(symbols[s].slot, &fn, sizeof fn);
    }
    return handle;
}

void coil_dynlib_close(void *handle)
{
    if (handle) dlclose(handle);
}
