/* libFuzzer target: the EXR reader (coil_image_read_exr) on arbitrary
 * bytes. A decoded image must have a sane size and its buffers. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_image_file.h"
#include "image/image.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_read_image("exr", coil_image_read_exr, data, size);
    /* the shadow-camera attribute reader opens the same files */
    float cam[32];
    int n = 0;
    coil_context *ctx = coil_context_new();
    if (!ctx) abort();
    coil_image_read_exr_floats(ctx, path, COIL_EXR_SHADOW_CAMERA, cam, 32, &n);
    coil_context_free(ctx);
    if (n < 0 || n > 32) abort();
    return 0;
}
