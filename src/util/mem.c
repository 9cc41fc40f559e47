/* madvise()'s MADV_HUGEPAGE and mremap() are Linux's, outside POSIX. */
#if defined(__linux__)
#define _GNU_SOURCE
#endif
#include "util/mem.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* Blocks from this size on are aligned to 2 MiB and asked to be backed by
 * transparent huge pages where the system has them: one page fault for
 * each 2 MiB instead of 512 (texture levels, curly maps, depth maps; on
 * curly hair the faults of the maps' first touch were 4% of the render). */
#define HUGE_FROM COIL_HUGE_PAGE_BYTES

static void *alloc_huge(size_t bytes)
{
    void *p = NULL;
    if (posix_memalign(&p, HUGE_FROM, bytes) != 0) return NULL;
#if defined(MADV_HUGEPAGE)
    (void)madvise(p, bytes / HUGE_FROM * HUGE_FROM, MADV_HUGEPAGE); /* advice: refused, the pages are ordinary */
#endif
    return p;
}

/* Asks for the whole 2 MiB pages inside [p, p + bytes) to be huge pages. */
static void advise_huge(void *p, size_t bytes)
{
#if defined(MADV_HUGEPAGE)
    uintptr_t lo = ((uintptr_t)p + HUGE_FROM - 1) & ~(uintptr_t)(HUGE_FROM - 1);
    uintptr_t hi = ((uintptr_t)p + bytes) & ~(uintptr_t)(HUGE_FROM - 1);
    if (p && hi > lo) (void)madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

void *coil_alloc(size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    return bytes >= HUGE_FROM ? alloc_huge(bytes) : malloc(bytes ? bytes : 1);
}

void *coil_calloc(size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    /* calloc's fresh pages are zero without being touched: the advice
     * covers the whole huge pages inside them */
    void *p = calloc(bytes ? bytes : 1, 1);
    if (bytes >= HUGE_FROM) advise_huge(p, bytes);
    return p;
}

void *coil_realloc(void *p, size_t count, size_t size)
{
    size_t bytes;
    if (!coil_mul_size(count, size, &bytes)) return NULL;
    return realloc(p, bytes ? bytes : 1);
}

/* Sanitizer builds take the pages from malloc, which the address
 * sanitizer guards. */
#if defined(__SANITIZE_ADDRESS__)
#define PAGES_FROM_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PAGES_FROM_MALLOC 1
#endif
#endif
#if !defined(__linux__) || !defined(MAP_ANONYMOUS)
#define PAGES_FROM_MALLOC 1
#endif

void *coil_pages_alloc(size_t bytes)
{
    if (bytes == 0) bytes = 1;
    if (bytes > SIZE_MAX - 2 * HUGE_FROM) return NULL;
    size_t whole = (bytes + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM;
#if defined(PAGES_FROM_MALLOC)
    (void)whole; /* the size asked: the address sanitizer then sees overruns */
    void *p = alloc_huge(bytes);
    if (p) memset(p, 0, bytes);
    return p;
#else
    /* one page more than asked, then the unaligned ends given back */
    size_t span = whole + HUGE_FROM;
    unsigned char *m = mmap(NULL, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) return NULL;
    uintptr_t at = ((uintptr_t)m + HUGE_FROM - 1) & ~(uintptr_t)(HUGE_FROM - 1);
    size_t head = at - (uintptr_t)m, tail = span - head - whole;
    if (head) (void)munmap(m, head);
    if (tail) (void)munmap((void *)(at + whole), tail);
#if defined(MADV_HUGEPAGE)
    (void)madvise((void *)at, whole, MADV_HUGEPAGE); /* advice: refused, the pages are ordinary */
#endif
    return (void *)at;
#endif
}

void coil_pages_free(void *p, size_t bytes)
{
    if (!p) return;
#if defined(PAGES_FROM_MALLOC)
    (void)bytes;
    free(p);
#else
    if (bytes == 0) bytes = 1;
    (void)munmap(p, (bytes + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM);
#endif
}

int coil_pages_worth(size_t bytes)
{
    if (bytes < HUGE_FROM / 2 || bytes > SIZE_MAX - 2 * HUGE_FROM) return 0;
    size_t whole = (bytes + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM;
    return whole - bytes <= bytes / 2;
}

void *coil_block_alloc(size_t bytes, size_t *pages)
{
    *pages = 0;
    if (!coil_pages_worth(bytes)) return calloc(bytes ? bytes : 1, 1);
    void *p = coil_pages_alloc(bytes);
    if (p) *pages = bytes;
    return p;
}

void coil_block_free(void *p, size_t pages)
{
    if (pages)
        coil_pages_free(p, pages);
    else
        free(p);
}

void *coil_block_grow(void *p, size_t *pages, size_t old_bytes, size_t new_bytes)
{
    if (p && new_bytes <= old_bytes) return p;
    if (*pages) {
        if (new_bytes <= *pages) return p; /* room already: the pages' size stays what was mapped */
        void *q = coil_pages_grow(p, *pages, new_bytes);
        if (q) *pages = new_bytes;
        return q;
    }
    if (coil_pages_worth(new_bytes)) { /* out of malloc's memory into pages */
        void *q = coil_pages_alloc(new_bytes);
        if (!q) return NULL;
        if (p) memcpy(q, p, old_bytes);
        free(p);
        *pages = new_bytes;
        return q;
    }
    return realloc(p, new_bytes ? new_bytes : 1);
}

void *coil_pages_grow(void *p, size_t old_bytes, size_t new_bytes)
{
    if (!p) return coil_pages_alloc(new_bytes);
    if (new_bytes <= old_bytes) return p;
#if !defined(PAGES_FROM_MALLOC) && defined(MREMAP_FIXED)
    size_t old_whole = (old_bytes + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM;
    if (new_bytes <= old_whole) return p; /* the pages have room already */
    if (new_bytes > SIZE_MAX - 2 * HUGE_FROM) return NULL;
    size_t new_whole = (new_bytes + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM;
    void *target = coil_pages_alloc(new_bytes);
    if (!target) return NULL;
    /* The old pages moved onto the new, aligned range: neither copied nor
     * faulted in again. A failure may already have unmapped the target,
     * so it is left alone (some address space lost, nothing else). */
    if (mremap(p, old_whole, new_whole, MREMAP_MAYMOVE | MREMAP_FIXED, target) == target) return target;
#endif
    void *q = coil_pages_alloc(new_bytes);
    if (!q) return NULL;
    memcpy(q, p, old_bytes);
    coil_pages_free(p, old_bytes);
    return q;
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
    size_t pages;            /* the block's bytes if it is pages (coil_pages_alloc), else 0 */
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
        if (b->pages)
            coil_pages_free(b, b->pages);
        else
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
        /* Whole huge pages (coil_pages_alloc), already zero, for a block
         * that rounding up to them grows by at most half (about 1.34 MiB or
         * more: a big Curves' points, a mesh's arrays), and for the standard
         * block once the arena holds 2 MiB, which is then one whole page (a
         * scene's meshes: the twists' hair): a page fault per 2 MiB, not
         * 512. What rounding adds serves the next requests when the block
         * leads (below). */
        int big = cap <= SIZE_MAX - 2 * HUGE_FROM &&
                  (coil_pages_worth(sizeof *b + cap) || (cap == ARENA_BLOCK_SIZE && arena->used_total >= HUGE_FROM));
        size_t whole = big ? (sizeof *b + cap + HUGE_FROM - 1) / HUGE_FROM * HUGE_FROM : 0;
        b = big ? coil_pages_alloc(whole) : malloc(sizeof *b + cap);
        if (!b) return NULL;
        b->pages = big ? whole : 0;
        b->size = big ? whole - sizeof *b : cap;
        b->used = 0;
        /* The block with more room left after this request leads: a big
         * one-off block goes behind the current one, so that neither's free
         * space is wasted. */
        if (arena->head && b->size - bytes < arena->head->size - arena->head->used) {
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
    if (!b->pages) memset(p, 0, bytes); /* fresh pages are zero, and a block's bytes are handed out once */
    return p;
}

char *coil_arena_strdup(coil_arena *arena, const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = coil_arena_alloc(arena, n, 1);
    if (r) memcpy(r, s, n);
    return r;
}
