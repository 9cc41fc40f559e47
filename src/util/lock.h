/* Taking a mutex whose holders keep it for a moment only. */
#ifndef COIL_UTIL_LOCK_H
#define COIL_UTIL_LOCK_H

#include <pthread.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define COIL_CPU_RELAX() _mm_pause()
#elif defined(__aarch64__)
#define COIL_CPU_RELAX() __asm__ __volatile__("yield")
#else
#define COIL_CPU_RELAX() ((void)0)
#endif

/* Locks m, trying for a short while before sleeping on it. Where critical
 * sections are a hash lookup, a contended pthread_mutex_lock sleeps in the
 * kernel and is woken by the holder's unlock, both system calls far longer
 * than the wait (on the hair frame's 2 threads, 5% of the CPU time). */
static inline void coil_lock_briefly_held(pthread_mutex_t *m)
{
    for (int i = 0; i < 64; i++) {
        if (pthread_mutex_trylock(m) == 0) return;
        for (int k = 0; k < 8; k++) COIL_CPU_RELAX();
    }
    pthread_mutex_lock(m);
}

#endif
