#include "util/parallel.h"

#include <pthread.h>
#include <stdatomic.h>
#include <unistd.h>

/* More would only queue on the cores. */
#define MAX_THREADS 64
/* Ranges per thread: curves differ in cost (those near the head collide
 * more), so threads take small ranges in turn rather than one half each. */
#define RANGES_PER_THREAD 16

int coil_parallel_thread_count(int threads)
{
    if (threads > 0) return threads > MAX_THREADS ? MAX_THREADS : threads;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : (int)n;
}

typedef struct range_queue {
    coil_range_fn fn;
    void *user;
    int n, step;
    atomic_int next;            /* first item not yet taken */
    atomic_int failed;
} range_queue;

static void *take_ranges(void *arg)
{
    range_queue *q = arg;
    for (;;) {
        int begin = atomic_fetch_add(&q->next, q->step);
        if (begin >= q->n) break;
        int end = begin + q->step < q->n ? begin + q->step : q->n;
        if (!q->fn(q->user, begin, end)) atomic_store(&q->failed, 1);
    }
    return NULL;
}

int coil_parallel(int n, int threads, int min_items, coil_range_fn fn, void *user)
{
    if (n <= 0) return 1;
    int t = coil_parallel_thread_count(threads);
    if (min_items < 1) min_items = 1;
    if (t > n / min_items) t = n / min_items;
    if (t <= 1) return fn(user, 0, n);
    range_queue q;
    q.fn = fn;
    q.user = user;
    q.n = n;
    q.step = n / (t * RANGES_PER_THREAD);
    if (q.step < min_items) q.step = min_items;
    atomic_init(&q.next, 0);
    atomic_init(&q.failed, 0);
    pthread_t ids[MAX_THREADS];
    int started = 0;
    while (started < t - 1 && pthread_create(&ids[started], NULL, take_ranges, &q) == 0) started++;
    take_ranges(&q); /* the calling thread works too, and alone if no thread started */
    for (int i = 0; i < started; i++) pthread_join(ids[i], NULL);
    return !atomic_load(&q.failed);
}
