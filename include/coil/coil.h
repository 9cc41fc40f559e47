/* coil: a REYES renderer for African hairstyles.
 *
 * The embedding API. The life cycle follows Embree's: create a context, load
 * (build) a scene, render it, release both. All state lives in the context or
 * the scene; nothing is global, so several contexts may render at once from
 * different threads. A context itself must not be used by two threads at once.
 *
 * Every call that can fail returns a coil_status; the message of the last
 * failure is kept in the context (coil_context_error).
 */
#ifndef COIL_COIL_H
#define COIL_COIL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Marks the library's public functions: libcoil is built with hidden
 * visibility, so only what is declared with COIL_API is exported. */
#if defined(__GNUC__) || defined(__clang__)
#define COIL_API __attribute__((visibility("default")))
#else
#define COIL_API
#endif

#define COIL_VERSION_MAJOR 0
#define COIL_VERSION_MINOR 1
#define COIL_VERSION_PATCH 0
#define COIL_VERSION_STRING "0.1.0"

typedef enum coil_status {
    COIL_OK = 0,
    COIL_ERROR_INPUT,   /* bad scene, parameter or file: the user's input */
    COIL_ERROR_LIMIT,   /* a request would exceed a resource limit */
    COIL_ERROR_NOMEM,   /* an allocation failed */
    COIL_ERROR_IO,      /* an output file could not be written */
    COIL_ERROR_RENDER   /* anything else that stopped a render */
} coil_status;

typedef struct coil_context coil_context;
typedef struct coil_scene coil_scene;

/* ---- context ---------------------------------------------------------- */

/* A new context with the built-in shaders registered; NULL if out of memory. */
COIL_API coil_context *coil_context_new(void);
COIL_API void coil_context_free(coil_context *ctx);

/* Asks the render running on ctx to stop, as the settings' cancel flag does
 * (COIL_ERROR_RENDER, "interrupted", no file written). The one call that is
 * safe from another thread (a UI's) while ctx renders: it sets an atomic
 * flag, checked between buckets and between grids in a bucket. A request
 * made while nothing renders stops the next render at once; coil_render
 * clears it when it returns. */
COIL_API void coil_context_cancel(coil_context *ctx);

/* The message of the last failure ("" if none; coil_render and the scene
 * loaders clear it when they start). Valid until the next call. */
COIL_API const char *coil_context_error(const coil_context *ctx);

/* Warnings (unknown requests, substituted formats, ...) go to this callback;
 * by default they are written to stderr. Pass NULL to silence them. */
typedef void (*coil_message_fn)(void *user, const char *message);
COIL_API void coil_context_set_warning_handler(coil_context *ctx, coil_message_fn fn, void *user);

/* Upper bound, in bytes, on memory a single request may ask for (meshes,
 * hair counts, images). Requests beyond it fail with COIL_ERROR_LIMIT. */
COIL_API void coil_context_set_memory_limit(coil_context *ctx, size_t bytes);
COIL_API size_t coil_context_memory_limit(const coil_context *ctx);

/* Threads for building hair while a scene loads (styling, collision,
 * duplicates, interpolation, polylines): 0 (the default) every core. The
 * hair is the same for any count; the CLI passes --threads. */
COIL_API void coil_context_set_threads(coil_context *ctx, int threads);
COIL_API int coil_context_threads(const coil_context *ctx);

/* Turntables (docs/farm.md): scenes loaded while `on` is 1 see their
 * camera orbited by `degrees` about the world's y (up) axis through the
 * world-space point `pivot`, at WorldBegin of every frame that writes an
 * image (frames that only write zfiles keep their camera: lights and their
 * maps stay put in the world). 0 turns it off. */
COIL_API void coil_context_set_orbit(coil_context *ctx, int on, float degrees, const float pivot[3]);

/* ---- scenes ----------------------------------------------------------- */

COIL_API coil_status coil_scene_load_file(coil_context *ctx, const char *path, coil_scene **out);
/* `name` is used in messages ("name:line:col: error: ..."); `dir` resolves
 * relative ReadArchive/Include paths (NULL: the working directory). */
COIL_API coil_status coil_scene_load_string(coil_context *ctx, const char *text, const char *name,
                                   const char *dir, coil_scene **out);
/* The built-in demo: cornrows on the built-in head under the three-point
 * light rig with shadows (scenes/head.coil is the bald head it was before). */
