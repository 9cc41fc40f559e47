/* Loops shared out over threads: hair generation and the built-in head's
 * lattice. Every user works item by item (a curve, a lattice row), each
 * item's result depending only on its own inputs and on random numbers
 * hashed from its index (util/random.h), and writes where the serial order
 * puts it, so splitting the items into contiguous ranges that threads take
 * in turn gives the same results bit for bit for any thread count. */
#ifndef COIL_UTIL_PARALLEL_H
#define COIL_UTIL_PARALLEL_H

/* Work on items [begin, end); returns 0 on failure (out of memory). */
typedef int (*coil_range_fn)(void *user, int begin, int end);

/* Runs fn over [0, n) in contiguous ranges on up to `threads` threads
 * (<= 0: every core), the calling thread among them; a thread that cannot
 * be started leaves its share to the others. Ranges are at least
 * min_items long, so small inputs stay on one thread. Returns 0 if any
 * range failed. */
int coil_parallel(int n, int threads, int min_items, coil_range_fn fn, void *user);

/* The thread count `threads` (<= 0: every core) resolves to. */
int coil_parallel_thread_count(int threads);

#endif
