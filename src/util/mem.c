/* madvise()'s MADV_HUGEPAGE is Linux's, outside POSIX. */
#if defined(__linux__)
#define _DEFAULT_SOURCE
#endif
#include "util/mem.h"

#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

void *coil_alloc(size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    return malloc(bytes ? bytes : 1);
}

void *coil_calloc(size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    return calloc(bytes ? bytes : 1, 1);
}

void *coil_alloc_aligned_huge(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
    void *p = NULL;
    if (bytes == 0 || posix_memalign(&p, huge, bytes) != 0) return NULL;
#if defined(MADV_HUGEPAGE)
    (void)madvise(p, bytes, MADV_HUGEPAGE); /* advice: refused, the pages are ordinary */
#endif
    return p;
}

void *coil_realloc(void *p, size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    return realloc(p, bytes ? bytes : 1);
}

char *coil_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = malloc(n);
    if (r) memcpy(r, s, n);
    return r;
}

struct coil_arena_block {
    coil_arena_block *next;
    size_t size, used;
    _Alignas(16) unsigned char data[];
};

#define ARENA_BLOCK_SIZE ((size_t)64 * 1024)

void coil_arena_init(coil_arena *arena)
{
    arena->head = NULL;
    arena->used_total = 0;
}

void coil_arena_free(coil_arena *arena)
{
    coil_arena_block *b = arena->head;
    while (b) {
        coil_arena_block *next = b->next;
        free(b);
        b = next;
    }
    arena->head = NULL;
    arena->used_total = 0;
}

void *coil_arena_alloc(coil_arena *arena, size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes) || bytes > SIZE_MAX - 64) return NULL;
    bytes = (bytes + 15) & ~(size_t)15;
    if (bytes == 0) bytes = 16;
    coil_arena_block *b = arena->head;
    if (!b || b->size - b->used < bytes) {
        size_t cap = bytes > ARENA_BLOCK_SIZE / 4 ? bytes : ARENA_BLOCK_SIZE;
        b = malloc(sizeof *b + cap);
        if (!b) return NULL;
        b->size = cap;
        b->used = 0;
        /* Keep a big one-off block behind the current block so the current
         * block's free space is not wasted. */
        if (arena->head && cap != ARENA_BLOCK_SIZE) {
            b->next = arena->head->next;
            arena->head->next = b;
        } else {
            b->next = arena->head;
            arena->head = b;
        }
    }
    void *p = b->data + b->used;
    b->used += bytes;
    arena->used_total += bytes;
    memset(p, 0, bytes);
    return p;
}

char *coil_arena_strdup(coil_arena *arena, const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = coil_arena_alloc(arena, n, 1);
    if (r) memcpy(r, s, n);
    return r;
}
