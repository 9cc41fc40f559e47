/* Loading scenes: files, strings, the built-in demo, and ReadArchive /
 * Include, whose relative paths resolve against the including file's
 * directory. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/parser.h"
#include "util/mem.h"

static void describe_errno(int err, char *buf, size_t len)
{
    if (strerror_r(err, buf, len) != 0) snprintf(buf, len, "error %d", err);
}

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

/* Fails at the request (line > 0) or, for the top file, without position. */
static coil_status file_error(coil_parser *p, int line, int col, coil_status status, const char *fmt,
                              const char *a, const char *b)
{
    if (line > 0) return coil_parse_error(p, line, col, status, fmt, a, b);
    return coil_fail(p->ctx, status, fmt, a, b);
}

/* Reads and parses one file. `shown` is the name as written (for messages),
 * (line, col) the including request, or 0 for the top file. */
static coil_status parse_file(coil_parser *p, const char *path, const char *shown, int line, int col)
{
    char reason[256];
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        describe_errno(errno, reason, sizeof reason);
        return file_error(p, line, col, COIL_ERROR_INPUT, "cannot open '%s': %s", shown, reason);
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0 || S_ISDIR(sb.st_mode)) {
        int e = S_ISDIR(sb.st_mode) ? EISDIR : errno;
        close(fd);
        describe_errno(e, reason, sizeof reason);
        return file_error(p, line, col, COIL_ERROR_INPUT, "cannot open '%s': %s", shown, reason);
    }
    for (int i = 0; i < p->nfiles; i++)
        if (p->files[i].dev == sb.st_dev && p->files[i].ino == sb.st_ino) {
            close(fd);
            return file_error(p, line, col, COIL_ERROR_INPUT, "%s'%s' is already being read (an include cycle)",
                              line > 0 ? "ReadArchive: " : "", shown);
        }
    coil_status st = coil_check_memory(p->ctx, (double)sb.st_size + 1.0, "reading a scene file");
    if (st != COIL_OK) {
        close(fd);
        return line > 0 ? coil_parse_error_ctx(p, line, col, st, NULL) : st;
    }
    size_t cap = (size_t)sb.st_size + 1, len = 0;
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
                return line > 0 ? coil_parse_error_ctx(p, line, col, st, NULL) : st;
            }
            char *t = cap <= SIZE_MAX / 2 ? coil_realloc(text, cap * 2, 1) : NULL;
            if (!t) {
                free(text);
                close(fd);
                return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
            }
            text = t;
            cap *= 2;
        }
        ssize_t n = read(fd, text + len, cap - 1 - len);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            describe_errno(errno, reason, sizeof reason);
            free(text);
            close(fd);
            return file_error(p, line, col, COIL_ERROR_INPUT, "cannot read '%s': %s", shown, reason);
        }
        if (n == 0) break;
        len += (size_t)n;
    }
    close(fd);
    text[len] = '\0';

    const char *dir = directory_of(p, path);
    if (!dir) {
        free(text);
        return file_error(p, line, col, COIL_ERROR_NOMEM, "out of memory reading '%s'%s", shown, "");
    }
    p->files[p->nfiles].dev = sb.st_dev;
    p->files[p->nfiles].ino = sb.st_ino;
    p->nfiles++;
    st = coil_parse_text(p, text, len, path, dir);
    p->nfiles--;
    free(text);
    return st;
}

coil_status coil_req_read_archive(coil_parser *p, const coil_request *req)
{
    if (p->depth >= COIL_MAX_ARCHIVE_DEPTH)
        return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                "%s: archives nested more than %d deep", req->name, COIL_MAX_ARCHIVE_DEPTH);
    /* The nested parse reuses the request buffers: keep what we need. */
    const char *shown = coil_arena_strdup(&p->work, req->args[0].string);
    const char *path = shown ? coil_parse_resolve_path(p, shown) : NULL;
    if (!path) return coil_parse_error(p, req->line, req->col, COIL_ERROR_NOMEM, "out of memory");
    int line = req->line, col = req->col;
    p->depth++;
    coil_status st = parse_file(p, path, shown, line, col);
    p->depth--;
    return st;
}

static coil_status finish(coil_parser *p, coil_scene *scene, coil_status st, coil_scene **out)
{
    if (st == COIL_OK) st = coil_parse_finish(p);
    coil_parser_free(p);
    if (st != COIL_OK) {
        coil_scene_free(scene);
        return st;
    }
    *out = scene;
    return COIL_OK;
}

static coil_status begin(coil_context *ctx, coil_scene **out, coil_parser *p, coil_scene **scene)
{
    if (!ctx) return COIL_ERROR_INPUT;
    if (!out) return coil_fail(ctx, COIL_ERROR_INPUT, "no place for the scene (out is NULL)");
    *out = NULL;
    ctx->error[0] = '\0';
    *scene = coil_scene_alloc();
    if (!*scene) return coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory creating a scene");
    coil_parser_init(p, ctx, *scene);
    return COIL_OK;
}

coil_status coil_scene_load_file(coil_context *ctx, const char *path, coil_scene **out)
{
    coil_parser p;
    coil_scene *scene;
    coil_status st = begin(ctx, out, &p, &scene);
    if (st != COIL_OK) return st;
    if (!path) {
        coil_parser_free(&p);
        coil_scene_free(scene);
        return coil_fail(ctx, COIL_ERROR_INPUT, "no scene file given");
    }
    return finish(&p, scene, parse_file(&p, path, path, 0, 0), out);
}

coil_status coil_scene_load_string(coil_context *ctx, const char *text, const char *name, const char *dir,
                                   coil_scene **out)
{
    coil_parser p;
    coil_scene *scene;
    coil_status st = begin(ctx, out, &p, &scene);
    if (st != COIL_OK) return st;
    if (!text) {
        coil_parser_free(&p);
        coil_scene_free(scene);
        return coil_fail(ctx, COIL_ERROR_INPUT, "no scene text given");
    }
    const char *shown = coil_arena_strdup(&p.work, name ? name : "<string>");
    const char *d = coil_arena_strdup(&p.work, dir ? dir : "");
    if (!shown || !d) st = coil_fail(ctx, COIL_ERROR_NOMEM, "out of memory");
    else st = coil_parse_text(&p, text, strlen(text), shown, d);
    return finish(&p, scene, st, out);
}

coil_status coil_scene_load_demo(coil_context *ctx, coil_scene **out)
{
    return coil_scene_load_string(ctx, coil_demo_scene_text, "demo", NULL, out);
}
