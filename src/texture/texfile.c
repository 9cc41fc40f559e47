/* Texture files. MakeTexture's output is a tiled OpenEXR in OpenEXR's own
 * mip-map level mode (EXR_TILE_MIPMAP_LEVELS, levels rounded down), written
 * and read through OpenEXRCore: the pyramid is the file format's, not a
 * container of coil's. Plain PNG and scanline EXR images are read with
 * image/'s readers and get their pyramid built in memory.
 *
 * Everything a damaged header claims is checked before memory is allocated
 * for it: sizes against the memory limit, and every tile's packed size
 * against what its pixels could compress to. */
#include <errno.h>
#include <inttypes.h>
#include <fcntl.h>
#include <math.h>
#include <openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/context.h"
#include "filter/filter.h"
#include "image/exr_message.h"
#include "image/image.h"
#include "texture/texture.h"
#include "util/mem.h"

#define TILE_SIZE 64

/* Channel names by count, in texel order. */
static const char *const channel_names[5][4] = {
    {NULL}, {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"},
};

static coil_status check_limit(const char *path, double bytes, double limit, char *err, size_t errlen)
{
    if (bytes <= limit) return COIL_OK;
    snprintf(err, errlen, "%s: the texture needs %.3g MiB, over what the memory limit leaves (%.3g MiB)", path,
             bytes / (1024.0 * 1024.0), (limit > 0 ? limit : 0) / (1024.0 * 1024.0));
    return COIL_ERROR_LIMIT;
}

/* ---- plain images -------------------------------------------------------- */

/* A PNG's size from its IHDR chunk, before decoding anything. */
static int png_size(const unsigned char *head, size_t n, double *w, double *h)
{
    if (n < 24 || memcmp(head + 12, "IHDR", 4) != 0) return 0;
    uint32_t W = (uint32_t)head[16] << 24 | (uint32_t)head[17] << 16 | (uint32_t)head[18] << 8 | head[19];
    uint32_t H = (uint32_t)head[20] << 24 | (uint32_t)head[21] << 16 | (uint32_t)head[22] << 8 | head[23];
    *w = W;
    *h = H;
    return 1;
}

/* The image's RGB (and A if any texel is not opaque) as level 0. */
static coil_status texture_from_image(const char *path, coil_image *img, double limit, coil_texture **out,
                                      char *err, size_t errlen)
{
    size_t n = (size_t)img->width * (size_t)img->height;
    int channels = 3;
    for (size_t i = 0; i < n; i++)
        if (img->rgba[i * 4 + 3] != 1.0f) {
            channels = 4;
            break;
        }
    coil_status st = check_limit(path, coil_texture_pyramid_bytes(img->width, img->height, channels), limit, err,
                                 errlen);
    if (st != COIL_OK) return st;
    coil_texture *tex = coil_texture_alloc(path, img->width, img->height, channels, 0);
    if (!tex) {
        snprintf(err, errlen, "%s: out of memory for a %d x %d texture", path, img->width, img->height);
        return COIL_ERROR_NOMEM;
    }
    float *dst = tex->levels[0].texels;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < channels; c++) dst[i * (size_t)channels + (size_t)c] = img->rgba[i * 4 + (size_t)c];
    coil_texture_build_levels(tex, NULL);
    *out = tex;
    return COIL_OK;
}

/* A plain image through image/'s reader, then its pyramid. The readers
 * report into a context: this one is the caller's own (a lookup may read a
 * file from any rendering thread), with the memory the cache has left. */
typedef coil_status (*image_reader)(coil_context *ctx, const char *path, coil_image *out);

static coil_status read_plain(image_reader read, const char *path, double limit, coil_texture **out, char *err,
                              size_t errlen)
{
    coil_context *scratch = coil_context_create();
    if (!scratch) {
        snprintf(err, errlen, "%s: out of memory", path);
        return COIL_ERROR_NOMEM;
    }
    coil_context_set_memory_limit(scratch, limit >= (double)SIZE_MAX ? SIZE_MAX : limit > 0 ? (size_t)limit : 0);
    coil_image img = {0};
    coil_status st = read(scratch, path, &img);
    if (st != COIL_OK) snprintf(err, errlen, "%s", coil_context_error(scratch));
    else st = texture_from_image(path, &img, limit, out, err, errlen);
    free(img.rgba);
    free(img.z);
    coil_context_free(scratch);
    return st;
}

