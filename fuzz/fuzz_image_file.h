/* Shared by the image-reader fuzz targets: the readers take a path, so each
 * input is written to one temporary file per process (made with mkstemp on
 * first use, removed at exit) and read back from there. */
#ifndef COIL_FUZZ_IMAGE_FILE_H
#define COIL_FUZZ_IMAGE_FILE_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char fuzz_path[64];
static int fuzz_fd = -1;

static void fuzz_remove_file(void)
{
    if (fuzz_path[0]) unlink(fuzz_path);
}

/* Replaces the file's contents with data; returns its path or NULL. */
static const char *fuzz_write_file(const char *prefix, const uint8_t *data, size_t size)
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

#endif
