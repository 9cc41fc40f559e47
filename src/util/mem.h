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

/* Whole 2 MiB pages from the system, zeroed and asked to be huge pages,
 * for a render thread's big buffers (its samples, fragments, kept grids);
 * freed only by coil_pages_free with the same size. Blocks from malloc
 * come out of the calling thread's arena, whose pages fault in one at a
 * time: on curly hair about 1,700 faults a worker a render, at about 13
 * microseconds each on the machines coil is benchmarked on, where a huge
 * page costs one. NULL on overflow or failure. */
#define COIL_HUGE_PAGE_BYTES ((size_t)2 << 20)
void *coil_pages_alloc(size_t bytes);
void coil_pages_free(void *p, size_t bytes);
/* A block of `bytes` that is kept once written (texture levels): whole
 * huge pages where they are worth it (coil_pages_worth: rounding up to
 * them adds at most half, so from about 1.34 MiB on), else from malloc,
 * zeroed either way; *pages gets the pages' size or 0, which
 * coil_block_free needs. NULL on failure. */
void *coil_block_alloc(size_t bytes, size_t *pages);
void coil_block_free(void *p, size_t pages);
/* Such a block (p NULL: none yet) grown from old_bytes to new_bytes, what
 * it held kept and the rest unspecified, moved into pages once they are
 * worth it; *pages as for coil_block_alloc. NULL if out of memory, p then
 * untouched. */
void *coil_block_grow(void *p, size_t *pages, size_t old_bytes, size_t new_bytes);
int coil_pages_worth(size_t bytes);

/* p's pages grown to new_bytes, what they held kept (p NULL: new pages);
 * NULL if out of memory, p then untouched. On Linux the pages are moved,
 * not copied. */
void *coil_pages_grow(void *p, size_t old_bytes, size_t new_bytes);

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
