/* coil-bench: the thesis's chapter-6 timing and quality figures reproduced
 * on coil's sample scenes, each checked against the thesis's finding, and
 * the performance issues' throughput and scaling figures, all measured in
 * one run (docs/performance.md).
 *
 *   coil-bench [--full] [--figs LIST] [--out DIR]    (make bench)
 *   coil-bench --smoke [--out DIR]                   (one tiny figure, for make test)
 *   coil-bench --write-frame FILE.rib | --compare A.png B.png
 *
 * BENCH=full is --full; BENCH_FIGS=6.3,6.40 (figure numbers or section
 * names, bench_sections.def) is --figs. Writes DIR/report.md (default
 * out/bench), a CSV and a PNG chart per figure. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "bench_perf.h"
#include "bench_report.h"
#include "bench_run.h"
#include "coil/coil.h"
#include "image/image.h"

static const bench_section sections[] = {
#define BENCH_SECTION(name, figures, by_default, fn) {name, figures, by_default, fn},
#include "bench_sections.def"
#undef BENCH_SECTION
};

/* Whether BENCH_FIGS asks for the section by name or for one of its figures. */
static int section_selected(const bench_run *r, const bench_section *s)
{
    if (!r->figs || !*r->figs) return s->by_default;
    if (bench_list_has(r->figs, s->name)) return 1;
    char list[256];
    snprintf(list, sizeof list, "%s", s->figures);
    for (char *save = NULL, *id = strtok_r(list, ",", &save); id; id = strtok_r(NULL, ",", &save))
        if (bench_list_has(r->figs, id)) return 1;
    return 0;
}

/* The first item of BENCH_FIGS that names no section or figure, or NULL. */
static const char *unknown_item(const char *figs, char *buf, size_t cap)
{
    if (!figs || !*figs || strcmp(figs, "all") == 0) return NULL;
    snprintf(buf, cap, "%s", figs);
    for (char *save = NULL, *id = strtok_r(buf, ", ", &save); id; id = strtok_r(NULL, ", ", &save)) {
        int known = 0;
        for (size_t k = 0; k < sizeof sections / sizeof sections[0] && !known; k++)
            known = strcmp(sections[k].name, id) == 0 || (sections[k].figures[0] && bench_list_has(sections[k].figures, id));
        if (!known) return id;
    }
    return NULL;
}

/* mkdir -p */
static int make_dirs(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0755) != 0 && errno != EEXIST) return 0;
            *p = '/';
        }
    return mkdir(buf, 0755) == 0 || errno == EEXIST;
}

/* Mean absolute difference of two PNGs' RGBA values (0..1), to check that
 * a faster build renders the same image. */
static int compare_images(const char *a, const char *b)
{
    coil_image ia = {0}, ib = {0};
    coil_context *ctx = coil_context_new();
    if (!ctx || coil_image_read_png(ctx, a, &ia) != COIL_OK || coil_image_read_png(ctx, b, &ib) != COIL_OK) {
        fprintf(stderr, "coil-bench: %s\n", ctx ? coil_context_error(ctx) : "out of memory");
        coil_context_free(ctx);
        free(ia.rgba);
        free(ia.z);
        return 1;
    }
    coil_context_free(ctx);
    int rc = 0;
    if (ia.width != ib.width || ia.height != ib.height) {
        fprintf(stderr, "coil-bench: the images differ in size\n");
        rc = 1;
    } else {
        double sum = 0, worst = 0;
        size_t n = (size_t)ia.width * (size_t)ia.height * 4;
        for (size_t i = 0; i < n; i++) {
            double d = fabs((double)ia.rgba[i] - (double)ib.rgba[i]);
            sum += d;
            worst = d > worst ? d : worst;
        }
        printf("mean absolute difference %.6f, largest %.4f\n", sum / (double)n, worst);
    }
    free(ia.rgba);
    free(ia.z);
    free(ib.rgba);
    free(ib.z);
    return rc;
}

/* CPU seconds of this process and its children (the memory figures' forks). */
static double cpu_total(void)
{
    struct rusage self, kids;
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &kids);
    return (double)(self.ru_utime.tv_sec + self.ru_stime.tv_sec + kids.ru_utime.tv_sec + kids.ru_stime.tv_sec) +
           1e-6 * (double)(self.ru_utime.tv_usec + self.ru_stime.tv_usec + kids.ru_utime.tv_usec + kids.ru_stime.tv_usec);
}

/* report.md: the run, each section as written, the summary; through a
 * temporary file renamed into place. */
static int write_report(const bench_run *r, double seconds)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/report.md", r->outdir);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "coil-bench: cannot write %s\n", tmp);
        return 0;
    }
    fprintf(f, "# coil-bench report\n\n");
    fprintf(f, "coil %s, %ld cores, %s mode: timing images %dx%d (straight hair and rendering %dx%d), %d run%s a "
               "point (median, min–max), CPU seconds "
               "of the render on one thread unless a section says otherwise; %d figures in %.0f s (%.0f CPU s).\n\n",
            COIL_VERSION_STRING, sysconf(_SC_NPROCESSORS_ONLN), r->smoke ? "smoke" : r->full ? "full" : "quick", r->xres,
            r->yres, r->sxres, r->syres, r->runs, r->runs == 1 ? "" : "s", r->nfigures, seconds, cpu_total());
    fprintf(f, "The reference workload (the bald head, scenes/head.coil) is `load_reference_head` in tools/bench_scene.c. Polygons are "
               "the triangles and curve segments handed to the renderer.\n\n");
    if (r->text) fwrite(r->text, 1, r->text_len, f);
    if (r->nfindings) {
        fprintf(f, "## Summary\n\n");
        bench_report_summary(f, r->findings, r->nfindings);
        int holds = 0;
        for (int i = 0; i < r->nfindings; i++) holds += r->findings[i].holds;
        fprintf(f, "\n%d of %d findings hold.\n", holds, r->nfindings);
    }
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "coil-bench: cannot write %s\n", path);
        unlink(tmp);
        return 0;
    }
    printf("wrote %s\n", path);
    return 1;
}

