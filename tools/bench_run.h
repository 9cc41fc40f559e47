/* coil-bench's run: what BENCH / BENCH_FIGS asked for, the report being
 * gathered, progress on stdout, and the sections (bench_sections.def). */
#ifndef COIL_TOOLS_BENCH_RUN_H
#define COIL_TOOLS_BENCH_RUN_H

#include <stdio.h>

#include "bench_harness.h"

typedef struct bench_run {
    int full;                  /* BENCH=full: thesis-sized images, more points and runs */
    int smoke;                 /* --smoke: one tiny figure, for make test */
    int runs;                  /* timing runs a point (k) */
    int xres, yres;            /* image size of the curly figures */
    int sxres, syres;          /* the straight-hair, braid and rendering figures': the thesis's 640x480
                                  in quick runs too (at small sizes the fixed-size shadow maps
                                  outweigh what those figures vary) */
    const char *figs;          /* BENCH_FIGS (NULL: everything) */
    const char *outdir;        /* out/bench */
    const char *reference;     /* --reference: an older coil to time the frame workload against */
    double t0;                 /* start, wall clock */
    char *text;                /* report sections, as written */
    size_t text_len;
    FILE *text_f;
    bench_finding *findings;
    int nfindings, findings_cap;
    int nfigures;
    int failures;              /* files not written */
} bench_run;

/* 1 if BENCH_FIGS selects figure or section `id`. */
int bench_wants(const bench_run *r, const char *id);
/* A line of progress on stdout: elapsed time, then the text. */
void bench_progress(bench_run *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Text for the report (as markdown) and stdout. */
void bench_note(bench_run *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A finished figure: its checks, CSV and chart under outdir, its section
 * in the report, its findings kept for the summary. */
void bench_figure_done(bench_run *r, bench_figure *f);
/* "Format W H 1" for the run's image size (xres or, with thesis_size, sxres), in buf. */
const char *bench_format_line(const bench_run *r, int thesis_size, char *buf, size_t cap);

/* A section: a name for BENCH_FIGS (its figures are selected by their own
 * numbers too) and what it runs. */
typedef struct bench_section {
    const char *name;
    const char *figures;       /* the figures it makes, comma-separated ("" for none) */
    int by_default;            /* 1: runs when BENCH_FIGS is not set; 0: only when named */
    void (*run)(bench_run *r);
} bench_section;

/* Every section, declared from the one list. */
#define BENCH_SECTION(name, figures, by_default, fn) void fn(bench_run *r);
#include "bench_sections.def"
#undef BENCH_SECTION

#endif
