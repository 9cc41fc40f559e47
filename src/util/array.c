#include "util/array.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FIRST_CAPACITY 16

coil_status coil_array_reserve(void *items, size_t *cap, size_t need, size_t size, size_t max_bytes)
{
    if (need <= *cap) return COIL_OK;
    size_t grown = *cap <= SIZE_MAX / 2 ? *cap * 2 : SIZE_MAX;
    if (grown < FIRST_CAPACITY) grown = FIRST_CAPACITY;
    if (grown < need) grown = need;
    if (size == 0 || need > SIZE_MAX / size) return COIL_ERROR_LIMIT;
    size_t limit = max_bytes ? max_bytes / size : SIZE_MAX / size;
    if (need > limit) return COIL_ERROR_LIMIT;
    if (grown > limit) grown = limit; /* doubling stops at the limit, not before `need` */
    /* `items` points at a T*: read and write it as bytes, never as void*. */
    void *old;
    memcpy(&old, items, sizeof old);
    void *block = realloc(old, grown * size);
    if (!block) return COIL_ERROR_NOMEM;
    memcpy(items, &block, sizeof block);
    *cap = grown;
    return COIL_OK;
}
