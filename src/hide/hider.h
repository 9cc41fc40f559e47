/* The stochastic hider (REYES's "hidden" hider): jittered sub-pixel samples,
 * each keeping the nearest opaque surface and, in front of it, a list of
 * semi-transparent fragments that are sorted and composited front to back
 * when the bucket resolves. Then the pixel filter turns samples into pixels.
 *
 * A sample buffer covers one bucket's pixels plus the filter's reach into
 * the neighbouring pixels; buckets are independent, so several threads each
 * own one buffer. */
#ifndef COIL_HIDE_HIDER_H
#define COIL_HIDE_HIDER_H

#include <stdint.h>

#include "filter/filter.h"
#include "reyes/grid.h"

/* A sample whose fragments so far let through less than this in every
 * channel is opaque: the rest change it by less than 1/4096 of their colour,
 * under an 8-bit step and a half float's rounding. */
#define COIL_OPAQUE_TRANSMITTANCE (1.0f / 4096.0f)

typedef struct coil_fragment {
    float z;
    coil_color c, o;       /* premultiplied colour and opacity */
    int next;              /* next fragment of the same sample, or -1 */
} coil_fragment;

typedef struct coil_sample_buffer {
    int px0, py0, pw, ph;  /* sampled pixel region (raster pixels) */
    int xs, ys, spp;       /* samples per pixel: xs * ys */
    int nsamples, capacity;
    uint64_t seed;
    float near_clip, far_clip;
    unsigned char *arrays; /* the block sx .. ra, pixel_used, zpixel, tprod and zfar lie in */
    size_t arrays_bytes;   /* its size (util/mem.h's pages) */
    float *sx, *sy;        /* raster sample positions */
    float *zopaque;        /* depth of the nearest opaque surface (+inf: none) */
    int *head;             /* first transparent fragment, or -1 */
    coil_fragment *frags;  /* pages (util/mem.h), frags_cap of them */
    int nfrags;
    size_t frags_cap;
    /* resolved: composited colour and alpha per sample, one array per
     * channel so the filter's gather vectorises. Before the resolve, rr,
     * rg, rb hold the colour of each sample's opaque surface (where
     * zopaque is finite; anything elsewhere). */
    float *rr, *rg, *rb, *ra;
    unsigned char *pixel_used;  /* per pixel: any sample with colour or alpha */
    coil_fragment *sort_scratch;
    size_t sort_cap;
    uint64_t hits;         /* fragments stored (statistics) */
    /* Depth-only use (shadow maps): a fragment whose smallest opacity
     * channel reaches opaque_threshold counts as opaque (1 for images);
     * others are kept only if keep_transparent. zsecond, when not NULL,
     * tracks the second-nearest opaque depth for Woo's midpoint maps. */
    float opaque_threshold;
    int keep_transparent;
    float *zsecond;
    /* The depth beyond which nothing can change a sample, tested before
     * anything is stored or shaded: its opaque depth, and with
     * cull_transparent set, once the transparent fragments stored so far
     * let through less than half of opaque_transmittance in every channel,
     * just past the farthest of them (the resolve stops before it, whatever
     * comes nearer later). That leaves the nearest opaque depth (zopaque,
     * the pixels' z) unknown behind such samples, so it is for passes whose
     * depth nobody reads. tprod and zfar: the stored fragments' product of
     * their largest transmittance and their farthest depth, used only by
     * passes that cull (coil_samples_cull_transparent). */
    float *zcull, *tprod, *zfar;
    int cull_transparent;
    /* Compositing stops once a sample lets through less than this in every
     * channel (COIL_OPAQUE_TRANSMITTANCE; 0 composites every fragment). */
    float opaque_transmittance;
    /* Micropolygons are sampled, and the pixel filter gathers, 16 lanes at
     * a time (sample_wide.c, filter_wide.c) where the processor can; else 4
     * (hider.c, sample_filter.c). The same image either way. */
    int wide, wide_jitter; /* and sample positions 8 at a time */
    /* Per pixel, for the 16-lane sampler at 16 samples a pixel: no sample's
     * zcull is farther, so a micropolygon no nearer than it is hidden there
     * without reading the samples. Only ever too far (zcull comes nearer
     * behind its back), which skips nothing that is not hidden. NULL where
     * it is not kept (fewer or more samples, the portable sampler, midpoint
     * maps), so its users need only test it. */
    float *zpixel;
    /* separable filtering: each sample's weights towards the pixels around
     * it (the wide gather: its weights and its regrouped colours) */
    float *fwx, *fwy;
    size_t fwx_cap, fwy_cap;
} coil_sample_buffer;

/* Sets the buffer up for xs x ys samples over pixels of at most
 * max_w x max_h. Returns 0 if out of memory. */
int coil_samples_init(coil_sample_buffer *b, int xs, int ys, int max_w, int max_h, uint64_t seed,
                      float near_clip, float far_clip);
void coil_samples_free(coil_sample_buffer *b);
/* Switches the buffer to shadow-map use (see the fields above). Returns 0
 * if out of memory. */
int coil_samples_depth_mode(coil_sample_buffer *b, float opaque_threshold, int keep_transparent, int midpoint);
/* Turns cull_transparent on (see the fields). Returns 0 if its arrays are
 * missing (out of memory). */
int coil_samples_cull_transparent(coil_sample_buffer *b);
/* Starts a bucket: the pixel region [px0, px0+pw) x [py0, py0+ph). */
void coil_samples_begin(coil_sample_buffer *b, int px0, int py0, int pw, int ph);

/* Samples every micropolygon of a shaded grid (rx, ry, rz, Ci, Oi set).
 * smooth: Gouraud-interpolate colour; else each micropolygon takes its
 * first vertex's colour. cull_back: skip micropolygons facing away. Returns
 * the number of micropolygons that reached the buffer's region. */
uint64_t coil_samples_add_grid(coil_sample_buffer *b, const coil_grid *g, int smooth, int cull_back);

/* Stores one surface seen by sample s at depth z (premultiplied colour c,
 * opacity o), as a micropolygon's sample is stored: the nearest opaque
 * surface, or a transparent fragment in front of it. For hiders that find
 * surfaces by other means (the ray tracer, src/raytrace/). */
void coil_samples_store(coil_sample_buffer *b, int s, float z, coil_color c, coil_color o);

/* Composites every sample front to back into rc/ra. */
void coil_samples_resolve(coil_sample_buffer *b);

/* Filters resolved samples into the pixels [x0, x0+w) x [y0, y0+h), which
 * must lie inside the buffer's region shrunk by the filter radius. Writes
 * rgba (4 floats a pixel, row stride `stride` pixels) and z (nearest opaque
 * depth among the pixel's own samples). */
void coil_samples_filter(coil_sample_buffer *b, const coil_filter_table *filter,
                         int x0, int y0, int w, int h, float *rgba, float *z, int stride);

/* The depth of pixel (x, y): the nearest opaque depth among its own
 * samples, or with a midpoint buffer (zsecond) Woo's midpoint between the
 * two nearest surfaces, as zfiles and shadow maps store it. */
float coil_samples_pixel_depth(const coil_sample_buffer *b, int x, int y);

/* The position of sample k of pixel (x, y): stratified jitter. */
void coil_sample_position(uint64_t seed, int x, int y, int xs, int ys, int k, float *sx, float *sy);

#endif
