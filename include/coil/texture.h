/* coil texture API: filtered, mip-mapped texture lookups for C shaders, and
 * the context's texture cache.
 *
 * A texture is an image of 1..16 float channels with a mip-map pyramid. It
 * comes from a file (a tiled mip-mapped OpenEXR written by MakeTexture /
 * coil_make_texture, or a plain PNG or EXR, whose pyramid is built once in
 * memory) or from pixels a program registers under a name. Textures live in
 * the context's cache, shared by the rendering threads; their memory counts
 * against the context's memory limit (coil_context_set_memory_limit,
 * --max-memory).
 *
 * Coordinates follow RenderMan: (s, t) = (0, 0) is the top-left corner of the
 * image, (1, 1) the bottom-right; s runs along rows, t down the columns.
 *
 * Lookups work on a whole grid at once (structure of arrays). The filter
 * width comes from how s and t change between neighbouring grid points, so a
 * shader that scales or tiles its coordinates (s * 16) is filtered for the
 * coordinates it actually uses and does not alias at any distance.
 *
 * In a shader:
 *
 *     const coil_texture *tex = coil_texture_find(env, m->texturename);
 *     coil_color *Ct = coil_scratch_color(env, 3);
 *     coil_texture_color(tex, &m->texopt, grid, NULL, NULL, Ct);
 */
#ifndef COIL_TEXTURE_H
#define COIL_TEXTURE_H

/* shader.h includes this header at its end, after its types. */
#include "shader.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Marks the library's exported functions (coil.h defines it once symbols
 * are hidden by default). */
#ifndef COIL_API
#define COIL_API
#endif

typedef struct coil_texture coil_texture;

/* ---- options ---------------------------------------------------------- */

typedef enum coil_texture_wrap {
    COIL_WRAP_DEFAULT = 0,  /* in options: the texture's own mode (MakeTexture's swrap/twrap;
                               periodic for plain images and registered pixels by default) */
    COIL_WRAP_PERIODIC,     /* the image repeats */
    COIL_WRAP_CLAMP,        /* the edge texels extend outwards */
    COIL_WRAP_BLACK         /* zero outside [0, 1] */
} coil_texture_wrap;

typedef enum coil_texture_filter {
    COIL_TEXTURE_TRILINEAR = 0, /* bilinear in the two mip levels around the footprint's width */
    COIL_TEXTURE_ANISOTROPIC    /* level from the footprint's minor axis, up to 16 trilinear
                                   probes along its major axis: sharper at grazing angles */
} coil_texture_filter;

typedef struct coil_texture_options {
    coil_texture_wrap swrap, twrap;   /* COIL_WRAP_DEFAULT */
    coil_texture_filter filter;       /* COIL_TEXTURE_TRILINEAR */
    int first_channel;                /* 0: the first channel read */
    int channels;                     /* values per point coil_texture_lookup/grid write: 1 */
    float fill;                       /* value of channels the texture does not have: 0 */
    float sblur, tblur;               /* extra filter width, in texture coordinates: 0 */
    float swidth, twidth;             /* multipliers of the derivative filter width: 1 */
} coil_texture_options;

COIL_API void coil_texture_options_init(coil_texture_options *opt);

/* Reads RenderMan's texture() options from shader parameters, each name
 * prefixed by `prefix` (NULL or "" for none): "blur" (sets sblur and tblur),
 * "sblur", "tblur", "width" (sets swidth and twidth), "swidth", "twidth",
 * "fill", "firstchannel", "filter" ("trilinear" | "anisotropic"), "wrap"
 * (sets both), "swrap", "twrap"
 * ("periodic" | "clamp" | "black"). Absent names leave opt as it is. Bad
 * values fail with COIL_ERROR_INPUT and a message in err, as a shader's
 * bind() expects. */
COIL_API coil_status coil_texture_options_read(coil_texture_options *opt,
                                               const coil_param_list *params,
                                               const char *prefix, char *err, size_t errlen);

/* ---- finding textures -------------------------------------------------- */

/* In a shader's shade(): the texture `name` names, from the cache of the
 * context being rendered: pixels registered under that name, or else the file
 * of that name (read on first use; later calls are cheap). NULL when name is
 * NULL or "" or the file cannot be read; the render then fails with the reason
 * once the frame is done. Lookups on a NULL texture write opt->fill. */
COIL_API const coil_texture *coil_texture_find(const coil_shading_env *env, const char *name);

/* Outside rendering: makes `name` (registered, or a file read now) ready in
 * ctx's cache. Fails with COIL_ERROR_INPUT (missing, unreadable or corrupt
 * file) or COIL_ERROR_LIMIT (the cache would exceed the memory limit), with
 * the reason in ctx. The scene loader calls this for every texture parameter
 * a shader declares (coil_surface_shader_desc.texture_params), so a missing
 * file is a file:line:col error at load. */
COIL_API coil_status coil_texture_open(coil_context *ctx, const char *name, const coil_texture **out);

/* Registers width x height pixels of `channels` floats each (interleaved,
 * rows from the top, pixels[(y * width + x) * channels + c]) as texture
 * `name`, copied, with its pyramid built now. A texture already registered
 * or read under that name is replaced. Not during a render. swrap/twrap:
 * the default wrap modes (COIL_WRAP_DEFAULT means periodic). */
