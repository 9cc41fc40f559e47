/* PNG output and input through libpng.
 *
 * Output: RGBA, RGB or a grey alpha matte, 8 or 16 bits, one png_write_row
 * per image row. The rows come exposed (render/outputs.c); the samples are
 * the display's transfer option and Quantize applied (image/pixels.c). PNG stores straight
 * (un-premultiplied) alpha, so the exposed colour is divided by alpha before
 * it is encoded and quantized (for opaque pixels this changes nothing). The
 * colour chunks say what the samples are (PNG specification, 2nd edition,
 * 11.3.3): an sRGB chunk for the "srgb" transfer; otherwise gAMA holding
 * 1/gamma of Exposure, so linear samples (gamma 1, RISpec's default) carry
 * gAMA 1.0 and any viewer that reads gAMA shows them as they are meant.
 * Alpha is linear coverage and is never encoded; the alpha-only matte
 * carries gAMA 1.0.
 *
 * libpng reports errors by longjmp. Every libpng call sits in a small
 * function that calls setjmp itself and keeps all its state in a struct the
 * caller owns, so no local variable is live across the jump. */
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "core/error.h"
#include "image/image.h"
#include "image/pixels.h"
#include "util/mem.h"

#define MAX_IMAGE_PIXELS ((uint64_t)1 << 28)

#include "image/writers.h"

/* Where libpng's error message goes: a struct per reader or writer, never a global. */
typedef struct png_error_state {
    char message[256];
} png_error_state;

static void on_png_error(png_structp png, png_const_charp message)
{
    png_error_state *state = png_get_error_ptr(png);
    snprintf(state->message, sizeof state->message, "%s", message ? message : "unknown error");
    png_longjmp(png, 1);
}

/* Warnings (e.g. about ancillary chunks) are not failures and library code
 * never prints: drop them. */
static void on_png_warning(png_structp png, png_const_charp message)
{
    (void)png;
    (void)message;
}

/* [0,1], with NaN and -inf at 0 and +inf at 1. */
static float clamp_unit(float v)
{
    if (!(v > 0.0f)) return 0.0f;
    return v < 1.0f ? v : 1.0f;
}

/* ---- writing ---------------------------------------------------------- */

struct coil_png_writer {
    png_structp png;
    png_infop info;
    int fd;
    int io_errno;          /* errno of a failed write(2), 0 if none */
    int width, height;
    unsigned channels;     /* COIL_CHANNEL_RGB and/or COIL_CHANNEL_A */
    int bits;              /* 8 or 16 */
    int y;                 /* the next row's number, for the dither */
    coil_pixel_values values;
    int samples;           /* per pixel: 4 (RGBA), 3 (RGB) or 1 (alpha matte) */
    unsigned char *row;    /* one encoded row */
    png_error_state error;
};

static void write_to_fd(png_structp png, png_bytep data, size_t length)
{
    coil_png_writer *writer = png_get_io_ptr(png);
    while (length > 0) {
        ssize_t n = write(writer->fd, data, length);
        if (n < 0) {
            if (errno == EINTR) continue;
            writer->io_errno = errno;
            png_error(png, "write failed");
        }
        data += n;
        length -= (size_t)n;
    }
}

static void flush_nothing(png_structp png)
{
    (void)png; /* the sink closes the descriptor; there is no user-space buffer */
}

static void put_sample(unsigned char *out, int bits, unsigned q)
{
    if (bits == 8) {
        out[0] = (unsigned char)q;
    } else {
        out[0] = (unsigned char)(q >> 8); /* PNG samples are big-endian */
        out[1] = (unsigned char)(q & 0xff);
    }
}

/* One row of premultiplied linear RGBA to the file's samples. */
static void encode_row(coil_png_writer *writer, const float *rgba)
{
    int bytes = writer->bits / 8;
    int has_rgb = (writer->channels & COIL_CHANNEL_RGB) != 0;
    int has_alpha = (writer->channels & COIL_CHANNEL_A) != 0;
    const coil_pixel_values v = writer->values; /* a copy: the stores to the row cannot alias it */
    const int srgb = v.transfer == COIL_TRANSFER_SRGB;
    unsigned char *out = writer->row;
    /* The quantizer inlined (the writer's time is the renderer's serial
     * tail and shares the cores with the workers); the values are
     * coil_pixel_quantize_keyed's. */
    for (int x = 0; x < writer->width; x++) {
        const float *p = rgba + (size_t)x * 4;
        float alpha = clamp_unit(p[3]);
        uint64_t key = coil_pixel_dither_key(&v, x, writer->y);
        if (has_rgb) {
            for (int c = 0; c < 3; c++) {
                float colour = p[c]; /* exposed already (render/outputs.c) */
                if (has_alpha) colour = alpha > 0.0f ? colour / alpha : 0.0f; /* else over black */
                if (srgb) colour = coil_pixel_transfer(&v, colour);
                put_sample(out, writer->bits, coil_pixel_quantize_inline(&v, colour, key, c));
                out += bytes;
            }
        }
        if (has_alpha) {
            put_sample(out, writer->bits, coil_pixel_quantize_inline(&v, alpha, key, 3));
            out += bytes;
        }
    }
    writer->y++;
}

