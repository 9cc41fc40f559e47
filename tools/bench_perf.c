/* coil-bench's throughput and scaling figures (the performance issues):
 * shading and sampling rates, threads, memory, the straight-hair reference
 * workload, the frame-filling workload and its scaling; and, when named in
 * BENCH_FIGS, texture lookups and hair building. Text sections of the
 * report. */
#define _DEFAULT_SOURCE /* wait4: a child's own peak memory */
#include "bench_perf.h"

#include <errno.h>
#include <fcntl.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench_run.h"
#include "bench_scene.h"
#include "coil/coil.h"
#include "coil/texture.h"

static double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The reference workload (bench_scene.c) at xres x yres (0: its own size). */
static coil_scene *load_head(coil_context *ctx, int xres, int yres)
{
    coil_scene *scene = load_reference_head(ctx);
    if (xres > 0) {
        scene->options.xres = xres;
        scene->options.yres = yres;
    }
    return scene;
}

static coil_render_stats render_once(coil_context *ctx, const coil_scene *scene, int threads)
{
    coil_render_settings s;
    coil_render_settings_init(&s);
    s.threads = threads;
    s.write_files = 0;
    coil_render_stats st;
    if (coil_render(ctx, scene, &s, &st) != COIL_OK) {
        fprintf(stderr, "coil-bench: render failed: %s\n", coil_context_error(ctx));
        exit(1);
    }
    return st;
}

/* Shading and sampling rates from the reference head at one thread: the stage timers
 * of the renderer itself, so the figures are for real grids. */
static void bench_rates(bench_run *r)
{
    coil_context *ctx = bench_context();
    coil_scene *scene = load_head(ctx, 0, 0);
    int runs = !r->full ? 3 : 7;
    double shade[16], sample[16], seconds[16], hits[16];
    coil_render_stats st = {0};
    for (int i = 0; i < runs; i++) {
        st = render_once(ctx, scene, 1);
        shade[i] = (double)st.shaded_points / st.seconds_shade;
        sample[i] = (double)st.micropolygons / st.seconds_sample;
        seconds[i] = st.seconds_sample;
        hits[i] = (double)st.sample_hits / st.seconds_sample;
    }
    bench_note(r, "shade   : %.2f M vertices/s per thread (plastic, 3 spotlights; median of %d; target >= 5)\n",
           bench_median(shade, runs) / 1e6, runs);
    /* The sampling target (8 M micropolygons/s) was set when the head's
     * triangles were diced as collapsed quads: HEAD_MICROPOLYGONS_THEN of
     * them, about 1.9 sample hits each. Its meaning is kept by counting
     * the head's sampling in those micropolygons: the same image's hiding
     * in at most HEAD_MICROPOLYGONS_THEN / 8e6 seconds. */
    enum { HEAD_MICROPOLYGONS_THEN = 1210927 }; /* --stats of scenes/head.coil rendered by commit 7231760 */
    double t = bench_median(seconds, runs);
    bench_note(r, "sample  : the head's sampling %.3f s: %.2f M of its %llu micropolygons/s, %.1f M sample hits/s per thread "
                  "(%dx%d samples; median of %d)\n",
           t, bench_median(sample, runs) / 1e6, (unsigned long long)st.micropolygons, bench_median(hits, runs) / 1e6,
           scene->options.xsamples, scene->options.ysamples, runs);
    bench_note(r, "          in the measure the target was set in (the head as %d micropolygons): %.2f M micropolygons/s "
                  "(target >= 8)\n",
           HEAD_MICROPOLYGONS_THEN, (double)HEAD_MICROPOLYGONS_THEN / t / 1e6);
    bench_note(r, "          head: %llu grids, %llu vertices, %llu micropolygons, %llu samples\n",
           (unsigned long long)st.grids, (unsigned long long)st.shaded_points,
           (unsigned long long)st.micropolygons, (unsigned long long)st.samples);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* The peak resident memory (KiB) of the program and arguments `args`
 * (NULL-terminated; "/proc/self/exe" is coil-bench) run as a fresh
 * process, or -1. A child forked from the bench would count from the
 * bench's own size, which grows as sections run (Linux carries a forked
 * copy's high-water mark over exec too), so the program runs two steps
 * away: a fresh coil-bench (--peak-exec, a few MiB) starts it and reports
 * its ru_maxrss. */
long bench_fresh_peak_kib(char *const args[])
{
    char *argv[16] = {"coil-bench", "--peak-exec"};
    int n = 2;
    for (int i = 0; args[i] && n < 15; i++) argv[n++] = args[i];
    argv[n] = NULL;
    int fds[2];
    if (pipe(fds) != 0) return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        close(fds[0]);
        dup2(fds[1], STDOUT_FILENO);
        execv("/proc/self/exe", argv);
        _exit(127);
    }
    close(fds[1]);
    char text[64] = "";
    ssize_t got = read(fds[0], text, sizeof text - 1);
    close(fds[0]);
    int status;
    if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || got <= 0) return -1;
    text[got] = '\0';
    return strtol(text, NULL, 10);
}

