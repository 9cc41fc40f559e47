/* A monotonic clock for the render statistics (seconds). */
#ifndef COIL_UTIL_CLOCK_H
#define COIL_UTIL_CLOCK_H

#include <time.h>

static inline double coil_now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

#endif
