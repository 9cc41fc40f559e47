/* coil-bench: the performance figures the issues ask for, measured side by
 * side in one run and reported as medians (the machines are noisy).
 *
 *   coil-bench [--quick] [--only NAME]
 *
 * Benchmarks:
 *   shade    plastic + three spotlights on real grids: shaded vertices/s (1 thread)
 *   sample   4x4 samples: micropolygons sampled/s (1 thread)
 *   threads  the demo at 1 and 2 threads: wall time and speed-up
 *   memory   peak RSS of the demo at 1024x1024 and 4096x4096 (child processes)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "coil/coil.h"
#include "scene/scene.h"

typedef struct bench_args {
    int quick;
    const char *only;
} bench_args;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void silent(void *user, const char *msg)
{
    (void)user;
    (void)msg;
}

static coil_scene *load_demo(coil_context *ctx, int xres, int yres)
{
    coil_scene *scene = NULL;
    if (coil_scene_load_demo(ctx, &scene) != COIL_OK) {
        fprintf(stderr, "coil-bench: %s\n", coil_context_error(ctx));
        exit(1);
    }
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

/* Shading and sampling rates from the demo at one thread: the stage timers
 * of the renderer itself, so the figures are for real grids. */
static void bench_rates(const bench_args *a)
{
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = load_demo(ctx, 0, 0);
    int runs = a->quick ? 3 : 7;
    double shade[16], sample[16];
    coil_render_stats st = {0};
    for (int i = 0; i < runs; i++) {
        st = render_once(ctx, scene, 1);
        shade[i] = (double)st.shaded_points / st.seconds_shade;
        sample[i] = (double)st.micropolygons / st.seconds_sample;
    }
    printf("shade   : %.2f M vertices/s per thread (plastic, 3 spotlights; median of %d; target >= 5)\n",
           median(shade, runs) / 1e6, runs);
    printf("sample  : %.2f M micropolygons/s per thread (%dx%d samples; median of %d; target >= 3)\n",
           median(sample, runs) / 1e6, scene->options.xsamples, scene->options.ysamples, runs);
    printf("          demo: %llu grids, %llu vertices, %llu micropolygons, %llu samples\n",
           (unsigned long long)st.grids, (unsigned long long)st.shaded_points,
           (unsigned long long)st.micropolygons, (unsigned long long)st.samples);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

static void bench_threads(const bench_args *a)
{
    coil_context *ctx = coil_context_new();
    coil_context_set_warning_handler(ctx, silent, NULL);
    coil_scene *scene = load_demo(ctx, 0, 0);
    int runs = a->quick ? 3 : 5;
    double t1[16], t2[16];
    for (int i = 0; i < runs; i++) { /* interleaved, so drift hits both alike */
        t1[i] = render_once(ctx, scene, 1).seconds_total;
        t2[i] = render_once(ctx, scene, 2).seconds_total;
    }
    double m1 = median(t1, runs), m2 = median(t2, runs);
    printf("threads : demo 1 thread %.3f s, 2 threads %.3f s: speed-up %.2fx (median of %d; target >= 1.8)\n", m1,
           m2, m1 / m2, runs);
    coil_scene_free(scene);
    coil_context_free(ctx);
}

/* Peak resident memory of a child that renders the demo at res x res; the
 * child reports its own getrusage through a pipe. */
static long child_peak_kib(int res)
{
    int fds[2];
    if (pipe(fds) != 0) return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        close(fds[0]);
        coil_context *ctx = coil_context_new();
        coil_context_set_warning_handler(ctx, silent, NULL);
        coil_scene *scene = load_demo(ctx, res, res);
        render_once(ctx, scene, 2);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        long kib = ru.ru_maxrss;
        ssize_t w = write(fds[1], &kib, sizeof kib);
        _exit(w == (ssize_t)sizeof kib ? 0 : 1);
    }
    close(fds[1]);
    long kib = -1;
    if (read(fds[0], &kib, sizeof kib) != (ssize_t)sizeof kib) kib = -1;
    close(fds[0]);
    int status;
    if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    return kib;
}

static void bench_memory(const bench_args *a)
{
    (void)a;
    long small = child_peak_kib(1024), large = child_peak_kib(4096);
    printf("memory  : demo peak RSS 1024x1024 %.1f MiB, 4096x4096 %.1f MiB: ratio %.2f (target < 2)\n",
           (double)small / 1024.0, (double)large / 1024.0, (double)large / (double)small);
}

typedef struct bench {
    const char *name;
    void (*run)(const bench_args *);
} bench;

static const bench benches[] = {
    {"rates", bench_rates},
    {"threads", bench_threads},
    {"memory", bench_memory},
};

int main(int argc, char **argv)
{
    bench_args a = {0};
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) a.quick = 1;
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc) a.only = argv[++i];
        else {
            fprintf(stderr, "usage: coil-bench [--quick] [--only rates|threads|memory]\n");
            return 2;
        }
    }
    printf("coil-bench %s, %ld cores\n", COIL_VERSION_STRING, sysconf(_SC_NPROCESSORS_ONLN));
    for (size_t i = 0; i < sizeof benches / sizeof benches[0]; i++)
        if (!a.only || strcmp(a.only, benches[i].name) == 0) benches[i].run(&a);
    return 0;
}
