/* OpenEXR output and input through OpenEXRCore, the C API of OpenEXR 3.
 *
 * Output: one scanline part, ZIP compression (16 rows a chunk), channels
 * R, G, B (and A) as HALF, premultiplied linear, which is EXR's own
 * convention (Technical Introduction to OpenEXR, "Premultiplied vs.
 * Un-Premultiplied Color Channels"), and Z as FLOAT. Rows are
 * gathered until a chunk is complete and each chunk is compressed and
 * written at once, in increasing y; no more than one chunk is ever held.
 * Depth is written as given, so empty pixels keep their +inf (a valid FLOAT
 * value); a NaN depth is written as +inf, a NaN colour as 0. Infinite colour
 * stays infinite (HALF has infinities; values past 65504 round to them).
 *
 * OpenEXRCore writes through a callback on the sink's descriptor, so the
 * library never opens, renames or removes files itself, and its error
 * messages go to a buffer in the reader or writer, never to stderr. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/error.h"
#include "image/exr_message.h"
#include "image/exr_tile.h"
#include "image/image.h"
#include "util/array.h"
#include "util/mem.h"

/* As in sink.c: 2^28 pixels, 2^24 on a side (row strides are int32 bytes). */
#define MAX_IMAGE_PIXELS ((int64_t)1 << 28)
#define MAX_IMAGE_SIDE ((int64_t)1 << 24)

#include "image/writers.h"

void coil_exr_on_error(exr_const_context_t ctxt, exr_result_t code, const char *message)
{
    void *user = NULL;
    if (exr_get_user_data(ctxt, &user) != EXR_ERR_SUCCESS || !user) return;
    coil_exr_message *out = user;
    if (out->text[0]) return; /* keep the first message: later ones are consequences */
    snprintf(out->text, sizeof out->text, "%s",
             message ? message : exr_get_default_error_message(code));
}

exr_result_t coil_exr_decoder_for_chunk(exr_const_context_t ctxt, const exr_chunk_info_t *chunk,
                                        exr_decode_pipeline_t *decoder, int *ready)
{
    if (*ready) return exr_decoding_update(ctxt, 0, chunk, decoder);
    exr_result_t rv = exr_decoding_initialize(ctxt, 0, chunk, decoder);
    if (rv == EXR_ERR_SUCCESS) *ready = 1;
    return rv;
}

exr_result_t coil_exr_start_read(exr_context_t *ctx, const char *path, coil_exr_message *message)
{
    memset(message, 0, sizeof *message);
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coil_exr_on_error;
    init.user_data = message;
    *ctx = NULL;
    return exr_start_read(ctx, path, &init);
}

const char *coil_exr_result_message(const coil_exr_message *message, exr_result_t rv)
{
    return message->text[0] ? message->text : exr_get_default_error_message(rv);
}

/* ---- writing ---------------------------------------------------------- */

struct coil_exr_writer {
    coil_exr_output out;       /* first: the context's user data points here */
    exr_context_t ctx;
    int width, height;
    unsigned channels;
    const coil_display *display;
    int chunk_lines;           /* scanlines per chunk: 16 for ZIP */
    int chunk_y;               /* first row of the chunk being gathered */
    int buffered_rows;         /* rows of it gathered so far */
    float *rgba_rows;          /* chunk_lines * width * 4 */
    float *z_rows;             /* chunk_lines * width, or NULL without Z */
    exr_encode_pipeline_t encoder;
    int encoder_ready;
    int aov_channels;          /* an output variable's display: its 1 or 3 channels, else 0 */
    char aov_names[3][80];     /* "diffuse.R", "N.X", "s": OpenEXR's layer.channel names */
};

