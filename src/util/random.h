/* Hashing and counter-based random numbers. A value depends only on its
 * inputs, never on call order, so sample positions do not depend on bucket
 * order or thread count, and a hairstyle is the same whatever order builds
 * it. */
#ifndef COIL_UTIL_RANDOM_H
#define COIL_UTIL_RANDOM_H

#include <stddef.h>
#include <stdint.h>

/* SplitMix64's finaliser: a strong 64-bit mix. */
static inline uint64_t coil_mix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/* A float in [0, 1) from the top 24 bits. */
static inline float coil_unit_float(uint64_t h) { return (float)(h >> 40) * (1.0f / 16777216.0f); }

/* A hash of (seed, stream, i, j); streams keep the draws of different
 * operations independent. */
static inline uint64_t coil_hash4(uint64_t seed, uint64_t stream, uint64_t i, uint64_t j)
{
    uint64_t h = coil_mix64(seed ^ (stream * 0xD1B54A32D192ED03ull));
    h = coil_mix64(h ^ i);
    return coil_mix64(h ^ (j * 0x9E3779B97F4A7C15ull));
}

/* The k-th float in [0, 1) of the draw (seed, stream, i, j). */
static inline float coil_random4(uint64_t seed, uint64_t stream, uint64_t i, uint64_t j, unsigned k)
{
    return coil_unit_float(coil_mix64(coil_hash4(seed, stream, i, j) + k));
}

/* FNV-1a over bytes, for hash tables of names. */
static inline uint64_t coil_hash_bytes(const char *s, size_t len)
{
    uint64_t h = 0xCBF29CE484222325ull;
    for (size_t i = 0; i < len; i++) h = (h ^ (unsigned char)s[i]) * 0x100000001B3ull;
    return h;
}

#endif
