/* Counter-based random numbers: a value depends only on its inputs, so
 * sample positions do not depend on bucket order or thread count. */
#ifndef COIL_RENDER_RANDOM_H
#define COIL_RENDER_RANDOM_H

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

#endif
