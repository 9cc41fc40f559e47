/* Nearest names, for "did you mean" in messages (rib/names.h). */
#include "rib/names.h"

#include <limits.h>
#include <string.h>

/* Optimal string alignment distance (Levenshtein plus swaps of two
 * neighbouring letters, the commonest typo: "detial"). */
int coil_edit_distance(const char *a, size_t la, const char *b)
{
    enum { MAXN = 48 };
    size_t lb = strlen(b);
    if (la > MAXN) la = MAXN;
    if (lb > MAXN) lb = MAXN;
    int rows[3][MAXN + 1]; /* rows i-2, i-1 and i of the distance matrix */
    for (size_t j = 0; j <= lb; j++) rows[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int *cur = rows[i % 3], *prev = rows[(i + 2) % 3], *prev2 = rows[(i + 1) % 3];
        cur[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int best = prev[j - 1] + cost;
            if (prev[j] + 1 < best) best = prev[j] + 1;
            if (cur[j - 1] + 1 < best) best = cur[j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && prev2[j - 2] + 1 < best)
                best = prev2[j - 2] + 1;
            cur[j] = best;
        }
    }
    return rows[la % 3][lb];
}

int coil_is_typo_of(int distance, size_t length)
{
    /* Close enough to be a typo: a third of the name, at least one edit. */
    int limit = (int)length / 3;
    if (limit < 1) limit = 1;
    return distance <= limit;
}

const char *coil_nearest_name(const char *name, size_t length, const char *const *names, size_t n)
{
    const char *best = NULL;
    int best_d = INT_MAX;
    for (size_t i = 0; i < n; i++) {
        int d = coil_edit_distance(name, length, names[i]);
        if (d < best_d) best_d = d, best = names[i];
    }
    return best && coil_is_typo_of(best_d, length) ? best : NULL;
}
