/* Requests and parameter lists (RenderMan Interface 3.2, section 2.2 and
 * appendix C: the RIB binding): the parser reads each request into a
 * coil_request and hands it to its handler through the request table. */
#include "rib/parser.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rib/diag.h"
#include "rib/handlers.h"
#include "rib/req_cond.h"
#include "rib/req_hair.h"
#include "rib/source.h"
#include "util/array.h"
#include "util/mem.h"

static int name_equals(const char *a, const char *b, size_t blen)
{
    return strncmp(a, b, blen) == 0 && a[blen] == '\0';
}

/* ---- buffers ----------------------------------------------------------- */

static coil_status out_of_memory(coil_parser *p)
{
    return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_NOMEM, "out of memory");
}

/* Appends a string (len bytes + NUL) to the string pool; returns its offset. */
static int pool_string(coil_parser *p, const char *s, size_t len, size_t *offset)
{
    if (len > SIZE_MAX - p->slen - 1) return 0;
    if (COIL_ARRAY_RESERVE(p->sbuf, &p->scap, p->slen + len + 1, 0) != COIL_OK) return 0;
    memcpy(p->sbuf + p->slen, s, len);
    p->sbuf[p->slen + len] = '\0';
    *offset = p->slen;
    p->slen += len + 1;
    return 1;
}

/* Adds a string value; returns its index among the request's strings. */
static int push_string_value(coil_parser *p, const char *s, size_t len, size_t *index)
{
    size_t off;
    if (!pool_string(p, s, len, &off)) return 0;
    if (COIL_ARRAY_RESERVE(p->soff, &p->soff_cap, p->scount + 1, 0) != COIL_OK) return 0;
    p->soff[p->scount] = off;
    *index = p->scount++;
    return 1;
}

/* ---- reading tokens ---------------------------------------------------- */

static coil_status advance(coil_parser *p)
{
    if (coil_lexer_next(p->lexer, &p->tok) == COIL_TOKEN_ERROR)
        return coil_rib_error(p, p->tok.line, p->tok.col, p->lexer->error_status, "%s", p->lexer->error);
    return COIL_OK;
}

static const char *token_description(const coil_token *t)
{
    switch (t->kind) {
    case COIL_TOKEN_NUMBER: return "a number";
    case COIL_TOKEN_STRING: return "a string";
    case COIL_TOKEN_LBRACKET: return "an array";
    case COIL_TOKEN_RBRACKET: return "']'";
    case COIL_TOKEN_NAME: return "a request name";
    default: return "the end of the file";
    }
}

/* Makes room in fbuf for `need` floats. Small buffers grow as arrays do;
 * from 64 KiB on the buffer grows into blocks of whole 2 MiB pages
 * (coil_alloc's huge pages), at least doubling: a big Curves file's "P" is
 * read into one block that costs a page fault or two, where doubling by
 * realloc faulted in every 4 KiB page of each step, the biggest cost of
 * loading it. Every growth of fbuf goes through here (a coil_alloc block is
 * never realloc'd). */
static int reserve_floats(coil_parser *p, size_t need)
{
    if (need <= p->fcap) return 1;
    const size_t huge = ((size_t)2 << 20) / sizeof *p->fbuf, small = huge / 32;
    if (need <= small) return COIL_ARRAY_RESERVE(p->fbuf, &p->fcap, need, 0) == COIL_OK;
    size_t cap = p->fcap < huge ? huge : p->fcap;
    while (cap < need) {
        if (cap > SIZE_MAX / 2 / sizeof *p->fbuf) return 0;
        cap *= 2;
    }
    float *block = coil_alloc(cap, sizeof *block);
    if (!block) return 0;
    if (p->fcount) memcpy(block, p->fbuf, p->fcount * sizeof *block);
    free(p->fbuf);
    p->fbuf = block;
    p->fcap = cap;
    return 1;
}

static int fits_int(double v) { return v >= INT_MIN && v <= INT_MAX && v == floor(v); }

