/* coil: the command-line renderer.
 *   coil render [SCENE] [options]   render a scene file (none: the built-in demo)
 * Exit codes: 0 success, 1 render failure, 2 bad input. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/curlymap.h"
#include "cli/farm.h"
#include "coil/coil.h"

static const char usage_text[] =
    "usage: coil render [SCENE] [options]\n"
    "       coil merge TILE.exr... -o OUT        assemble render-farm tiles (docs/farm.md)\n"
    "       coil farm submit SCENE [options] | coil farm status [DIR]\n"
    "       coil curlymap PREFIX [--layers N] [--density N] [--seed S] ...\n"
    "       coil --help | --version\n"
    "\n"
    "Renders SCENE (a RIB-flavoured .coil/.rib file; none: the built-in demo).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE        write FILE instead of the scene's Display: .png, .exr or .tif\n"
    "                           (any case; other extensions are refused). A symbolic\n"
    "                           link is written through; a device is written into;\n"
    "                           a scene input, directory or FIFO is refused\n"
    "  --samples XxY            pixel samples, e.g. 4x4 (default: the scene's PixelSamples)\n"
    "  --filter NAME[:WIDTH]    box, triangle, catmull-rom, gaussian or sinc, optional width\n"
    "  --hider NAME             hidden (REYES sampling), blend or raytrace (default: the scene's Hider)\n"
    "  --raytrace-shadows       every shadow-casting light traces shadow rays instead of maps\n"
    "  --threads N              render and hair-building threads (default: all cores)\n"
    "  --seed S                 added to the sample seeds (default 0)\n"
    "  --crop X0 X1 Y0 Y1       crop window in NDC (0..1, X0 < X1, Y0 < Y1), as CropWindow\n"
    "  --max-memory SIZE        refuse requests above SIZE bytes (suffix K, M, G; default 8G)\n"
    "  --quiet                  no progress bar, no warnings\n"
    "  --stats                  print counts and the time of each stage\n"
    "  --frames N               a turntable: N frames, the camera orbiting the world's\n"
    "                           up (y) axis by 360/N degrees a frame; OUT.0001.png ...\n"
    "  --pivot X Y Z            the turntable's pivot in world space (default: the\n"
    "                           centre of the scene's hair, or of all of it)\n"
    "  --frame K | A-B          render only frame K (or A to B): the turntable's, else\n"
    "                           the scene's FrameBegin frames counted from 1\n"
    "  --passes all|depth|image depth: only frames that write zfiles, and MakeShadow;\n"
    "                           image: the others, reading maps already made\n"
    "  --tile K/N               render tile K of N (a grid of whole buckets coil\n"
    "                           chooses) into -o FILE.exr, for coil merge\n"
    "  --tiles XxY              the tile grid (with --tile K, N = X*Y)\n"
    "\n"
    "curlymap writes the curly-hair layer maps PREFIX.opacity.NN.exr and\n"
    "PREFIX.tangent.NN.exr for HairLayers \"maps\"; its options are HairLayers'\n"
    "parameters: --layers --density --curlradius --curlfrequency --strandradius\n"
    "--depth --slice --lengthvariation --resolution --seed (docs/hair-curly.md).\n"
    "\n"
    "exit status: 0 ok, 1 render failure, 2 bad input, 130 interrupted (nothing written)\n";

typedef struct cli_options {
    const char *scene;
    int quiet, stats;
    int turntable;              /* --frames N; 0: none */
    int has_pivot;
    float pivot[3];
    size_t max_memory;
    coil_render_settings settings;
} cli_options;

static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, "coil: error: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(see coil --help)\n");
    return 2;
}

static int parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return 0;
    *out = v;
    return 1;
}

/* "AsepB" (or "A" alone when sep_optional) into two integers in lo..hi
 * (B >= A when b_from_a); 0 on anything else. */
static int parse_pair(const char *s, char sep, int sep_optional, long lo, long hi, int b_from_a, long *a, long *b)
{
    char buf[64];
    if (!s || strlen(s) >= sizeof buf) return 0;
    strcpy(buf, s);
    char *mid = strchr(buf, sep);
    if (!mid && !sep_optional) return 0;
    if (mid) *mid = 0;
    if (!parse_int(buf, lo, hi, a)) return 0;
    if (!mid) {
        *b = *a;
        return 1;
    }
    return parse_int(mid + 1, b_from_a ? *a : lo, hi, b);
}

