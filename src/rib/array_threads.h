/* A big array's numbers converted on several threads (rib/array_threads.c):
 * the array's text is cut at whitespace into pieces that threads convert at
 * once, each number by the lexer's one conversion, so the floats, and where
 * the lexer is left, are those of coil_lexer_read_floats for any thread
 * count. */
#ifndef COIL_RIB_ARRAY_THREADS_H
#define COIL_RIB_ARRAY_THREADS_H

#include <stddef.h>

#include "rib/lexer.h"

/* Room the numbers of the text from the lexer's position to the next ']'
 * may need (one per two bytes, and one per piece), or 0 when that text is
 * shorter than min_bytes: below it one thread is as fast. */
size_t coil_array_threads_room(const coil_lexer *lexer, size_t min_bytes);

/* coil_lexer_read_floats on up to `threads` threads (<= 0: every core) for
 * the same text; out has the room coil_array_threads_room gave. Returns how
 * many numbers were read, the lexer left where coil_lexer_read_floats
 * would have left it (a comment, a string, a bad number: the serial reader
 * takes over there). */
size_t coil_array_threads_read(coil_lexer *lexer, float *out, size_t room, int threads);

#endif
