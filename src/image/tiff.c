/* TIFF output through libtiff: what RenderMan's "file" and "tiff" display
 * drivers write. RGB, RGBA or one grey channel (alpha, or depth for a "z"
 * display), 8 or 16 bits per sample by Quantize, or 32-bit IEEE floats for
 * Quantize one 0 (and always for depth). Alpha is an associated extra sample
 * (TIFF 6.0, ExtraSamples = 1): the colour stays premultiplied, as
 * RenderMan's TIFF files are. Integer samples are the display's pixel
 * values (image/pixels.c); floats are the exposed rows as they are.
 *
 * libtiff closes the descriptor it writes through, and the sink owns its
 * descriptor, so the writer works on a dup(2) of it. Its messages go to a
 * handler per file (TIFFOpenOptions), never to a global one.
 *
 * libtiff is opened by each writer (util/dynlib.h), not linked: with the
 * codecs it pulls in it cost every coil process about 4 ms of start-up. */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <tiffio.h>
#include <unistd.h>

#include "image/image.h"
#include "image/pixels.h"
#include "image/writers.h"
#include "util/dynlib.h"
#include "util/mem.h"

/* The libtiff functions the writer calls, typed from tiffio.h. */
typedef struct tiff_api {
    void *library;
    __typeof__(&TIFFOpenOptionsAlloc) OpenOptionsAlloc;
    __typeof__(&TIFFOpenOptionsFree) OpenOptionsFree;
    __typeof__(&TIFFOpenOptionsSetErrorHandlerExtR) OpenOptionsSetErrorHandlerExtR;
    __typeof__(&TIFFOpenOptionsSetWarningHandlerExtR) OpenOptionsSetWarningHandlerExtR;
    __typeof__(&TIFFFdOpenExt) FdOpenExt;
    __typeof__(&TIFFSetField) SetField;
    __typeof__(&TIFFDefaultStripSize) DefaultStripSize;
    __typeof__(&TIFFWriteScanline) WriteScanline;
    __typeof__(&TIFFFlush) Flush;
    __typeof__(&TIFFClose) Close;
} tiff_api;

static int tiff_api_open(tiff_api *api, char *err, size_t errlen)
{
    /* libtiff 4.5 and later (the TIFFOpenOptions functions) is soname 6 */
    static const char *const names[] = {"libtiff.so.6", "libtiff.so"};
    const coil_dynlib_symbol symbols[] = {
        {"TIFFOpenOptionsAlloc", &api->OpenOptionsAlloc},
        {"TIFFOpenOptionsFree", &api->OpenOptionsFree},
        {"TIFFOpenOptionsSetErrorHandlerExtR", &api->OpenOptionsSetErrorHandlerExtR},
        {"TIFFOpenOptionsSetWarningHandlerExtR", &api->OpenOptionsSetWarningHandlerExtR},
        {"TIFFFdOpenExt", &api->FdOpenExt},
        {"TIFFSetField", &api->SetField},
        {"TIFFDefaultStripSize", &api->DefaultStripSize},
        {"TIFFWriteScanline", &api->WriteScanline},
        {"TIFFFlush", &api->Flush},
        {"TIFFClose", &api->Close},
    };
    api->library = coil_dynlib_open(names, (int)(sizeof names / sizeof names[0]), symbols, (int)(sizeof symbols / sizeof symbols[0]), err, errlen);
    return api->library != NULL;
}

struct coil_tiff_writer {
    tiff_api tiff;
    TIFF *tif;
    int width, height, y;
    int samples;               /* per pixel: 4, 3 or 1 */
    int bits;                  /* 8, 16 or 32 (float) */
    int depth;                 /* the one sample is depth */
    unsigned channels;
    coil_pixel_values values;
    unsigned char *row;
    char message[256];         /* libtiff's last error */
};

static int on_tiff_error(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    (void)tif;
    (void)module;
    coil_tiff_writer *w = user;
    vsnprintf(w->message, sizeof w->message, fmt, ap);
    return 1;
}

static int on_tiff_warning(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    (void)tif, (void)user, (void)module, (void)fmt, (void)ap;
    return 1; /* library code never prints */
}

static void free_writer(coil_tiff_writer *w)
{
    if (w->tif) w->tiff.Close(w->tif);
    coil_dynlib_close(w->tiff.library);
    free(w->row);
    free(w);
}

