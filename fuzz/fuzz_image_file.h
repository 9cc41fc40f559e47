/* Shared by the image-reader fuzz targets: the readers take a path, so each
 * input is written to one temporary file per process (made with mkstemp on
 * first use, removed at exit) and read back from there. */
#ifndef COIL_FUZZ_IMAGE_FILE_H
#define COIL_FUZZ_IMAGE_FILE_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "image/image.h"

static char fuzz_path[64];
static int fuzz_fd = -1;

static void fuzz_remove_file(void)
{
    if (fuzz_path[0]) unlink(fuzz_path);
}

/* Replaces the file's contents with data; returns its path or NULL. */
static inline const char *fuzz_write_file(const char *prefix, const uint8_t *data, size_t size)
{
    if (fuzz_fd < 0) {
        snprintf(fuzz_path, sizeof fuzz_path, "/tmp/coil-fuzz-%s-XXXXXX", prefix);
        fuzz_fd = mkstemp(fuzz_path);
        if (fuzz_fd < 0) return NULL;
        atexit(fuzz_remove_file);
    }
    if (ftruncate(fuzz_fd, 0) != 0 || lseek(fuzz_fd, 0, SEEK_SET) != 0) return NULL;
    size_t done = 0;
    while (done < size) {
        ssize_t n = write(fuzz_fd, data + done, size - done);
        if (n <= 0) return NULL;
        done += (size_t)n;
    }
    return fuzz_path;
}

typedef coil_status (*fuzz_image_reader)(coil_context *ctx, const char *path, coil_image *out);

/* Reads the input through `read`: a decoded image must have a sane size and
 * its buffers, a failure a message and nothing allocated. Returns the path
 * (for further readers) or aborts. */
static inline const char *fuzz_read_image(const char *prefix, fuzz_image_reader read, const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_file(prefix, data, size);
    if (!path) abort();
    coil_image img;
    coil_context *ctx = coil_context_new(); /* a fresh message for each input */
    if (!ctx) abort();
    coil_status st = read(ctx, path, &img);
    const char *err = coil_context_error(ctx);
    if (st == COIL_OK) {
        if (img.width <= 0 || img.height <= 0 || !img.rgba) abort();
        /* touch the first and last pixel: the buffers must be that large */
        volatile float sink = img.rgba[0] + img.rgba[(size_t)img.width * (size_t)img.height * 4 - 1];
        if (img.z) sink += img.z[(size_t)img.width * (size_t)img.height - 1];
        (void)sink;
    } else if (err[0] == '\0' || img.rgba || img.z) {
        abort(); /* failures explain themselves and leave nothing allocated */
    }
    free(img.rgba);
    free(img.z);
    coil_context_free(ctx);
    return path;
}

#endif