int64_t coil_exr_write_fd(exr_const_context_t ctxt, void *user, const void *buffer, uint64_t size, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb)
{
    coil_exr_output *out = user;
    const unsigned char *bytes = buffer;
    uint64_t done = 0;
    while (done < size) {
        ssize_t n = pwrite(out->fd, bytes + done, (size_t)(size - done), (off_t)(offset + done));
        if (n < 0) {
            if (errno == EINTR) continue;
            out->io_errno = errno;
            if (error_cb) error_cb(ctxt, EXR_ERR_WRITE_IO, "write failed");
            return -1;
        }
        done += (uint64_t)n;
    }
    return (int64_t)done;
}

static void report_write_failure(const coil_exr_writer *writer, exr_result_t rv, char *err,
                                 size_t errlen)
{
    if (writer->out.io_errno) {
        char reason[128];
        coil_describe_errno(writer->out.io_errno, reason, sizeof reason);
        snprintf(err, errlen, "cannot write image: %s", reason);
    } else {
        snprintf(err, errlen, "OpenEXR: %s", coil_exr_result_message(&writer->out.message, rv));
    }
}

static void free_writer(coil_exr_writer *writer)
{
    if (writer->encoder_ready) exr_encoding_destroy(writer->ctx, &writer->encoder);
    if (writer->ctx) exr_finish(&writer->ctx);
    free(writer->rgba_rows);
    free(writer->z_rows);
    free(writer);
}

