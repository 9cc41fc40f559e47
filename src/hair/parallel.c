#include "hair/parallel.h"

#include <pthread.h>
#include <unistd.h>

/* More would only queue on the cores. */
#define MAX_HAIR_THREADS 64

int coil_hair_thread_count(int threads)
{
    if (threads > 0) return threads > MAX_HAIR_THREADS ? MAX_HAIR_THREADS : threads;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > MAX_HAIR_THREADS ? MAX_HAIR_THREADS : (int)n;
}

typedef struct range_job {
    coil_hair_range_fn fn;
    void *user;
    int begin, end;
    int ok;
} range_job;

static void *run_range(void *arg)
{
    range_job *r = arg;
    r->ok = r->fn(r->user, r->begin, r->end);
    return NULL;
}

int coil_hair_parallel(int n, int threads, int min_items, coil_hair_range_fn fn, void *user)
{
    if (n <= 0) return 1;
    int t = coil_hair_thread_count(threads);
    if (min_items < 1) min_items = 1;
    if (t > n / min_items) t = n / min_items;
    if (t <= 1) return fn(user, 0, n);
    range_job jobs[MAX_HAIR_THREADS];
    pthread_t ids[MAX_HAIR_THREADS];
    int started[MAX_HAIR_THREADS];
    for (int i = 0; i < t; i++) {
        jobs[i] = (range_job){fn, user, (int)((long long)n * i / t), (int)((long long)n * (i + 1) / t), 0};
        started[i] = i > 0 && pthread_create(&ids[i], NULL, run_range, &jobs[i]) == 0;
    }
    run_range(&jobs[0]);
    int ok = jobs[0].ok;
    for (int i = 1; i < t; i++) {
        if (started[i]) pthread_join(ids[i], NULL);
        else run_range(&jobs[i]);
        ok &= jobs[i].ok;
    }
    return ok;
}