COIL_API coil_status coil_scene_load_demo(coil_context *ctx, coil_scene **out);
COIL_API void coil_scene_free(coil_scene *scene);

/* Frames in the scene file (FrameBegin/FrameEnd blocks; at least 1).
 * coil_render renders them in order; -o, image_out and the Display
 * queries below concern the last one. */
COIL_API int coil_scene_frame_count(const coil_scene *scene);
/* The image files the last frame's Display requests name (0 if none). */
COIL_API int coil_scene_display_count(const coil_scene *scene);
COIL_API const char *coil_scene_display_path(const coil_scene *scene, int index);
/* Frames that write an image (not only zfiles), and the world-space centre
 * of the last such frame's hair (of all its primitives if it has no hair),
 * the turntable's default pivot: 0 if it has no finite bound. */
COIL_API int coil_scene_image_frame_count(const coil_scene *scene);
/* 1 when frame `number` (1-based position in the file) writes an image. */
COIL_API int coil_scene_frame_is_image(const coil_scene *scene, int number);
COIL_API int coil_scene_centre(const coil_scene *scene, float centre[3]);
/* Warnings issued while loading. */
COIL_API int coil_scene_warning_count(const coil_scene *scene);

/* ---- images ----------------------------------------------------------- */

/* A float image: rgba holds width*height*4 values (premultiplied alpha,
 * linear), z holds width*height depths (camera-space z; +inf where empty). */
typedef struct coil_image {
    int width, height;
    float *rgba;
    float *z;
} coil_image;

COIL_API void coil_image_free(coil_image *image);

/* ---- rendering -------------------------------------------------------- */

typedef struct coil_render_stats {
    uint64_t primitives;       /* primitives in the scene */
    uint64_t splits;           /* split operations */
    uint64_t grids;            /* grids diced and shaded */
    uint64_t micropolygons;    /* micropolygons sampled */
    uint64_t shaded_points;    /* grid vertices shaded */
    uint64_t samples;          /* sub-pixel samples */
    uint64_t sample_hits;      /* micropolygon/sample overlaps stored */
    double seconds_setup;      /* scene preparation: bounding, bucket sorting */
    double seconds_shadow;     /* making shadow maps (all lights) */
    double seconds_dice;       /* split and dice, summed over threads */
    double seconds_shade;      /* shading, summed over threads */
    double seconds_sample;     /* sampling (hiding), summed over threads */
    double seconds_filter;     /* compositing and filtering, summed over threads */
    double seconds_output;     /* writing files */
    double seconds_total;      /* wall clock of the whole render */
    int threads;               /* threads used */
    double seconds_bound;      /* bounding top-level patches into buckets (part of setup) */
    double seconds_bucket;     /* starting buckets (sample positions), summed over threads */
    double seconds_wait;       /* workers waiting for the writer to free a strip, summed */
    uint64_t grids_occluded;   /* grids diced but not shaded: hidden behind nearer surfaces */
    uint64_t grids_reused;     /* grids sampled as a neighbouring bucket shaded them (not counted in grids) */
    double seconds_output_tail; /* the part of seconds_output after the last bucket: the rest runs beside the workers */
    double seconds_idle;       /* workers done with their last bucket while another still worked, summed */
} coil_render_stats;

/* The seconds of a render's wall clock its stages explain: setup, shadow
 * maps, the workers' stages (summed over threads) over the thread count,
 * and the output that did not run beside the workers. */
COIL_API double coil_render_stats_staged(const coil_render_stats *stats);

/* The hider: how the visible surfaces of a scene become pixels. */
typedef enum coil_hider {
    COIL_HIDER_DEFAULT = 0,    /* settings: the scene's Hider; scene: "hidden" */
    COIL_HIDER_HIDDEN,         /* REYES stochastic sampling ("hidden") */
    COIL_HIDER_BLEND,          /* LeBlanc pixel blending of curves over a REYES background ("blend") */
    COIL_HIDER_RAYTRACE        /* ray tracing ("raytrace") */
} coil_hider;

/* The hider called `name` ("hidden", "blend", "raytrace") into *out;
 * returns 0 if there is none of that name. */
COIL_API int coil_hider_from_name(const char *name, coil_hider *out);
/* The name of a hider ("hidden" for COIL_HIDER_DEFAULT). */
COIL_API const char *coil_hider_name(coil_hider hider);