static int parse_float(const char *s, float *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return 0;
    *out = (float)v;
    return 1;
}

static int parse_size(const char *s, size_t *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || !(v > 0)) return 0;
    double mult = 1;
    if (*end == 'K' || *end == 'k') mult = 1024.0, end++;
    else if (*end == 'M' || *end == 'm') mult = 1024.0 * 1024.0, end++;
    else if (*end == 'G' || *end == 'g') mult = 1024.0 * 1024.0 * 1024.0, end++;
    if (*end == 'B' || *end == 'b') end++;
    if (*end) return 0;
    double bytes = v * mult;
    if (bytes > (double)SIZE_MAX / 2) return 0;
    *out = (size_t)bytes;
    return 1;
}

/* Returns -1 to go on, else the exit code. */
static int parse_args(int argc, char **argv, cli_options *o, char *filter_name, size_t filter_len)
{
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *next = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) {
            if (!next || !next[0]) return bad_usage("%s needs a file name", a);
            o->settings.output = next;
            i++;
        } else if (strcmp(a, "--samples") == 0) {
            long x, y;
            if (!next) return bad_usage("%s needs XxY, e.g. 4x4", a);
            if (!strchr(next, 'x')) return bad_usage("--samples wants XxY, e.g. 4x4, not '%s'", next);
            if (!parse_pair(next, 'x', 0, 1, 64, 0, &x, &y))
                return bad_usage("--samples: each count must be 1..64, not '%s'", next);
            o->settings.xsamples = (int)x;
            o->settings.ysamples = (int)y;
            i++;
        } else if (strcmp(a, "--filter") == 0) {
            if (!next || strlen(next) >= filter_len) return bad_usage("%s needs a filter name", a);
            strcpy(filter_name, next);
            char *colon = strchr(filter_name, ':');
            if (colon) {
                *colon = 0;
                float w;
                if (!parse_float(colon + 1, &w) || !(w > 0))
                    return bad_usage("--filter: bad width in '%s'", next);
                o->settings.filter_xwidth = o->settings.filter_ywidth = w;
            }
            o->settings.filter = filter_name;
            i++;
        } else if (strcmp(a, "--hider") == 0) {
            if (!next || !coil_hider_from_name(next, &o->settings.hider))
                return bad_usage("--hider needs hidden, blend or raytrace", a);
            i++;
        } else if (strcmp(a, "--raytrace-shadows") == 0) {
            o->settings.raytrace_shadows = 1;
        } else if (strcmp(a, "--threads") == 0) {
            long n;
            if (!next || !parse_int(next, 1, 256, &n)) return bad_usage("--threads needs a count 1..256", a);
            o->settings.threads = (int)n;
            i++;
        } else if (strcmp(a, "--seed") == 0) {
            char *end;
            if (!next) return bad_usage("%s needs a number", a);
            errno = 0;
            unsigned long long s = strtoull(next, &end, 10);
            if (errno || *end || end == next) return bad_usage("--seed: '%s' is not a whole number", next);
            o->settings.seed = (uint64_t)s;
            i++;
        } else if (strcmp(a, "--crop") == 0) {
            if (i + 4 >= argc) return bad_usage("%s needs four numbers: x0 x1 y0 y1", a);
            for (int k = 0; k < 4; k++)
                if (!parse_float(argv[i + 1 + k], &o->settings.crop[k]) || o->settings.crop[k] < 0 ||
                    o->settings.crop[k] > 1)
                    return bad_usage("--crop: '%s' is not a number in 0..1", argv[i + 1 + k]);
            o->settings.has_crop = 1;
            i += 4;
        } else if (strcmp(a, "--max-memory") == 0) {
            if (!next || !parse_size(next, &o->max_memory)) return bad_usage("--max-memory needs a size like 2G", a);
            i++;
        } else if (strcmp(a, "--frames") == 0) {
            long n;
            if (!next || !parse_int(next, 1, 9999, &n)) return bad_usage("%s needs a frame count 1..9999", a);
            o->turntable = (int)n;
            i++;
        } else if (strcmp(a, "--pivot") == 0) {
            if (i + 3 >= argc) return bad_usage("%s needs three numbers: x y z", a);
            for (int k = 0; k < 3; k++)
                if (!parse_float(argv[i + 1 + k], &o->pivot[k]))
                    return bad_usage("--pivot: '%s' is not a number", argv[i + 1 + k]);
            o->has_pivot = 1;
            i += 3;
        } else if (strcmp(a, "--frame") == 0) {
            long f0, f1;
            if (!parse_pair(next, '-', 1, 1, 9999, 1, &f0, &f1))
                return bad_usage("--frame wants K or A-B with 1 <= A <= B <= 9999, not '%s'", next ? next : "");
            o->settings.frame_first = (int)f0;
            o->settings.frame_last = (int)f1;
            i++;
        } else if (strcmp(a, "--passes") == 0) {
            if (next && strcmp(next, "all") == 0) o->settings.passes = COIL_PASSES_ALL;
            else if (next && strcmp(next, "depth") == 0) o->settings.passes = COIL_PASSES_DEPTH;
            else if (next && strcmp(next, "image") == 0) o->settings.passes = COIL_PASSES_IMAGE;
            else return bad_usage("%s needs all, depth or image", a);
            i++;
        } else if (strcmp(a, "--tile") == 0) {
            long k, n;
            if (!parse_pair(next, '/', 1, 1, 1 << 24, 1, &k, &n))
                return bad_usage("--tile wants K/N with 1 <= K <= N, not '%s'", next ? next : "");
            o->settings.tile = (int)k;
            o->settings.tile_count = strchr(next, '/') ? (int)n : 0;
            i++;
        } else if (strcmp(a, "--tiles") == 0) {
            long x, y;
            if (!parse_pair(next, 'x', 0, 1, 4096, 0, &x, &y))
                return bad_usage("--tiles wants XxY, each 1..4096, not '%s'", next ? next : "");
            o->settings.tiles_x = (int)x;
            o->settings.tiles_y = (int)y;
            i++;
        } else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            o->quiet = 1;
        } else if (strcmp(a, "--stats") == 0) {
            o->stats = 1;
        } else if (a[0] == '-' && a[1] != 0) {
            return bad_usage("unknown option '%s'", a);
        } else if (!o->scene) {
            o->scene = a;
        } else {
            return bad_usage("more than one scene given ('%s')", a);
        }
    }
    if (o->settings.tile > 0 && o->settings.tiles_x > 0 && o->settings.tile_count > 0 &&
        o->settings.tile_count != o->settings.tiles_x * o->settings.tiles_y)
        return bad_usage("--tile K/N and --tiles XxY disagree: N must be X*Y", "");
    if (o->settings.tile > 0 && o->settings.tiles_x == 0 && o->settings.tile_count == 0)
        return bad_usage("--tile K needs the tile count: --tile K/N or --tiles XxY", "");
    if (o->settings.tiles_x > 0 && o->settings.tile == 0)
        return bad_usage("--tiles XxY needs --tile K (which tile to render)", "");
    if (o->settings.tile > 0 && (!o->settings.output || !o->settings.output[0]))
        return bad_usage("--tile needs -o FILE.exr (where the tile goes)", "");
    if (o->turntable && o->settings.frame_last > o->turntable)
        return bad_usage("--frame: the turntable has frames 1 to --frames N only", "");
    if (o->has_pivot && !o->turntable) return bad_usage("--pivot needs --frames N (a turntable)", "");
    return -1;
}