static exr_result_t define_part(coil_exr_writer *writer)
{
    int part = 0;
    exr_result_t rv = exr_add_part(writer->ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(writer->ctx, part, writer->width, writer->height,
                                                 EXR_COMPRESSION_ZIP);
    /* OpenEXRCore keeps the channel list sorted by name, as the file format
     * requires, whatever the order they are added in. */
    const coil_display_tile *tile = writer->display->tile;
    /* A farm tile keeps full float colour: the merge converts once, as one
     * machine's render would. */
    exr_pixel_type_t colour = tile ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    if (rv == EXR_ERR_SUCCESS && tile) rv = coil_exr_tile_header(writer->ctx, part, tile);
    for (int c = 0; c < writer->aov_channels && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(writer->ctx, part, writer->aov_names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1,
                             1);
    if (rv == EXR_ERR_SUCCESS && !writer->aov_channels && (writer->channels & COIL_CHANNEL_RGB)) {
        const char *names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3 && rv == EXR_ERR_SUCCESS; c++)
            rv = exr_add_channel(writer->ctx, part, names[c], colour,
                                 EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    }
    if (rv == EXR_ERR_SUCCESS && (writer->channels & COIL_CHANNEL_A))
        rv = exr_add_channel(writer->ctx, part, "A", colour, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (rv == EXR_ERR_SUCCESS && (writer->channels & COIL_CHANNEL_Z))
        rv = exr_add_channel(writer->ctx, part, "Z", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (rv == EXR_ERR_SUCCESS && writer->display->shadow_camera_count > 0)
        rv = exr_attr_set_float_vector(writer->ctx, part, COIL_EXR_SHADOW_CAMERA,
                                       writer->display->shadow_camera_count, writer->display->shadow_camera);
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(writer->ctx);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_scanlines_per_chunk(writer->ctx, part, &writer->chunk_lines);
    if (rv == EXR_ERR_SUCCESS && writer->chunk_lines <= 0) rv = EXR_ERR_UNKNOWN;
    return rv;
}

coil_exr_writer *coil_exr_writer_open(int fd, const char *name, const coil_display *display,
                                      int width, int height, char *err, size_t errlen)
{
    coil_exr_writer *writer = coil_calloc(1, sizeof *writer);
    if (!writer) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    writer->out.fd = fd;
    writer->width = width;
    writer->height = height;
    writer->channels = display->channels;
    writer->display = display;
    if (display->aov != COIL_AOV_NONE && display->aov_name) {
        /* An output variable's display: its own channels, no A or Z. */
        writer->aov_channels = display->aov_size == 1 ? 1 : 3;
        writer->channels = COIL_CHANNEL_RGB;
        const char *suffix[2][3] = {{".R", ".G", ".B"}, {".X", ".Y", ".Z"}};
        for (int c = 0; c < writer->aov_channels; c++)
            snprintf(writer->aov_names[c], sizeof writer->aov_names[c], "%.60s%s", display->aov_name,
                     writer->aov_channels == 1 ? "" : suffix[display->aov_vector ? 1 : 0][c]);
    }

    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coil_exr_on_error;
    init.user_data = writer;
    init.write_fn = coil_exr_write_fd;
    exr_result_t rv = exr_start_write(&writer->ctx, name, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) writer->ctx = NULL;
    if (rv == EXR_ERR_SUCCESS) rv = define_part(writer);
    if (rv != EXR_ERR_SUCCESS) {
        report_write_failure(writer, rv, err, errlen);
        free_writer(writer);
        return NULL;
    }

    writer->rgba_rows = coil_alloc((size_t)writer->chunk_lines * (size_t)width, 4 * sizeof(float));
    if (writer->channels & COIL_CHANNEL_Z)
        writer->z_rows = coil_alloc((size_t)writer->chunk_lines * (size_t)width, sizeof(float));
    if (!writer->rgba_rows || ((writer->channels & COIL_CHANNEL_Z) && !writer->z_rows)) {
        snprintf(err, errlen, "out of memory");
        free_writer(writer);
        return NULL;
    }
    return writer;
}

/* Points the encoder's channels at the gathered rows, whatever order the
 * part lists them in. */
static void bind_encoder_channels(coil_exr_writer *writer)
{
    int rgba_line = writer->width * 4 * (int)sizeof(float);
    for (int i = 0; i < writer->encoder.channel_count; i++) {
        exr_coding_channel_info_t *ch = &writer->encoder.channels[i];
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
        const char *name = ch->channel_name;
        if (strcmp(name, "Z") == 0) {
            ch->encode_from_ptr = (const uint8_t *)writer->z_rows;
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = writer->width * (int32_t)sizeof(float);
            continue;
        }
        int component = strcmp(name, "R") == 0 ? 0 : strcmp(name, "G") == 0 ? 1
                        : strcmp(name, "B") == 0 ? 2 : 3;
        for (int c = 0; c < writer->aov_channels; c++)
            if (strcmp(name, writer->aov_names[c]) == 0) component = c;
        ch->encode_from_ptr = (const uint8_t *)(writer->rgba_rows + component);
        ch->user_pixel_stride = 4 * (int32_t)sizeof(float);
        ch->user_line_stride = rgba_line;
    }
}

static int flush_chunk(coil_exr_writer *writer, char *err, size_t errlen)
{
    exr_chunk_info_t chunk;
    /* chunk_y counts from the data window's top (a tile's is not 0) */
    int y0 = writer->display->tile ? writer->display->tile->y : 0;
    exr_result_t rv = exr_write_scanline_chunk_info(writer->ctx, 0, y0 + writer->chunk_y, &chunk);
    if (rv == EXR_ERR_SUCCESS) {
        if (writer->encoder_ready) {
            rv = exr_encoding_update(writer->ctx, 0, &chunk, &writer->encoder);
        } else {
            rv = exr_encoding_initialize(writer->ctx, 0, &chunk, &writer->encoder);
            if (rv == EXR_ERR_SUCCESS) writer->encoder_ready = 1;
        }
    }
    if (rv == EXR_ERR_SUCCESS) {
        bind_encoder_channels(writer);
        rv = exr_encoding_choose_default_routines(writer->ctx, 0, &writer->encoder);
    }
    if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(writer->ctx, 0, &writer->encoder);
    if (rv != EXR_ERR_SUCCESS) {
        report_write_failure(writer, rv, err, errlen);
        return 0;
    }
    writer->chunk_y += writer->buffered_rows;
    writer->buffered_rows = 0;
    return 1;
}

/* Copies rows into the chunk buffer: NaN colour becomes 0, NaN depth +inf. */
static void gather_rows(coil_exr_writer *writer, int nrows, const float *rgba, const float *z)
{
    size_t first = (size_t)writer->buffered_rows * (size_t)writer->width;
    size_t count = (size_t)nrows * (size_t)writer->width;
    float *colour_out = writer->rgba_rows + first * 4;
    for (size_t i = 0; i < count * 4; i++) colour_out[i] = isnan(rgba[i]) ? 0.0f : rgba[i];
    if (writer->z_rows) {
        float *z_out = writer->z_rows + first;
        for (size_t i = 0; i < count; i++) z_out[i] = isnan(z[i]) ? INFINITY : z[i];
    }
    writer->buffered_rows += nrows;
}

int coil_exr_writer_rows(coil_exr_writer *writer, int nrows, const float *rgba, const float *z,
                         char *err, size_t errlen)
{
    while (nrows > 0) {
        int rows_in_chunk = writer->height - writer->chunk_y;
        if (rows_in_chunk > writer->chunk_lines) rows_in_chunk = writer->chunk_lines;
        int take = rows_in_chunk - writer->buffered_rows;
        if (take > nrows) take = nrows;
        gather_rows(writer, take, rgba, z);
        rgba += (size_t)take * (size_t)writer->width * 4;
        if (z) z += (size_t)take * (size_t)writer->width;
        nrows -= take;
        if (writer->buffered_rows == rows_in_chunk && !flush_chunk(writer, err, errlen)) return 0;
    }
    return 1;
}

int coil_exr_writer_finish(coil_exr_writer *writer, char *err, size_t errlen)
{
    int ok = 1;
    if (writer->chunk_y != writer->height) {
        snprintf(err, errlen, "OpenEXR: %d of %d rows written", writer->chunk_y, writer->height);
        ok = 0;
    }
    if (writer->encoder_ready) {
        exr_encoding_destroy(writer->ctx, &writer->encoder);
        writer->encoder_ready = 0;
    }
    /* exr_finish writes the chunk offset table. */
    exr_result_t rv = exr_finish(&writer->ctx);
    writer->ctx = NULL;
    if (ok && (rv != EXR_ERR_SUCCESS || writer->out.io_errno)) {
        report_write_failure(writer, rv, err, errlen);
        ok = 0;
    }
    free_writer(writer);
    return ok;
}

void coil_exr_writer_abort(coil_exr_writer *writer)
{
    free_writer(writer);
}

/* ---- reading ---------------------------------------------------------- */

enum { SLOT_R, SLOT_G, SLOT_B, SLOT_A, SLOT_Z, SLOT_Y, SLOT_COUNT };
static const char *const slot_names[SLOT_COUNT] = {"R", "G", "B", "A", "Z", "Y"};

typedef struct exr_reader {
    coil_exr_message message;       /* first: the context's user data points here */
    exr_context_t ctx;
    int64_t min_x, min_y;      /* data window origin */
    int width, height;
    int has[SLOT_COUNT];
    int use_y;                 /* grey: Y and no R, G or B */
    float *rgba;
    float *z;
    exr_decode_pipeline_t decoder;
    int decoder_ready;
    float *scratch;            /* where channels coil does not use are decoded */
    size_t scratch_cap;        /* floats */
    /* A, B, G, R and nothing else: A is decoded apart (at scratch +
     * alpha_at) and copied in, since OpenEXRCore 3.1's fast unpacker for
     * exactly four half channels into reversed interleaved floats writes
     * them in file order (an RGBA file read back as A, B, G, R). */
    int alpha_apart;
    size_t alpha_at;
    int alpha_first_row;
} exr_reader;

static int channel_slot(const exr_reader *r, const exr_coding_channel_info_t *ch)
{
    int slot = SLOT_COUNT;
    for (int s = 0; s < SLOT_COUNT; s++)
        if (strcmp(ch->channel_name, slot_names[s]) == 0) slot = s;
    return slot == SLOT_Y && !r->use_y ? SLOT_COUNT : slot;
}

/* Points the decoder at the rows of this chunk. Channels coil does not use
 * (and Y when there is colour) are decoded into scratch memory rather than
 * skipped with a NULL pointer: OpenEXRCore 3.1's fast unpackers write
 * through every channel's pointer when the channels look interleaved, and a
 * crafted file with an unused channel first crashed there (fuzz_exr).
 * Returns 0 if out of memory. */
static int bind_decoder_channels(exr_reader *r, int first_row)
{
    size_t unused = 0;
    for (int i = 0; i < r->decoder.channel_count; i++) {
        const exr_coding_channel_info_t *ch = &r->decoder.channels[i];
        if (channel_slot(r, ch) == SLOT_COUNT && ch->width > 0 && ch->height > 0)
            unused += (size_t)ch->width * (size_t)ch->height;
    }
    int colour_slots = 0;
    for (int i = 0; i < r->decoder.channel_count; i++) {
        int slot = channel_slot(r, &r->decoder.channels[i]);
        colour_slots += slot == SLOT_R || slot == SLOT_G || slot == SLOT_B || slot == SLOT_A;
    }
    r->alpha_apart = r->decoder.channel_count == 4 && colour_slots == 4;
    size_t alpha_floats = 0;
    for (int i = 0; r->alpha_apart && i < r->decoder.channel_count; i++) {
        const exr_coding_channel_info_t *ch = &r->decoder.channels[i];
        if (channel_slot(r, ch) == SLOT_A && ch->width > 0 && ch->height > 0)
            alpha_floats = (size_t)ch->width * (size_t)ch->height;
    }
    if (COIL_ARRAY_RESERVE(r->scratch, &r->scratch_cap, unused + alpha_floats, 0) != COIL_OK) return 0;
    r->alpha_at = unused;
    r->alpha_first_row = first_row;
    size_t used = 0;
    for (int i = 0; i < r->decoder.channel_count; i++) {
        exr_coding_channel_info_t *ch = &r->decoder.channels[i];
        int slot = channel_slot(r, ch);
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
        if (slot == SLOT_COUNT) {
            ch->decode_to_ptr = NULL;
            if (ch->width <= 0 || ch->height <= 0) continue;
            ch->decode_to_ptr = (uint8_t *)(r->scratch + used);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = ch->width * (int32_t)sizeof(float);
            used += (size_t)ch->width * (size_t)ch->height;
            continue;
        }
        if (slot == SLOT_A && r->alpha_apart) {
            ch->decode_to_ptr = (uint8_t *)(r->scratch + r->alpha_at);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = ch->width * (int32_t)sizeof(float);
        } else if (slot == SLOT_Z) {
            ch->decode_to_ptr = (uint8_t *)(r->z + (size_t)first_row * (size_t)r->width);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = r->width * (int32_t)sizeof(float);
        } else {
            int component = slot == SLOT_Y ? SLOT_R : slot;
            ch->decode_to_ptr =
                (uint8_t *)(r->rgba + (size_t)first_row * (size_t)r->width * 4 + component);
            ch->user_pixel_stride = 4 * (int32_t)sizeof(float);
            ch->user_line_stride = r->width * 4 * (int32_t)sizeof(float);
        }
    }
    return 1;
}

static exr_result_t read_chunk(exr_reader *r, int y)
{
    exr_chunk_info_t chunk;
    exr_result_t rv = exr_read_scanline_chunk_info(r->ctx, 0, y, &chunk);
    if (rv != EXR_ERR_SUCCESS) return rv;
    int64_t first_row = (int64_t)chunk.start_y - r->min_y;
    if (first_row < 0 || chunk.height <= 0 || first_row + chunk.height > r->height ||
        chunk.start_x != r->min_x || chunk.width != r->width) {
        if (!r->message.text[0])
            snprintf(r->message.text, sizeof r->message.text,
                     "the chunk for row %d lies outside the data window", y);
        return EXR_ERR_CORRUPT_CHUNK;
    }
    rv = coil_exr_decoder_for_chunk(r->ctx, &chunk, &r->decoder, &r->decoder_ready);
    if (rv != EXR_ERR_SUCCESS) return rv;
    if (!bind_decoder_channels(r, (int)first_row)) return EXR_ERR_OUT_OF_MEMORY;
    rv = exr_decoding_choose_default_routines(r->ctx, 0, &r->decoder);
    if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(r->ctx, 0, &r->decoder);
    if (rv == EXR_ERR_SUCCESS && r->alpha_apart) {
        /* the chunk lies inside the data window (checked above): width x height floats */
        size_t n = (size_t)chunk.width * (size_t)chunk.height;
        float *rgba = r->rgba + (size_t)r->alpha_first_row * (size_t)r->width * 4;
        for (size_t i = 0; i < n; i++) rgba[i * 4 + 3] = r->scratch[r->alpha_at + i];
    }
    return rv;
}

/* Checks the header and finds the channels; fills width, height, has[]. */
static coil_status inspect_header(exr_reader *r, const char *path, char *err, size_t errlen)
{
    exr_storage_t storage;
    exr_attr_box2i_t window;
    const exr_attr_chlist_t *channels = NULL;
    exr_result_t rv = exr_get_storage(r->ctx, 0, &storage);
    if (rv == EXR_ERR_SUCCESS && storage != EXR_STORAGE_SCANLINE) {
        snprintf(err, errlen, "%s: only scanline OpenEXR images are supported (this one is %s)",
                 path, storage == EXR_STORAGE_TILED ? "tiled" : "deep");
        return COIL_ERROR_INPUT;
    }
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(r->ctx, 0, &window);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_channels(r->ctx, 0, &channels);
    if (rv != EXR_ERR_SUCCESS || !channels) {
        snprintf(err, errlen, "%s: corrupt OpenEXR header: %s", path,
                 coil_exr_result_message(&r->message, rv));
        return COIL_ERROR_INPUT;
    }
    int64_t width = (int64_t)window.max.x - window.min.x + 1;
    int64_t height = (int64_t)window.max.y - window.min.y + 1;
    if (width <= 0 || height <= 0) {
        snprintf(err, errlen, "%s: corrupt OpenEXR header: empty data window", path);
        return COIL_ERROR_INPUT;
    }
    if (width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE || width * height > MAX_IMAGE_PIXELS) {
        snprintf(err, errlen,
                 "%s: image of %lld x %lld pixels exceeds the limit of %lld pixels (%lld on a side)",
                 path, (long long)width, (long long)height, (long long)MAX_IMAGE_PIXELS,
                 (long long)MAX_IMAGE_SIDE);
        return COIL_ERROR_LIMIT;
    }
    r->min_x = window.min.x;
    r->min_y = window.min.y;
    r->width = (int)width;
    r->height = (int)height;

    int found = 0;
    for (int i = 0; i < channels->num_channels; i++) {
        const exr_attr_chlist_entry_t *entry = &channels->entries[i];
        for (int s = 0; s < SLOT_COUNT; s++) {
            if (!entry->name.str || strcmp(entry->name.str, slot_names[s]) != 0) continue;
            if (entry->x_sampling != 1 || entry->y_sampling != 1) {
                snprintf(err, errlen, "%s: subsampled channel %s is not supported", path,
                         slot_names[s]);
                return COIL_ERROR_INPUT;
            }
            r->has[s] = 1;
            found = 1;
        }
    }
    if (!found) {
        snprintf(err, errlen, "%s: no R, G, B, A, Y or Z channel", path);
        return COIL_ERROR_INPUT;
    }
    r->use_y = r->has[SLOT_Y] && !r->has[SLOT_R] && !r->has[SLOT_G] && !r->has[SLOT_B];
    return COIL_OK;
}

static coil_status read_pixels(exr_reader *r, const char *path, char *err, size_t errlen)
{
    int32_t lines = 0;
    exr_result_t rv = exr_get_scanlines_per_chunk(r->ctx, 0, &lines);
    if (rv == EXR_ERR_SUCCESS && lines <= 0) rv = EXR_ERR_INVALID_ATTR;
    exr_compression_t compression = EXR_COMPRESSION_NONE;
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_compression(r->ctx, 0, &compression);
    /* Every chunk must be in the file, and able to hold its pixels, before
     * the image is allocated: a damaged header of a few hundred bytes can
     * claim 2^28 pixels. No lossless codec packs more than about 1032:1
     * (zlib's limit; PXR24 adds 4:3 on floats, RLE and PIZ pack less), so
     * twice that is a safe bound; lossy DWA has none and is not checked. */
    int bounded = compression != EXR_COMPRESSION_DWAA && compression != EXR_COMPRESSION_DWAB;
    int major = 0, minor = 0, patch = 0;
    const char *extra = NULL;
    exr_get_library_version(&major, &minor, &patch, &extra);
    if (rv == EXR_ERR_SUCCESS && !bounded && (major < 3 || (major == 3 && minor < 2))) {
        /* OpenEXRCore before 3.2 cannot decode DWA: say so before allocating. */
        snprintf(err, errlen, "%s: DWAA/DWAB compression cannot be read with OpenEXRCore %d.%d", path, major, minor);
        return COIL_ERROR_INPUT;
    }
    for (int64_t y = r->min_y; rv == EXR_ERR_SUCCESS && y < r->min_y + r->height; y += lines) {
        exr_chunk_info_t chunk;
        rv = exr_read_scanline_chunk_info(r->ctx, 0, (int)y, &chunk);
        if (rv == EXR_ERR_SUCCESS && bounded && (double)chunk.packed_size * 2064.0 < (double)chunk.unpacked_size) {
            snprintf(r->message.text, sizeof r->message.text,
                     "the chunk for row %d holds %llu bytes, too few for its %llu bytes of pixels", (int)y,
                     (unsigned long long)chunk.packed_size, (unsigned long long)chunk.unpacked_size);
            rv = EXR_ERR_CORRUPT_CHUNK;
        }
    }
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: truncated or corrupt OpenEXR file: %s", path,
                 coil_exr_result_message(&r->message, rv));
        return COIL_ERROR_INPUT;
    }
    size_t pixels = (size_t)r->width * (size_t)r->height;
    r->rgba = coil_calloc(pixels, 4 * sizeof(float)); /* absent colour channels read as 0 */
    if (r->has[SLOT_Z]) r->z = coil_alloc(pixels, sizeof(float));
    if (!r->rgba || (r->has[SLOT_Z] && !r->z)) {
        snprintf(err, errlen, "%s: out of memory for a %d x %d image", path, r->width, r->height);
        return COIL_ERROR_NOMEM;
    }
    for (int64_t y = r->min_y; rv == EXR_ERR_SUCCESS && y < r->min_y + r->height; y += lines)
        rv = read_chunk(r, (int)y);
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: truncated or corrupt OpenEXR file: %s", path,
                 coil_exr_result_message(&r->message, rv));
        return COIL_ERROR_INPUT;
    }

    for (size_t i = 0; i < pixels; i++) {
        float *p = r->rgba + i * 4;
        if (r->use_y) p[1] = p[2] = p[0];
        if (!r->has[SLOT_A]) p[3] = 1.0f;
    }
    return COIL_OK;
}

