#include "render/grid_cache.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "util/array.h"
#include "util/lock.h"
#include "util/mem.h"
#include "util/random.h"

/* What identifies a piece: its primitive's element and its parameter
 * range (the split tree's node), and the grid it is diced into. */
typedef struct piece_key {
    const coil_primitive *prim;
    int element, mesh_face, nu, nv;
    float u0, u1, v0, v1;
} piece_key;

typedef struct entry {
    struct entry *next;     /* in its slot's chain, or in its size class's free list */
    struct entry *next_out; /* kept entries with the same last bucket */
    piece_key key;
    int last_bucket;
    int size_class;
    coil_cached_grid kept;
} entry;

/* Entries come from blocks cut from 2 MiB chunks that the cache keeps
 * until it is freed: grids are kept and dropped all through a render, and
 * through malloc the heap's top grew and was given back over and over, a
 * page fault per new page (on curly hair as much time as the sharing
 * saved). Chunks are aligned to, and asked to be, transparent huge pages
 * where the system has them: one fault a chunk, but each costs the
 * clearing of 2 MiB, so blocks are sized in quarter octaves (class c holds
 * (4 + c % 4) << (c / 4 + 6) bytes: 256, 320, 384, 448, 512, 640, ...), at
 * less than a quarter over the entry rather than up to twice it, all multiples
 * of 64 bytes, so blocks cut one after another stay aligned. */
#define CLASSES 53 /* the last, (4 << 19) bytes, is a whole chunk */
#define CHUNK_BYTES COIL_HUGE_PAGE_BYTES
#define SLOTS 16384 /* hash chains: a power of two */

struct coil_grid_cache {
    pthread_mutex_t lock;
    entry **slots;          /* SLOTS of them */
    int count;              /* buckets, in the order they are handed out */
    unsigned char *done;    /* per bucket */
    entry **last_out;       /* per bucket: the entries no bucket after it reaches */
    int finished;           /* buckets 0 .. finished - 1 are all done */
    entry *free_blocks[CLASSES];
    void **chunks;           /* the newest last */
    size_t nchunks, chunks_cap;
    size_t chunk_used;       /* bytes of the newest chunk cut into blocks */
    size_t bytes, max_bytes; /* in chunks */
    int max_points;
    coil_vec3 *unit_x;       /* max_points of (1, 0, 0): every kept grid's I */
    coil_color *opaque;      /* max_points of (1, 1, 1): the Oi of every opaque kept grid */
    uint64_t hits;
};

static size_t class_bytes(int k) { return (size_t)(4 + k % 4) << (k / 4 + 6); }

/* The smallest class that holds `bytes`, or CLASSES when none does. */
static int class_of(size_t bytes)
{
    int k = 0;
    while (k < CLASSES && class_bytes(k) < bytes) k++;
    return k;
}

/* Under the lock: a block of class k, or NULL (too big, no room, or out of memory). */
static entry *take_block(coil_grid_cache *c, int k)
{
    if (k >= CLASSES) return NULL;
    if (c->free_blocks[k]) {
        entry *e = c->free_blocks[k];
        c->free_blocks[k] = e->next;
        return e;
    }
    size_t block = class_bytes(k), at = c->chunk_used;
    if (c->nchunks == 0 || at + block > CHUNK_BYTES) {
        if (c->bytes + CHUNK_BYTES > c->max_bytes) return NULL;
        if (COIL_ARRAY_RESERVE(c->chunks, &c->chunks_cap, c->nchunks + 1, 0) != COIL_OK) return NULL;
        void *mem = coil_pages_alloc(CHUNK_BYTES); /* a huge page (util/mem.h) */
        if (!mem) return NULL;
        c->chunks[c->nchunks++] = mem;
        c->bytes += CHUNK_BYTES;
        at = 0;
    }
    c->chunk_used = at + block;
    return (entry *)((unsigned char *)c->chunks[c->nchunks - 1] + at);
}

static void give_block(coil_grid_cache *c, entry *e)
{
    e->next = c->free_blocks[e->size_class];
    c->free_blocks[e->size_class] = e;
}

static piece_key key_of(const coil_patch *p, int nu, int nv)
{
    piece_key k;
    memset(&k, 0, sizeof k); /* compared and hashed as bytes: no stray padding */
    k.prim = p->prim;
    k.element = p->element;
    k.mesh_face = p->mesh_face;
    k.nu = nu;
    k.nv = nv;
    k.u0 = p->u0;
    k.u1 = p->u1;
    k.v0 = p->v0;
    k.v1 = p->v1;
    return k;
}