/* Reads a bracketed array (p->tok is '['). Numbers go to fbuf (or ibuf when
 * want_ints), strings to the string pool. */
static coil_status read_array(coil_parser *p, const char *request, int want_ints, int *is_string,
                              size_t *first, int *count)
{
    coil_token open = p->tok;
    int strings = -1; /* unknown until the first value */
    size_t start = want_ints ? p->icount : p->fcount;
    size_t sstart = p->scount;
    for (;;) {
        /* Runs of numbers go straight into fbuf; what the fast path does not
         * take (the first string, ']', an error) is read as a token. */
        if (!want_ints && strings != 1) {
            if (!reserve_floats(p, p->fcount + 64)) return out_of_memory(p);
            size_t got = coil_lexer_read_floats(p->lexer, p->fbuf + p->fcount, p->fcap - p->fcount);
            if (got) strings = 0;
            p->fcount += got;
        }
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
        coil_token_kind k = p->tok.kind;
        if (k == COIL_TOKEN_NUMBER) {
            if (strings == 1) goto mixed;
            strings = 0;
            if (want_ints) {
                if (!fits_int(p->tok.number))
                    return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                            "%s: expected an integer, got '%.*s'", request,
                                            (int)p->tok.length, p->tok.text);
                if (p->icount == p->icap && COIL_ARRAY_RESERVE(p->ibuf, &p->icap, p->icount + 1, 0) != COIL_OK)
                    return out_of_memory(p);
                p->ibuf[p->icount++] = (int)p->tok.number;
            } else {
                if (!reserve_floats(p, p->fcount + 1))
                    return out_of_memory(p);
                p->fbuf[p->fcount++] = (float)p->tok.number;
            }
        } else if (k == COIL_TOKEN_STRING) {
            if (strings == 0 || want_ints) goto mixed;
            strings = 1;
            size_t idx;
            if (!push_string_value(p, p->tok.text, p->tok.length, &idx)) return out_of_memory(p);
        } else if (k == COIL_TOKEN_RBRACKET) {
            break;
        } else if (k == COIL_TOKEN_LBRACKET) {
            return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                    "%s: '[' inside an array", request);
        } else {
            return coil_rib_error(p, open.line, open.col, COIL_ERROR_INPUT,
                                    "%s: unmatched '[' (array not closed before %s)", request,
                                    token_description(&p->tok));
        }
        continue;
    mixed:
        return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                want_ints ? "%s: expected integers in the array, got a string"
                                          : "%s: mixed numbers and strings in one array", request);
    }
    *is_string = strings == 1;
    if (strings == 1) {
        *first = sstart;
        *count = (int)(p->scount - sstart);
    } else {
        size_t n = (want_ints ? p->icount : p->fcount) - start;
        if (n > INT_MAX) return coil_rib_error(p, open.line, open.col, COIL_ERROR_LIMIT, "%s: array too long", request);
        *first = start;
        *count = (int)n;
    }
    return advance(p);
}