/* Fills the caller's *out (zeroed on failure); the caller frees out->rgba and
 * out->z with free(). Part 0 of a scanline file; HALF, FLOAT or UINT channels
 * R, G, B, A, Z, or Y as grey; missing colour reads as 0, missing A as 1. */
static coil_status read_exr(const char *path, coil_image *out, char *err, size_t errlen)
{
    out->width = out->height = 0;
    out->rgba = NULL;
    out->z = NULL;

    /* Open it once ourselves for a plain "cannot open" message. */
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        char reason[128];
        coil_describe_errno(errno, reason, sizeof reason);
        snprintf(err, errlen, "%s: cannot open: %s", path, reason);
        return COIL_ERROR_INPUT;
    }
    close(fd);

    exr_reader *r = coil_calloc(1, sizeof *r);
    if (!r) {
        snprintf(err, errlen, "%s: out of memory", path);
        return COIL_ERROR_NOMEM;
    }
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coil_exr_on_error;
    init.user_data = r;
    /* Report missing or damaged chunks instead of guessing at them. */
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    exr_result_t rv = exr_start_read(&r->ctx, path, &init);
    coil_status status = COIL_OK;
    if (rv != EXR_ERR_SUCCESS) {
        r->ctx = NULL;
        snprintf(err, errlen, "%s: not an OpenEXR file, or its header is corrupt: %s", path,
                 coil_exr_result_message(&r->message, rv));
        status = COIL_ERROR_INPUT;
    }
    if (status == COIL_OK) status = inspect_header(r, path, err, errlen);
    if (status == COIL_OK) status = read_pixels(r, path, err, errlen);

    if (r->decoder_ready) exr_decoding_destroy(r->ctx, &r->decoder);
    if (r->ctx) exr_finish(&r->ctx);
    free(r->scratch);
    if (status == COIL_OK) {
        out->width = r->width;
        out->height = r->height;
        out->rgba = r->rgba;
        out->z = r->z;
    } else {
        free(r->rgba);
        free(r->z);
    }
    free(r);
    return status;
}

