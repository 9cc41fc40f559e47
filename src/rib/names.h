/* Nearest names, for "did you mean" in messages: the request table and the
 * parameter reader suggest the known name a misspelt one is closest to. */
#ifndef COIL_RIB_NAMES_H
#define COIL_RIB_NAMES_H

#include <stddef.h>

/* Levenshtein distance between a[0..la) and the string b (names are short: longer ones are cut). */
int coil_edit_distance(const char *a, size_t la, const char *b);
/* Whether `distance` edits from a name of `length` bytes is close enough to be a typo. */
int coil_is_typo_of(int distance, size_t length);
/* The name among names[0..n) nearest to name[0..length), if it is close
 * enough to be a typo; else NULL. */
const char *coil_nearest_name(const char *name, size_t length, const char *const *names, size_t n);

#endif