static coil_status read_args(coil_parser *p, coil_request *req)
{
    const char *sig = req->def->args;
    const char *name = req->name;
    int total = 0;
    for (const char *s = sig; *s; s++) total += *s != '|';
    int optional = 0;
    for (const char *s = sig; *s; s++) {
        char c = *s;
        if (c == '|') {
            optional = 1;
            continue;
        }
        const coil_token *t = &p->tok;
        int numeric = (c == 'f' || c == 'i' || c == 'M' || c == 'F' || c == 'I');
        if (t->kind == COIL_TOKEN_NAME || t->kind == COIL_TOKEN_EOF ||
            (optional && numeric && t->kind == COIL_TOKEN_STRING)) {
            if (optional) break;
            return coil_rib_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                    "%s: expected %d argument%s, got %d", name, total,
                                    total == 1 ? "" : "s", req->nargs);
        }
        if (t->kind == COIL_TOKEN_RBRACKET)
            return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT, "unmatched ']'");
        coil_arg *a = &req->args[req->nargs];
        memset(a, 0, sizeof *a);
        a->line = t->line;
        a->col = t->col;
        int argno = req->nargs + 1;
        switch (c) {
        case 'f':
        case 'i': {
            if (t->kind == COIL_TOKEN_LBRACKET) {
                /* a run of numbers given as one array */
                int run = 0;
                while (s[run] == 'f' || s[run] == 'i') run++;
                int is_string, count;
                size_t first;
                coil_source_pos at = {t->line, t->col};
                coil_status st = read_array(p, name, 0, &is_string, &first, &count);
                if (st != COIL_OK) return st;
                /* the run, or its first part ("Hyperboloid [x1 y1 z1] [x2 y2 z2] tmax") */
                if (is_string || count < 1 || count > run)
                    return coil_rib_error(p, at.line, at.col, COIL_ERROR_INPUT,
                                            "%s: expected an array of %d numbers", name, run);
                run = count;
                for (int k = 0; k < run; k++) {
                    coil_arg *b = &req->args[req->nargs++];
                    memset(b, 0, sizeof *b);
                    b->kind = COIL_ARG_NUMBER;
                    b->line = at.line;
                    b->col = at.col;
                    double v = p->fbuf[first + (size_t)k];
                    if (s[k] == 'i' && !fits_int(v))
                        return coil_rib_error(p, at.line, at.col, COIL_ERROR_INPUT,
                                                "%s: argument %d should be an integer", name, req->nargs);
                    b->number = (float)v;
                    b->integer = s[k] == 'i' ? (int)v : 0;
                }
                s += run - 1;
                continue;
            }
            if (t->kind != COIL_TOKEN_NUMBER)
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a number, not %s", name, argno,
                                        token_description(t));
            if (c == 'i' && !fits_int(t->number))
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be an integer, not '%.*s'", name, argno,
                                        (int)t->length, t->text);
            a->kind = COIL_ARG_NUMBER;
            a->number = (float)t->number;
            a->integer = c == 'i' ? (int)t->number : 0;
            break;
        }
        case 's':
            if (t->kind != COIL_TOKEN_STRING)
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a string, not %s", name, argno,
                                        token_description(t));
            a->kind = COIL_ARG_STRING;
            if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            break;
        case 'h':
            if (t->kind == COIL_TOKEN_STRING) {
                a->kind = COIL_ARG_STRING;
                if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            } else if (t->kind == COIL_TOKEN_NUMBER && fits_int(t->number)) {
                a->kind = COIL_ARG_NUMBER;
                a->number = (float)t->number;
                a->integer = (int)t->number;
            } else {
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a light handle (an integer or a string)",
                                        name, argno);
            }
            break;
        case 'b':
            if (t->kind == COIL_TOKEN_STRING) {
                a->kind = COIL_ARG_STRING;
                if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            } else if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string, count;
                coil_status st = read_array(p, name, 0, &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string || count != 16)
                    return coil_rib_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                            "%s: argument %d should be a basis name or 16 numbers", name, argno);
                a->kind = COIL_ARG_NUMBERS;
                a->count = 16;
                req->nargs++;
                continue;
            } else {
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a basis name or 16 numbers", name, argno);
            }
            break;
        case 'I':
        case 'F':
            if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string, count;
                coil_status st = read_array(p, name, c == 'I', &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string)
                    return coil_rib_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                            "%s: argument %d should be an array of numbers", name, argno);
                a->kind = c == 'I' ? COIL_ARG_INTS : COIL_ARG_NUMBERS;
                a->count = count;
                req->nargs++;
                continue;
            }
            if (t->kind != COIL_TOKEN_NUMBER)
                return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be an array of %s, not %s", name, argno,
                                        c == 'I' ? "integers" : "numbers", token_description(t));
            if (c == 'I') {
                if (!fits_int(t->number))
                    return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                            "%s: expected an integer, got '%.*s'", name, (int)t->length, t->text);
                if (COIL_ARRAY_RESERVE(p->ibuf, &p->icap, p->icount + 1, 0) != COIL_OK) return out_of_memory(p);
                a->first = p->icount;
                p->ibuf[p->icount++] = (int)t->number;
                a->kind = COIL_ARG_INTS;
            } else {
                if (!reserve_floats(p, p->fcount + 1)) return out_of_memory(p);
                a->first = p->fcount;
                p->fbuf[p->fcount++] = (float)t->number;
                a->kind = COIL_ARG_NUMBERS;
            }
            a->count = 1;
            break;
        case 'S':
            if (t->kind == COIL_TOKEN_STRING) {
                size_t idx;
                if (!push_string_value(p, t->text, t->length, &idx)) return out_of_memory(p);
                a->first = idx;
                a->count = 1;
                a->kind = COIL_ARG_STRINGS;
                break;
            }
            if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string, count;
                coil_status st = read_array(p, name, 0, &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (!is_string && count > 0)
                    return coil_rib_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                            "%s: argument %d should be an array of strings", name, argno);
                a->kind = COIL_ARG_STRINGS;
                a->count = count;
                req->nargs++;
                continue;
            }
            return coil_rib_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                    "%s: argument %d should be an array of strings, not %s", name, argno,
                                    token_description(t));
        case 'M': {
            int count = 0;
            if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string;
                coil_status st = read_array(p, name, 0, &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string) count = -1;
            } else if (t->kind == COIL_TOKEN_NUMBER) {
                a->first = p->fcount;
                while (p->tok.kind == COIL_TOKEN_NUMBER && count < 16) {
                    if (!reserve_floats(p, p->fcount + 1)) return out_of_memory(p);
                    p->fbuf[p->fcount++] = (float)p->tok.number;
                    count++;
                    coil_status st = advance(p);
                    if (st != COIL_OK) return st;
                }
            }
            if (count != 16)
                return coil_rib_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a matrix of 16 numbers", name, argno);
            a->kind = COIL_ARG_NUMBERS;
            a->count = 16;
            req->nargs++;
            continue;
        }
        default:
            return coil_rib_error(p, req->line, req->col, COIL_ERROR_RENDER,
                                    "%s: bad signature in the request table", name);
        }
        req->nargs++;
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
    }
    return COIL_OK;
}

