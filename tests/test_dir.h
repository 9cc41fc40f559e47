/* A temporary directory per test (CMocka setup/teardown), shared by the
 * tests that write files. */
#ifndef COIL_TEST_DIR_H
#define COIL_TEST_DIR_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct test_dir {
    char path[256];
} test_dir;

static int make_dir(void **state)
{
    test_dir *dir = calloc(1, sizeof *dir);
    assert_non_null(dir);
    const char *tmp = getenv("TMPDIR");
    snprintf(dir->path, sizeof dir->path, "%s/coil-test-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    assert_non_null(mkdtemp(dir->path));
    *state = dir;
    return 0;
}

/* Removes the directory's files (tests make no subdirectories) and the directory. */
static int remove_dir(void **state)
{
    test_dir *dir = *state;
    DIR *d = opendir(dir->path);
    if (d) {
        struct dirent *e;
        char file[600];
        while ((e = readdir(d)) != NULL) {
            if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
            snprintf(file, sizeof file, "%s/%s", dir->path, e->d_name);
            unlink(file);
        }
        closedir(d);
    }
    rmdir(dir->path);
    free(dir);
    return 0;
}

static void dir_file(const test_dir *dir, const char *name, char *out, size_t len)
{
    snprintf(out, len, "%s/%s", dir->path, name);
}

/* Number of entries in the directory besides . and ..; *only gets the last name. */
static int count_entries(const test_dir *dir, char *only, size_t len)
{
    DIR *d = opendir(dir->path);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        if (only) snprintf(only, len, "%s", e->d_name);
        n++;
    }
    closedir(d);
    return n;
}

#endif