int bench_run_quiet(char *const argv[], struct rusage *ru)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return 0;
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        if (null >= 0) {
            dup2(null, STDOUT_FILENO);
            dup2(null, STDERR_FILENO);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    int status, got;
    while ((got = wait4(pid, &status, 0, ru)) < 0 && errno == EINTR) {
    }
    return got >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/* coil-bench --peak-exec PROGRAM ARGS...: runs PROGRAM (its output
 * thrown away) and prints its peak resident memory in KiB. */
int bench_peak_exec(char **argv)
{
    struct rusage ru;
    if (!bench_run_quiet(argv, &ru)) return 1;
    printf("%ld\n", ru.ru_maxrss);
    return 0;
}
/* The reference head at res x res on 2 threads. */
static void head_at(int res)
{
    coil_context *ctx = bench_context();
    coil_scene *scene = load_head(ctx, res, res);
    render_once(ctx, scene, 2);
}

/* The peak memory (KiB) of head_at(res) in a fresh process. */
static long head_peak_kib(int res)
{
    char size[16];
    snprintf(size, sizeof size, "%d", res);
    char *args[] = {"/proc/self/exe", "--peak-work", "head", size, NULL};
    return bench_fresh_peak_kib(args);
}

static void bench_memory(bench_run *r)
{
    (void)r;
    int sizes[2] = {1024, 4096};
    long small = head_peak_kib(sizes[0]), large = head_peak_kib(sizes[1]);
    bench_note(r, "memory  : head peak RSS 1024x1024 %.1f MiB, 4096x4096 %.1f MiB: ratio %.2f (target < 2)\n",
           (double)small / 1024.0, (double)large / 1024.0, (double)large / (double)small);
}

/* ---- the straight-hair reference workload (issue "straight hair") ------ */

/* A hair workload: `strands` linear curves of `segments` segments drooping
 * over a unit sphere (golden-angle roots), width 0.004, the hair shader,
 * two spotlights, 4x4 samples, gaussian 2. The straight-hair issue's
 * reference sits 4.5 units away; the frame-filling one (issue 13) is 3
 * units away, so the hair covers a 640x480 frame, and adds an ambient light. */
typedef struct hair_scene {
    int strands, segments;
    int xres, yres;
    float distance;
    int ambient;
} hair_scene;

static const hair_scene straight_reference = {7200, 20, 640, 480, 4.5f, 0};
static const hair_scene frame_filling = {7200, 20, 640, 480, 3.0f, 1};

static char *hair_workload_text(const hair_scene *h)
{
    size_t cap = (size_t)h->strands * (size_t)(h->segments + 1) * 3 * 16 + 4096;
    char *text = malloc(cap);
    if (!text) return NULL;
    size_t n = 0;
    n += (size_t)snprintf(text + n, cap - n,
                          "Format %d %d 1\nPixelSamples 4 4\nPixelFilter \"gaussian\" 2 2\n"
                          "Projection \"perspective\" \"fov\" 40\nTranslate 0 0 %g\nWorldBegin\n%s"
                          "LightSource \"spotlight\" 1 \"from\" [3 4 -5] \"to\" [0 0 0] \"intensity\" 50 "
                          "\"coneangle\" 0.6\n"
                          "LightSource \"spotlight\" 2 \"from\" [-4 2 -3] \"to\" [0 0 0] \"intensity\" 15 "
                          "\"coneangle\" 0.6 \"__nonspecular\" 1\n"
                          "Surface \"hair\" \"Kd\" 0.6 \"Ks\" 0.4\nColor [0.1 0.07 0.05]\n"
                          "Curves \"linear\" [",
                          h->xres, h->yres, (double)h->distance,
                          h->ambient ? "LightSource \"ambientlight\" 3 \"intensity\" 0.1\n" : "");
    for (int i = 0; i < h->strands; i++) n += (size_t)snprintf(text + n, cap - n, "%d ", h->segments + 1);
    n += (size_t)snprintf(text + n, cap - n, "] \"nonperiodic\" \"P\" [");
    for (int i = 0; i < h->strands; i++) {
        /* golden-angle spiral: uniform roots over the sphere */
        float z = 1.0f - 2.0f * ((float)i + 0.5f) / (float)h->strands;
        float r = sqrtf(1.0f - z * z), phi = 2.39996323f * (float)i;
        float dx = r * cosf(phi), dy = z, dz = r * sinf(phi);
        for (int k = 0; k <= h->segments; k++) {
            float t = (float)k / (float)h->segments, len = 0.35f * t;
            float x = dx * (1.0f + len), y = dy * (1.0f + len) - 0.3f * t * t, zz = dz * (1.0f + len);
            n += (size_t)snprintf(text + n, cap - n, "%.4f %.4f %.4f ", x, y, zz);
        }
    }
    snprintf(text + n, cap - n, "] \"constantwidth\" 0.004\nWorldEnd\n");
    return text;
}

static char *hair_workload(int strands, int segments)
{
    hair_scene h = straight_reference;
    h.strands = strands;
    h.segments = segments;
    return hair_workload_text(&h);
}

/* Renders the straight-hair workload (4x4, gaussian 2) on one thread;
 * returns the CPU seconds of the render. */
static double hair_render_seconds(int strands, int segments, coil_render_stats *out)
{
    char *text = hair_workload(strands, segments);
    if (!text) {
        fprintf(stderr, "coil-bench: out of memory\n");
        exit(1);
    }
    coil_context *ctx = bench_context();
    coil_scene *scene = bench_load(ctx, text, "hair-workload");
    free(text);
    coil_render_stats st;
    double t = bench_render(ctx, scene, NULL, &st, NULL);
    if (out) *out = st;
    coil_scene_free(scene);
    coil_context_free(ctx);
    return t;
}

static void bench_hair(bench_run *r)
{
    int runs = !r->full ? 1 : 3;
    double t[8];
    coil_render_stats st = {0};
    for (int i = 0; i < runs; i++) t[i] = hair_render_seconds(7200, 20, &st);
    bench_note(r, "hair    : 7,200 strands x 20 segments, 640x480, 4x4, 1 thread: %.3f CPU s (median of %d; target < 0.8)\n", bench_median(t, runs), runs);
    bench_note(r, "          %llu grids, %llu micropolygons\n", (unsigned long long)st.grids,
           (unsigned long long)st.micropolygons);
    if (!r->full) return;
    /* linearity: strands and segments, each point a median of 3 */
    int strands[3] = {1800, 3600, 7200}, segs[3] = {5, 10, 20};
    bench_note(r, "          strands:");
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < runs; i++) t[i] = hair_render_seconds(strands[k], 20, NULL);
        bench_note(r, " %d -> %.3f s", strands[k], bench_median(t, runs));
    }
    bench_note(r, "\n          segments:");
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < runs; i++) t[i] = hair_render_seconds(7200, segs[k], NULL);
        bench_note(r, " %d -> %.3f s", segs[k], bench_median(t, runs));
    }
    bench_note(r, "\n");
}