/* Attribute and Option values given as tokens where a number is declared,
 * as PRMan, BMRT and Aqsis read them (Attribute "light" "shadows" ["on"]):
 * "on", "true", "yes" are 1, "off", "false", "no" are 0, and a string that is
 * a whole number ("2", "0.5") is that number. The strings at soff[first..]
 * become numbers appended to fbuf; *out is their first index, or
 * (size_t)-1 when a string is none of these (the caller then reports the
 * type mismatch). */
static coil_status coerce_tokens(coil_parser *p, size_t first, int count, size_t *out)
{
    static const char *const on[] = {"on", "true", "yes"}, *const off[] = {"off", "false", "no"};
    size_t start = p->fcount;
    *out = (size_t)-1;
    for (int k = 0; k < count; k++) {
        const char *v = p->sbuf + p->soff[first + (size_t)k];
        double x = 0.0;
        int ok = 0;
        for (int j = 0; j < 3 && !ok; j++) {
            if (strcmp(v, on[j]) == 0) ok = 1, x = 1.0;
            else if (strcmp(v, off[j]) == 0) ok = 1, x = 0.0;
        }
        if (!ok && v[0] && strchr("+-.0123456789", v[0])) {
            char *end;
            x = strtod(v, &end);
            ok = *end == '\0' && isfinite(x);
        }
        if (!ok) {
            p->fcount = start;
            return COIL_OK;
        }
        if (!reserve_floats(p, p->fcount + 1)) return out_of_memory(p);
        p->fbuf[p->fcount++] = (float)x;
    }
    *out = start;
    return COIL_OK;
}