/* Set by SIGINT, SIGTERM and SIGHUP (the terminal closed); the render stops
 * between buckets or grids and writes nothing. */
static volatile sig_atomic_t interrupted;

static void on_interrupt(int sig)
{
    (void)sig;
    interrupted = 1;
}

static void progress_bar(void *user, double fraction)
{
    (void)user;
    int width = 40, filled = (int)(fraction * width + 0.5);
    fprintf(stderr, "\r[");
    for (int i = 0; i < width; i++) fputc(i < filled ? '#' : '.', stderr);
    fprintf(stderr, "] %3d%%", (int)(fraction * 100.0 + 0.5));
    if (fraction >= 1.0) fputc('\n', stderr);
    fflush(stderr);
}

static void drop_message(void *user, const char *message)
{
    (void)user;
    (void)message;
}

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void print_stats(const coil_render_stats *s, double load)
{
    fprintf(stderr,
            "coil stats:\n"
            "  primitives     %12llu\n"
            "  splits         %12llu\n"
            "  grids          %12llu (and %llu hidden, not shaded; %llu shaded in a neighbouring bucket)\n"
            "  shaded points  %12llu\n"
            "  micropolygons  %12llu\n"
            "  samples        %12llu\n"
            "  sample hits    %12llu\n"
            "  threads        %12d\n"
            "  load           %10.3f s (reading the scene, building hair)\n"
            "  setup          %10.3f s (of which patch bounding %.3f s)\n"
            "  shadow maps    %10.3f s\n"
            "  dice           %10.3f s (summed over threads)\n"
            "  shade          %10.3f s (summed over threads)\n"
            "  sample         %10.3f s (summed over threads)\n"
            "  filter         %10.3f s (summed over threads)\n"
            "  bucket starts  %10.3f s (a worker's set-up and each bucket's sample positions; summed over threads)\n"
            "  waiting        %10.3f s (for the writer; summed over threads)\n"
            "  idle           %10.3f s (out of buckets while another thread worked; summed over threads)\n"
            "  output         %10.3f s (%.3f s of it after the last bucket)\n"
            "  total          %10.3f s (wall clock)\n",
            (unsigned long long)s->primitives, (unsigned long long)s->splits, (unsigned long long)s->grids,
            (unsigned long long)s->grids_occluded, (unsigned long long)s->grids_reused,
            (unsigned long long)s->shaded_points, (unsigned long long)s->micropolygons,
            (unsigned long long)s->samples, (unsigned long long)s->sample_hits, s->threads, load, s->seconds_setup, s->seconds_bound,
            s->seconds_shadow, s->seconds_dice, s->seconds_shade, s->seconds_sample, s->seconds_filter,
            s->seconds_bucket, s->seconds_wait, s->seconds_idle, s->seconds_output, s->seconds_output_tail,
            s->seconds_total);
    /* Output beside the workers is inside their time: only its tail counts. */
    double staged = coil_render_stats_staged(s);
    if (s->seconds_total > 0.0)
        fprintf(stderr, "  accounted      %10.1f %% of the wall clock\n", 100.0 * staged / s->seconds_total);
}