/* ---- tiled mip-mapped EXR: reading -------------------------------------- */

typedef struct tiled_reader {
    coil_exr_message note;             /* first: the context's user data points here */
    exr_context_t ctx;
    const char *path;
    int slot[64];              /* per file channel: texel channel, or -1 unused */
    exr_decode_pipeline_t decoder;
    int decoder_ready;
    float *scratch;
    size_t scratch_cap;
} tiled_reader;

static void parse_wrapmodes(tiled_reader *r, coil_texture *tex)
{
    int32_t len = 0;
    const char *modes = NULL;
    if (exr_attr_get_string(r->ctx, 0, "wrapmodes", &len, &modes) != EXR_ERR_SUCCESS || !modes || len <= 0) return;
    char buf[64];
    snprintf(buf, sizeof buf, "%.*s", (int)len, modes);
    char *comma = strchr(buf, ',');
    if (comma) *comma = '\0';
    coil_texture_wrap w;
    if (coil_texture_wrap_from_name(buf, &w)) tex->swrap = tex->twrap = w;
    if (comma && coil_texture_wrap_from_name(comma + 1, &w)) tex->twrap = w;
}

/* Which channels the texture takes: R G B (A), or Y (A). */
static coil_status tiled_channels(tiled_reader *r, int *channels, char *err, size_t errlen)
{
    const exr_attr_chlist_t *list = NULL;
    exr_result_t rv = exr_get_channels(r->ctx, 0, &list);
    if (rv != EXR_ERR_SUCCESS || !list || list->num_channels <= 0 || list->num_channels > 64) {
        snprintf(err, errlen, "%s: corrupt OpenEXR channel list", r->path);
        return COIL_ERROR_INPUT;
    }
    int has[5] = {0}; /* R G B A Y */
    const char *names[5] = {"R", "G", "B", "A", "Y"};
    for (int i = 0; i < list->num_channels; i++)
        for (int k = 0; k < 5; k++)
            if (list->entries[i].name.str && strcmp(list->entries[i].name.str, names[k]) == 0) {
                if (list->entries[i].x_sampling != 1 || list->entries[i].y_sampling != 1) {
                    snprintf(err, errlen, "%s: subsampled channel %s is not supported", r->path, names[k]);
                    return COIL_ERROR_INPUT;
                }
                has[k] = 1;
            }
    int rgb = has[0] || has[1] || has[2];
    if (!rgb && !has[4]) {
        snprintf(err, errlen, "%s: no R, G, B or Y channel", r->path);
        return COIL_ERROR_INPUT;
    }
    *channels = rgb ? 3 + has[3] : 1 + has[3];
    for (int i = 0; i < list->num_channels; i++) {
        const char *name = list->entries[i].name.str ? list->entries[i].name.str : "";
        int s = -1;
        if (rgb) {
            if (strcmp(name, "R") == 0) s = 0;
            else if (strcmp(name, "G") == 0) s = 1;
            else if (strcmp(name, "B") == 0) s = 2;
            else if (strcmp(name, "A") == 0) s = 3;
        } else {
            if (strcmp(name, "Y") == 0) s = 0;
            else if (strcmp(name, "A") == 0) s = 1;
        }
        r->slot[i] = s;
    }
    return COIL_OK;
}

/* Points the decoder's channels into level texels at tile origin (x0, y0);
 * channels the texture does not use go to scratch (see image/exr.c: a NULL
 * pointer there crashed OpenEXRCore 3.1's fast unpackers). */