static coil_status read_params(coil_parser *p, coil_request *req)
{
    const char *rname = req->name;
    while (p->tok.kind == COIL_TOKEN_STRING) {
        coil_token nt = p->tok;
        coil_decl decl;
        int declared = 1;
        size_t name_off;
        if (memchr(nt.text, ' ', nt.length) || memchr(nt.text, '\t', nt.length)) {
            char err[256];
            const char *word;
            size_t wlen;
            if (!coil_decl_parse(nt.text, 1, &decl, &word, &wlen, err, sizeof err))
                return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: %s", rname, err);
            if (!pool_string(p, word, wlen, &name_off)) return out_of_memory(p);
        } else {
            coil_decl tmp;
            const coil_decl *d = coil_decl_find(&p->decls, nt.text, &tmp);
            if (d) decl = *d;
            else declared = 0;
            if (!pool_string(p, nt.text, nt.length, &name_off)) return out_of_memory(p);
        }
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
        int is_string = 0, count = 0;
        size_t first = 0;
        const char *pname = p->sbuf + name_off;
        switch (p->tok.kind) {
        case COIL_TOKEN_NUMBER:
            if (!reserve_floats(p, p->fcount + 1)) return out_of_memory(p);
            first = p->fcount;
            p->fbuf[p->fcount++] = (float)p->tok.number;
            count = 1;
            st = advance(p);
            break;
        case COIL_TOKEN_STRING:
            if (!push_string_value(p, p->tok.text, p->tok.length, &first)) return out_of_memory(p);
            is_string = 1;
            count = 1;
            st = advance(p);
            break;
        case COIL_TOKEN_LBRACKET:
            st = read_array(p, rname, 0, &is_string, &first, &count);
            break;
        case COIL_TOKEN_RBRACKET:
            return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT, "unmatched ']'");
        default:
            return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: parameter \"%s\" has no value",
                                    rname, p->sbuf + name_off);
        }
        if (st != COIL_OK) return st;
        pname = p->sbuf + name_off; /* the pool may have moved */
        if (!declared) {
            decl.storage = COIL_CLASS_UNIFORM;
            decl.type = is_string ? COIL_PARAM_STRING : COIL_PARAM_FLOAT;
            decl.size = 1;
            char key[300];
            snprintf(key, sizeof key, "undeclared:%s", pname);
            if (coil_rib_first_time(p, key))
                coil_rib_warn(p, nt.line, nt.col, "%s: parameter \"%s\" is not declared; assuming \"uniform %s\"",
                                rname, pname, is_string ? "string" : "float");
        }
        if (count > 0 && is_string && decl.type != COIL_PARAM_STRING && (name_equals("Attribute", rname, strlen(rname)) ||
                                                                     name_equals("Option", rname, strlen(rname)))) {
            size_t numbers;
            st = coerce_tokens(p, first, count, &numbers);
            if (st != COIL_OK) return st;
            if (numbers != (size_t)-1) is_string = 0, first = numbers;
        }
        if (count > 0 && is_string != (decl.type == COIL_PARAM_STRING))
            return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: \"%s\" should be %s, not %s",
                                    rname, pname, decl.type == COIL_PARAM_STRING ? "strings" : "numbers",
                                    is_string ? "strings" : "numbers");
        if (decl.size > 1 && count % decl.size != 0)
            return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT,
                                    "%s: \"%s\" has %d values, not a multiple of %d", rname, pname, count,
                                    decl.size);
        if (p->nraw == INT_MAX || COIL_ARRAY_RESERVE(p->raw, &p->raw_cap, (size_t)p->nraw + 1, 0) != COIL_OK)
            return out_of_memory(p);
        coil_raw_param *r = &p->raw[p->nraw++];
        r->name = name_off;
        r->type = decl.type;
        r->storage = decl.storage;
        r->is_string = is_string || decl.type == COIL_PARAM_STRING;
        r->first = first;
        r->count = count;
        r->pos.line = nt.line;
        r->pos.col = nt.col;
    }
    return COIL_OK;
}