/* The key's words folded by multiply-xorshift steps (util/random.h's
 * mixer): a byte-wise hash took 2% of a hair frame's render. */
static size_t hash_key(const piece_key *k)
{
    uint32_t f[4];
    memcpy(&f[0], &k->u0, sizeof f[0]);
    memcpy(&f[1], &k->u1, sizeof f[1]);
    memcpy(&f[2], &k->v0, sizeof f[2]);
    memcpy(&f[3], &k->v1, sizeof f[3]);
    uint64_t h = coil_mix64((uint64_t)(uintptr_t)k->prim ^ ((uint64_t)(uint32_t)k->element << 32));
    h = coil_mix64(h ^ ((uint64_t)f[0] << 32 | f[1]));
    h = coil_mix64(h ^ ((uint64_t)f[2] << 32 | f[3]));
    h = coil_mix64(h ^ ((uint64_t)(uint32_t)k->nu << 32 | (uint32_t)k->nv) ^ (uint64_t)k->mesh_face);
    return (size_t)h;
}

coil_grid_cache *coil_grid_cache_new(int buckets, int max_points, size_t max_bytes)
{
    if (buckets < 1 || max_points < 1) return NULL;
    coil_grid_cache *c = coil_calloc(1, sizeof *c);
    if (!c) return NULL;
    if (pthread_mutex_init(&c->lock, NULL) != 0) {
        free(c);
        return NULL;
    }
    c->slots = coil_calloc(SLOTS, sizeof *c->slots);
    c->done = coil_calloc((size_t)buckets, sizeof *c->done);
    c->last_out = coil_calloc((size_t)buckets, sizeof *c->last_out);
    c->unit_x = coil_alloc((size_t)max_points, sizeof *c->unit_x);
    c->opaque = coil_alloc((size_t)max_points, sizeof *c->opaque);
    if (!c->slots || !c->done || !c->last_out || !c->unit_x || !c->opaque) {
        coil_grid_cache_free(c);
        return NULL;
    }
    for (int k = 0; k < max_points; k++) {
        c->unit_x[k] = v3(1.0f, 0.0f, 0.0f);
        c->opaque[k] = (coil_color){1.0f, 1.0f, 1.0f};
    }
    c->max_points = max_points;
    c->count = buckets;
    c->max_bytes = max_bytes;
    return c;
}

void coil_grid_cache_free(coil_grid_cache *c)
{
    if (!c) return;
    for (size_t i = 0; i < c->nchunks; i++) coil_pages_free(c->chunks[i], CHUNK_BYTES);
    free(c->chunks);
    pthread_mutex_destroy(&c->lock);
    free(c->slots);
    free(c->done);
    free(c->last_out);
    free(c->unit_x);
    free(c->opaque);
    free(c);
}

/* Under the lock. */
static entry *lookup(coil_grid_cache *c, const piece_key *k)
{
    for (entry *e = c->slots[hash_key(k) & (SLOTS - 1)]; e; e = e->next)
        if (memcmp(&e->key, k, sizeof *k) == 0) return e;
    return NULL;
}

const coil_cached_grid *coil_grid_cache_find(coil_grid_cache *c, const coil_patch *patch, int nu, int nv, int bucket)
{
    piece_key k = key_of(patch, nu, nv);
    coil_lock_briefly_held(&c->lock);
    entry *e = lookup(c, &k);
    /* An entry whose last bucket comes before the caller's can go while
     * the caller reads it; such a grid misses the caller's bucket anyway. */
    if (e && e->last_bucket < bucket) e = NULL;
    if (e) c->hits++;
    pthread_mutex_unlock(&c->lock);
    return e ? &e->kept : NULL;
}

/* Whether every vertex's Oi is exactly (1, 1, 1). */
static int grid_opaque(const coil_grid *g)
{
    int all = 1;
    for (int i = 0; i < g->count; i++) all &= (g->Oi[i].r == 1.0f) & (g->Oi[i].g == 1.0f) & (g->Oi[i].b == 1.0f);
    return all;
}

size_t coil_grid_cache_entry_bytes(int points, int with_facing, int opaque)
{
    size_t n = points > 0 ? (size_t)points : 0;
    /* rx, ry, rz; Ci, Oi unless opaque; Ng.I's vector */
    return sizeof(entry) + n * (3 * sizeof(float) + (opaque ? 1 : 2) * sizeof(coil_color) +
                                (with_facing ? sizeof(coil_vec3) : 0));
}