static int exit_code_for(coil_status st)
{
    return (st == COIL_ERROR_INPUT || st == COIL_ERROR_LIMIT) ? 2 : 1;
}

/* The default output name when neither -o nor a Display gives one:
 * the scene's base name with .png, in the working directory; with several
 * frames, numbered ("s.####.png": the library writes s.0001.png, ...). */
static void default_output(const char *scene, int frames, char *out, size_t len)
{
    const char *base = scene ? strrchr(scene, '/') : NULL;
    base = base ? base + 1 : scene ? scene : "demo";
    snprintf(out, len, "%s", base);
    char *dot = strrchr(out, '.');
    if (dot && dot != out) *dot = 0;
    size_t n = strlen(out);
    snprintf(out + n, len - n, frames > 1 ? ".####.png" : ".png");
}

/* FNV-1a over the scene file's bytes: with its name, what a farm tile
 * records so that tiles of an edited scene are not merged with old ones. */
static uint64_t file_digest(const char *path)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    FILE *f = path ? fopen(path, "rb") : NULL;
    if (!f) return h;
    unsigned char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        for (size_t i = 0; i < n; i++) h = (h ^ buf[i]) * 0x100000001b3ULL;
    fclose(f);
    return h;
}

/* "out.png" -> "out.0007.png" ("####" in the name is replaced instead). */
static void numbered_output(const char *base, int number, char *out, size_t len)
{
    const char *hash = strstr(base, "####");
    if (hash) {
        snprintf(out, len, "%.*s%04d%s", (int)(hash - base), base, number, hash + 4);
        return;
    }
    const char *slash = strrchr(base, '/');
    const char *dot = strrchr(base, '.');
    if (!dot || (slash && dot < slash) || dot == base || (slash && dot == slash + 1)) dot = base + strlen(base);
    snprintf(out, len, "%.*s.%04d%s", (int)(dot - base), base, number, dot);
}