/* Turns offsets into pointers once the request's buffers stop growing. */
static coil_status finalize_request(coil_parser *p, coil_request *req)
{
    if (COIL_ARRAY_RESERVE(p->sptr, &p->sptr_cap, p->scount + 1, 0) != COIL_OK) return out_of_memory(p);
    for (size_t k = 0; k < p->scount; k++) p->sptr[k] = p->sbuf + p->soff[k];
    if (COIL_ARRAY_RESERVE(p->items, &p->items_cap, (size_t)p->nraw, 0) != COIL_OK ||
        COIL_ARRAY_RESERVE(p->item_pos, &p->item_pos_cap, (size_t)p->nraw, 0) != COIL_OK)
        return out_of_memory(p);
    static const float no_floats[1] = {0.0f};
    static const int no_ints[1] = {0};
    for (int i = 0; i < p->nraw; i++) {
        const coil_raw_param *r = &p->raw[i];
        coil_param *it = &p->items[i];
        it->name = p->sbuf + r->name;
        it->type = r->type;
        it->storage = r->storage;
        it->count = r->count;
        it->floats = r->is_string ? NULL : (p->fbuf ? p->fbuf + r->first : no_floats);
        it->strings = r->is_string ? p->sptr + r->first : NULL;
        p->item_pos[i] = r->pos;
    }
    req->params.items = p->items;
    req->params.count = p->nraw;
    req->param_pos = p->item_pos;
    for (int i = 0; i < req->nargs; i++) {
        coil_arg *a = &req->args[i];
        if (a->kind == COIL_ARG_STRING) a->string = p->sptr[a->first];
        /* An empty array before any number was read: the buffer may still
         * be NULL, and NULL + 0 is undefined. */
        else if (a->kind == COIL_ARG_NUMBERS) a->floats = p->fbuf ? p->fbuf + a->first : no_floats;
        else if (a->kind == COIL_ARG_INTS) a->ints = p->ibuf ? p->ibuf + a->first : no_ints;
        else if (a->kind == COIL_ARG_STRINGS) a->strings = a->count ? p->sptr + a->first : NULL;
    }
    return COIL_OK;
}

/* Skips a request's arguments: everything up to the next request name. */
static coil_status skip_request(coil_parser *p)
{
    coil_status st = advance(p);
    while (st == COIL_OK && p->tok.kind != COIL_TOKEN_NAME && p->tok.kind != COIL_TOKEN_EOF) st = advance(p);
    return st;
}

