/* Reading scene files: whole files into memory under the context's memory
 * limit, include cycles refused, and relative paths resolved against the
 * including file's directory. Parsing is the parser's (rib/parser.c). */
#include "core/error.h"
#include "rib/source.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rib/diag.h"
#include "util/array.h"
#include "util/mem.h"

/* The directory part of path ("" for a bare name), in the work arena. */
static const char *directory_of(coil_parser *p, const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash) return "";
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    char *d = coil_arena_alloc(&p->work, n + 1, 1);
    if (d) memcpy(d, path, n);
    return d;
}

/* The offset of the first byte in text[0..n) that no scene file holds (a
 * NUL, or bytes that are not UTF-8), or n if there is none. A sequence cut
 * off at n is not judged. */
static size_t first_binary_byte(const unsigned char *t, size_t n)
{
    size_t i = 0;
    while (i < n) {
        unsigned char c = t[i];
        if (c == 0) return i;
        if (c < 0x80) {
            i++;
            continue;
        }
        size_t k = c >= 0xC2 && c <= 0xDF ? 1 : c >= 0xE0 && c <= 0xEF ? 2 : c >= 0xF0 && c <= 0xF4 ? 3 : 0;
        if (k == 0) return i;
        for (size_t j = 1; j <= k; j++)
            if (i + j < n && (t[i + j] & 0xC0) != 0x80) return i;
        i += k + 1;
    }
    return n;
}

/* Fails at the request (line > 0) or, for the top file, without position. */
static coil_status file_error(coil_parser *p, int line, int col, coil_status status, const char *fmt,
                              const char *a, const char *b)
{
    if (line > 0) return coil_rib_error(p, line, col, status, fmt, a, b);
    return coil_fail(p->ctx, status, fmt, a, b);
}

coil_status coil_source_read(coil_parser *p, const char *path, const char *shown, int line, int col,
                             coil_source *out)
{
    memset(out, 0, sizeof *out);
    char reason[256];
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        coil_describe_errno(errno, reason, sizeof reason);
        return file_error(p, line, col, COIL_ERROR_INPUT, "cannot open '%s': %s", shown, reason);
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0 || S_ISDIR(sb.st_mode)) {
        int e = S_ISDIR(sb.st_mode) ? EISDIR : errno;
        close(fd);
        coil_describe_errno(e, reason, sizeof reason);
        return file_error(p, line, col, COIL_ERROR_INPUT, "cannot open '%s': %s", shown, reason);
    }
    for (int i = 0; i < p->nfiles; i++)
        if (p->files[i].dev == sb.st_dev && p->files[i].ino == sb.st_ino) {
            close(fd);
            return file_error(p, line, col, COIL_ERROR_INPUT, "%s'%s' is already being read (an include cycle)",
                              line > 0 ? "ReadArchive: " : "", shown);
        }
    coil_status st = coil_check_memory(p->ctx, (double)sb.st_size + 2.0, "reading a scene file");
    if (st != COIL_OK) {
        close(fd);
        return line > 0 ? coil_rib_context_error(p, line, col, st, NULL) : st;
    }
    /* A pipe or a device has no size: binary data (/dev/urandom) is told
     * from its first KiB rather than read to the memory limit. Regular
     * files are bounded by their size; the lexer names the first bad byte. */
    int sniff = !S_ISREG(sb.st_mode);
    /* One byte more than the file and its NUL: the read that finds the end
     * of the file then has room, and the buffer is not doubled (a copy of
     * the whole file) only to learn that nothing is left. */
    size_t cap = (size_t)sb.st_size + 2, len = 0;
    /* A big file's text in whole 2 MiB blocks, which coil_alloc backs by
     * huge pages: the read then faults in one page per 2 MiB, not 512 (the
     * text lives only while its file is parsed). */
    const size_t huge = (size_t)2 << 20;
    if (cap >= huge / 2 && cap <= SIZE_MAX - huge) cap = (cap + huge - 1) / huge * huge;
    char *text = coil_alloc(cap, 1);
    if (!text) {
        close(fd);
        return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
    }
    for (;;) {
        if (len + 1 >= cap) { /* the file grew, or st_size was 0 (a pipe) */
            /* An endless source (a FIFO, /dev/zero) stops at the limit. */
            st = coil_check_memory(p->ctx, (double)cap * 2.0, "reading a scene file");
            if (st != COIL_OK) {
                free(text);
                close(fd);
                return line > 0 ? coil_rib_context_error(p, line, col, st, NULL) : st;
            }
            if (cap > SIZE_MAX / 2 || COIL_ARRAY_RESERVE(text, &cap, cap * 2, 0) != COIL_OK) {
                free(text);
                close(fd);
                return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
            }
        }
        ssize_t n = read(fd, text + len, cap - 1 - len);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            coil_describe_errno(errno, reason, sizeof reason);
            free(text);
            close(fd);
            return file_error(p, line, col, COIL_ERROR_INPUT, "cannot read '%s': %s", shown, reason);
        }
        if (n > 0) len += (size_t)n;
        if (sniff && (len >= 1024 || n == 0)) {
            sniff = 0;
            size_t head = len < 1024 ? len : 1024, at = first_binary_byte((const unsigned char *)text, head);
            if (at < head) {
                char what[96];
                snprintf(what, sizeof what, "byte 0x%02x at offset %zu", (unsigned char)text[at], at);
                free(text);
                close(fd);
                return file_error(p, line, col, COIL_ERROR_INPUT,
                                  "'%s' is binary data, not a scene file (%s; binary RIB is not supported)", shown,
                                  what);
            }
        }
        if (n == 0) break;
    }
    close(fd);
    text[len] = '\0';

    const char *dir = directory_of(p, path);
    if (!dir) {
        free(text);
        return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
    }
    /* Remembered so that no output may be written over it (render/render.c). */
    if (!coil_scene_note_input(p->state.scene, path)) {
        free(text);
        return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
    }
    out->text = text;
    out->length = len;
    out->dir = dir;
    out->id.dev = sb.st_dev;
    out->id.ino = sb.st_ino;
    return COIL_OK;
}

void coil_source_free(coil_source *source)
{
    free(source->text);
    source->text = NULL;
}


const char *coil_rib_resolve_path(coil_parser *p, const char *name)
{
    if (name[0] == '/' || !p->dir || !p->dir[0]) return coil_arena_strdup(&p->work, name);
    size_t dl = strlen(p->dir), nl = strlen(name);
    char *r = coil_arena_alloc(&p->work, dl + nl + 2, 1);
    if (!r) return NULL;
    memcpy(r, p->dir, dl);
    size_t k = dl;
    if (p->dir[dl - 1] != '/') r[k++] = '/';
    memcpy(r + k, name, nl + 1);
    return r;
}

