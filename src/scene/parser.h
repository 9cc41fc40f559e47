/* The scene-file parser: reads requests (name, positional arguments, then a
 * parameter list of "name" value pairs), resolves parameter declarations, and
 * dispatches through one table of requests (coil_requests in parser.c).
 *
 * To add a request, add a row to that table: its name, its positional
 * argument signature, a handler, and flags. Signature characters:
 *   f  a number            i  an integer          s  a string
 *   h  a light handle (integer or string)
 *   b  a basis (a string, or an array of 16 numbers)
 *   I  an array of integers (a bare integer counts as an array of one)
 *   F  an array of numbers
 *   M  a matrix: 16 numbers, bracketed or not
 *   |  the arguments after it are optional
 * A run of consecutive f/i arguments may also be written as one bracketed
 * array of exactly that many numbers (RIB's "Color [r g b]").
 *
 * Handlers report errors with coil_parse_error at a token position; the
 * message reads "path:line:col: error: what". */
#ifndef COIL_SCENE_PARSER_H
#define COIL_SCENE_PARSER_H

#include <stdint.h>
#include <sys/types.h>

#include "coil/shader.h"
#include "core/context.h"
#include "scene/lexer.h"
#include "scene/scene.h"
#include "scene/state.h"

#define COIL_MAX_ARGS 8
#define COIL_MAX_ARCHIVE_DEPTH 32

typedef enum coil_arg_kind {
    COIL_ARG_NUMBER, COIL_ARG_STRING, COIL_ARG_NUMBERS, COIL_ARG_INTS
} coil_arg_kind;

typedef struct coil_arg {
    coil_arg_kind kind;
    int line, col;
    float number;              /* NUMBER */
    int integer;               /* NUMBER read for an 'i' or 'h' argument */
    const char *string;        /* STRING */
    int count;                 /* NUMBERS, INTS */
    const float *floats;       /* NUMBERS */
    const int *ints;           /* INTS */
    size_t first;              /* internal: offset of the values in the request buffers */
} coil_arg;

typedef struct coil_source_pos { int line, col; } coil_source_pos;

typedef struct coil_request_def coil_request_def;

typedef struct coil_request {
    const coil_request_def *def;
    const char *name;          /* the table's name */
    int line, col;             /* of the request name */
    int nargs;                 /* positional arguments present */
    coil_arg args[COIL_MAX_ARGS];
    coil_param_list params;
    const coil_source_pos *param_pos; /* position of each parameter's name */
} coil_request;

typedef struct coil_parser coil_parser;
typedef coil_status (*coil_request_fn)(coil_parser *p, const coil_request *req);

enum {
    COIL_REQ_OPTION = 1u << 0, /* only before WorldBegin */
    COIL_REQ_WORLD = 1u << 1   /* only between WorldBegin and WorldEnd */
};

struct coil_request_def {
    const char *name;
    const char *args;          /* positional signature, see above */
    coil_request_fn handler;
    unsigned flags;            /* COIL_REQ_* */
};

/* A parameter type as declared: "[class] type[n]". */
typedef struct coil_decl {
    const char *name;
    coil_param_class storage;
    coil_param_type type;
    int size;                  /* floats (or strings) per element: float 1, color 3, hpoint 4, matrix 16, times n */
} coil_decl;

/* A raw parameter while its request is being read (values as offsets). */
typedef struct coil_raw_param {
    size_t name;               /* offset into sbuf */
    coil_param_type type;
    coil_param_class storage;
    int is_string;
    size_t first;
    int count;
    coil_source_pos pos;
} coil_raw_param;

/* A file currently being read, for cycle detection. */
typedef struct coil_open_file { dev_t dev; ino_t ino; } coil_open_file;

struct coil_parser {
    coil_context *ctx;
    coil_scene *scene;
    coil_state state;
    coil_arena work;           /* paths, names and declarations of this load */

    const char *path;          /* the file being read, for messages */
    const char *dir;           /* its directory, for relative paths ("" : working dir) */
    int depth;                 /* archive nesting: 0 for the top file */
    coil_open_file files[COIL_MAX_ARCHIVE_DEPTH + 1];
    int nfiles;
    coil_lexer *lexer;
    coil_token tok;            /* lookahead */

    /* Buffers for the request being read, reused by every request. */
    float *fbuf; size_t fcount, fcap;
    int *ibuf; size_t icount, icap;
    char *sbuf; size_t slen, scap;
    size_t *soff; size_t scount, soff_cap;
    const char **sptr; size_t sptr_cap;
    coil_raw_param *raw; int nraw, raw_cap;
    coil_param *items; coil_source_pos *item_pos; int items_cap;

    coil_decl *decls; int ndecls, decls_cap;   /* Declare, newest last */
    const char **warned; int nwarned, warned_cap; /* keys already warned about */

    const char *skip_end;      /* skipping requests up to this name (ObjectEnd, ...) */
    const char *skip_begin;
    int skip_depth;
    int motion;                /* 0 no motion block, 1 take the next request, 2 skip to MotionEnd */
};

coil_status coil_parser_init(coil_parser *p, coil_context *ctx, coil_scene *scene);
void coil_parser_free(coil_parser *p);

/* Parses `text` as the file `path` (for messages), resolving relative paths
 * against `dir`. Used for the top file and for every archive. */
coil_status coil_parse_text(coil_parser *p, const char *text, size_t length,
                            const char *path, const char *dir);
/* After the top file: fails if a block is still open. */
coil_status coil_parse_finish(coil_parser *p);

/* Errors and warnings at a position of the current file. */
coil_status coil_parse_error(coil_parser *p, int line, int col, coil_status status, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* Rewrites the message already in ctx (from a state or shade function) as
 * "path:line:col: error: <request>: <message>". */
coil_status coil_parse_error_ctx(coil_parser *p, int line, int col, coil_status status, const char *request);
void coil_parse_warn(coil_parser *p, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* Returns 1 (and remembers key) the first time key is seen in this load. */
int coil_parse_first_time(coil_parser *p, const char *key);

/* A declaration by name (Declare'd or standard), or NULL. */
const coil_decl *coil_parse_find_decl(const coil_parser *p, const char *name);
/* Parses "[class] type[n] [name]" into *out; with want_name the last word is
 * the name (stored in the parser's work arena). Returns 0 and writes a reason into err. */
int coil_parse_declaration(coil_parser *p, const char *text, int want_name, coil_decl *out,
                           char *err, size_t errlen);

/* The position of parameter `name` in req (or of the request itself). */
coil_source_pos coil_param_pos(const coil_request *req, const char *name);
const coil_param *coil_request_param(const coil_request *req, const char *name, int *index);

/* Resolves a path relative to the current file's directory (work arena). */
const char *coil_parse_resolve_path(coil_parser *p, const char *name);

/* ReadArchive / Include (scene/load.c). */
coil_status coil_req_read_archive(coil_parser *p, const coil_request *req);

/* The built-in demo scene (scene/demo.c). */
extern const char coil_demo_scene_text[];

/* The request table and the standard RenderMan requests coil skips. */
const coil_request_def *coil_find_request(const char *name, size_t length);
extern const coil_request_def coil_requests[];
extern const int coil_request_count;

#endif