static coil_status read_exr_floats(const char *path, const char *attribute, float *values, int max, int *count,
                                   char *err, size_t errlen)
{
    *count = 0;
    coil_exr_message message;
    exr_context_t ctx = NULL;
    exr_result_t rv = coil_exr_start_read(&ctx, path, &message);
    if (rv != EXR_ERR_SUCCESS) {
        snprintf(err, errlen, "%s: not an OpenEXR file, or its header is corrupt: %s", path,
                 coil_exr_result_message(&message, rv));
        return COIL_ERROR_INPUT;
    }
    int32_t n = 0;
    const float *v = NULL;
    rv = exr_attr_get_float_vector(ctx, 0, attribute, &n, &v);
    coil_status st = COIL_OK;
    if (rv != EXR_ERR_SUCCESS || !v || n < 0 || n > max) {
        snprintf(err, errlen, "%s: no valid \"%s\" attribute", path, attribute);
        st = COIL_ERROR_INPUT;
    } else {
        memcpy(values, v, (size_t)n * sizeof *values);
        *count = n;
    }
    exr_finish(&ctx);
    return st;
}

/* The readers below fill a message buffer (OpenEXRCore reports into one);
 * the interface moves it into the context. */
coil_status coil_image_read_exr(coil_context *ctx, const char *path, coil_image *out)
{
    char err[COIL_ERROR_MAX] = "";
    coil_status st = read_exr(path, out, err, sizeof err);
    return st == COIL_OK ? st : coil_fail(ctx, st, "%s", err);
}

coil_status coil_image_read_exr_floats(coil_context *ctx, const char *path, const char *attribute, float *values,
                                       int max, int *count)
{
    char err[COIL_ERROR_MAX] = "";
    coil_status st = read_exr_floats(path, attribute, values, max, count, err, sizeof err);
    return st == COIL_OK ? st : coil_fail(ctx, st, "%s", err);
}
