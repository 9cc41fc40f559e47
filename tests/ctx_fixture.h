/* Library functions report failures into a context: tests of the image and
 * mesh readers share one context per test program, whose message TEST_ERROR
 * reads, and wrappers keep the image tests' "did it work" checks short. */
#ifndef COIL_TESTS_CTX_FIXTURE_H
#define COIL_TESTS_CTX_FIXTURE_H

#include <stdlib.h>

#include "coil/coil.h"
#include "image/image.h"

static coil_context *test_ctx(void)
{
    static coil_context *ctx;
    if (!ctx) {
        ctx = coil_context_new();
        if (!ctx) abort();
    }
    return ctx;
}

#define TEST_ERROR coil_context_error(test_ctx())

static inline coil_image_sink *open_sink(const coil_display *display, int width, int height)
{
    coil_image_sink *sink = NULL;
    (void)coil_sink_open(test_ctx(), display, width, height, &sink);
    return sink;
}

/* 1 when the rows were written, 0 on failure (message in TEST_ERROR). */
static inline int write_rows(coil_image_sink *sink, int nrows, const float *rgba, const float *z)
{
    return coil_sink_write_rows(test_ctx(), sink, nrows, rgba, z) == COIL_OK;
}

static inline int finish_sink(coil_image_sink *sink) { return coil_sink_finish(test_ctx(), sink) == COIL_OK; }

#endif