static int start_png(coil_png_writer *writer)
{
    if (setjmp(png_jmpbuf(writer->png))) return 0;
    png_set_write_fn(writer->png, writer, write_to_fd, flush_nothing);
    /* The writer runs beside the render threads, so it should cost little:
     * one fixed filter (Paeth) instead of libpng's adaptive choice among
     * five per row, and zlib's run-length strategy (Z_RLE, OpenCV's default
     * for PNG) instead of a search for matches. On coil's renders this takes
     * about 30-50% less time than level 2 with adaptive filters and gives
     * files 2-15% smaller, except dense dithered hair (about 8% larger);
     * docs/performance.md has the figures. The pixels are the same. */
    png_set_compression_strategy(writer->png, Z_RLE);
    png_set_filter(writer->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_PAETH);
    int colour_type = writer->samples == 4   ? PNG_COLOR_TYPE_RGB_ALPHA
                      : writer->samples == 3 ? PNG_COLOR_TYPE_RGB
                                             : PNG_COLOR_TYPE_GRAY;
    png_set_IHDR(writer->png, writer->info, (png_uint_32)writer->width,
                 (png_uint_32)writer->height, writer->bits, colour_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (writer->samples == 1) png_set_gAMA_fixed(writer->png, writer->info, PNG_GAMMA_LINEAR);
    else if (writer->values.transfer == COIL_TRANSFER_SRGB)
        png_set_sRGB(writer->png, writer->info, PNG_sRGB_INTENT_PERCEPTUAL);
    else
        png_set_gAMA(writer->png, writer->info, 1.0 / (double)writer->values.gamma);
    png_write_info(writer->png, writer->info);
    return 1;
}

static int put_rows(coil_png_writer *writer, int nrows, const float *rgba)
{
    if (setjmp(png_jmpbuf(writer->png))) return 0;
    for (int r = 0; r < nrows; r++) {
        encode_row(writer, rgba + (size_t)r * (size_t)writer->width * 4);
        png_write_row(writer->png, writer->row);
    }
    return 1;
}

static int end_png(coil_png_writer *writer)
{
    if (setjmp(png_jmpbuf(writer->png))) return 0;
    png_write_end(writer->png, writer->info);
    return 1;
}

static void report_failure(const coil_png_writer *writer, char *err, size_t errlen)
{
    if (writer->io_errno) {
        char reason[128];
        coil_describe_errno(writer->io_errno, reason, sizeof reason);
        snprintf(err, errlen, "cannot write image: %s", reason);
    } else {
        snprintf(err, errlen, "PNG encoder: %s", writer->error.message);
    }
}

static void free_writer(coil_png_writer *writer)
{
    png_destroy_write_struct(&writer->png, &writer->info);
    free(writer->row);
    free(writer);
}

coil_png_writer *coil_png_writer_open(int fd, const coil_display *display, int width,
                                      int height, char *err, size_t errlen)
{
    coil_png_writer *writer = coil_calloc(1, sizeof *writer);
    if (!writer) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    writer->fd = fd;
    writer->width = width;
    writer->height = height;
    writer->channels = display->channels & (COIL_CHANNEL_RGB | COIL_CHANNEL_A); /* Z has no place */
    writer->values = coil_pixel_values_for(display);
    writer->bits = coil_pixel_bits(&writer->values);
    if (writer->bits != 8 && writer->bits != 16) {
        snprintf(err, errlen, "PNG holds 8- or 16-bit integers; Quantize asks for floats (one 0)");
        free(writer);
        return NULL;
    }
    writer->samples = (writer->channels & COIL_CHANNEL_RGB ? 3 : 0) +
                      (writer->channels & COIL_CHANNEL_A ? 1 : 0);
    writer->row = coil_alloc((size_t)width, (size_t)writer->samples * (size_t)(writer->bits / 8));
    writer->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &writer->error, on_png_error,
                                          on_png_warning);
    if (writer->png) writer->info = png_create_info_struct(writer->png);
    if (!writer->row || !writer->png || !writer->info) {
        snprintf(err, errlen, "out of memory");
        free_writer(writer);
        return NULL;
    }
    if (!start_png(writer)) {
        report_failure(writer, err, errlen);
        free_writer(writer);
        return NULL;
    }
    return writer;
}