static coil_status load_scene(coil_context *ctx, const cli_options *o, coil_scene **scene)
{
    coil_status st = o->scene ? coil_scene_load_file(ctx, o->scene, scene) : coil_scene_load_demo(ctx, scene);
    if (st != COIL_OK) fprintf(stderr, "%s\n", coil_context_error(ctx));
    return st;
}

/* After the built-in demo: where its image went and where to go next, for
 * the newcomer who ran `make demo` (on stderr, with coil's other notes). */
static void print_demo_note(const coil_scene *scene, const coil_render_settings *settings)
{
    const char *path = settings->output ? settings->output
                       : coil_scene_display_count(scene) > 0 ? coil_scene_display_path(scene, 0)
                                                              : settings->default_output;
    fprintf(stderr,
            "coil: the demo (cornrows on the built-in head) is in %s\n"
           "  other scenes: coil render scenes/showcase/NAME.coil -o out/NAME.png\n"
           "                (curly, straight, cornrows, twists and combined styles; ls scenes/showcase)\n"
           "                coil render scenes/head.coil (the bald head)\n"
           "  all of them:  make gallery (writes docs/gallery/)\n",
           path);
}

/* Renders a loaded scene with settings s; prints errors and statistics. */
static coil_status render_loaded(coil_context *ctx, coil_scene *scene, const cli_options *o,
                                 coil_render_settings *s, double load)
{
    char fallback[4096];
    if (!s->output) {
        int frames = coil_scene_frame_count(scene);
        default_output(o->scene, frames, fallback, sizeof fallback);
        if (!o->quiet && coil_scene_display_count(scene) == 0)
            fprintf(stderr, "coil: note: the scene has no Display; writing %s%s\n", fallback,
                    frames > 1 ? " (#### is the frame number)" : "");
        s->default_output = fallback;
    }
    coil_render_stats stats;
    coil_status st = coil_render(ctx, scene, s, &stats);
    if (st != COIL_OK) {
        fprintf(stderr, "coil: error: %s\n", coil_context_error(ctx));
    } else if (o->stats) {
        print_stats(&stats, load);
    }
    if (st == COIL_OK && !o->scene && !o->quiet) print_demo_note(scene, s);
    s->default_output = NULL;
    return st;
}

/* --frames N: one load and one render a frame, the camera orbited by
 * 360 (k - 1) / N degrees about the pivot for frame k. */
