/* coil-bench's throughput and scaling sections (bench_perf.c). */
#ifndef COIL_TOOLS_BENCH_PERF_H
#define COIL_TOOLS_BENCH_PERF_H

/* Writes the frame-filling workload as a scene file (to time the CLI); 0 on success. */
int bench_write_frame(const char *path);
/* The straight-hair reference workload moved close enough to fill the
 * frame, as scene text (malloc'ed), or NULL. */
char *bench_frame_filling_hair(void);

/* Peak memory as a fresh process (bench_perf.c): the KiB that coil-bench
 * run with `args` (NULL-terminated) reaches, or -1; and the two modes it
 * goes through, --peak-exec PROGRAM ARGS... and --peak-work WHAT ARGS... */
long bench_fresh_peak_kib(char *const args[]);
/* Runs argv (argv[0] the program's path) with its output thrown away and
 * waits: 1 if it exited 0, with its resource use in *ru. */
struct rusage;
int bench_run_quiet(char *const argv[], struct rusage *ru);
int bench_peak_exec(char **argv);
int bench_peak_work(int argc, char **argv);

#endif
