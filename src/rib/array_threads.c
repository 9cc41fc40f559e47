/* Converting a big array's numbers on several threads. The text up to the
 * next ']' is cut at whitespace bytes into pieces; each piece is converted
 * by coil_lexer_read_floats into its own stretch of the output (room for
 * one number per two bytes), up to the first '#' in it. The pieces are then
 * joined in order, up to the first that stopped before its end: up to
 * there the text holds only numbers and whitespace, so every cut fell
 * between two numbers and each number was converted as the serial reader
 * converts it. Whatever stopped a piece (a comment, a string, a bad
 * number) is left to the serial reader, at the same position. */
#include "rib/array_threads.h"

#include <string.h>

#include "hair/parallel.h"

/* Pieces per thread: threads that share cores with other work take pieces
 * in turn rather than one half each. */
#define PIECES_PER_THREAD 4
#define MAX_PIECES 256

typedef struct piece {
    const char *begin, *end;
    size_t first;              /* its stretch of the output */
    size_t count;              /* numbers read */
    const char *stop;          /* where reading stopped (end: the whole piece) */
    int lines;                 /* newlines before stop */
    const char *line_start;    /* after the last of them */
} piece;

typedef struct piece_job {
    piece *pieces;
    float *out;
} piece_job;

static int is_space(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

static const char *array_end(const coil_lexer *lx)
{
    const char *close = memchr(lx->pos, ']', (size_t)(lx->end - lx->pos));
    return close ? close : lx->end;
}

size_t coil_array_threads_room(const coil_lexer *lx, size_t min_bytes)
{
    if (lx->error_status != COIL_OK) return 0;
    size_t bytes = (size_t)(array_end(lx) - lx->pos);
    if (bytes < min_bytes || bytes == 0) return 0;
    return bytes / 2 + MAX_PIECES;
}

static int convert_pieces(void *user, int begin, int end)
{
    piece_job *job = user;
    for (int i = begin; i < end; i++) {
        piece *pc = &job->pieces[i];
        /* A comment may run on into the next piece: stop before it. */
        const char *hash = memchr(pc->begin, '#', (size_t)(pc->end - pc->begin));
        coil_lexer sub;
        memset(&sub, 0, sizeof sub); /* not coil_lexer_init: no byte-order mark inside a file */
        sub.pos = sub.line_start = pc->begin;
        sub.end = hash ? hash : pc->end;
        sub.error_status = COIL_OK;
        pc->count = coil_lexer_read_floats(&sub, job->out + pc->first, (size_t)(pc->end - pc->begin) / 2 + 1);
        pc->stop = sub.pos;
        pc->lines = sub.line;
        pc->line_start = sub.line_start;
    }
    return 1;
}

size_t coil_array_threads_read(coil_lexer *lx, float *out, size_t room, int threads)
{
    if (lx->error_status != COIL_OK) return 0;
    const char *from = lx->pos, *to = array_end(lx);
    size_t bytes = (size_t)(to - from);
    int t = coil_hair_thread_count(threads);
    int npieces = t * PIECES_PER_THREAD;
    if (npieces > MAX_PIECES) npieces = MAX_PIECES;
    if ((size_t)npieces > bytes / 64 + 1) npieces = (int)(bytes / 64 + 1);
    piece pieces[MAX_PIECES];
    /* Cuts at the first whitespace byte from each equal share on. */
    int n = 0;
    size_t first = 0;
    const char *at = from;
    while (at < to && n < npieces) {
        const char *cut = n == npieces - 1 ? to : from + bytes / (size_t)npieces * (size_t)(n + 1);
        if (cut < at) cut = at;
        while (cut < to && !is_space((unsigned char)*cut)) cut++;
        piece *pc = &pieces[n++];
        pc->begin = at;
        pc->end = cut;
        pc->first = first;
        first += (size_t)(cut - at) / 2 + 1;
        at = cut;
    }
    if (n == 0 || first > room) return 0;
    piece_job job = {pieces, out};
    (void)coil_hair_parallel(n, t, 1, convert_pieces, &job); /* converting cannot fail */
    size_t total = 0;
    const char *stop = from;
    for (int i = 0; i < n; i++) {
        const piece *pc = &pieces[i];
        if (pc->first != total) memmove(out + total, out + pc->first, pc->count * sizeof *out);
        total += pc->count;
        lx->line += pc->lines;
        if (pc->lines) lx->line_start = pc->line_start;
        stop = pc->stop;
        if (pc->stop != pc->end) break;
    }
    lx->pos = stop;
    return total;
}