static int bind_tile(tiled_reader *r, coil_texture *tex, int l, int x0, int y0)
{
    size_t unused = 0;
    for (int i = 0; i < r->decoder.channel_count; i++) {
        const exr_coding_channel_info_t *ch = &r->decoder.channels[i];
        if ((i >= 64 || r->slot[i] < 0) && ch->width > 0 && ch->height > 0)
            unused += (size_t)ch->width * (size_t)ch->height;
    }
    if (unused > r->scratch_cap) {
        float *grown = coil_realloc(r->scratch, unused, sizeof *grown);
        if (!grown) return 0;
        r->scratch = grown;
        r->scratch_cap = unused;
    }
    const coil_texture_level *L = &tex->levels[l];
    size_t c = (size_t)tex->channels, used = 0;
    for (int i = 0; i < r->decoder.channel_count; i++) {
        exr_coding_channel_info_t *ch = &r->decoder.channels[i];
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
        int s = i < 64 ? r->slot[i] : -1;
        if (s < 0) {
            ch->decode_to_ptr = NULL;
            if (ch->width <= 0 || ch->height <= 0) continue;
            ch->decode_to_ptr = (uint8_t *)(r->scratch + used);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = ch->width * (int32_t)sizeof(float);
            used += (size_t)ch->width * (size_t)ch->height;
            continue;
        }
        ch->decode_to_ptr =
            (uint8_t *)(L->texels + ((size_t)y0 * (size_t)L->width + (size_t)x0) * c + (size_t)s);
        ch->user_pixel_stride = (int32_t)(c * sizeof(float));
        ch->user_line_stride = (int32_t)((size_t)L->width * c * sizeof(float));
    }
    return 1;
}

static exr_result_t read_tile(tiled_reader *r, coil_texture *tex, int l, int tx, int ty, int tw, int th)
{
    exr_chunk_info_t chunk;
    exr_result_t rv = exr_read_tile_chunk_info(r->ctx, 0, tx, ty, l, l, &chunk);
    if (rv != EXR_ERR_SUCCESS) return rv;
    const coil_texture_level *L = &tex->levels[l];
    int x0 = tx * tw, y0 = ty * th;
    if (chunk.width <= 0 || chunk.height <= 0 || x0 + chunk.width > L->width || y0 + chunk.height > L->height) {
        snprintf(r->note.text, sizeof r->note.text, "tile %d,%d of level %d lies outside the level", tx, ty, l);
        return EXR_ERR_CORRUPT_CHUNK;
    }
    rv = coil_exr_decoder_for_chunk(r->ctx, &chunk, &r->decoder, &r->decoder_ready);
    if (rv != EXR_ERR_SUCCESS) return rv;
    if (!bind_tile(r, tex, l, x0, y0)) return EXR_ERR_OUT_OF_MEMORY;
    rv = exr_decoding_choose_default_routines(r->ctx, 0, &r->decoder);
    if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(r->ctx, 0, &r->decoder);
    return rv;
}

/* Every tile's chunk must exist and be able to hold its pixels (lossless
 * codecs pack at most about 1032:1; see image/exr.c) before the levels
 * are allocated. */
static exr_result_t check_tiles(tiled_reader *r, int nlevels, int tw, int th, const int *ws, const int *hs)
{
    for (int l = 0; l < nlevels; l++) {
        int cx = (ws[l] + tw - 1) / tw, cy = (hs[l] + th - 1) / th;
        for (int ty = 0; ty < cy; ty++)
            for (int tx = 0; tx < cx; tx++) {
                exr_chunk_info_t chunk;
                exr_result_t rv = exr_read_tile_chunk_info(r->ctx, 0, tx, ty, l, l, &chunk);
                if (rv != EXR_ERR_SUCCESS) return rv;
                if ((double)chunk.packed_size * 2064.0 < (double)chunk.unpacked_size) {
                    snprintf(r->note.text, sizeof r->note.text, "tile %d,%d of level %d is too small for its pixels",
                             tx, ty, l);
                    return EXR_ERR_CORRUPT_CHUNK;
                }
            }
    }
    return EXR_ERR_SUCCESS;
}

