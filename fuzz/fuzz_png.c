/* libFuzzer target: the PNG reader (coil_image_read_png) on arbitrary
 * bytes. A decoded image must have a sane size and its buffers. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_image_file.h"
#include "image/image.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_read_image("png", coil_image_read_png, data, size);
    return 0;
}