int coil_png_writer_rows(coil_png_writer *writer, int nrows, const float *rgba, char *err,
                         size_t errlen)
{
    if (put_rows(writer, nrows, rgba)) return 1;
    report_failure(writer, err, errlen);
    return 0;
}

int coil_png_writer_finish(coil_png_writer *writer, char *err, size_t errlen)
{
    int ok = end_png(writer);
    if (!ok) report_failure(writer, err, errlen);
    free_writer(writer);
    return ok;
}

void coil_png_writer_abort(coil_png_writer *writer)
{
    free_writer(writer);
}

/* ---- reading ---------------------------------------------------------- */

typedef enum png_transfer { TRANSFER_SRGB, TRANSFER_POWER } png_transfer;

typedef struct png_reader {
    png_structp png;
    png_infop info;
    FILE *file;
    png_error_state error;
    png_uint_32 width, height;
    int too_large;
    int out_of_memory;
    int bit_depth;           /* after expansion: 8 or 16 */
    png_transfer transfer;
    double decode_exponent;  /* TRANSFER_POWER: linear = encoded ^ decode_exponent */
    float *rgba;             /* the result; rows are read into it as bytes first */
    png_bytep *rows;
} png_reader;

/* Chooses how samples become linear light: an sRGB chunk, or no colour
 * information at all, means sRGB; a gAMA chunk alone gives a power law
 * (PNG specification section 11.3.3.2: the stored gamma g encodes
 * sample = linear ^ g). */
static void choose_transfer(png_reader *r)
{
    r->transfer = TRANSFER_SRGB;
    if (png_get_valid(r->png, r->info, PNG_INFO_sRGB)) return;
    png_fixed_point gamma = 0;
    if (png_get_gAMA_fixed(r->png, r->info, &gamma) && gamma > 0) {
        /* 45455 is 1/2.2, the value files write to mean "sRGB-like". */
        if (gamma >= 45000 && gamma <= 45500) return;
        r->transfer = TRANSFER_POWER;
        r->decode_exponent = 100000.0 / (double)gamma;
    }
}

static int read_guarded(png_reader *r)
{
    if (setjmp(png_jmpbuf(r->png))) return 0;
    png_init_io(r->png, r->file);
    png_set_sig_bytes(r->png, 8);
    png_read_info(r->png, r->info);
    r->width = png_get_image_width(r->png, r->info);
    r->height = png_get_image_height(r->png, r->info);
    if ((uint64_t)r->width * r->height > MAX_IMAGE_PIXELS) {
        r->too_large = 1;
        return 0;
    }
    /* Deflate cannot compress more than 1032:1 (zlib technical details,
     * "maximum compression factor"): a file too short to hold the rows the
     * header claims is truncated, and is refused before the image is
     * allocated (a 100-byte file could otherwise ask for 4 GiB). */
    struct stat sb;
    double raw = (double)r->height * (double)png_get_rowbytes(r->png, r->info);
    if (fstat(fileno(r->file), &sb) == 0 && S_ISREG(sb.st_mode) && (double)sb.st_size * 1032.0 < raw)
        png_error(r->png, "the file is too short for the image its header describes");
    int colour_type = png_get_color_type(r->png, r->info);
    int has_trns = png_get_valid(r->png, r->info, PNG_INFO_tRNS) != 0;
    /* Everything becomes 8- or 16-bit RGBA. */
    png_set_expand(r->png); /* palette to RGB, grey below 8 bits to 8, tRNS to alpha */
    if (!(colour_type & PNG_COLOR_MASK_COLOR)) png_set_gray_to_rgb(r->png);
    if (!(colour_type & PNG_COLOR_MASK_ALPHA) && !has_trns)
        png_set_add_alpha(r->png, 0xffff, PNG_FILLER_AFTER);
    png_set_interlace_handling(r->png);
    png_read_update_info(r->png, r->info);
    r->bit_depth = png_get_bit_depth(r->png, r->info);
    if ((r->bit_depth != 8 && r->bit_depth != 16) || png_get_channels(r->png, r->info) != 4 ||
        png_get_rowbytes(r->png, r->info) != (size_t)r->width * 4 * (size_t)(r->bit_depth / 8))
        png_error(r->png, "unexpected layout after expansion to RGBA");
    choose_transfer(r);

    /* Each row's bytes are read into the start of its own float row (a float
     * row is at least twice as long), then widened in place. */
    r->rgba = coil_alloc((size_t)r->width * r->height, 4 * sizeof(float));
    r->rows = coil_alloc(r->height, sizeof *r->rows);
    if (!r->rgba || !r->rows) {
        r->out_of_memory = 1;
        return 0;
    }
    for (png_uint_32 y = 0; y < r->height; y++)
        r->rows[y] = (png_bytep)(r->rgba + (size_t)y * r->width * 4);
    png_read_image(r->png, r->rows);
    png_read_end(r->png, NULL);
    return 1;
}