static coil_status read_tiled(tiled_reader *r, double limit, coil_texture **out, char *err, size_t errlen)
{
    const char *path = r->path;
    uint32_t tw = 0, th = 0;
    exr_tile_level_mode_t mode;
    exr_tile_round_mode_t round;
    exr_attr_box2i_t window;
    exr_compression_t compression = EXR_COMPRESSION_NONE;
    exr_result_t rv = exr_get_tile_descriptor(r->ctx, 0, &tw, &th, &mode, &round);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(r->ctx, 0, &window);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_compression(r->ctx, 0, &compression);
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: corrupt tiled OpenEXR header: %s", path, coil_exr_result_message(&r->note, rv));
        return COIL_ERROR_INPUT;
    }
    if (compression == EXR_COMPRESSION_DWAA || compression == EXR_COMPRESSION_DWAB) {
        snprintf(err, errlen, "%s: DWA-compressed textures are not supported", path);
        return COIL_ERROR_INPUT;
    }
    if (mode == EXR_TILE_RIPMAP_LEVELS || round != EXR_TILE_ROUND_DOWN) {
        snprintf(err, errlen, "%s: only one-level or mip-mapped (rounded down) tiled OpenEXR textures are supported",
                 path);
        return COIL_ERROR_INPUT;
    }
    int64_t width = (int64_t)window.max.x - window.min.x + 1, height = (int64_t)window.max.y - window.min.y + 1;
    if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24) || tw == 0 || th == 0 ||
        tw > (1u << 24) || th > (1u << 24)) {
        snprintf(err, errlen, "%s: corrupt tiled OpenEXR header: bad data window or tile size", path);
        return COIL_ERROR_INPUT;
    }
    int channels = 0;
    coil_status st = tiled_channels(r, &channels, err, errlen);
    if (st != COIL_OK) return st;
    int ws[COIL_TEXTURE_MAX_LEVELS], hs[COIL_TEXTURE_MAX_LEVELS];
    int nlevels = coil_texture_level_sizes((int)width, (int)height, ws, hs);
    int32_t file_levels = 1;
    if (mode == EXR_TILE_MIPMAP_LEVELS) {
        rv = exr_get_tile_levels(r->ctx, 0, &file_levels, NULL);
        if (rv != EXR_ERR_SUCCESS || file_levels != nlevels) {
            snprintf(err, errlen, "%s: corrupt mip-mapped OpenEXR: %d levels for %lld x %lld", path, (int)file_levels,
                     (long long)width, (long long)height);
            return COIL_ERROR_INPUT;
        }
        for (int l = 0; l < nlevels; l++) {
            int32_t lw = 0, lh = 0;
            rv = exr_get_level_sizes(r->ctx, 0, l, l, &lw, &lh);
            if (rv != EXR_ERR_SUCCESS || lw != ws[l] || lh != hs[l]) {
                snprintf(err, errlen, "%s: corrupt mip-mapped OpenEXR: level %d size", path, l);
                return COIL_ERROR_INPUT;
            }
        }
    }
    st = check_limit(path, coil_texture_pyramid_bytes((int)width, (int)height, channels), limit, err, errlen);
    if (st != COIL_OK) return st;
    rv = check_tiles(r, (int)file_levels, (int)tw, (int)th, ws, hs);
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: truncated or corrupt OpenEXR file: %s", path, coil_exr_result_message(&r->note, rv));
        return COIL_ERROR_INPUT;
    }
    coil_texture *tex = coil_texture_alloc(path, (int)width, (int)height, channels, 0);
    if (!tex) {
        snprintf(err, errlen, "%s: out of memory for a %lld x %lld texture", path, (long long)width,
                 (long long)height);
        return COIL_ERROR_NOMEM;
    }
    parse_wrapmodes(r, tex);
    for (int l = 0; l < (int)file_levels && rv == EXR_ERR_SUCCESS; l++) {
        int cx = (ws[l] + (int)tw - 1) / (int)tw, cy = (hs[l] + (int)th - 1) / (int)th;
        for (int ty = 0; ty < cy && rv == EXR_ERR_SUCCESS; ty++)
            for (int tx = 0; tx < cx && rv == EXR_ERR_SUCCESS; tx++) rv = read_tile(r, tex, l, tx, ty, (int)tw, (int)th);
    }
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: truncated or corrupt OpenEXR file: %s", path, coil_exr_result_message(&r->note, rv));
        coil_texture_free(tex);
        return COIL_ERROR_INPUT;
    }
    /* A one-level tiled image gets its pyramid here, like a plain image. */
    if (file_levels == 1) coil_texture_build_levels(tex, NULL);
    *out = tex;
    return COIL_OK;
}

