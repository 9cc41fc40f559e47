/* coil-bench's braid and twist figures from scenes/braid_sample.coil (a row
 * of four braids; its marked HairBraid line): 6.15 time against clusters,
 * 6.17 against segments (smooth and constant shading), 6.19 against the
 * sides of twists, 6.14 quality against clusters. */
#include <stdio.h>
#include <stdlib.h>

#include "bench_run.h"
#include "bench_scene.h"

/* The sample at the run's size with n more replacements. */
static bench_point *braid_point(const bench_run *r, const char *sample, int n, const char *const *from,
                                const char *const *to, bench_series *s, double x, int runs, coil_image **img)
{
    char format[64];
    const char *f[8] = {"Format 640 480 1"}, *t[8] = {bench_format_line(r, 1, format, sizeof format)};
    for (int i = 0; i < n && i < 7; i++) f[i + 1] = from[i], t[i + 1] = to[i];
    char *text = bench_edit(sample, n + 1, f, t);
    coil_context *ctx = bench_context();
    coil_scene *scene = bench_load(ctx, text, "braid_sample");
    free(text);
    bench_point *p = bench_series_point(s, x, NULL);
    bench_time_point(p, ctx, scene, NULL, runs, img);
    coil_scene_free(scene);
    coil_context_free(ctx);
    return p;
}

/* The braids issue asks more than the thesis's "grows": time linear in
 * clusters, segments and sides (R^2 >= 0.98). Checked on each series. */
static void linear_target(bench_figure *f, const char *why_not)
{
    for (int k = 0; k < f->nseries; k++) {
        const bench_series *s = &f->s[k];
        if (s->n < 3) continue;
        double x[BENCH_MAX_POINTS], y[BENCH_MAX_POINTS];
        for (int i = 0; i < s->n; i++) {
            x[i] = s->p[i].x;
            y[i] = s->p[i].median;
        }
        bench_fit fit = bench_linear_fit(x, y, s->n);
        char what[112]; /* "linear in " + variable[48] + ": " + name[48] */
        snprintf(what, sizeof what, "linear in %s%s%s", f->variable, s->name[0] ? ": " : "", s->name);
        bench_finding *fd = bench_figure_finding(f, what, "not the thesis: the braids issue asks R^2 >= 0.98", fit.r2 >= 0.98,
                                                 "R^2 %.3f, slope %.4g s per %s", fit.r2, fit.slope, f->variable);
        if (fd && !fd->holds) snprintf(fd->why, sizeof fd->why, "%s", why_not);
    }
}

static const char *setup_fmt = "scenes/braid_sample.coil at %dx%d: four braids of five control points, 4 samples a "
                               "span, radius 0.05, 16 samples, three-point rig with shadows, the strand texture as "
                               "colour, opacity and bump map; %s";

static void fig_6_15(bench_run *r, const char *sample)
{
    bench_figure f;
    bench_figure_init(&f, "6.15", "time against clusters per braid", "clusters", BENCH_CHECK_GROWS, 0.02);
    snprintf(f.setup, sizeof f.setup, setup_fmt, r->sxres, r->syres,
             "`\"clusters\" c` (8 sides, 4 segments: 1,024 triangles a cluster).");
    snprintf(f.thesis, sizeof f.thesis, "grows with clusters (1,536 polygons a cluster)");
    bench_series *s = bench_figure_series(&f, "");
    int n = r->full ? 6 : 4;
    for (int c = 1; c <= n; c++) {
        char to[64];
        snprintf(to, sizeof to, "HairBraid \"clusters\" %d", c);
        const char *from[1] = {"HairBraid \"clusters\" 3"}, *tt[1] = {to};
        bench_progress(r, "fig 6.15: %d clusters", c);
        braid_point(r, sample, 1, from, tt, s, c, r->runs, NULL);
    }
    linear_target(&f, "noise: each cluster adds its own cylinders, so the micropolygons grow with clusters");
    snprintf(f.why_not, sizeof f.why_not, "the backdrop and shadow maps' fixed cost hides a cluster's within noise");
    bench_figure_done(r, &f);
}