/* ---- the frame-filling hair workload (issue 13) ------------------------ */

static coil_scene *load_hair_scene(coil_context *ctx, const char *text)
{
    coil_scene *scene = NULL;
    if (!text || coil_scene_load_string(ctx, text, "frame-workload", NULL, &scene) != COIL_OK) {
        fprintf(stderr, "coil-bench: frame workload: %s\n", text ? coil_context_error(ctx) : "out of memory");
        exit(1);
    }
    return scene;
}

/* The workload's text, or exit when there was no memory for it. */
static char *need_text(char *text)
{
    if (!text) {
        fprintf(stderr, "coil-bench: out of memory for a workload\n");
        exit(1);
    }
    return text;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Seconds of loading and rendering h on `threads` threads: wall clock, or
 * with cpu set the process's CPU time (all its threads), which a busy
 * machine disturbs far less: for one thread it is the work itself. */
static double frame_time(const hair_scene *h, int threads, int cpu, coil_render_stats *out, double *load)
{
    coil_context *ctx = bench_context();
    coil_context_set_threads(ctx, threads);
    /* the scene file's text is made first: loading is reading it, as coil render does */
    char *text = hair_workload_text(h);
    double t0 = bench_now(), c0 = cpu_now();
    coil_scene *scene = load_hair_scene(ctx, text);
    double t1 = bench_now(), c1 = cpu_now();
    free(text);
    coil_render_stats st = render_once(ctx, scene, threads);
    double c2 = cpu_now();
    if (out) *out = st;
    if (load) *load = cpu ? c1 - c0 : t1 - t0;
    coil_scene_free(scene);
    coil_context_free(ctx);
    return cpu ? c2 - c0 : st.seconds_total + (t1 - t0);
}

static double frame_seconds(const hair_scene *h, int threads, coil_render_stats *out, double *load)
{
    return frame_time(h, threads, 0, out, load);
}

static double frame_cpu_seconds(const hair_scene *h, coil_render_stats *out, double *load)
{
    return frame_time(h, 1, 1, out, load);
}

/* The peak memory (KiB) of loading and rendering the frame-filling
 * workload at h's image size on 2 threads, in a fresh process. */
static long frame_peak_kib(const hair_scene *h)
{
    char xres[16], yres[16];
    snprintf(xres, sizeof xres, "%d", h->xres);
    snprintf(yres, sizeof yres, "%d", h->yres);
    char *args[] = {"/proc/self/exe", "--peak-work", "frame", xres, yres, NULL};
    return bench_fresh_peak_kib(args);
}

/* coil-bench --peak-work head RES | frame XRES YRES: the work whose peak
 * memory the perf section reports, alone in this process. */
int bench_peak_work(int argc, char **argv)
{
    if (argc == 2 && strcmp(argv[0], "head") == 0) {
        int res = atoi(argv[1]);
        head_at(res);
        return 0;
    }
    if (argc == 3 && strcmp(argv[0], "frame") == 0) {
        hair_scene h = frame_filling;
        h.xres = atoi(argv[1]);
        h.yres = atoi(argv[2]);
        frame_seconds(&h, 2, NULL, NULL);
        return 0;
    }
    fprintf(stderr, "coil-bench: --peak-work head RES | frame XRES YRES\n");
    return 2;
}

/* The scaling table: time against strands and against image size. The
 * biggest points (to 115,200 strands and 3840x2160) run with BENCH=full. */
static void frame_scaling(bench_run *r, int runs)
{
    int full = r->full;
    int strands[7] = {1800, 3600, 7200, 14400, 28800, 57600, 115200};
    int nstrands = full ? 7 : 4;
    double xs[7], ys[7], t[8];
    bench_note(r, "          scaling (1 thread, CPU seconds of load + render, medians of %d)%s\n", runs,
           full ? "" : "; the biggest points with BENCH=full");
    bench_note(r, "          strands:");
    for (int k = 0; k < nstrands; k++) {
        hair_scene h = frame_filling;
        h.strands = strands[k];
        for (int i = 0; i < runs; i++) t[i] = frame_cpu_seconds(&h, NULL, NULL);
        xs[k] = strands[k];
        ys[k] = bench_median(t, runs);
        bench_note(r, " %d -> %.3f s", strands[k], ys[k]);
        fflush(stdout);
    }
    bench_note(r, "\n          linear fit in strands: R^2 = %.4f (target >= 0.98)\n", bench_linear_fit(xs, ys, nstrands).r2);
    int sizes[4][2] = {{640, 480}, {1280, 960}, {1920, 1080}, {3840, 2160}};
    int nsizes = full ? 4 : 2;
    bench_note(r, "          image size:");
    for (int k = 0; k < nsizes; k++) {
        hair_scene h = frame_filling;
        h.xres = sizes[k][0];
        h.yres = sizes[k][1];
        for (int i = 0; i < runs; i++) t[i] = frame_cpu_seconds(&h, NULL, NULL);
        bench_note(r, " %dx%d -> %.3f s", h.xres, h.yres, bench_median(t, runs));
        fflush(stdout);
    }
    bench_note(r, "\n");
    hair_scene big = frame_filling;
    big.xres = sizes[nsizes - 1][0];
    big.yres = sizes[nsizes - 1][1];
    long small_kib = frame_peak_kib(&frame_filling);
    long big_kib = frame_peak_kib(&big);
    bench_note(r, "          peak RSS (2 threads): 640x480 %.1f MiB (target <= 64), %dx%d %.1f MiB\n",
           (double)small_kib / 1024.0, big.xres, big.yres, (double)big_kib / 1024.0);
}

static void bench_frame(bench_run *r)
{
    int runs = !r->full ? 3 : 5;
    double t1[16], t2[16], cpu[16], load[16], cover[16], filter[16];
    coil_render_stats st = {0};
    for (int i = 0; i < runs; i++) { /* interleaved, so drift hits both alike */
        cpu[i] = frame_cpu_seconds(&frame_filling, NULL, &load[i]);
        t1[i] = frame_seconds(&frame_filling, 1, &st, NULL);
        cover[i] = coil_render_stats_staged(&st) / st.seconds_total;
        filter[i] = st.seconds_filter;
        t2[i] = frame_seconds(&frame_filling, 2, NULL, NULL);
    }
    double m1 = bench_median(t1, runs), m2 = bench_median(t2, runs);
    bench_note(r, "frame   : 7,200 strands x 20 segments filling 640x480, 4x4, gaussian 2, two spotlights + ambient, hair"
           " shader (medians of %d; load + render)\n", runs);
    bench_note(r, "          1 thread %.3f s CPU (load %.3f s CPU, filter stage %.3f s); wall clock 1 thread %.3f s,"
           " 2 threads %.3f s: speed-up %.2fx (target >= 1.9)\n",
           bench_median(cpu, runs), bench_median(load, runs), bench_median(filter, runs), m1, m2, m1 / m2);
    bench_note(r, "          %llu grids, %llu micropolygons, %llu shaded points, %llu sample hits; --stats stages cover"
           " %.1f%% of the render's wall clock (target >= 95)\n",
           (unsigned long long)st.grids, (unsigned long long)st.micropolygons,
           (unsigned long long)st.shaded_points, (unsigned long long)st.sample_hits, 100.0 * bench_median(cover, runs));
    bench_note(r, "          sampling %.2f M micropolygons/s\n", (double)st.micropolygons / st.seconds_sample / 1e6);
    frame_scaling(r, !r->full ? 1 : 3);
}

/* ---- 1 against 2 threads on each hair workload -------------------------- */

/* Seconds of one load (the scene text, or the reference head when text is
 * NULL) and one render on `threads` threads, wall clock (what threads are
 * for); the render's own wall clock in *render. */
static double load_and_render(const char *text, const char *name, int threads, double *render)
{
    coil_context *ctx = bench_context();
    coil_context_set_threads(ctx, threads);
    double t0 = bench_now();
    coil_scene *scene = text ? bench_load(ctx, text, name) : load_head(ctx, 0, 0);
    double t1 = bench_now();
    coil_render_stats st = render_once(ctx, scene, threads);
    *render = st.seconds_total;
    coil_scene_free(scene);
    coil_context_free(ctx);
    return t1 - t0 + st.seconds_total;
}

/* ---- what the machine gives two threads --------------------------------- */

/* A fixed arithmetic loop in registers: where nothing is shared, not even
 * the caches or memory, two threads can gain no more than it does. */
static void *spin(void *arg)
{
    float x[16], sum = 0.0f;
    for (int i = 0; i < 16; i++) x[i] = (float)i * 1e-3f;
    for (long k = 0; k < 3000000; k++)
        for (int i = 0; i < 16; i++) x[i] = x[i] * 0.9999f + 1e-4f;
    for (int i = 0; i < 16; i++) sum += x[i];
    *(volatile float *)arg = sum;
    return NULL;
}

/* The median of v's finite values (a helper thread that could not start
 * gives NAN), NAN if there are none. */
static double finite_median(const double *v, int n)
{
    double kept[16];
    int k = 0;
    for (int i = 0; i < n && k < 16; i++)
        if (isfinite(v[i])) kept[k++] = v[i];
    return k ? bench_median(kept, k) : NAN;
}

/* The speed-up of fn on two threads at once, fn(both[0]) here and
 * fn(both[1]) on a helper, over fn(alone) by itself: 2 x alone / both;
 * NAN if the helper could not start. */
static double at_once_speedup(void *(*fn)(void *), void *alone, void *both[2])
{
    double t0 = bench_now();
    fn(alone);
    double one = bench_now() - t0;
    pthread_t t;
    t0 = bench_now();
    if (pthread_create(&t, NULL, fn, both[1]) != 0) return NAN;
    fn(both[0]);
    pthread_join(t, NULL);
    return 2.0 * one / (bench_now() - t0);
}

static double spin_speedup(void)
{
    volatile float out[3];
    void *both[2] = {(void *)&out[1], (void *)&out[2]};
    return at_once_speedup(spin, (void *)&out[0], both);
}

typedef struct render_copy {
    coil_context *ctx;
    coil_scene *scene;
} render_copy;

static void *render_copy_main(void *arg)
{
    render_copy *c = arg;
    render_once(c->ctx, c->scene, 1);
    return NULL;
}

/* Two copies of a workload rendered at once on one thread each, each copy
 * with its own context and scene, against one copy alone (each render the
 * first of its context, as in load_and_render): the speed-up the machine
 * gives this workload when the two threads share nothing but the machine
 * (its caches, memory bandwidth and clock). */
static double copies_speedup(const char *text, const char *name)
{
    render_copy c[3];
    for (int k = 0; k < 3; k++) {
        c[k].ctx = bench_context();
        coil_context_set_threads(c[k].ctx, 1);
        c[k].scene = text ? bench_load(c[k].ctx, text, name) : load_head(c[k].ctx, 0, 0);
    }
    void *both[2] = {&c[1], &c[2]};
    double speedup = at_once_speedup(render_copy_main, &c[0], both);
    for (int k = 0; k < 3; k++) {
        coil_scene_free(c[k].scene);
        coil_context_free(c[k].ctx);
    }
    return speedup;
}

/* The 2-thread speed-up of the head, the frame-filling workload and two
 * sample hairstyles, side by side: 1 and 2 threads turn about, run after
 * run, so the machine's drift hits both alike; medians of the times and
 * of the pairs' ratios, for the render and for load + render. Beside
 * them, what the machine allows: two independent copies at once, and the
 * arithmetic loop. */
static void bench_threads(bench_run *r)
{
    int runs = !r->full ? 3 : 5;
    struct {
        const char *name, *file; /* file NULL: the head, or the frame workload */
        int frame;
    } loads[4] = {{"head", NULL, 0}, {"frame", NULL, 1}, {"curly_sample", "scenes/curly_sample.coil", 0},
                  {"twists", "scenes/twists.coil", 0}};
    double spin_ratio[16];
    for (int i = 0; i < runs; i++) spin_ratio[i] = spin_speedup();
    bench_note(r, "threads : 1 against 2 threads, wall clock, interleaved, medians of %d (target >= 1.9x on each)\n", runs);
    bench_note(r, "          the machine: an arithmetic loop in registers on 2 threads %.2fx; 'copies': two 1-thread\n"
               "          renders of the workload at once, each its own context, against one alone (nothing shared\n"
               "          but the machine); 'share': the 2-thread speed-up over the copies'\n",
               finite_median(spin_ratio, runs));
    bench_note(r, "          %-13s %9s %9s %8s %8s %7s %6s | %9s %9s %8s\n", "workload", "render 1", "render 2",
               "speed-up", "pairs", "copies", "share", "+load 1", "+load 2", "speed-up");
    for (int k = 0; k < 4; k++) {
        char *text = loads[k].frame ? need_text(hair_workload_text(&frame_filling))
                     : loads[k].file ? bench_read_source(loads[k].file) : NULL;
        double r1[16], r2[16], a1[16], a2[16], ratio[16], ratio_all[16], copies[16];
        for (int i = 0; i < runs; i++) {
            a1[i] = load_and_render(text, loads[k].name, 1, &r1[i]);
            a2[i] = load_and_render(text, loads[k].name, 2, &r2[i]);
            copies[i] = copies_speedup(text, loads[k].name);
            ratio[i] = r1[i] / r2[i];
            ratio_all[i] = a1[i] / a2[i];
        }
        double m1 = bench_median(r1, runs), m2 = bench_median(r2, runs);
        double l1 = bench_median(a1, runs), l2 = bench_median(a2, runs), mc = finite_median(copies, runs);
        bench_note(r, "          %-13s %7.3f s %7.3f s %7.2fx %7.2fx %6.2fx %5.0f%% | %7.3f s %7.3f s %7.2fx (pairs %.2fx)\n",
                   loads[k].name, m1, m2, m1 / m2, bench_median(ratio, runs), mc, 100.0 * m1 / m2 / mc, l1, l2,
                   l1 / l2, bench_median(ratio_all, runs));
        fflush(stdout);
        free(text);
    }
}

/* ---- building hair: scenes/straight.coil's load on 1 and 2 threads ------ */

static double load_seconds(const char *text, int threads)
{
    coil_context *ctx = bench_context();
    coil_context_set_threads(ctx, threads);
    coil_scene *scene = NULL;
    double t0 = bench_now();
    if (coil_scene_load_string(ctx, text, "straight", NULL, &scene) != COIL_OK) {
        fprintf(stderr, "coil-bench: straight.coil: %s\n", coil_context_error(ctx));
        exit(1);
    }
    double t = bench_now() - t0;
    coil_scene_free(scene);
    coil_context_free(ctx);
    return t;
}

static void bench_hairload(bench_run *r)
{
    int runs = !r->full ? 3 : 5;
    char *text = bench_read_source("scenes/straight.coil");
    double t1[16], t2[16];
    for (int i = 0; i < runs; i++) {
        t1[i] = load_seconds(text, 1);
        t2[i] = load_seconds(text, 2);
    }
    double m1 = bench_median(t1, runs), m2 = bench_median(t2, runs);
    bench_note(r, "hairload: scenes/straight.coil loaded (hair styled, collided, duplicated, made polylines): 1 thread"
           " %.3f s, 2 threads %.3f s: speed-up %.2fx (medians of %d)\n", m1, m2, m1 / m2, runs);
    free(text);
}

static double thread_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Texture lookups through the public API on a 1024x1024 RGB texture: grids
 * of 256 points, footprints from 0.5 to 64 texels (so most lookups blend
 * two levels), 1 and 3 channels. */
static void bench_textures(bench_run *r)
{
    enum { SIZE = 1024, N = 256, ADJACENT = 64, SETS = ADJACENT + 1024 };
    coil_context *ctx = coil_context_new();
    float *pixels = malloc((size_t)SIZE * SIZE * 3 * sizeof(float));
    float *s = malloc(sizeof(float) * N * SETS * 5), *out = malloc(sizeof(float) * N * 3);
    if (!ctx || !pixels || !s || !out) {
        fprintf(stderr, "coil-bench: out of memory\n");
        exit(1);
    }
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (size_t i = 0; i < (size_t)SIZE * SIZE * 3; i++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        pixels[i] = (float)(x >> 40) / (float)(1 << 24);
    }
    if (coil_texture_register(ctx, "bench", SIZE, SIZE, 3, pixels, COIL_WRAP_PERIODIC, COIL_WRAP_PERIODIC) != COIL_OK) {
        fprintf(stderr, "coil-bench: %s\n", coil_context_error(ctx));
        exit(1);
    }
    const coil_texture *tex = NULL;
    coil_texture_open(ctx, "bench", &tex);
    /* s, t, dsu, dtv, dsv per point. Each set is a 16x16 grid as the
     * renderer makes them, neighbouring points one footprint apart; as in a
     * bucket, grids come in blocks of 4x4 adjacent ones on one surface, each
     * block at a random place with its own footprint (log-uniform in 0.5..64
     * texels) and aspect. */
    float *t = s + N * SETS, *dsu = t + N * SETS, *dtv = dsu + N * SETS, *dsv = dtv + N * SETS;
    float s0 = 0, t0 = 0, w = 0, aspect = 1;
    for (int g = 0; g < SETS; g++) {
        if (g % 16 == 0) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            s0 = (float)(x & 0xffff) / 65536.0f;
            t0 = (float)((x >> 16) & 0xffff) / 65536.0f;
            w = exp2f(-1.0f + 7.0f * (float)((x >> 32) & 0xffff) / 65536.0f) / SIZE;
            aspect = 0.3f + 0.7f * (float)((x >> 48) & 0xff) / 256.0f;
        }
        int bx = (g % 16) % 4, by = (g % 16) / 4;
        if (g >= ADJACENT) {
            /* Then 1024 grids each on its own, scattered, more than the
             * caches hold: every grid starts cold (the worst case). */
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            s0 = (float)(x & 0xffff) / 65536.0f;
            t0 = (float)((x >> 16) & 0xffff) / 65536.0f;
            bx = by = 0;
        }
        for (int i = 0; i < N; i++) {
            int k = g * N + i;
            s[k] = s0 + (float)(bx * 15 + i % 16) * w;
            t[k] = t0 + (float)(by * 15 + i / 16) * w * aspect;
            dsu[k] = w;
            dtv[k] = w * aspect;
            dsv[k] = 0.1f * w;
        }
    }
    int runs = !r->full ? 3 : 7, reps = !r->full ? 40 : 120;
    const struct {
        const char *label;
        coil_texture_filter filter;
        int channels;
        int scattered;
    } kinds[] = {
        {"trilinear, 1 channel, adjacent grids", COIL_TEXTURE_TRILINEAR, 1, 0},
        {"trilinear, 3 channels, adjacent grids", COIL_TEXTURE_TRILINEAR, 3, 0},
        {"anisotropic, 3 channels, adjacent grids", COIL_TEXTURE_ANISOTROPIC, 3, 0},
        {"trilinear, 1 channel, scattered grids", COIL_TEXTURE_TRILINEAR, 1, 1},
        {"trilinear, 3 channels, scattered grids", COIL_TEXTURE_TRILINEAR, 3, 1},
    };
    volatile float sink = 0.0f;
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        coil_texture_options opt;
        coil_texture_options_init(&opt);
        opt.filter = kinds[k].filter;
        opt.channels = kinds[k].channels;
        double rate[16];
        for (int r = 0; r < runs; r++) {
            double t0 = thread_cpu_seconds();
            int nrep = kinds[k].scattered ? 1 + reps * ADJACENT / (SETS - ADJACENT) : reps;
            for (int rep = 0; rep < nrep; rep++)
                for (int g = kinds[k].scattered ? ADJACENT : 0; g < (kinds[k].scattered ? SETS : ADJACENT); g++) {
                    size_t o = (size_t)g * N;
                    coil_texture_lookup(tex, &opt, N, s + o, t + o, dsu + o, dsv + o, dsv + o, dtv + o, out);
                    sink += out[0];
                }
            rate[r] = (double)nrep * (kinds[k].scattered ? SETS - ADJACENT : ADJACENT) * N / (thread_cpu_seconds() - t0);
        }
        bench_note(r, "textures: %.1f M lookups per CPU second, %s (1024^2 RGB, 16x16 grids, footprints 0.5-64 texels; median of %d%s)\n",
               bench_median(rate, runs) / 1e6, kinds[k].label, runs, k < 2 ? "; target >= 20" : "");
    }
    /* A shader's colour, opacity and height from one texture at the same
     * points (the cluster shader's strand maps), in one
     * coil_texture_grid_maps call per grid; each map counts as a lookup. */
    float *more = malloc(sizeof(float) * N * 2);
    if (!more) {
        fprintf(stderr, "coil-bench: out of memory\n");
        exit(1);
    }
    coil_texture_options colour, alpha, height;
    coil_texture_options_init(&colour);
    colour.channels = 3;
    coil_texture_options_init(&alpha);
    alpha.first_channel = 1;
    height = alpha;
    height.first_channel = 2;
    const coil_texture_map maps[3] = {{tex, &colour, out}, {tex, &alpha, more}, {tex, &height, more + N}};
    double rate[16];
    for (int r = 0; r < runs; r++) {
        double t0 = thread_cpu_seconds();
        for (int rep = 0; rep < reps; rep++)
            for (int g = 0; g < ADJACENT; g++) {
                size_t o = (size_t)g * N;
                coil_shading_grid grid = {.count = N, .nu = 16, .nv = 16, .s = s + o, .t = t + o};
                coil_texture_grid_maps(&grid, NULL, NULL, 3, maps);
                sink += out[0] + more[N];
            }
        rate[r] = 3.0 * reps * ADJACENT * N / (thread_cpu_seconds() - t0);
    }
    bench_note(r, "textures: %.1f M lookups per CPU second, trilinear, colour + opacity + height of one texture in one "
                  "call, adjacent grids (1024^2 RGB, 16x16 grids; median of %d)\n",
               bench_median(rate, runs) / 1e6, runs);
    free(more);
    (void)sink;
    free(pixels);
    free(s);
    free(out);
    coil_context_free(ctx);
}