/* An EXR: tiled ones are read here, scanline ones by image/. */
static coil_status read_exr(const char *path, double limit, coil_texture **out, char *err, size_t errlen)
{
    tiled_reader *r = coil_calloc(1, sizeof *r);
    if (!r) {
        snprintf(err, errlen, "%s: out of memory", path);
        return COIL_ERROR_NOMEM;
    }
    r->path = path;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coil_exr_on_error;
    init.user_data = r;
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    exr_result_t rv = exr_start_read(&r->ctx, path, &init);
    coil_status st = COIL_OK;
    exr_storage_t storage = EXR_STORAGE_SCANLINE;
    exr_attr_box2i_t window;
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_storage(r->ctx, 0, &storage);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(r->ctx, 0, &window);
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: not an OpenEXR file, or its header is corrupt: %s", path, coil_exr_result_message(&r->note, rv));
        st = COIL_ERROR_INPUT;
    } else if (storage == EXR_STORAGE_TILED) {
        st = read_tiled(r, limit, out, err, errlen);
    } else if (storage != EXR_STORAGE_SCANLINE) {
        snprintf(err, errlen, "%s: deep OpenEXR images are not textures", path);
        st = COIL_ERROR_INPUT;
    } else {
        /* The reader's RGBA float image plus the pyramid, checked before
         * anything is decoded. */
        double w = (double)window.max.x - window.min.x + 1, h = (double)window.max.y - window.min.y + 1;
        st = w > 0 && h > 0 ? check_limit(path, w * h * 16.0 + coil_texture_pyramid_bytes((int)fmin(w, 1 << 25), (int)fmin(h, 1 << 25), 4),
                                          limit, err, errlen)
                            : COIL_OK;
    }
    if (r->decoder_ready) exr_decoding_destroy(r->ctx, &r->decoder);
    if (r->ctx) exr_finish(&r->ctx);
    free(r->scratch);
    int scanline = rv == EXR_ERR_SUCCESS && storage == EXR_STORAGE_SCANLINE;
    free(r);
    if (st != COIL_OK || !scanline) return st;
    return read_plain(coil_image_read_exr, path, limit, out, err, errlen);
}

coil_status coil_texture_read_file(const char *path, double limit, coil_texture **out, char *err, size_t errlen)
{
    *out = NULL;
    /* Non-blocking, and regular files only: a FIFO or a device named as a
     * texture must not hang or stream the load. */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        char reason[128];
        coil_describe_errno(errno, reason, sizeof reason);
        snprintf(err, errlen, "texture \"%s\": cannot open: %s", path, reason);
        return COIL_ERROR_INPUT;
    }
    struct stat info;
    if (fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
        close(fd);
        snprintf(err, errlen, "texture \"%s\": not a regular file", path);
        return COIL_ERROR_INPUT;
    }
    unsigned char head[24];
    ssize_t n = read(fd, head, sizeof head);
    close(fd);
    static const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};
    static const unsigned char png_magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n >= 4 && memcmp(head, exr_magic, 4) == 0) return read_exr(path, limit, out, err, errlen);
    if (n >= 8 && memcmp(head, png_magic, 8) == 0) {
        double w = 0, h = 0;
        if (png_size(head, (size_t)n, &w, &h) && w > 0 && h > 0) {
            coil_status st = check_limit(path, w * h * 16.0 + coil_texture_pyramid_bytes((int)fmin(w, 1 << 25), (int)fmin(h, 1 << 25), 4),
                                         limit, err, errlen);
            if (st != COIL_OK) return st;
        }
        return read_plain(coil_image_read_png, path, limit, out, err, errlen);
    }
    snprintf(err, errlen, "texture \"%s\": not a PNG or OpenEXR file", path);
    return COIL_ERROR_INPUT;
}

/* ---- tiled mip-mapped EXR: writing -------------------------------------- */

typedef struct tiled_writer {
    coil_exr_output out;               /* first: the context's user data points here */
    exr_context_t ctx;
    exr_encode_pipeline_t encoder;
    int encoder_ready;
} tiled_writer;