static coil_status parse_request(coil_parser *p)
{
    coil_token nt = p->tok;
    if (nt.kind != COIL_TOKEN_NAME) {
        if (nt.kind == COIL_TOKEN_RBRACKET)
            return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "unmatched ']'");
        return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "expected a request name, got %s",
                                token_description(&nt));
    }
    if (p->skip_end && p->recording) {
        coil_status st = coil_object_record_request(p, &nt);
        return st == COIL_OK ? skip_request(p) : st;
    }
    if (p->skip_end) {
        if (name_equals(p->skip_begin, nt.text, nt.length)) p->skip_depth++;
        else if (name_equals(p->skip_end, nt.text, nt.length) && --p->skip_depth == 0) p->skip_end = NULL;
        return skip_request(p);
    }
    if (coil_cond_skips(p, nt.text, nt.length)) return skip_request(p);
    int motion_end = nt.length == 9 && memcmp(nt.text, "MotionEnd", 9) == 0;
    if (p->motion == 2 && !motion_end) return skip_request(p);

    const coil_request_def *def = coil_find_request(nt.text, nt.length);
    if (!def) {
        const coil_unsupported_request *u = coil_find_unsupported_request(nt.text, nt.length);
        if (u) {
            /* A block's closer (MotionEnd, ObjectEnd, ...) was announced by its opener. */
            size_t n = strlen(u->name);
            int closer = n > 3 && strcmp(u->name + n - 3, "End") == 0;
            if (!closer && coil_rib_first_time(p, u->name))
                coil_rib_warn(p, nt.line, nt.col, "'%s' is not supported by coil; skipped", u->name);
            if (u->end) {
                p->skip_begin = u->name;
                p->skip_end = u->end;
                p->skip_depth = 1;
                p->skip_path = p->path;
                p->skip_line = nt.line;
                p->skip_col = nt.col;
            }
            /* Motion blocks: keep the first time sample of the request inside. */
            if (strcmp(u->name, "MotionBegin") == 0) {
                p->motion = 1;
                p->motion_path = p->path;
                p->motion_line = nt.line;
                p->motion_col = nt.col;
            }
            if (motion_end) p->motion = 0;
            return skip_request(p);
        }
        const char *guess = coil_suggest_request(nt.text, nt.length);
        if (guess)
            return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT,
                                    "unknown request '%.*s' (did you mean '%s'?)", (int)nt.length, nt.text, guess);
        return coil_rib_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "unknown request '%.*s'",
                                (int)nt.length, nt.text);
    }
    if (p->motion == 1) p->motion = 2;

    coil_request req;
    req.def = def;
    req.name = def->name;
    req.line = nt.line;
    req.col = nt.col;
    req.nargs = 0;
    p->fcount = p->icount = p->slen = p->scount = 0;
    p->nraw = 0;
    coil_status st = advance(p);
    if (st == COIL_OK) st = read_args(p, &req);
    if (st == COIL_OK) st = read_params(p, &req);
    if (st != COIL_OK) return st;
    if (p->tok.kind == COIL_TOKEN_NUMBER || p->tok.kind == COIL_TOKEN_LBRACKET) {
        if (p->nraw == 0)
            return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                    "%s: too many arguments (%s takes %d)", def->name, def->name, req.nargs);
        return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                "%s: expected a parameter name, got %s", def->name, token_description(&p->tok));
    }
    if (p->tok.kind == COIL_TOKEN_RBRACKET)
        return coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT, "unmatched ']'");
    st = finalize_request(p, &req);
    if (st != COIL_OK) return st;
    if ((def->flags & COIL_REQ_OPTION) && p->state.in_world)
        return coil_rib_error(p, req.line, req.col, COIL_ERROR_INPUT, "%s: options must come before WorldBegin",
                                def->name);
    if ((def->flags & COIL_REQ_WORLD) && !p->state.in_world)
        return coil_rib_error(p, req.line, req.col, COIL_ERROR_INPUT,
                                "%s: must be inside WorldBegin/WorldEnd", def->name);
    /* After a world has ended: options for the frames to come (rib/req_frames.c). */
    if ((def->flags & COIL_REQ_OPTION) && p->state.world_seen) st = coil_req_option_after_world(p, &req);
    else st = def->handler(p, &req);
    coil_user_vars_pop(p);
    return st == COIL_OK ? coil_rib_check_scene_memory(p, &req) : st;
}

/* ---- files ------------------------------------------------------------- */

coil_status coil_parser_init(coil_parser *p, coil_context *ctx, coil_scene *scene)
{
    memset(p, 0, sizeof *p);
    p->ctx = ctx;
    coil_arena_init(&p->work);
    coil_state_init(&p->state, ctx, scene, &p->work);
    p->path = "";
    p->dir = "";
    return COIL_OK;
}

void coil_parser_free(coil_parser *p)
{
    coil_state_free(&p->state);
    free(p->fbuf);
    free(p->ibuf);
    free(p->sbuf);
    free(p->soff);
    free(p->sptr);
    free(p->raw);
    free(p->items);
    free(p->item_pos);
    coil_decl_table_free(&p->decls);
    coil_hair_block_free(p->hair);
    p->hair = NULL;
    coil_name_map_free(&p->warned);
    coil_cond_free(&p->cond);
    coil_user_vars_free(&p->uservars);
    for (int d = 0; d < 9; d++) coil_mesh_data_free(&p->heads[d]);
    coil_arena_free(&p->work);
}

static coil_status read_include(coil_parser *p);

coil_status coil_parse_text(coil_parser *p, const char *text, size_t length, const char *path, const char *dir)
{
    return coil_parse_text_at(p, text, length, path, dir, 1);
}

