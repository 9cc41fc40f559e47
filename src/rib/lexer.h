/* Tokens of coil's RIB-flavoured scene format: request names, numbers,
 * "strings" with C escapes, [ ] array brackets; # comments run to the end of
 * the line. Every token carries its line and column (1-based, in bytes).
 *
 * The lexer never allocates per token: names and numbers point into the
 * source text, and decoded strings live in one buffer the lexer reuses (a
 * string token is valid until the next call). */
#ifndef COIL_RIB_LEXER_H
#define COIL_RIB_LEXER_H

#include <stddef.h>
#include "coil/coil.h"

typedef enum coil_token_kind {
    COIL_TOKEN_EOF,
    COIL_TOKEN_NAME,      /* a request name: [A-Za-z_][A-Za-z0-9_]* */
    COIL_TOKEN_NUMBER,
    COIL_TOKEN_STRING,
    COIL_TOKEN_LBRACKET,
    COIL_TOKEN_RBRACKET,
    COIL_TOKEN_ERROR      /* lexer->error holds the message */
} coil_token_kind;

typedef struct coil_token {
    coil_token_kind kind;
    int line, col;
    const char *text;     /* NAME, NUMBER: the source text; STRING: the decoded
                             value, NUL-terminated (lexer buffer) */
    size_t length;        /* bytes of text (STRING: decoded length) */
    double number;        /* NUMBER: the value (always finite, within float range) */
    int is_integer;       /* NUMBER: written without '.' or exponent */
} coil_token;

typedef struct coil_lexer {
    const char *pos, *end;
    const char *line_start;
    int line;
    char *buf;            /* decoded string of the last STRING token */
    size_t buf_cap;
    coil_status error_status; /* COIL_ERROR_INPUT, or COIL_ERROR_NOMEM */
    char error[256];      /* message of the last COIL_TOKEN_ERROR, without position */
} coil_lexer;

void coil_lexer_init(coil_lexer *lexer, const char *text, size_t length);
void coil_lexer_free(coil_lexer *lexer);
/* Reads the next token into *token and returns its kind. After an error the
 * lexer stays at the error (every later call fails the same way). */
coil_token_kind coil_lexer_next(coil_lexer *lexer, coil_token *token);

/* Reads the numbers that come next straight into out[0..max), each the
 * float of the value coil_lexer_next gives it, and returns how many: the
 * fast path of big arrays (no token per number). It stops before the first
 * token that is not a number, or that is a number it refuses (which
 * coil_lexer_next then reads or reports at its position), or when out is
 * full; lines and columns stay counted as coil_lexer_next counts them. */
size_t coil_lexer_read_floats(coil_lexer *lexer, float *out, size_t max);

/* "name", "number", "string", "'['", "']'", "end of file": for messages. */
const char *coil_token_kind_name(coil_token_kind kind);

#endif