static void fig_6_17(bench_run *r, const char *sample)
{
    bench_figure f;
    bench_figure_init(&f, "6.17", "time against segments per cylinder, smooth and constant shading", "segments",
                      BENCH_CHECK_GROWS, 0.02);
    snprintf(f.setup, sizeof f.setup, setup_fmt, r->sxres, r->syres,
             "3 clusters, `\"segments\" n` (n x 768 triangles a braid), `ShadingInterpolation` smooth or constant.");
    snprintf(f.thesis, sizeof f.thesis, "grows with segments; smooth shading about 3%% slower than constant");
    int n = r->full ? 6 : 3;
    for (int shading = 0; shading < 2; shading++) {
        bench_series *s = bench_figure_series(&f, shading ? "constant" : "smooth");
        for (int k = 1; k <= n; k++) {
            char to[64];
            snprintf(to, sizeof to, "\"segments\" %d\n", k);
            const char *from[2] = {"\"segments\" 4\n", "ShadingInterpolation \"smooth\""};
            const char *tt[2] = {to, "ShadingInterpolation \"constant\""};
            bench_progress(r, "fig 6.17: %d segments, %s", k, s->name);
            braid_point(r, sample, shading ? 2 : 1, from, tt, s, k, r->runs, NULL);
        }
    }
    double sum = 0;
    for (int i = 0; i < f.s[0].n; i++) sum += f.s[0].p[i].median / f.s[1].p[i].median - 1.0;
    double extra = sum / f.s[0].n;
    snprintf(f.why_not, sizeof f.why_not, "coil shades every grid vertex in both modes; constant only changes how "
             "the colours are spread over a micropolygon");
    bench_figure_finding(&f, "smooth shading costs more", "about 3% more", extra >= 0.0 && extra <= 0.10,
                         "smooth over constant: %+.1f%% (mean over segments)", 100.0 * extra);
    linear_target(&f, "REYES dices by size on screen: more segments make smaller faces of the same area, so the "
                      "micropolygons (see the counts) and the time grow far less than the polygons");
    snprintf(f.why_not, sizeof f.why_not, "the braids' fixed cost (backdrop, shadow maps) hides a segment's within noise");
    bench_figure_done(r, &f);
}

static void fig_6_19(bench_run *r, const char *sample)
{
    bench_figure f;
    bench_figure_init(&f, "6.19", "time against sides per cylinder (twists)", "sides", BENCH_CHECK_GROWS, 0.02);
    snprintf(f.setup, sizeof f.setup, setup_fmt, r->sxres, r->syres,
             "`HairTwist` of 3 clusters, 4 segments, `\"sides\" s` (s x 576 triangles a twist).");
    snprintf(f.thesis, sizeof f.thesis, "grows with sides (about 5 to 7.5 s for 1..8 sides)");
    static const int quick[] = {2, 4, 8}, full[] = {2, 3, 4, 5, 6, 7, 8};
    const int *v = r->full ? full : quick;
    int n = r->full ? 7 : 3;
    bench_series *s = bench_figure_series(&f, "");
    for (int i = 0; i < n; i++) {
        char to[64];
        snprintf(to, sizeof to, "\"sides\" %d ", v[i]);
        const char *from[3] = {"HairBraid \"clusters\"", "\"flatness\" 2 ", "\"sides\" 8 "};
        const char *tt[3] = {"HairTwist \"clusters\"", "", to};
        bench_progress(r, "fig 6.19: %d sides", v[i]);
        braid_point(r, sample, 3, from, tt, s, v[i], r->runs, NULL);
    }
    linear_target(&f, "REYES dices by size on screen: more sides make smaller faces of the same area, so the "
                      "micropolygons (see the counts) and the time level off");
    snprintf(f.why_not, sizeof f.why_not, "more sides make smaller triangles of the same screen area: the "
             "micropolygons, set by the shading rate, barely change");
    bench_figure_done(r, &f);
}

static void fig_6_14(bench_run *r, const char *sample)
{
    bench_figure f;
    bench_figure_init_quality(&f, "6.14", "image quality against clusters per braid", "clusters", 5);
    snprintf(f.setup, sizeof f.setup, setup_fmt, r->sxres, r->syres, "`\"clusters\" c`; RMSE and SSIM against 8 clusters.");
    snprintf(f.thesis, sizeof f.thesis, "at least 3 clusters; more than 5 gains nothing visible");
    bench_series tmp = {0};
    coil_image *ref = NULL;
    const char *from[1] = {"HairBraid \"clusters\" 3"};
    const char *to8[1] = {"HairBraid \"clusters\" 8"};
    bench_progress(r, "fig 6.14: reference, 8 clusters");
    braid_point(r, sample, 1, from, to8, &tmp, 8, 1, &ref);
    bench_series *s = bench_figure_series(&f, "");
    static const int full[] = {1, 2, 3, 4, 5, 6}, quick[] = {1, 3, 5, 6};
    for (int i = 0; i < (r->full ? 6 : 4); i++) {
        int c = r->full ? full[i] : quick[i];
        char to[64];
        snprintf(to, sizeof to, "HairBraid \"clusters\" %d", c);
        const char *tt[1] = {to};
        bench_progress(r, "fig 6.14: %d clusters", c);
        coil_image *img = NULL;
        bench_point *p = braid_point(r, sample, 1, from, tt, s, c, 1, &img);
        bench_point_compare(p, img, ref);
    }
    coil_image_free(ref);
    bench_figure_note(&f, "Clusters share the braid's radius: more clusters are thinner, so the image converges on "
                          "the many-cluster look.");
    bench_figure_done(r, &f);
}

void bench_section_braids(bench_run *r)
{
    char *sample = bench_read_source("scenes/braid_sample.coil");
    int all = bench_wants(r, "braids");
    if (all || bench_wants(r, "6.15")) fig_6_15(r, sample);
    if (all || bench_wants(r, "6.17")) fig_6_17(r, sample);
    if (all || bench_wants(r, "6.19")) fig_6_19(r, sample);
    if (all || bench_wants(r, "6.14")) fig_6_14(r, sample);
    free(sample);
}