coil_status coil_parse_text_at(coil_parser *p, const char *text, size_t length, const char *path, const char *dir,
                               int line)
{
    const char *outer_path = p->path, *outer_dir = p->dir;
    coil_lexer *outer_lexer = p->lexer;
    coil_token outer_tok = p->tok;
    coil_lexer lexer;
    coil_lexer_init(&lexer, text, length);
    lexer.line = line;
    p->lexer = &lexer;
    p->path = path;
    p->dir = dir ? dir : "";
    int outer_cond_base = p->cond.base;
    p->cond.base = p->cond.count; /* each file closes the IfBegin blocks it opens */
    coil_status st = advance(p);
    while (st == COIL_OK && p->tok.kind != COIL_TOKEN_EOF) {
        st = parse_request(p);
        if (st == COIL_OK && p->include.path) st = read_include(p);
    }
    /* An ObjectBegin (or ArchiveBegin) left open swallows the rest of the
     * file, WorldEnd included: name it rather than the world, at the end of
     * the file (an archive too) that opened it. */
    if (st == COIL_OK && p->skip_end && (p->depth == 0 || p->skip_path == path))
        st = coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                            "%s at %d:%d is never closed (no %s before the end of the file)", p->skip_begin,
                            p->skip_line, p->skip_col, p->skip_end);
    if (st == COIL_OK && p->motion && (p->depth == 0 || p->motion_path == path))
        st = coil_rib_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                            "MotionBegin at %d:%d is never closed (no MotionEnd before the end of the file)",
                            p->motion_line, p->motion_col);
    if (st == COIL_OK) st = coil_cond_check_closed(p);
    p->cond.base = outer_cond_base;
    coil_lexer_free(&lexer);
    p->lexer = outer_lexer;
    p->tok = outer_tok;
    p->path = outer_path;
    p->dir = outer_dir;
    return st;
}

coil_status coil_parse_finish(coil_parser *p)
{
    if (p->state.nblocks > 0) {
        const coil_block *b = &p->state.blocks[p->state.nblocks - 1];
        return coil_fail_at(p->ctx, COIL_ERROR_INPUT, b->path, b->line, b->col,
                            "%s is never closed (no %s before the end of the file)", coil_block_begin_name(b->kind),
                            coil_block_end_name(b->kind));
    }
    return coil_state_finish_frames(&p->state);
}

coil_status coil_parse_file(coil_parser *p, const char *path, const char *shown, int line, int col)
{
    coil_source source;
    coil_status st = coil_source_read(p, path, shown, line, col, &source);
    if (st != COIL_OK) return st;
    p->files[p->nfiles++] = source.id;
    st = coil_parse_text(p, source.text, source.length, path, source.dir);
    p->nfiles--;
    coil_source_free(&source);
    return st;
}

/* The ReadArchive the last request asked for (rib/req_frames.c). */
static coil_status read_include(coil_parser *p)
{
    coil_include inc = p->include;
    p->include.path = NULL;
    p->include.scoped = 0;
    int blocks = p->state.nblocks;
    /* Procedural "DelayedReadArchive": the archive's attributes stay inside it. */
    if (inc.scoped) {
        coil_status st = coil_state_push(&p->state, COIL_BLOCK_ATTRIBUTE, p->path, inc.line, inc.col);
        if (st != COIL_OK) return coil_rib_context_error(p, inc.line, inc.col, st, "Procedural");
    }
    p->depth++;
    coil_status st = coil_parse_file(p, inc.path, inc.shown, inc.line, inc.col);
    p->depth--;
    if (st == COIL_OK && inc.scoped) {
        if (p->state.nblocks != blocks + 1)
            return coil_rib_error(p, inc.line, inc.col, COIL_ERROR_INPUT,
                                  "Procedural: the archive '%s' does not close the blocks it opens", inc.shown);
        st = coil_state_pop(&p->state, COIL_BLOCK_ATTRIBUTE, p->path);
        if (st != COIL_OK) return coil_rib_context_error(p, inc.line, inc.col, st, "Procedural");
    }
    return st;
}