static coil_status render_turntable(coil_context *ctx, cli_options *o, const char *id)
{
    coil_scene *scene = NULL;
    double t0 = seconds_now();
    coil_status st = load_scene(ctx, o, &scene);
    if (st != COIL_OK) return st;
    double load = seconds_now() - t0;
    char base[4096];
    if (o->settings.output) snprintf(base, sizeof base, "%s", o->settings.output);
    else if (coil_scene_display_path(scene, 0)) snprintf(base, sizeof base, "%s", coil_scene_display_path(scene, 0));
    else default_output(o->scene, 1, base, sizeof base);
    if (coil_scene_image_frame_count(scene) != 1) {
        fprintf(stderr, "coil: error: a turntable turns a scene with one image frame; this one has %d\n",
                coil_scene_image_frame_count(scene));
        coil_scene_free(scene);
        return COIL_ERROR_INPUT;
    }
    if (!o->has_pivot && !coil_scene_centre(scene, o->pivot)) {
        fprintf(stderr, "coil: error: the scene has nothing to turn about (give --pivot X Y Z)\n");
        coil_scene_free(scene);
        return COIL_ERROR_INPUT;
    }
    int first = o->settings.frame_first > 0 ? o->settings.frame_first : 1;
    int last = o->settings.frame_last > 0 ? o->settings.frame_last : o->turntable;
    if (o->settings.tile > 0 && first != last) {
        fprintf(stderr, "coil: error: a tile render writes one turntable frame: choose it with --frame K\n");
        coil_scene_free(scene);
        return COIL_ERROR_INPUT;
    }
    coil_passes passes = o->settings.passes;
    if (passes == COIL_PASSES_DEPTH) {
        /* depth frames do not turn: made once for every turntable frame */
        coil_render_settings s = o->settings;
        s.frame_first = s.frame_last = 0;
        st = render_loaded(ctx, scene, o, &s, load);
        coil_scene_free(scene);
        return st;
    }
    coil_scene_free(scene);
    for (int k = first; st == COIL_OK && k <= last; k++) {
        float degrees = 360.0f * (float)(k - 1) / (float)o->turntable;
        coil_context_set_orbit(ctx, 1, degrees, o->pivot);
        t0 = seconds_now();
        st = load_scene(ctx, o, &scene);
        coil_context_set_orbit(ctx, 0, 0.0f, NULL);
        if (st != COIL_OK) break;
        load = seconds_now() - t0;
        coil_render_settings s = o->settings;
        s.frame_first = s.frame_last = 0;
        /* the first frame makes the depth maps (with passes all); the rest reuse them */
        s.passes = k == first ? passes : passes == COIL_PASSES_ALL ? COIL_PASSES_IMAGE : passes;
        char out[4200], tile_id[4600];
        if (s.tile <= 0) {
            numbered_output(base, k, out, sizeof out);
            s.output = out;
        }
        snprintf(tile_id, sizeof tile_id, "%s; turntable frame %d of %d about %.9g %.9g %.9g", id, k, o->turntable,
                 (double)o->pivot[0], (double)o->pivot[1], (double)o->pivot[2]);
        s.tile_id = tile_id;
        st = render_loaded(ctx, scene, o, &s, load);
        coil_scene_free(scene);
        scene = NULL;
    }
    return st;
}

static int cmd_render(int argc, char **argv)
{
    cli_options o;
    memset(&o, 0, sizeof o);
    coil_render_settings_init(&o.settings);
    char filter_name[64];
    int rc = parse_args(argc, argv, &o, filter_name, sizeof filter_name);
    if (rc >= 0) return rc;

    coil_context *ctx = coil_context_new();
    if (!ctx) {
        fprintf(stderr, "coil: error: out of memory\n");
        return 1;
    }
    if (o.quiet) coil_context_set_warning_handler(ctx, drop_message, NULL);
    if (o.max_memory) coil_context_set_memory_limit(ctx, o.max_memory);
    coil_context_set_threads(ctx, o.settings.threads); /* hair is built while loading */
    /* Tiles record what they render, so coil merge can refuse a tile of
     * another scene; only a tile reads the scene file a second time for it. */
    char id[4200];
    snprintf(id, sizeof id, "%s#%016llx", o.scene ? o.scene : "(demo)",
             (unsigned long long)(o.scene && o.settings.tile > 0 ? file_digest(o.scene) : 0));
    o.settings.tile_id = id;

    if (!o.quiet && isatty(STDERR_FILENO)) o.settings.progress = progress_bar;
    o.settings.cancel = &interrupted;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);

    coil_status st;
    if (o.turntable) {
        st = render_turntable(ctx, &o, id);
    } else {
        coil_scene *scene = NULL;
        double load_start = seconds_now();
        st = load_scene(ctx, &o, &scene);
        if (st == COIL_OK) {
            st = render_loaded(ctx, scene, &o, &o.settings, seconds_now() - load_start);
            coil_scene_free(scene);
        } else {
            coil_context_free(ctx);
            return exit_code_for(st);
        }
    }
    int code = st == COIL_OK ? 0 : interrupted ? 130 : exit_code_for(st);
    coil_context_free(ctx);
    return code;
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        fputs(usage_text, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("coil %s\n", COIL_VERSION_STRING);
        return 0;
    }
    if (strcmp(argv[1], "render") == 0) return cmd_render(argc, argv);
    if (strcmp(argv[1], "curlymap") == 0) return coil_cli_curlymap(argc, argv);
    if (strcmp(argv[1], "merge") == 0) return coil_cli_merge(argc, argv);
    if (strcmp(argv[1], "farm") == 0) return coil_cli_farm(argc, argv);
    fprintf(stderr, "coil: error: unknown command '%s' (did you mean 'coil render %s'?)\n", argv[1], argv[1]);
    return 2;
}