/* Which frames of a scene a render draws (coil_render_settings.passes). */
typedef enum coil_passes {
    COIL_PASSES_ALL = 0,       /* every frame and every MakeShadow */
    COIL_PASSES_DEPTH,         /* frames whose every Display is a zfile, and every MakeShadow: the maps */
    COIL_PASSES_IMAGE          /* the other frames, no MakeShadow: the maps are already made */
} coil_passes;

/* Called from the rendering thread with the fraction done (0..1). */
typedef void (*coil_progress_fn)(void *user, double fraction);

typedef struct coil_render_settings {
    int xsamples, ysamples;    /* 0: the scene's PixelSamples */
    const char *filter;        /* NULL: the scene's PixelFilter */
    float filter_xwidth, filter_ywidth; /* 0: the filter's default or the scene's */
    int threads;               /* 0: all cores */
    uint64_t seed;             /* added to every sample seed */
    int has_crop;              /* crop window in NDC, overrides CropWindow */
    float crop[4];             /* xmin xmax ymin ymax */
    const char *output;        /* overrides the last frame's Display files (NULL: keep) */
    /* Written by each frame that has no Display (and, for the last frame, no
     * `output`); "####" in it becomes the frame's number, 1-based and four
     * digits ("s.####.png": s.0001.png, s.0002.png). NULL: such frames
     * write no file. Same extension rule as `output`. */
    const char *default_output;
    int write_files;           /* 1: write the scene's Display files */
    coil_image **image_out;    /* if not NULL: receives the rendered image */
    coil_progress_fn progress;
    void *progress_user;
    /* If not NULL, checked between buckets and between grids in a bucket:
     * once it is non-zero the render stops with COIL_ERROR_RENDER
     * ("interrupted") and writes no file. For a signal handler; from another
     * thread use coil_context_cancel. */
    const volatile sig_atomic_t *cancel;
    coil_hider hider;          /* COIL_HIDER_DEFAULT: the scene's Hider */
    int raytrace_shadows;      /* 1: every light that casts shadows does so by rays ("shadowname" "raytrace") */
    /* Render farms (docs/farm.md). tile > 0 renders only that tile (1-based,
     * row-major) of a grid of whole buckets, into `output` as an OpenEXR
     * tile for coil_merge_tiles: tiles_x x tiles_y if both are set, else
     * tile_count tiles in the grid coil_tile_grid chooses. tile_id is
     * recorded in the tile (the scene's name and digest) so that tiles of
     * different renders are not merged. */
    int tile, tile_count, tiles_x, tiles_y;
    const char *tile_id;
    /* Only frames frame_first..frame_last (1-based positions in the file;
     * 0: from the first / to the last) are rendered, with the MakeShadow
     * requests that stand before and after them; and `passes` keeps only
     * depth frames (every Display a zfile) or only image frames. */
    int frame_first, frame_last;
    coil_passes passes;
} coil_render_settings;

COIL_API void coil_render_settings_init(coil_render_settings *settings);

/* ---- render farms (docs/farm.md) --------------------------------------- */

/* The tile grid coil uses for `count` tiles of a width x height image cut
 * into buckets of `bucket` pixels: the factorisation nx * ny = count whose
 * tiles are nearest to square, with at least one bucket per tile on each
 * axis. 0 if there is none (count < 1, or more tiles than buckets). */
COIL_API int coil_tile_grid(int width, int height, int bucket, int count, int *nx, int *ny);
/* Tile `index` (1-based, row-major) of an nx x ny grid: x, y, w, h in
 * pixels of the image. Tiles are whole buckets, so each bucket renders as
 * it would in the whole image, and the merged tiles equal it bit for bit. */
COIL_API void coil_tile_rect(int width, int height, int bucket, int nx, int ny, int index, int rect[4]);
/* Assembles the tile files of one render (paths, n of them) into `output`
 * (.png or .exr, as `coil render -o output` would write it). Refuses a
 * missing, duplicate or foreign tile (another grid, size, scene, frame,
 * samples, filter, seed or hider) with a message naming the files and the
 * missing tiles; writes through a temporary file, so `output` appears only
 * complete. */
COIL_API coil_status coil_merge_tiles(coil_context *ctx, const char *const *paths, int n, const char *output);

COIL_API coil_status coil_render(coil_context *ctx, const coil_scene *scene,
                        const coil_render_settings *settings, coil_render_stats *stats);

#ifdef __cplusplus
}
#endif
#endif
