/* The scene-file lexer. It is the inner loop of parsing big Curves files, so
 * numbers are converted by hand (no strtod: locale-independent and about
 * three times faster) and nothing is allocated per token. */
#include "rib/lexer.h"

#include <float.h>
#include <stdarg.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/array.h"
#include "util/mem.h"

void coil_lexer_init(coil_lexer *lx, const char *text, size_t length)
{
    memset(lx, 0, sizeof *lx);
    lx->pos = text;
    lx->end = text + length;
    lx->line_start = text;
    lx->line = 1;
    lx->error_status = COIL_OK;
    /* A UTF-8 byte-order mark (editors on Windows write one) is not text. */
    if (length >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) {
        lx->pos += 3;
        lx->line_start += 3;
    }
}

void coil_lexer_free(coil_lexer *lx)
{
    free(lx->buf);
    lx->buf = NULL;
    lx->buf_cap = 0;
}

const char *coil_token_kind_name(coil_token_kind kind)
{
    switch (kind) {
    case COIL_TOKEN_EOF: return "end of file";
    case COIL_TOKEN_NAME: return "name";
    case COIL_TOKEN_NUMBER: return "number";
    case COIL_TOKEN_STRING: return "string";
    case COIL_TOKEN_LBRACKET: return "'['";
    case COIL_TOKEN_RBRACKET: return "']'";
    case COIL_TOKEN_ERROR: break;
    }
    return "bad token";
}

