/* coil-bench's curly-hair section (tools/bench_curly.c). */
#ifndef COIL_TOOLS_BENCH_CURLY_H
#define COIL_TOOLS_BENCH_CURLY_H

/* Prints the section; quick: fewer points and one run each. */
void coil_bench_curly(int quick);

#endif
