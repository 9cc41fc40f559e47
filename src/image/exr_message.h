/* OpenEXRCore helpers shared by every reader and writer that uses it
 * (image/exr.c, texture/texfile.c): error messages go to a buffer in the
 * caller's struct, never to stderr; one decoder serves a file's chunks. */
#ifndef COIL_IMAGE_EXR_MESSAGE_H
#define COIL_IMAGE_EXR_MESSAGE_H

#include <openexr.h>
#include <stddef.h>
#include <stdint.h>

/* The first thing a reader or writer struct holds, so that the one error
 * callback finds the buffer through the context's user data. */
typedef struct coil_exr_message {
    char text[256];
} coil_exr_message;

/* What a writer struct holds first when it opens its file itself (a
 * temporary made with O_EXCL) and OpenEXRCore writes through
 * coil_exr_write_fd: the library never opens, renames or removes a file. */
typedef struct coil_exr_output {
    coil_exr_message message; /* first: coil_exr_on_error finds it */
    int fd;
    int io_errno;             /* errno of a failed pwrite(2), 0 if none */
} coil_exr_output;

/* The write_fn of an exr_context_initializer_t whose user_data points at a
 * coil_exr_output: pwrite(2) at the offset, whole. */
int64_t coil_exr_write_fd(exr_const_context_t ctxt, void *user, const void *buffer, uint64_t size, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb);

/* The error_handler_fn of an exr_context_initializer_t whose user_data
 * points at a struct starting with a coil_exr_message: keeps the first
 * message (later ones are consequences). */
void coil_exr_on_error(exr_const_context_t ctxt, exr_result_t code, const char *message);
/* The kept message, or OpenEXRCore's default one for rv. */
const char *coil_exr_result_message(const coil_exr_message *message, exr_result_t rv);
/* Points `decoder` at `chunk` of part 0: initialises it the first time
 * (*ready 0, then set to 1) and only updates it after, so one decoder
 * serves every chunk of a file. */
exr_result_t coil_exr_decoder_for_chunk(exr_const_context_t ctxt, const exr_chunk_info_t *chunk,
                                        exr_decode_pipeline_t *decoder, int *ready);
/* exr_start_read of path with the error callback writing into *message
 * (cleared first); *ctx is NULL unless it succeeds. */
exr_result_t coil_exr_start_read(exr_context_t *ctx, const char *path, coil_exr_message *message);

#endif