/* Writes the frame-filling workload as a scene file, to time the CLI. */
int bench_write_frame(const char *path)
{
    char *text = hair_workload_text(&frame_filling);
    FILE *f = text ? fopen(path, "wb") : NULL;
    int ok = f && fputs(text, f) >= 0;
    if (f && fclose(f) != 0) ok = 0;
    free(text);
    if (!ok) fprintf(stderr, "coil-bench: cannot write %s\n", path);
    return ok ? 0 : 1;
}
/* The frame-filling workload moved closer still (the ray-tracing comparison). */
char *bench_frame_filling_hair(void)
{
    char *text = hair_workload(7200, 20);
    if (!text) return NULL;
    const char *from[1] = {"Translate 0 0 4.5"}, *to[1] = {"Translate 0 0 2.5"};
    char *moved = bench_edit(text, 1, from, to);
    free(text);
    return moved;
}

/* The hairstyle samples at their own size against the reference head, turn
 * about in the same run (CPU seconds of the render, one thread). */
static void bench_hairstyles(bench_run *r)
{
    static const char *scenes[4] = {"scenes/curly_sample.coil", "scenes/straight_sample.coil",
                                    "scenes/braid_sample.coil", "scenes/twists.coil"};
    int runs = r->full ? 3 : 1;
    bench_note(r, "styles  : each sample scene at its own size and samples against the reference head, 1 thread, CPU "
                  "seconds of the render, medians of %d (the hair issues' targets: <= 1.5 s, about 2.6x the head)\n",
               runs);
    coil_context *hctx = bench_context();
    coil_scene *head = load_reference_head(hctx);
    for (int k = 0; k < 4; k++) {
        char *text = bench_read_source(scenes[k]);
        coil_context *ctx = bench_context();
        coil_scene *scene = bench_load(ctx, text, scenes[k]);
        free(text);
        double ts[BENCH_MAX_RUNS], th[BENCH_MAX_RUNS], ratio[BENCH_MAX_RUNS];
        coil_render_stats st;
        for (int i = 0; i < runs; i++) {
            ts[i] = bench_render(ctx, scene, NULL, &st, NULL);
            coil_render_stats hs;
            th[i] = bench_render(hctx, head, NULL, &hs, NULL);
            ratio[i] = ts[i] / th[i];
        }
        bench_counts c = bench_counts_of(scene, &st);
        bench_note(r, "          %-28s %7.3f s, head %7.3f s, ratio %5.2f; %llu polygons, %llu micropolygons\n", scenes[k],
                   bench_median(ts, runs), bench_median(th, runs), bench_median(ratio, runs), c.polygons,
                   c.micropolygons);
        coil_scene_free(scene);
        coil_context_free(ctx);
    }
    coil_scene_free(head);
    coil_context_free(hctx);
}

void bench_section_perf(bench_run *r)
{
    bench_note(r, "## Throughput and scaling\n\nThe performance issues' figures, measured in this run (no peers: "
                  "none is installed).\n\n```\n");
    bench_progress(r, "perf: rates");
    bench_rates(r);
    bench_progress(r, "perf: memory");
    bench_memory(r);
    bench_progress(r, "perf: straight-hair workload");
    bench_hair(r);
    bench_progress(r, "perf: frame-filling workload");
    bench_frame(r);
    bench_progress(r, "perf: hairstyles against the reference head");
    bench_hairstyles(r);
    bench_progress(r, "perf: threads");
    bench_threads(r);
    bench_note(r, "```\n\n");
}

void bench_section_textures(bench_run *r)
{
    bench_note(r, "## Texture lookups\n\n```\n");
    bench_textures(r);
    bench_note(r, "```\n\n");
}

void bench_section_hairload(bench_run *r)
{
    bench_note(r, "## Building hair\n\n```\n");
    bench_hairload(r);
    bench_note(r, "```\n\n");
}

void bench_section_threads(bench_run *r)
{
    bench_note(r, "## Threads\n\n```\n");
    bench_threads(r);
    bench_note(r, "```\n\n");
}