coil_tiff_writer *coil_tiff_writer_open(int fd, const coil_display *display, int width, int height, char *err,
                                        size_t errlen)
{
    coil_tiff_writer *w = coil_calloc(1, sizeof *w);
    if (!w) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    if (!tiff_api_open(&w->tiff, err, errlen)) {
        free(w);
        return NULL;
    }
    w->width = width;
    w->height = height;
    w->values = coil_pixel_values_for(display);
    w->channels = display->channels;
    int colour = (display->channels & COIL_CHANNEL_RGB) != 0, alpha = (display->channels & COIL_CHANNEL_A) != 0;
    w->depth = !colour && !alpha;
    w->samples = w->depth ? 1 : (colour ? 3 : 0) + (alpha ? 1 : 0);
    w->bits = w->depth ? 32 : coil_pixel_bits(&w->values);
    w->row = coil_alloc((size_t)width, (size_t)w->samples * (size_t)(w->bits / 8));
    int dupfd = dup(fd);
    TIFFOpenOptions *opts = w->tiff.OpenOptionsAlloc();
    if (!w->row || dupfd < 0 || !opts) {
        snprintf(err, errlen, dupfd < 0 ? "cannot write image: %s" : "out of memory", strerror(errno));
        if (dupfd >= 0) close(dupfd);
        if (opts) w->tiff.OpenOptionsFree(opts);
        free_writer(w);
        return NULL;
    }
    w->tiff.OpenOptionsSetErrorHandlerExtR(opts, on_tiff_error, w);
    w->tiff.OpenOptionsSetWarningHandlerExtR(opts, on_tiff_warning, w);
    w->tif = w->tiff.FdOpenExt(dupfd, display->path, "w", opts);
    w->tiff.OpenOptionsFree(opts);
    if (!w->tif) {
        close(dupfd);
        snprintf(err, errlen, "TIFF encoder: %s", w->message[0] ? w->message : "cannot start the file");
        free_writer(w);
        return NULL;
    }
    TIFF *t = w->tif;
    __typeof__(&TIFFSetField) set = w->tiff.SetField;
    int ok = set(t, TIFFTAG_IMAGEWIDTH, (uint32_t)width) && set(t, TIFFTAG_IMAGELENGTH, (uint32_t)height) &&
             set(t, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)w->samples) &&
             set(t, TIFFTAG_BITSPERSAMPLE, (uint16_t)w->bits) &&
             set(t, TIFFTAG_SAMPLEFORMAT, (uint16_t)(w->bits == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT)) &&
             set(t, TIFFTAG_PHOTOMETRIC, (uint16_t)(colour ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK)) &&
             set(t, TIFFTAG_PLANARCONFIG, (uint16_t)PLANARCONFIG_CONTIG) &&
             set(t, TIFFTAG_ORIENTATION, (uint16_t)ORIENTATION_TOPLEFT) &&
             set(t, TIFFTAG_COMPRESSION, (uint16_t)COMPRESSION_ADOBE_DEFLATE) &&
             set(t, TIFFTAG_ROWSPERSTRIP, w->tiff.DefaultStripSize(t, 0)) &&
             set(t, TIFFTAG_SOFTWARE, "coil");
    if (ok && colour && alpha) {
        uint16_t extra = EXTRASAMPLE_ASSOCALPHA;
        ok = set(t, TIFFTAG_EXTRASAMPLES, (uint16_t)1, &extra);
    }
    if (!ok) {
        snprintf(err, errlen, "TIFF encoder: %s", w->message[0] ? w->message : "cannot set the header");
        free_writer(w);
        return NULL;
    }
    return w;
}

static void put(coil_tiff_writer *w, unsigned char *out, float v, int x, int channel, int encode)
{
    if (w->bits == 32) {
        memcpy(out, &v, sizeof v); /* libtiff writes the host's byte order and says so */
        return;
    }
    if (encode) v = coil_pixel_transfer(&w->values, v);
    unsigned q = coil_pixel_quantize(&w->values, v, x, w->y, channel);
    if (w->bits == 8) {
        out[0] = (unsigned char)q;
    } else {
        uint16_t s = (uint16_t)q;
        memcpy(out, &s, sizeof s);
    }
}

int coil_tiff_writer_rows(coil_tiff_writer *w, int nrows, const float *rgba, const float *z, char *err,
                          size_t errlen)
{
    size_t bytes = (size_t)w->bits / 8;
    int colour = (w->channels & COIL_CHANNEL_RGB) != 0, alpha = (w->channels & COIL_CHANNEL_A) != 0;
    for (int r = 0; r < nrows; r++) {
        unsigned char *out = w->row;
        const float *p = rgba + (size_t)r * (size_t)w->width * 4;
        for (int x = 0; x < w->width; x++, p += 4) {
            if (w->depth) {
                float d = z[(size_t)r * (size_t)w->width + (size_t)x];
                memcpy(out, &d, sizeof d);
                out += bytes;
                continue;
            }
            if (colour)
                for (int c = 0; c < 3; c++, out += bytes) put(w, out, p[c], x, c, 1);
            if (alpha) {
                put(w, out, p[3], x, 3, 0);
                out += bytes;
            }
        }
        if (w->tiff.WriteScanline(w->tif, w->row, (uint32_t)w->y, 0) < 0) {
            snprintf(err, errlen, "TIFF encoder: %s", w->message[0] ? w->message : "cannot write a row");
            return 0;
        }
        w->y++;
    }
    return 1;
}

int coil_tiff_writer_finish(coil_tiff_writer *w, char *err, size_t errlen)
{
    int ok = w->tiff.Flush(w->tif) == 1;
    if (!ok) snprintf(err, errlen, "TIFF encoder: %s", w->message[0] ? w->message : "cannot finish the file");
    free_writer(w);
    return ok;
}

void coil_tiff_writer_abort(coil_tiff_writer *w)
{
    free_writer(w);
}
