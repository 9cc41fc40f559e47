/* Checked allocation. Sizes are multiplied with overflow checks, so that an
 * absurd count from a scene file fails cleanly instead of wrapping. */
#ifndef COIL_UTIL_MEM_H
#define COIL_UTIL_MEM_H

#include <stddef.h>
#include <stdint.h>

/* 1 and *out = a*b if it fits in size_t, else 0. */
static inline int coil_mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a) return 0;
    *out = a * b;
    return 1;
}

/* malloc/calloc/realloc of count*size bytes; NULL on overflow or failure.
 * Blocks of 2 MiB or more are asked to be backed by huge pages (mem.c);
 * coil_alloc's are also aligned to 2 MiB. */
void *coil_alloc(size_t count, size_t size);
void *coil_calloc(size_t count, size_t size);
void *coil_realloc(void *p, size_t count, size_t size);
char *coil_strdup(const char *s);

/* A bump allocator: many small allocations freed together. */
typedef struct coil_arena_block coil_arena_block;
typedef struct coil_arena {
    coil_arena_block *head;
    size_t used_total;
} coil_arena;

void coil_arena_init(coil_arena *arena);
void coil_arena_free(coil_arena *arena);
/* Zeroed, 16-byte aligned memory of count*size bytes; NULL on failure. */
void *coil_arena_alloc(coil_arena *arena, size_t count, size_t size);
char *coil_arena_strdup(coil_arena *arena, const char *s);

#endif
