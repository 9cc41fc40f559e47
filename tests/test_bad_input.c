/* Every file in tests/bad/ must fail to load with exactly the message its
 * first line announces ("## expect: <message after the path>") and the status
 * its second line names ("## status: input" or "## status: limit"). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "coil/coil.h"

static void silent(void *user, const char *message)
{
    (void)user;
    (void)message;
}

static void read_header(const char *path, char *expect, size_t elen, coil_status *status)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    char line[2048];
    assert_non_null(fgets(line, sizeof line, f));
    const char *tag = "## expect: ";
    if (strncmp(line, tag, strlen(tag)) != 0) fail_msg("%s: first line must be '## expect: ...'", path);
    line[strcspn(line, "\r\n")] = '\0';
    snprintf(expect, elen, "%s", line + strlen(tag));
    *status = COIL_ERROR_INPUT;
    if (fgets(line, sizeof line, f) && strncmp(line, "## status: limit", 16) == 0) *status = COIL_ERROR_LIMIT;
    fclose(f);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void test_bad_files(void **state)
{
    (void)state;
    const char *root = getenv("COIL_SOURCE_ROOT");
    assert_non_null(root);
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/tests/bad", root);
    DIR *d = opendir(dir);
    assert_non_null(d);
    char *names[512];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < 512) {
        size_t len = strlen(e->d_name);
        if (len > 4 && strcmp(e->d_name + len - 4, ".rib") == 0) names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], compare_names);
    assert_true(n >= 25);

    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_context_set_warning_handler(ctx, silent, NULL);
    int failures = 0;
    for (int i = 0; i < n; i++) {
        char path[4600], expect[2048], want[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        coil_status want_status;
        read_header(path, expect, sizeof expect, &want_status);
        snprintf(want, sizeof want, "%s:%s", path, expect);
        coil_scene *scene = (coil_scene *)&ctx; /* must be reset to NULL */
        coil_status st = coil_scene_load_file(ctx, path, &scene);
        const char *got = coil_context_error(ctx);
        if (st != want_status || strcmp(got, want) != 0 || scene != NULL) {
            print_message("%s:\n  status %d, expected %d\n  got      %s\n  expected %s\n", names[i], st,
                          want_status, got, want);
            failures++;
        }
        coil_scene_free(scene == (coil_scene *)&ctx ? NULL : scene);
        free(names[i]);
    }
    coil_context_free(ctx);
    assert_int_equal(failures, 0);
}

/* Archives nested more than 32 deep: a chain of distinct files. */
static void test_archive_depth(void **state)
{
    (void)state;
    char tmpl[] = "/tmp/coil_depth_XXXXXX";
    char *dir = mkdtemp(tmpl);
    assert_non_null(dir);
    char path[600];
    for (int i = 0; i <= 33; i++) {
        snprintf(path, sizeof path, "%s/a%d.rib", dir, i);
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        if (i < 33) fprintf(f, "# level %d\nReadArchive \"a%d.rib\"\n", i, i + 1);
        else fprintf(f, "WorldBegin\nWorldEnd\n");
        fclose(f);
    }
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    snprintf(path, sizeof path, "%s/a0.rib", dir);
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_ERROR_INPUT);
    assert_null(scene);
    char want[800];
    snprintf(want, sizeof want, "%s/a32.rib:2:1: error: ReadArchive: archives nested more than 32 deep", dir);
    assert_string_equal(coil_context_error(ctx), want);
    /* 32 levels are fine: start one file further down */
    snprintf(path, sizeof path, "%s/a1.rib", dir);
    assert_int_equal(coil_scene_load_file(ctx, path, &scene), COIL_OK);
    coil_scene_free(scene);
    coil_context_free(ctx);
    for (int i = 0; i <= 33; i++) {
        snprintf(path, sizeof path, "%s/a%d.rib", dir, i);
        unlink(path);
    }
    rmdir(dir);
}

static void test_missing_top_file(void **state)
{
    (void)state;
    coil_context *ctx = coil_context_new();
    coil_scene *scene = NULL;
    assert_int_equal(coil_scene_load_file(ctx, "/nonexistent/scene.rib", &scene), COIL_ERROR_INPUT);
    assert_null(scene);
    assert_string_equal(coil_context_error(ctx), "cannot open '/nonexistent/scene.rib': No such file or directory");
    /* A string with an error names the string. */
    assert_int_equal(coil_scene_load_string(ctx, "WorldBegin\n Sphre 1 -1 1 360\n", "inline", NULL, &scene),
                     COIL_ERROR_INPUT);
    assert_string_equal(coil_context_error(ctx), "inline:2:2: error: unknown request 'Sphre' (did you mean 'Sphere'?)");
    coil_context_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_archive_depth),
        cmocka_unit_test(test_missing_top_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