size_t coil_grid_cache_block_bytes(size_t entry_bytes)
{
    int k = class_of(entry_bytes);
    return k < CLASSES ? class_bytes(k) : 0;
}

void coil_grid_cache_keep(coil_grid_cache *c, const coil_patch *patch, int nu, int nv, const coil_grid *g,
                          int with_facing, float minx, float miny, float maxx, float maxy, float zmin, int last_bucket)
{
    if (g->count < 1 || g->count > c->max_points) return;
    size_t n = (size_t)g->count;
    int opaque = grid_opaque(g);
    int size_class = class_of(coil_grid_cache_entry_bytes(g->count, with_facing, opaque));
    coil_lock_briefly_held(&c->lock);
    entry *e = take_block(c, size_class);
    pthread_mutex_unlock(&c->lock);
    if (!e) return;
    memset(e, 0, sizeof *e);
    e->key = key_of(patch, nu, nv);
    e->last_bucket = last_bucket;
    e->size_class = size_class;
    coil_grid *k = &e->kept.grid;
    k->nu = g->nu;
    k->nv = g->nv;
    k->count = k->capacity = g->count;
    /* the arrays after the entry, vectors and colours first (alignment) */
    unsigned char *p = (unsigned char *)(e + 1);
    k->Ci = (coil_color *)p;
    p += n * sizeof(coil_color);
    if (opaque) {
        k->Oi = c->opaque; /* every value 1: the same floats */
    } else {
        k->Oi = (coil_color *)p;
        p += n * sizeof(coil_color);
        memcpy(k->Oi, g->Oi, n * sizeof(coil_color));
    }
    if (with_facing) {
        k->Ng = (coil_vec3 *)p;
        p += n * sizeof(coil_vec3);
        k->I = c->unit_x;
        for (size_t i = 0; i < n; i++) k->Ng[i] = v3(v3_dot(g->Ng[i], g->I[i]), 0.0f, 0.0f);
    }
    k->rx = (float *)p;
    p += n * sizeof(float);
    k->ry = (float *)p;
    p += n * sizeof(float);
    k->rz = (float *)p;
    memcpy(k->Ci, g->Ci, n * sizeof(coil_color));
    memcpy(k->rx, g->rx, n * sizeof(float));
    memcpy(k->ry, g->ry, n * sizeof(float));
    memcpy(k->rz, g->rz, n * sizeof(float));
    e->kept.minx = minx;
    e->kept.miny = miny;
    e->kept.maxx = maxx;
    e->kept.maxy = maxy;
    e->kept.zmin = zmin;
    coil_lock_briefly_held(&c->lock);
    /* Another thread kept the same piece meanwhile (its copy is the same),
     * or the rows it reaches are done already. */
    int keep = !lookup(c, &e->key) && last_bucket >= c->finished && last_bucket < c->count;
    if (keep) {
        size_t slot = hash_key(&e->key) & (SLOTS - 1);
        e->next = c->slots[slot];
        c->slots[slot] = e;
        e->next_out = c->last_out[last_bucket];
        c->last_out[last_bucket] = e;
    } else {
        give_block(c, e);
    }
    pthread_mutex_unlock(&c->lock);
}

/* Under the lock: takes e out of its slot's chain and frees its block. */
static void drop(coil_grid_cache *c, entry *e)
{
    entry **link = &c->slots[hash_key(&e->key) & (SLOTS - 1)];
    while (*link != e) link = &(*link)->next;
    *link = e->next;
    give_block(c, e);
}

void coil_grid_cache_bucket_done(coil_grid_cache *c, int bucket)
{
    if (bucket < 0 || bucket >= c->count) return;
    coil_lock_briefly_held(&c->lock);
    c->done[bucket] = 1;
    /* Buckets finish out of order on several threads: entries go once
     * every bucket up to their last one is done. */
    while (c->finished < c->count && c->done[c->finished]) {
        for (entry *e = c->last_out[c->finished], *next; e; e = next) {
            next = e->next_out;
            drop(c, e);
        }
        c->last_out[c->finished] = NULL;
        c->finished++;
    }
    pthread_mutex_unlock(&c->lock);
}

uint64_t coil_grid_cache_hits(const coil_grid_cache *c) { return c ? c->hits : 0; }
