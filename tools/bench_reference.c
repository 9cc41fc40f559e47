/* The frame-filling workload against a reference build of coil, side by
 * side in one run (issue 13: "at most a quarter of the time of main as it
 * was at commit 7231760, with the same image"). `make bench` builds that
 * commit into build-ref/ from the git history and passes its binary as
 * --reference; without one the section says so and is skipped.
 *
 * Both are timed as whole processes through `coil render` on 1 thread, as a
 * user runs them, in turn (A B B A ...), so that drift in the machine's
 * speed hits both alike; the ratio is taken pair by pair. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "bench_harness.h"
#include "bench_perf.h"
#include "bench_run.h"
#include "coil/coil.h"
#include "image/image.h"

/* The peers, as it measured them against commit 7231760's 5.7 s on
 * the same scene: another REYES renderer 33 s, Blender's Cycles 41 s. */
#define PEER_REYES_OVER_REFERENCE (33.0 / 5.7)
#define PEER_CYCLES_OVER_REFERENCE (41.0 / 5.7)

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Runs `exe render scene --threads n --quiet -o out` as a fresh process:
 * its CPU seconds (user + system) and wall clock (either may be NULL).
 * Returns 0 if it could not run or failed. */
static int run_render(const char *exe, const char *scene, const char *out, const char *threads, double *cpu,
                      double *wall)
{
    /* execv's argument array is not const, though it leaves the strings as they are */
    char *argv[] = {(char *)exe, "render", (char *)scene, "--threads", (char *)threads, "--quiet", "-o", (char *)out, NULL};
    struct rusage ru;
    double t0 = now_seconds();
    if (!bench_run_quiet(argv, &ru)) return 0;
    if (wall) *wall = now_seconds() - t0;
    if (cpu)
        *cpu = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    return 1;
}

/* This build's coil: beside tools/, where coil-bench runs from. */
static int own_coil(char *buf, size_t cap)
{
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return 0;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash) return 0;
    *slash = '\0';
    slash = strrchr(exe, '/');
    if (!slash) return 0;
    *slash = '\0';
    return snprintf(buf, cap, "%s/coil", exe) < (int)cap;
}

/* Mean absolute difference of two EXRs' RGBA values, or -1. */
static double mean_difference(const char *a, const char *b)
{
    coil_context *ctx = coil_context_new();
    coil_image ia = {0}, ib = {0};
    double mean = -1;
    if (ctx && coil_image_read_exr(ctx, a, &ia) == COIL_OK && coil_image_read_exr(ctx, b, &ib) == COIL_OK &&
        ia.width == ib.width && ia.height == ib.height) {
        double sum = 0;
        size_t n = (size_t)ia.width * (size_t)ia.height * 4;
        for (size_t i = 0; i < n; i++) sum += fabs((double)ia.rgba[i] - (double)ib.rgba[i]);
        mean = sum / (double)n;
    }
    free(ia.rgba);
    free(ia.z);
    free(ib.rgba);
    free(ib.z);
    coil_context_free(ctx);
    return mean;
}

