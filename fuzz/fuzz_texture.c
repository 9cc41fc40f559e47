/* libFuzzer target: the texture reader (coil_texture_read_file: tiled
 * mip-mapped OpenEXR, plain EXR and PNG) on arbitrary bytes, under the CI's
 * 64 MiB, then lookups at every level. A texture must have sane levels; a
 * failure a message. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_image_file.h"
#include "texture/texture.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_file("texture", data, size);
    if (!path) abort();
    coil_texture *tex = NULL;
    char err[1024] = "";
    coil_status st = coil_texture_read_file(path, 64.0 * 1024 * 1024, &tex, err, sizeof err);
    if (st != COIL_OK) {
        if (tex || !err[0]) abort();
        return 0;
    }
    if (!tex || tex->nlevels < 1 || tex->channels < 1) abort();
    for (int l = 0; l < tex->nlevels; l++) {
        const coil_texture_level *L = &tex->levels[l];
        if (L->width < 1 || L->height < 1 || !L->texels) abort();
        volatile float last = L->texels[(size_t)L->width * (size_t)L->height * (size_t)tex->channels - 1];
        (void)last;
    }
    coil_texture_options opt;
    coil_texture_options_init(&opt);
    opt.channels = 4;
    float s[3] = {0.1f, 0.5f, 1.7f}, t[3] = {0.9f, -0.2f, 0.5f}, d[3] = {0.0f, 0.05f, 3.0f}, out[12];
    coil_texture_lookup(tex, &opt, 3, s, t, d, d, d, d, out);
    coil_texture_free(tex);
    return 0;
}