static coil_token_kind fail(coil_lexer *lx, coil_token *tok, coil_status status, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static coil_token_kind fail(coil_lexer *lx, coil_token *tok, coil_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(lx->error, sizeof lx->error, fmt, ap);
    va_end(ap);
    lx->error_status = status;
    tok->kind = COIL_TOKEN_ERROR;
    /* Stay here: the next call reports the same error again. */
    lx->pos = lx->end;
    return COIL_TOKEN_ERROR;
}

/* Byte classes, looked up once per byte in the inner loops. */
enum { CLASS_SPACE = 1, CLASS_DELIMITER = 2 };

#define SPACE_CLASS (CLASS_SPACE | CLASS_DELIMITER)
static const unsigned char byte_class[256] = {
    ['\t'] = SPACE_CLASS, ['\n'] = SPACE_CLASS, ['\v'] = SPACE_CLASS, ['\f'] = SPACE_CLASS,
    ['\r'] = SPACE_CLASS, [' '] = SPACE_CLASS,
    ['['] = CLASS_DELIMITER, [']'] = CLASS_DELIMITER, ['"'] = CLASS_DELIMITER, ['#'] = CLASS_DELIMITER,
};
#undef SPACE_CLASS

static int is_space(unsigned char c) { return byte_class[c] & CLASS_SPACE; }

static int is_alpha(unsigned char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
static int is_digit(unsigned char c) { return c >= '0' && c <= '9'; }

/* Characters that may follow a number or a name directly: whitespace,
 * brackets, a string's quote, a comment's '#'. */
static int is_delimiter(unsigned char c) { return byte_class[c] & CLASS_DELIMITER; }

/* Exact powers of ten representable in a double. */
static const double exact_pow10[] = {
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22
};

static double scale_pow10(double v, int e)
{
    if (v == 0.0) return 0.0;
    if (e >= 0 && e <= 22) return v * exact_pow10[e];
    if (e < 0 && e >= -22) return v / exact_pow10[-e];
    if (e > 400) return HUGE_VAL;
    if (e < -400) return 0.0;
    return v * pow(10.0, e);
}

static int word_is(const char *p, size_t n, const char *word)
{
    if (strlen(word) != n) return 0;
    for (size_t i = 0; i < n; i++) {
        char c = p[i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != word[i]) return 0;
    }
    return 1;
}

static int is_nonfinite_word(const char *p, size_t n)
{
    return word_is(p, n, "nan") || word_is(p, n, "inf") || word_is(p, n, "infinity");
}

static const char *skip_to_delimiter(const char *p, const char *end)
{
    while (p < end && !is_delimiter((unsigned char)*p)) p++;
    return p;
}

/* What scan_number found. */
typedef enum number_scan {
    NUMBER_OK,
    NUMBER_SYNTAX,    /* not a number: lex_number says why */
    NUMBER_NONFINITE, /* beyond float range */
    NUMBER_RANGE      /* beyond 1e30 */
} number_scan;

/* The one conversion of a number's text [p, end) to a double: a sign,
 * digits with an optional point, an optional exponent, then a delimiter or
 * the end. Up to 19 significant digits are kept in an integer mantissa, the
 * rest only move the decimal exponent; the value is mantissa x 10^exp10
 * (scale_pow10: exact powers divide or multiply once, so numbers of up to
 * 15 digits and exponents within 22 are correctly rounded). *stop is where
 * the number ends. Inline: both the lexer and the array fast path use it. */
static inline number_scan scan_number(const char *p, const char *end, const char **stop, double *value,
                                      int *is_integer)
{
    int negative = 0;
    if (*p == '+' || *p == '-') {
        negative = (*p == '-');
        p++;
    }
    /* The digits once, accumulated without checks: with at most 19 of them
     * (about every number written), they all fit and the exponent is minus
     * the count after the point. Longer runs are read again by the rule. */
    const char *digits = p;
    uint64_t mantissa = 0;
    while (p < end && is_digit((unsigned char)*p)) mantissa = mantissa * 10 + (uint64_t)(*p++ - '0');
    size_t before_point = (size_t)(p - digits), after_point = 0;
    int integer = 1;
    if (p < end && *p == '.') {
        integer = 0;
        const char *f = ++p;
        while (p < end && is_digit((unsigned char)*p)) mantissa = mantissa * 10 + (uint64_t)(*p++ - '0');
        after_point = (size_t)(p - f);
    }
    if (before_point + after_point == 0) return NUMBER_SYNTAX;
    int exp10 = -(int)after_point;
    if (before_point + after_point > 19) {
        /* The first 19 significant digits (leading zeros are none); the
         * integer digits beyond them raise the exponent, the fraction's
         * beyond them are dropped. */
        int kept = 0;
        mantissa = 0;
        exp10 = 0;
        for (const char *q = digits; q < p; q++) {
            if (*q == '.') continue;
            int fraction = q > digits + before_point;
            if (kept < 19) {
                mantissa = mantissa * 10 + (uint64_t)(*q - '0');
                if (mantissa) kept++;
                if (fraction) exp10--;
            } else if (!fraction) {
                exp10++;
            }
        }
    }
    if (p < end && (*p == 'e' || *p == 'E')) {
        integer = 0;
        const char *q = p + 1;
        int eneg = 0, evalue = 0;
        if (q < end && (*q == '+' || *q == '-')) {
            eneg = (*q == '-');
            q++;
        }
        if (q >= end || !is_digit((unsigned char)*q)) return NUMBER_SYNTAX;
        while (q < end && is_digit((unsigned char)*q)) {
            if (evalue < 100000) evalue = evalue * 10 + (*q - '0');
            q++;
        }
        exp10 += eneg ? -evalue : evalue;
        p = q;
    }
    if (p < end && !is_delimiter((unsigned char)*p)) return NUMBER_SYNTAX;
    *stop = p;
    double v = scale_pow10((double)mantissa, exp10);
    if (!(fabs(v) <= FLT_MAX)) return NUMBER_NONFINITE;
    /* RenderMan's "infinity" is 1e30; beyond it, geometry makes dicing
     * arithmetic overflow, so such numbers are refused as input. */
    if (fabs(v) > 1e30) return NUMBER_RANGE;
    *value = negative ? -v : v;
    *is_integer = integer;
    return NUMBER_OK;
}

/* Says what is wrong with a number scan_number refused as syntax. */
static coil_token_kind bad_number(coil_lexer *lx, coil_token *tok)
{
    const char *start = lx->pos, *p = start, *end = lx->end;
    if (*p == '+' || *p == '-') p++;
    if (p < end && is_alpha((unsigned char)*p)) {
        const char *w = p;
        while (p < end && is_alpha((unsigned char)*p)) p++;
        const char *stop = skip_to_delimiter(p, end);
        if (stop == p && is_nonfinite_word(w, (size_t)(p - w)))
            return fail(lx, tok, COIL_ERROR_INPUT, "non-finite number '%.*s'", (int)(stop - start), start);
        return fail(lx, tok, COIL_ERROR_INPUT, "bad number '%.*s'", (int)(stop - start), start);
    }
    int any_digit = 0;
    while (p < end && is_digit((unsigned char)*p)) p++, any_digit = 1;
    if (p < end && *p == '.') {
        p++;
        while (p < end && is_digit((unsigned char)*p)) p++, any_digit = 1;
    }
    if (!any_digit) {
        const char *stop = skip_to_delimiter(p, end);
        if (stop == start) stop = start + 1;
        return fail(lx, tok, COIL_ERROR_INPUT, "bad number '%.*s'", (int)(stop - start), start);
    }
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        if (q < end && (*q == '+' || *q == '-')) q++;
        if (q >= end || !is_digit((unsigned char)*q))
            return fail(lx, tok, COIL_ERROR_INPUT, "bad number '%.*s'", (int)(skip_to_delimiter(q, end) - start),
                        start);
        while (q < end && is_digit((unsigned char)*q)) q++;
        p = q;
    }
    return fail(lx, tok, COIL_ERROR_INPUT, "bad number '%.*s'", (int)(skip_to_delimiter(p, end) - start), start);
}

static coil_token_kind lex_number(coil_lexer *lx, coil_token *tok)
{
    const char *start = lx->pos, *p = start;
    double v = 0.0;
    int is_integer = 0;
    switch (scan_number(start, lx->end, &p, &v, &is_integer)) {
    case NUMBER_OK: break;
    case NUMBER_SYNTAX: return bad_number(lx, tok);
    case NUMBER_NONFINITE:
        return fail(lx, tok, COIL_ERROR_INPUT, "non-finite number '%.*s'", (int)(p - start), start);
    case NUMBER_RANGE:
        return fail(lx, tok, COIL_ERROR_INPUT, "number '%.*s' is out of range (at most 1e30)", (int)(p - start),
                    start);
    }
    tok->kind = COIL_TOKEN_NUMBER;
    tok->text = start;
    tok->length = (size_t)(p - start);
    tok->number = v;
    tok->is_integer = is_integer;
    lx->pos = p;
    return COIL_TOKEN_NUMBER;
}

static int buf_put(coil_lexer *lx, size_t *n, char c)
{
    if (COIL_ARRAY_RESERVE(lx->buf, &lx->buf_cap, *n + 2, 0) != COIL_OK) return 0;
    lx->buf[(*n)++] = c;
    return 1;
}

static int octal(char c) { return c >= '0' && c <= '7'; }

static int hex_value(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

static coil_token_kind lex_string(coil_lexer *lx, coil_token *tok)
{
    const char *p = lx->pos + 1, *end = lx->end;
    size_t n = 0;
    for (;;) {
        if (p >= end) return fail(lx, tok, COIL_ERROR_INPUT, "unterminated string");
        char c = *p++;
        if (c == '"') break;
        if (c == '\n') {
            lx->line++;
            lx->line_start = p;
        } else if (c == '\\') {
            if (p >= end) return fail(lx, tok, COIL_ERROR_INPUT, "unterminated string");
            char e = *p++;
            switch (e) {
            case 'n': c = '\n'; break;
            case 't': c = '\t'; break;
            case 'r': c = '\r'; break;
            case 'b': c = '\b'; break;
            case 'f': c = '\f'; break;
            case 'v': c = '\v'; break;
            case 'a': c = '\a'; break;
            case '\\': c = '\\'; break;
            case '"': c = '"'; break;
            case '\'': c = '\''; break;
            case '?': c = '?'; break;
            case '\n': /* a backslash at the end of a line continues the string */
                lx->line++;
                lx->line_start = p;
                continue;
            case 'x': {
                int v = 0, k = 0, h;
                while (k < 2 && p < end && (h = hex_value(*p)) >= 0) {
                    v = v * 16 + h;
                    p++;
                    k++;
                }
                if (k == 0) return fail(lx, tok, COIL_ERROR_INPUT, "bad escape '\\x' in string");
                c = (char)v;
                break;
            }
            default:
                if (octal(e)) {
                    int v = e - '0', k = 1;
                    while (k < 3 && p < end && octal(*p)) {
                        v = v * 8 + (*p++ - '0');
                        k++;
                    }
                    if (v > 0377)
                        return fail(lx, tok, COIL_ERROR_INPUT,
                                    "octal escape '\\%o' in string is above \\377 (one byte)", v);
                    c = (char)v;
                } else {
                    if ((unsigned char)e < 0x20 || (unsigned char)e >= 0x7f)
                        return fail(lx, tok, COIL_ERROR_INPUT, "bad escape (byte 0x%02x) in string",
                                    (unsigned char)e);
                    return fail(lx, tok, COIL_ERROR_INPUT, "bad escape '\\%c' in string", e);
                }
            }
        }
        /* A NUL would cut the string short (a file name "a\0b" opening "a"). */
        if (c == '\0') return fail(lx, tok, COIL_ERROR_INPUT, "NUL byte in string (strings cannot hold one)");
        if (!buf_put(lx, &n, c)) return fail(lx, tok, COIL_ERROR_NOMEM, "out of memory reading a string");
    }
    if (!buf_put(lx, &n, '\0')) return fail(lx, tok, COIL_ERROR_NOMEM, "out of memory reading a string");
    tok->kind = COIL_TOKEN_STRING;
    tok->text = lx->buf;
    tok->length = n - 1;
    lx->pos = p;
    return COIL_TOKEN_STRING;
}

/* Skips whitespace and comments from p, counting lines; returns the next
 * token's start. Inline: the array fast path keeps the line in registers. */
static inline const char *skip_space(const char *p, const char *end, int *line, const char **line_start)
{
    for (;;) {
        while (p < end && is_space((unsigned char)*p)) {
            if (*p == '\n') {
                ++*line;
                *line_start = p + 1;
            }
            p++;
        }
        if (p < end && *p == '#') {
            const char *nl = memchr(p, '\n', (size_t)(end - p));
            p = nl ? nl : end;
            continue;
        }
        return p;
    }
}

coil_token_kind coil_lexer_next(coil_lexer *lx, coil_token *tok)
{
    const char *p = lx->pos, *end = lx->end;
    if (lx->error_status != COIL_OK) {
        tok->kind = COIL_TOKEN_ERROR;
        return COIL_TOKEN_ERROR;
    }
    p = skip_space(p, end, &lx->line, &lx->line_start);
    lx->pos = p;
    tok->line = lx->line;
    tok->col = (int)(p - lx->line_start) + 1;
    tok->text = p;
    tok->length = 0;
    tok->number = 0.0;
    tok->is_integer = 0;
    if (p >= end) {
        tok->kind = COIL_TOKEN_EOF;
        return COIL_TOKEN_EOF;
    }
    unsigned char c = (unsigned char)*p;
    if (is_digit(c) || c == '.' || c == '-' || c == '+') return lex_number(lx, tok);
    if (is_alpha(c)) {
        const char *q = p + 1;
        while (q < end && (is_alpha((unsigned char)*q) || is_digit((unsigned char)*q))) q++;
        if (q < end && !is_delimiter((unsigned char)*q)) {
            const char *stop = skip_to_delimiter(q, end);
            return fail(lx, tok, COIL_ERROR_INPUT, "bad name '%.*s'", (int)(stop - p), p);
        }
        if (is_nonfinite_word(p, (size_t)(q - p)))
            return fail(lx, tok, COIL_ERROR_INPUT, "non-finite number '%.*s'", (int)(q - p), p);
        tok->kind = COIL_TOKEN_NAME;
        tok->length = (size_t)(q - p);
        lx->pos = q;
        return COIL_TOKEN_NAME;
    }
    switch (c) {
    case '"': return lex_string(lx, tok);
    case '[':
        lx->pos = p + 1;
        tok->kind = COIL_TOKEN_LBRACKET;
        tok->length = 1;
        return COIL_TOKEN_LBRACKET;
    case ']':
        lx->pos = p + 1;
        tok->kind = COIL_TOKEN_RBRACKET;
        tok->length = 1;
        return COIL_TOKEN_RBRACKET;
    default: break;
    }
    if (c < 0x20 || c >= 0x7f)
        return fail(lx, tok, COIL_ERROR_INPUT, "unexpected byte 0x%02x (binary RIB is not supported)", c);
    return fail(lx, tok, COIL_ERROR_INPUT, "unexpected character '%c'", c);
}

size_t coil_lexer_read_floats(coil_lexer *lx, float *out, size_t max)
{
    if (lx->error_status != COIL_OK) return 0;
    const char *p = lx->pos, *end = lx->end, *line_start = lx->line_start;
    int line = lx->line;
    size_t n = 0;
    while (n < max) {
        p = skip_space(p, end, &line, &line_start);
        if (p >= end) break;
        unsigned char c = (unsigned char)*p;
        if (!(is_digit(c) || c == '.' || c == '-' || c == '+')) break;
        const char *stop;
        double v;
        int is_integer;
        if (scan_number(p, end, &stop, &v, &is_integer) != NUMBER_OK) break;
        out[n++] = (float)v;
        p = stop;
    }
    lx->pos = p;
    lx->line = line;
    lx->line_start = line_start;
    return n;
}