void bench_section_reference(bench_run *r)
{
    if (!r->reference) {
        bench_note(r, "reference: skipped (no reference build: `make bench` builds commit 7231760 into build-ref/"
                      " from the git history, or pass --reference BIN)\n");
        return;
    }
    char coil[PATH_MAX], scene[PATH_MAX], out_now[PATH_MAX], out_ref[PATH_MAX];
    if (!own_coil(coil, sizeof coil) || access(coil, X_OK) != 0) {
        bench_note(r, "reference: skipped (this build's coil is not beside coil-bench)\n");
        return;
    }
    snprintf(scene, sizeof scene, "%s/frame.rib", r->outdir);
    char exr_now[PATH_MAX], exr_ref[PATH_MAX];
    snprintf(out_now, sizeof out_now, "%s/frame-now.png", r->outdir);
    snprintf(out_ref, sizeof out_ref, "%s/frame-reference.png", r->outdir);
    snprintf(exr_now, sizeof exr_now, "%s/frame-now.exr", r->outdir);
    snprintf(exr_ref, sizeof exr_ref, "%s/frame-reference.exr", r->outdir);
    if (bench_write_frame(scene) != 0) {
        bench_note(r, "reference: skipped (cannot write %s)\n", scene);
        r->failures++;
        return;
    }
    enum { MAX_RUNS = 15 };
    int runs = r->full ? 15 : 9;
    double now[MAX_RUNS], ref[MAX_RUNS], ratio[MAX_RUNS], now_wall[MAX_RUNS], ref_wall[MAX_RUNS], wall_ratio[MAX_RUNS];
    /* one run of each unmeasured, to EXR for the images' difference (and
     * the files into the page cache); the timed runs write PNG */
    int now_ok = run_render(coil, scene, exr_now, "1", NULL, NULL);
    int ref_ok = now_ok && run_render(r->reference, scene, exr_ref, "1", NULL, NULL);
    if (!now_ok || !ref_ok) {
        bench_note(r, "reference: FAILED: %s did not render %s\n", now_ok ? r->reference : coil, scene);
        r->failures++;
        return;
    }
    for (int i = 0; i < runs; i++) {
        /* A B, then B A: neither always runs on a machine the other warmed */
        int ok;
        if (i % 2 == 0)
            ok = run_render(coil, scene, out_now, "1", &now[i], &now_wall[i]) &&
                 run_render(r->reference, scene, out_ref, "1", &ref[i], &ref_wall[i]);
        else
            ok = run_render(r->reference, scene, out_ref, "1", &ref[i], &ref_wall[i]) &&
                 run_render(coil, scene, out_now, "1", &now[i], &now_wall[i]);
        if (!ok) {
            bench_note(r, "reference: a render failed\n");
            r->failures++;
            return;
        }
        ratio[i] = now[i] / ref[i];
        wall_ratio[i] = now_wall[i] / ref_wall[i];
    }
    double m_now = bench_median(now, runs), m_ref = bench_median(ref, runs), m_ratio, lo, hi;
    bench_stats(ratio, runs, &m_ratio, &lo, &hi);
    double diff = mean_difference(exr_now, exr_ref);
    if (diff < 0) {
        bench_note(r, "reference: FAILED: %s and %s could not be read or differ in size\n", exr_now, exr_ref);
        r->failures++;
        return;
    }
    double m_wall = bench_median(wall_ratio, runs);
    bench_note(r, "reference: the frame workload through `coil render` to PNG, 1 thread, whole process: %.3f s CPU"
                  " against %.3f s for the reference build (%s): %.3fx, pairs %.3f to %.3f (medians of %d; target"
                  " <= 0.25); wall clock %.3f s against %.3f s: %.3fx (the PNG writer runs on a thread of its own);"
                  " image mean difference (EXR) %.5f (target <= 0.002)\n",
               m_now, m_ref, r->reference, m_ratio, lo, hi, runs, bench_median(now_wall, runs),
               bench_median(ref_wall, runs), m_wall, diff);
    /* started by a fresh coil-bench, not by this one (bench_fresh_peak_kib) */
    char *args[] = {coil, "render", scene, "--threads", "2", "--quiet", "-o", out_now, NULL};
    long peak_kib = bench_fresh_peak_kib(args);
    if (peak_kib < 0) {
        bench_note(r, "          peak memory: FAILED (the 2-thread render did not finish)\n");
        r->failures++;
    } else {
        bench_note(r, "          peak memory of `coil render` (a fresh process, 2 threads): %.1f MiB (target <= 64)\n",
                   (double)peak_kib / 1024.0);
    }
    bench_note(r, "          if the reference is commit 7231760 (as make bench builds it), against the issue's peers"
                  " (their times over 7231760's as the issue measured them): 1/%.1f of the other REYES renderer's"
                  " time (target 1/25), 1/%.1f of Cycles' (target 1/30)\n",
               PEER_REYES_OVER_REFERENCE / m_ratio, PEER_CYCLES_OVER_REFERENCE / m_ratio);
}
