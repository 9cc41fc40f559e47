/* The growable array: a plain pointer, a count and a capacity kept by the
 * caller, and one function that makes room.
 *
 *     coil_status st = COIL_ARRAY_RESERVE(list->items, &list->cap, list->count + 1, limit);
 *     if (st != COIL_OK) return coil_fail_alloc(ctx, st, "the light list");
 *     list->items[list->count++] = item;
 *
 * Growth at least doubles, so appending n items costs O(n) copies. util/ has
 * no context, so a failure carries no message: callers with a context turn it
 * into one with coil_fail_alloc (core/error.h). */
#ifndef COIL_UTIL_ARRAY_H
#define COIL_UTIL_ARRAY_H

#include <stddef.h>
#include "coil/coil.h"

/* Makes *cap >= need for the array whose pointer is at `items` (a T **),
 * elements of `size` bytes. New capacity: the largest of need, twice *cap
 * and 16. COIL_OK; COIL_ERROR_LIMIT when the bytes overflow size_t or exceed
 * max_bytes (0: no limit beyond size_t); COIL_ERROR_NOMEM when realloc fails.
 * On failure the array and *cap are unchanged. */
coil_status coil_array_reserve(void *items, size_t *cap, size_t need, size_t size, size_t max_bytes);

/* The same, taking the element size from the array pointer itself. */
#define COIL_ARRAY_RESERVE(array, cap, need, max_bytes) \
    coil_array_reserve(&(array), (cap), (need), sizeof *(array), (max_bytes))

#endif
