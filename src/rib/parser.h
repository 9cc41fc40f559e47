/* The scene-file parser: reads requests (name, positional arguments, then a
 * parameter list of "name" value pairs), resolves parameter declarations
 * (rib/decls.c), and dispatches each request through the request table
 * (rib/request.h, rib/requests.c) to its handler. Handlers work on the
 * graphics state (state/state.h) held here; ReadArchive asks the parser to
 * read another file (coil_parser.include), which the parse loop does itself,
 * so that no handler calls back into the parser.
 *
 * Errors and warnings read "path:line:col: error: what" (rib/diag.h). */
#ifndef COIL_RIB_PARSER_H
#define COIL_RIB_PARSER_H

#include <stdint.h>
#include <sys/types.h>

#include "coil/shader.h"
#include "core/context.h"
#include "geometry/mesh_data.h"
#include "rib/decls.h"
#include "rib/lexer.h"
#include "rib/req_cond.h"
#include "rib/request.h"
#include "rib/rig.h"
#include "rib/user_vars.h"
#include "scene/scene.h"
#include "state/state.h"
#include "util/name_map.h"

#define COIL_MAX_ARCHIVE_DEPTH 32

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

/* A ReadArchive waiting to be read by the parse loop. */
typedef struct coil_include {
    const char *path;          /* resolved (work arena), NULL: none pending */
    const char *shown;         /* as written, for messages */
    int line, col;             /* of the request */
    int scoped;                /* Procedural "DelayedReadArchive": read inside an attribute block */
} coil_include;

struct coil_parser {
    coil_context *ctx;
    coil_state state;          /* the graphics state; state.scene is the frame being built */
    coil_arena work;           /* paths, names and declarations of this load */

    const char *path;          /* the file being read, for messages */
    const char *dir;           /* its directory, for relative paths ("" : working dir) */
    int depth;                 /* archive nesting: 0 for the top file */
    coil_open_file files[COIL_MAX_ARCHIVE_DEPTH + 1];
    int nfiles;
    coil_lexer *lexer;
    coil_token tok;            /* lookahead */
    coil_include include;

    /* Buffers for the request being read, reused by every request. */
    float *fbuf; size_t fcount, fcap;
    int *ibuf; size_t icount, icap;
    char *sbuf; size_t slen, scap;
    size_t *soff; size_t scount, soff_cap;
    const char **sptr; size_t sptr_cap;
    coil_raw_param *raw; int nraw; size_t raw_cap;
    coil_param *items; size_t items_cap;
    coil_source_pos *item_pos; size_t item_pos_cap;

    coil_decl_table decls;     /* Declare */
    coil_name_map warned;      /* keys already warned about */

    const char *skip_end;      /* skipping requests up to this name (ObjectEnd, ...) */
    const char *skip_begin;
    int skip_depth;
    int motion;                /* 0 no motion block, 1 take the next request, 2 skip to MotionEnd */
    const char *skip_path, *motion_path; /* where the skipped block and the motion block opened */
    int skip_line, skip_col, motion_line, motion_col;

    /* ObjectBegin definitions, newest first, and the one being recorded
     * (skip_* above then skip to its ObjectEnd) (rib/req_objects.c). */
    struct coil_rib_object *objects;
    int recording;             /* 1 an ObjectBegin, 2 an ArchiveBegin */
    const char *record_from, *record_handle;
    int record_line, record_col;
    coil_token record_refused; /* the first request an object may not hold (length 0: none) */
    size_t replayed;           /* bytes of instanced requests read so far (bounds nested instancing) */

    coil_cond_state cond;      /* IfBegin blocks (rib/req_cond.c) */
    coil_user_vars uservars;   /* what their expressions read (rib/user_vars.c) */

    coil_light_rig rig;        /* LightRig (rib/rig.c) */
    struct coil_hair_block *hair; /* the open HairBegin block (rib/req_hair.c), or NULL */

    /* The built-in head by detail (1..8), built at the first request that
     * asks for it and copied for the others (coil_rib_builtin_head). */
    coil_mesh_data heads[9];
    unsigned char head_built[9];

    coil_scene *counted;       /* frames before this one are in counted_bytes (rib/budget.c) */
    size_t counted_bytes;
};

/* Bytes the load holds so far, and the check after every request that the
 * total stays under the context's memory limit (rib/budget.c). */
size_t coil_rib_memory_used(coil_parser *p);
coil_status coil_rib_check_scene_memory(coil_parser *p, const coil_request *req);

coil_status coil_parser_init(coil_parser *p, coil_context *ctx, coil_scene *scene);
void coil_parser_free(coil_parser *p);

/* Parses `text` as the file `path` (for messages), resolving relative paths
 * against `dir`. Used for the top file and for every archive. */
/* coil_parse_text for text that starts at `line` of its file (an object's
 * recorded requests, rib/req_objects.c). */
coil_status coil_parse_text_at(coil_parser *p, const char *text, size_t length, const char *path, const char *dir,
                               int line);
/* A request name met while an ObjectBegin is recorded: refuses what
 * objects may not hold, ends the recording at ObjectEnd. */
coil_status coil_object_record_request(coil_parser *p, const coil_token *name);
coil_status coil_parse_text(coil_parser *p, const char *text, size_t length,
                            const char *path, const char *dir);
/* Reads and parses the file `path` (`shown` as written, for messages);
 * (line, col) is the including request, or 0 for the top file. */
coil_status coil_parse_file(coil_parser *p, const char *path, const char *shown, int line, int col);
/* After the top file: fails if a block is still open. */
coil_status coil_parse_finish(coil_parser *p);

/* The built-in demo scene (rib/demo.c). */
extern const char coil_demo_scene_text[];

#endif