static float decode_colour(const png_reader *r, float encoded)
{
    if (r->transfer == TRANSFER_SRGB) return coil_srgb_to_linear(encoded);
    return (float)pow(encoded, r->decode_exponent);
}

/* Widens one row in place, from the last pixel to the first: pixel x's
 * floats (bytes 16x..16x+15) only overlap bytes of pixels >= x, which are
 * already converted or are pixel x itself, read before writing. */
static void widen_row(const png_reader *r, float *row, const float *srgb_table)
{
    const unsigned char *bytes = (const unsigned char *)row;
    int sample_bytes = r->bit_depth / 8;
    for (size_t x = r->width; x-- > 0;) {
        const unsigned char *p = bytes + x * 4 * (size_t)sample_bytes;
        float v[4];
        for (int c = 0; c < 4; c++) {
            if (sample_bytes == 1) v[c] = c < 3 && srgb_table ? srgb_table[p[c]] : p[c] / 255.0f;
            else v[c] = (float)((p[2 * c] << 8) | p[2 * c + 1]) / 65535.0f;
        }
        if (!srgb_table)
            for (int c = 0; c < 3; c++) v[c] = decode_colour(r, v[c]);
        float *out = row + x * 4;
        out[0] = v[0] * v[3]; /* premultiply: coil keeps alpha premultiplied */
        out[1] = v[1] * v[3];
        out[2] = v[2] * v[3];
        out[3] = v[3];
    }
}

/* Fills the caller's *out (zeroed on failure); the caller frees out->rgba
 * with free(). Any PNG: palette, grey, with or without alpha or tRNS, 1 to 16
 * bits, interlaced or not, becomes premultiplied linear RGBA float. */
static coil_status read_png(const char *path, coil_image *out, char *err, size_t errlen)
{
    out->width = out->height = 0;
    out->rgba = NULL;
    out->z = NULL;

    png_reader r;
    memset(&r, 0, sizeof r);
    r.file = fopen(path, "rb");
    if (!r.file) {
        char reason[128];
        coil_describe_errno(errno, reason, sizeof reason);
        snprintf(err, errlen, "%s: cannot open: %s", path, reason);
        return COIL_ERROR_INPUT;
    }
    unsigned char signature[8];
    if (fread(signature, 1, sizeof signature, r.file) != sizeof signature ||
        png_sig_cmp(signature, 0, sizeof signature) != 0) {
        fclose(r.file);
        snprintf(err, errlen, "%s: not a PNG file", path);
        return COIL_ERROR_INPUT;
    }
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.error, on_png_error,
                                   on_png_warning);
    if (r.png) r.info = png_create_info_struct(r.png);
    coil_status status = COIL_OK;
    if (!r.png || !r.info) {
        snprintf(err, errlen, "%s: out of memory", path);
        status = COIL_ERROR_NOMEM;
    } else if (!read_guarded(&r)) {
        if (r.too_large) {
            snprintf(err, errlen, "%s: image of %lu x %lu pixels exceeds the limit of %lu pixels",
                     path, (unsigned long)r.width, (unsigned long)r.height,
                     (unsigned long)MAX_IMAGE_PIXELS);
            status = COIL_ERROR_LIMIT;
        } else if (r.out_of_memory) {
            snprintf(err, errlen, "%s: out of memory for a %lu x %lu image", path,
                     (unsigned long)r.width, (unsigned long)r.height);
            status = COIL_ERROR_NOMEM;
        } else {
            snprintf(err, errlen, "%s: truncated or corrupt PNG: %s", path, r.error.message);
            status = COIL_ERROR_INPUT;
        }
    }
    png_destroy_read_struct(&r.png, &r.info, NULL);
    fclose(r.file);
    free(r.rows);
    if (status != COIL_OK) {
        free(r.rgba);
        return status;
    }

    float srgb_table[256];
    int use_table = r.bit_depth == 8 && r.transfer == TRANSFER_SRGB;
    if (use_table)
        for (int i = 0; i < 256; i++) srgb_table[i] = coil_srgb_to_linear((float)i / 255.0f);
    for (png_uint_32 y = 0; y < r.height; y++)
        widen_row(&r, r.rgba + (size_t)y * r.width * 4, use_table ? srgb_table : NULL);

    out->width = (int)r.width;
    out->height = (int)r.height;
    out->rgba = r.rgba;
    return COIL_OK;
}

/* read_png fills a message buffer (libpng's error callback writes into
 * one); the interface moves it into the context. */
coil_status coil_image_read_png(coil_context *ctx, const char *path, coil_image *out)
{
    char err[COIL_ERROR_MAX] = "";
    coil_status st = read_png(path, out, err, sizeof err);
    return st == COIL_OK ? st : coil_fail(ctx, st, "%s", err);
}