static exr_result_t define_tiled_part(tiled_writer *w, const coil_texture *tex)
{
    int part = 0;
    exr_result_t rv = exr_add_part(w->ctx, NULL, EXR_STORAGE_TILED, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(w->ctx, part, tex->levels[0].width, tex->levels[0].height,
                                                 EXR_COMPRESSION_ZIP);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_set_tile_descriptor(w->ctx, part, TILE_SIZE, TILE_SIZE,
                                     tex->nlevels > 1 ? EXR_TILE_MIPMAP_LEVELS : EXR_TILE_ONE_LEVEL,
                                     EXR_TILE_ROUND_DOWN);
    for (int c = 0; c < tex->channels && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(w->ctx, part, channel_names[tex->channels][c], EXR_PIXEL_FLOAT,
                             EXR_PERCEPTUALLY_LINEAR, 1, 1);
    char modes[32];
    snprintf(modes, sizeof modes, "%s,%s", coil_texture_wrap_name(tex->swrap), coil_texture_wrap_name(tex->twrap));
    if (rv == EXR_ERR_SUCCESS) rv = exr_attr_set_string(w->ctx, part, "wrapmodes", modes);
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(w->ctx);
    return rv;
}

static exr_result_t write_tile(tiled_writer *w, const coil_texture *tex, int l, int tx, int ty)
{
    exr_chunk_info_t chunk;
    exr_result_t rv = exr_write_tile_chunk_info(w->ctx, 0, tx, ty, l, l, &chunk);
    if (rv != EXR_ERR_SUCCESS) return rv;
    if (w->encoder_ready) {
        rv = exr_encoding_update(w->ctx, 0, &chunk, &w->encoder);
    } else {
        rv = exr_encoding_initialize(w->ctx, 0, &chunk, &w->encoder);
        if (rv == EXR_ERR_SUCCESS) w->encoder_ready = 1;
    }
    if (rv != EXR_ERR_SUCCESS) return rv;
    const coil_texture_level *L = &tex->levels[l];
    size_t c = (size_t)tex->channels;
    const float *origin = L->texels + ((size_t)ty * TILE_SIZE * (size_t)L->width + (size_t)tx * TILE_SIZE) * c;
    for (int i = 0; i < w->encoder.channel_count; i++) {
        exr_coding_channel_info_t *ch = &w->encoder.channels[i];
        int slot = 0;
        for (int k = 0; k < tex->channels; k++)
            if (strcmp(ch->channel_name, channel_names[tex->channels][k]) == 0) slot = k;
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
        ch->encode_from_ptr = (const uint8_t *)(origin + slot);
        ch->user_pixel_stride = (int32_t)(c * sizeof(float));
        ch->user_line_stride = (int32_t)((size_t)L->width * c * sizeof(float));
    }
    rv = exr_encoding_choose_default_routines(w->ctx, 0, &w->encoder);
    if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(w->ctx, 0, &w->encoder);
    return rv;
}

coil_status coil_texture_write_exr(const coil_texture *tex, const char *path, char *err, size_t errlen)
{
    if (tex->channels < 1 || tex->channels > 4) {
        snprintf(err, errlen, "%s: a texture file holds 1 to 4 channels, not %d", path, tex->channels);
        return COIL_ERROR_INPUT;
    }
    /* unique to this process and this call, as the image sink's are */
    int namelen = snprintf(NULL, 0, "%s.tmp-%ld-%" PRIxPTR, path, (long)getpid(), (uintptr_t)tex);
    char *temp = coil_alloc((size_t)namelen + 1, 1);
    tiled_writer *w = coil_calloc(1, sizeof *w);
    if (!temp || !w) {
        free(temp);
        free(w);
        snprintf(err, errlen, "%s: out of memory", path);
        return COIL_ERROR_NOMEM;
    }
    snprintf(temp, (size_t)namelen + 1, "%s.tmp-%ld-%" PRIxPTR, path, (long)getpid(), (uintptr_t)tex);
    /* Opened here, never over an existing file (a link planted under the
     * temporary's name is refused, not followed); OpenEXRCore writes
     * through the descriptor. */
    w->out.fd = open(temp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (w->out.fd < 0) {
        char reason[128];
        coil_describe_errno(errno, reason, sizeof reason);
        snprintf(err, errlen, "%s: cannot write the texture: %s", path, reason);
        free(temp);
        free(w);
        return COIL_ERROR_IO;
    }
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coil_exr_on_error;
    init.user_data = w;
    init.write_fn = coil_exr_write_fd;
    exr_result_t rv = exr_start_write(&w->ctx, temp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) w->ctx = NULL;
    if (rv == EXR_ERR_SUCCESS) rv = define_tiled_part(w, tex);
    for (int l = 0; l < tex->nlevels && rv == EXR_ERR_SUCCESS; l++) {
        int cx = (tex->levels[l].width + TILE_SIZE - 1) / TILE_SIZE;
        int cy = (tex->levels[l].height + TILE_SIZE - 1) / TILE_SIZE;
        for (int ty = 0; ty < cy && rv == EXR_ERR_SUCCESS; ty++)
            for (int tx = 0; tx < cx && rv == EXR_ERR_SUCCESS; tx++) rv = write_tile(w, tex, l, tx, ty);
    }
    if (w->encoder_ready) exr_encoding_destroy(w->ctx, &w->encoder);
    exr_result_t finished = w->ctx ? exr_finish(&w->ctx) : EXR_ERR_SUCCESS;
    if (rv == EXR_ERR_SUCCESS) rv = finished;
    int io_errno = w->out.io_errno;
    if (close(w->out.fd) != 0 && !io_errno) io_errno = errno;
    coil_status st = COIL_OK;
    if (io_errno) {
        char reason[128];
        coil_describe_errno(io_errno, reason, sizeof reason);
        snprintf(err, errlen, "%s: cannot write the texture: %s", path, reason);
        st = COIL_ERROR_IO;
    } else if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: cannot write the texture: %s", path, coil_exr_result_message(&w->out.message, rv));
        st = COIL_ERROR_IO;
    } else if (rename(temp, path) != 0) {
        char reason[128];
        coil_describe_errno(errno, reason, sizeof reason);
        snprintf(err, errlen, "%s: cannot write the texture: %s", path, reason);
        st = COIL_ERROR_IO;
    }
    if (st != COIL_OK) unlink(temp);
    free(temp);
    free(w);
    return st;
}

/* ---- MakeTexture ------------------------------------------------------- */

coil_status coil_make_texture(coil_context *ctx, const char *in, const char *out, coil_texture_wrap swrap,
                              coil_texture_wrap twrap, const char *filter, float swidth, float twidth)
{
    if (!ctx) return COIL_ERROR_INPUT;
    if (!in || !in[0] || !out || !out[0]) return coil_fail(ctx, COIL_ERROR_INPUT, "a texture needs an input and an output file name");
    coil_pyramid_filter pf;
    coil_pyramid_filter_default(&pf);
    if (filter && filter[0] && !coil_filter_from_name(filter, &pf.kind))
        return coil_fail(ctx, COIL_ERROR_INPUT,
                         "unknown filter \"%s\" (box, triangle, catmull-rom, gaussian, sinc)", filter);
    if (!isfinite(swidth) || !isfinite(twidth) || swidth > 64.0f || twidth > 64.0f)
        return coil_fail(ctx, COIL_ERROR_INPUT, "filter widths must be finite and at most 64");
    pf.swidth = swidth > 0.0f ? swidth : coil_filter_default_width(pf.kind);
    pf.twidth = twidth > 0.0f ? twidth : coil_filter_default_width(pf.kind);
    coil_texture *tex = NULL;
    char err[COIL_ERROR_MAX] = "";
    coil_status st = coil_texture_read_file(in, (double)coil_context_memory_limit(ctx), &tex, err, sizeof err);
    if (st != COIL_OK) return coil_fail(ctx, st, "%s", err);
    tex->swrap = swrap == COIL_WRAP_DEFAULT ? COIL_WRAP_PERIODIC : swrap;
    tex->twrap = twrap == COIL_WRAP_DEFAULT ? COIL_WRAP_PERIODIC : twrap;
    coil_texture_build_levels(tex, &pf);
    /* As images are written (image/target.c): through a symbolic link to
     * the file it names, never onto a directory or a device. */
    coil_output_target target;
    st = coil_output_resolve(ctx, out, &target);
    if (st == COIL_OK && target.direct) {
        st = coil_fail(ctx, COIL_ERROR_IO, "%s: a texture is written to a file, not a device", out);
    } else if (st == COIL_OK) {
        st = coil_texture_write_exr(tex, target.path, err, sizeof err);
        if (st != COIL_OK) coil_fail(ctx, st, "%s", err);
    }
    coil_output_target_free(&target);
    coil_texture_free(tex);
    return st;
}