/* --smoke: the files the run says it wrote are there and readable. */
static int smoke_check(const bench_run *r)
{
    const char *files[3] = {"report.md", "fig6_3.csv", "fig6_3.png"};
    for (int i = 0; i < 3; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", r->outdir, files[i]);
        FILE *f = fopen(path, "rb");
        if (!f) {
            fprintf(stderr, "coil-bench: --smoke wrote no %s\n", path);
            return 0;
        }
        fclose(f);
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/fig6_3.png", r->outdir);
    coil_image img = {0};
    coil_context *ctx = coil_context_new();
    int ok = ctx && coil_image_read_png(ctx, path, &img) == COIL_OK && img.width > 0;
    if (!ok) fprintf(stderr, "coil-bench: --smoke: %s is not a PNG\n", path);
    free(img.rgba);
    free(img.z);
    coil_context_free(ctx);
    return ok;
}

int main(int argc, char **argv)
{
    bench_run r = {0};
    const char *mode = getenv("BENCH");
    r.full = mode && strcmp(mode, "full") == 0;
    r.figs = getenv("BENCH_FIGS");
    r.outdir = "out/bench";
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) r.full = 0;
        else if (strcmp(argv[i], "--full") == 0) r.full = 1;
        else if (strcmp(argv[i], "--smoke") == 0) r.smoke = 1;
        else if ((strcmp(argv[i], "--figs") == 0 || strcmp(argv[i], "--only") == 0) && i + 1 < argc) r.figs = argv[++i];
        else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) r.outdir = argv[++i];
        else if (strcmp(argv[i], "--reference") == 0 && i + 1 < argc) r.reference = argv[++i];
        else if (strcmp(argv[i], "--write-frame") == 0 && i + 1 < argc) return bench_write_frame(argv[++i]);
        else if (strcmp(argv[i], "--compare") == 0 && i + 2 < argc) return compare_images(argv[i + 1], argv[i + 2]);
        else if (strcmp(argv[i], "--peak-exec") == 0 && i + 1 < argc) return bench_peak_exec(argv + i + 1);
        else if (strcmp(argv[i], "--peak-work") == 0) return bench_peak_work(argc - i - 1, argv + i + 1);
        else {
            fprintf(stderr, "usage: coil-bench [--full] [--figs 6.3,6.40,perf,...] [--out DIR] [--smoke] [--reference BIN]\n"
                            "       coil-bench --write-frame FILE.rib | --compare A.png B.png\n"
                            "sections:");
            for (size_t k = 0; k < sizeof sections / sizeof sections[0]; k++)
                fprintf(stderr, " %s%s%s%s", sections[k].name, sections[k].figures[0] ? " (" : "",
                        sections[k].figures, sections[k].figures[0] ? ")" : "");
            fprintf(stderr, "\n");
            return 2;
        }
    }
    if (r.smoke) {
        r.figs = "6.3";
        r.full = 0;
    }
    char items[512];
    const char *unknown = unknown_item(r.figs, items, sizeof items);
    if (unknown) {
        fprintf(stderr, "coil-bench: BENCH_FIGS: no figure or section '%s' (coil-bench --help lists them)\n", unknown);
        return 2;
    }
    r.runs = r.smoke ? 1 : r.full ? 5 : 3;
    r.xres = r.smoke ? 64 : r.full ? 640 : 200;
    r.yres = r.smoke ? 48 : r.full ? 480 : 150;
    r.sxres = r.smoke ? 64 : 640;
    r.syres = r.smoke ? 48 : 480;
    if (!make_dirs(r.outdir)) {
        fprintf(stderr, "coil-bench: cannot make %s: %s\n", r.outdir, strerror(errno));
        return 1;
    }
    r.text_f = open_memstream(&r.text, &r.text_len);
    if (!r.text_f) {
        fprintf(stderr, "coil-bench: out of memory\n");
        return 1;
    }
    bench_progress(&r, "coil-bench %s, %ld cores, %s, %dx%d, %d runs a point; BENCH_FIGS=%s", COIL_VERSION_STRING,
                   sysconf(_SC_NPROCESSORS_ONLN), r.smoke ? "smoke" : r.full ? "BENCH=full" : "quick", r.xres, r.yres,
                   r.runs, r.figs ? r.figs : "(all)");
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (size_t k = 0; k < sizeof sections / sizeof sections[0]; k++)
        if (section_selected(&r, &sections[k])) {
            bench_progress(&r, "section %s", sections[k].name);
            sections[k].run(&r);
        }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    fclose(r.text_f);
    r.text_f = NULL;
    double seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    int ok = write_report(&r, seconds) && r.failures == 0;
    if (ok && r.smoke) ok = smoke_check(&r);
    int holds = 0;
    for (int i = 0; i < r.nfindings; i++) holds += r.findings[i].holds;
    bench_progress(&r, "done: %d figures, %d of %d findings hold, %.0f s (%.0f CPU s)", r.nfigures, holds, r.nfindings,
                   seconds, cpu_total());
    free(r.text);
    free(r.findings);
    return ok ? 0 : 1;
}
