/* Seeded, counter-based random numbers for the hair stage (internal).
 * A value depends only on (seed, stream, i, j), never on call order, so a
 * hairstyle is the same whatever order or thread builds it. */
#ifndef COIL_HAIR_HAIR_RANDOM_H
#define COIL_HAIR_HAIR_RANDOM_H

#include <stdint.h>
#include "render/random.h"

/* Streams keep the draws of different operations independent. */
enum {
    COIL_HAIR_STREAM_DUPLICATE = 1,
    COIL_HAIR_STREAM_INTERPOLATE,
    COIL_HAIR_STREAM_PHASE,
    COIL_HAIR_STREAM_LENGTH,
    COIL_HAIR_STREAM_JITTER,
    COIL_HAIR_STREAM_COLOUR
};

static inline uint64_t coil_hair_hash(uint64_t seed, uint64_t stream, uint64_t i, uint64_t j)
{
    uint64_t h = coil_mix64(seed ^ (stream * 0xD1B54A32D192ED03ull));
    h = coil_mix64(h ^ i);
    return coil_mix64(h ^ (j * 0x9E3779B97F4A7C15ull));
}

/* The k-th float in [0, 1) of the draw (seed, stream, i, j). */
static inline float coil_hair_random(uint64_t seed, uint64_t stream, uint64_t i, uint64_t j, unsigned k)
{
    return coil_unit_float(coil_mix64(coil_hair_hash(seed, stream, i, j) + k));
}

#endif
