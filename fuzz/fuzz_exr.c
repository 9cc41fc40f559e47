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
    const char *path = fuzz_write_file("exr", data, size);
    if (!path) abort();
    coil_image img;
    char err[1024] = "";
    coil_status st = coil_image_read_exr(path, &img, err, sizeof err);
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
    /* the shadow-camera attribute reader opens the same files */
    float cam[32];
    int n = 0;
    coil_image_read_exr_floats(path, COIL_EXR_SHADOW_CAMERA, cam, 32, &n, err, sizeof err);
    if (n < 0 || n > 32) abort();
    return 0;
}