COIL_API coil_status coil_texture_register(coil_context *ctx, const char *name, int width, int height,
                                           int channels, const float *pixels,
                                           coil_texture_wrap swrap, coil_texture_wrap twrap);

/* Size of the finest level, channels and mip levels (any pointer may be NULL). */
COIL_API void coil_texture_info(const coil_texture *tex, int *width, int *height, int *channels,
                                int *levels);

/* Bytes the context's texture cache holds. */
COIL_API size_t coil_texture_memory(const coil_context *ctx);

/* ---- lookups ----------------------------------------------------------- */

/* The basic lookup: count points at (s[i], t[i]); the filter footprint of
 * point i is spanned by (dsu[i], dtu[i]) and (dsv[i], dtv[i]), the change of
 * s and t to the neighbouring point along u and along v (RenderMan's
 * Du(s)*du, Du(t)*du, Dv(s)*dv, Dv(t)*dv). NULL derivative arrays mean a
 * point-sized footprint (the finest level). Writes opt->channels floats per
 * point: out[i * channels + c] is channel first_channel + c. */
COIL_API void coil_texture_lookup(const coil_texture *tex, const coil_texture_options *opt, int count,
                                  const float *s, const float *t, const float *dsu, const float *dtu,
                                  const float *dsv, const float *dtv, float *out);

/* The same over a grid: s and t (NULL: the grid's own s and t) hold one
 * coordinate per grid point, and the footprint is taken from their
 * differences between neighbouring grid points. */
COIL_API void coil_texture_grid(const coil_texture *tex, const coil_texture_options *opt,
                                const coil_shading_grid *grid, const float *s, const float *t,
                                float *out);

/* Colour (3 channels from opt->first_channel) and float (1 channel) lookups
 * over a grid; opt->channels is ignored. */
COIL_API void coil_texture_color(const coil_texture *tex, const coil_texture_options *opt,
                                 const coil_shading_grid *grid, const float *s, const float *t,
                                 coil_color *out);
COIL_API void coil_texture_float(const coil_texture *tex, const coil_texture_options *opt,
                                 const coil_shading_grid *grid, const float *s, const float *t,
                                 float *out);

/* Several maps at the same points of a grid, e.g. a layer's opacity and
 * tangent maps or a strand texture's colour, opacity and height: the same
 * values as one coil_texture_grid(tex, opt, grid, s, t, out) per map, but
 * the footprint is taken once, and the mip levels and texel weights once for
 * all maps of the same size, wrap modes and filter widths (the channels and
 * fill may differ). */
typedef struct coil_texture_map {
    const coil_texture *tex;          /* NULL: out gets opt->fill */
    const coil_texture_options *opt;  /* NULL: the defaults */
    float *out;                       /* grid->count * opt->channels floats; NULL: skipped */
} coil_texture_map;

/* Maps are looked up this many at a time (any number may be passed). */
#define COIL_TEXTURE_GRID_MAPS 8

COIL_API void coil_texture_grid_maps(const coil_shading_grid *grid, const float *s, const float *t, int nmaps,
                                     const coil_texture_map *maps);

/* ---- maps -------------------------------------------------------------- */

/* Bump map (Blinn 1978): the normal of the surface displaced along N by
 * amplitude * h, h being the texture's channel opt->first_channel at (s, t).
 * The height's slope across one micropolygon along u and along v (central
 * differences of filtered lookups) tilts the normal:
 * N' = dPdu x dPdv + hu (n x dPdv) + hv (dPdu x n), n = normalize(N), with
 * hu, hv per unit u and v, kept on N's side. Writes unit normals (not faceforwarded) to Nout;
 * a NULL texture gives normalize(N). */
COIL_API void coil_texture_bump(const coil_texture *tex, const coil_texture_options *opt,
                                const coil_shading_grid *grid, const float *s, const float *t,
                                float amplitude, coil_vec3 *Nout);

/* Tangent map: RGB (channels first_channel..+2) holds (T + 1) / 2 for a unit
 * vector T in the surface's frame (x along dPdu, z along N, y = z x x). Writes
 * T in camera space, unit length, to Tout; a NULL texture or a zero vector
 * gives normalize(dPdu). */
COIL_API void coil_texture_tangent(const coil_texture *tex, const coil_texture_options *opt,
                                   const coil_shading_grid *grid, const float *s, const float *t,
                                   coil_vec3 *Tout);

/* ---- making textures --------------------------------------------------- */

/* MakeTexture: reads a PNG or EXR image and writes `out` as a tiled OpenEXR
 * with OpenEXR's own mip-map levels (64x64 tiles, rounding level sizes down),
 * the levels filtered by `filter` ("box", "triangle", "catmull-rom",
 * "gaussian", "sinc"; NULL: "box") of width swidth x twidth (<= 0: the
 * filter's default) in texels of the level made, and swrap/twrap recorded as
 * the texture's wrap modes. Channels: RGB, plus A when the image has any
 * alpha below 1. Written to a temporary name and renamed: a failure leaves
 * no file. */
COIL_API coil_status coil_make_texture(coil_context *ctx, const char *in, const char *out,
                                       coil_texture_wrap swrap, coil_texture_wrap twrap,
                                       const char *filter, float swidth, float twidth);

#ifdef __cplusplus
}
#endif
#endif
